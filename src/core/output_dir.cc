#include "coplanar/core/output_dir.h"

#include <fcntl.h>
#include <pthread.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <set>
#include <system_error>

#include "coplanar/core/error.h"
#include "coplanar/core/progress.h"

namespace coplanar {
namespace fs = std::filesystem;

namespace {

constexpr const char* kManifest = ".coplanar-output";
bool g_fail_next_swap = false;

std::string ErrnoText(int error) {
  return error != 0 ? std::strerror(error) : "I/O error";
}

// fsync of a file or folder (a folder's fsync makes renames in it durable).
void SyncPath(const std::string& path, bool folder) {
  const int fd =
      ::open(path.c_str(), (folder ? O_DIRECTORY : 0) | O_RDONLY | O_CLOEXEC);
  if (fd < 0) ThrowInputError(path, "cannot open to sync: " + ErrnoText(errno));
  const int r = ::fsync(fd);
  const int error = errno;
  ::close(fd);
  if (r != 0) ThrowInputError(path, "cannot sync to disk: " + ErrnoText(error));
}

// The files a coplanar folder's manifest lists.
std::set<std::string> ReadManifest(const fs::path& dir) {
  std::set<std::string> names;
  std::ifstream in(dir / kManifest);
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty()) names.insert(line);
  }
  return names;
}

// An entry of `dir` no coplanar run wrote (empty when none).
std::string ForeignEntry(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return "";
  const std::set<std::string> ours = ReadManifest(dir);
  std::vector<std::string> foreign;
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name != kManifest && !ours.count(name)) foreign.push_back(name);
  }
  if (foreign.empty()) return "";
  std::sort(foreign.begin(), foreign.end());
  return foreign.front();
}

bool StartsWith(const std::string& s, const std::string& prefix) {
  return s.compare(0, prefix.size(), prefix) == 0;
}

}  // namespace

void AddToManifest(const std::string& dir, const std::string& name) {
  const fs::path manifest = fs::path(dir) / kManifest;
  std::error_code ec;
  if (!fs::exists(manifest, ec)) return;
  std::set<std::string> names = ReadManifest(dir);
  if (!names.insert(name).second) return;
  std::string text;
  for (const std::string& n : names) text += n + "\n";
  AtomicFile file(manifest.string());
  WriteTextFile(file.temp_path(), text);
  file.Commit();
}

void OutputDir::FailNextSwapForTesting() { g_fail_next_swap = true; }

namespace {

// Holds SIGINT and SIGTERM while the output's folders are made and
// registered for cleanup: one arriving in between found nothing to undo,
// ended the run at once and left the new parents behind. It is delivered
// when released, and the run then unwinds as from any other point.
class InterruptsHeld {
 public:
  InterruptsHeld() {
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &set, &previous_);
  }
  ~InterruptsHeld() { pthread_sigmask(SIG_SETMASK, &previous_, nullptr); }
  InterruptsHeld(const InterruptsHeld&) = delete;
  InterruptsHeld& operator=(const InterruptsHeld&) = delete;

 private:
  sigset_t previous_;
};

}  // namespace

OutputDir::OutputDir(const std::string& dir,
                     const std::vector<std::string>& inputs) {
  if (dir.empty()) throw InputError("an output folder is required (--out)");
  std::error_code ec;
  fs::path path = fs::absolute(dir, ec).lexically_normal();
  if (path.filename().empty()) path = path.parent_path();
  std::error_code link_ec;
  if (fs::is_symlink(path, link_ec)) path = fs::canonical(path, ec);
  if (ec || path == path.root_path() || path.filename() == "." ||
      path.filename() == "..") {
    ThrowInputError(dir, "not usable as an output folder");
  }
  dir_ = path.string();
  parent_ = path.parent_path().string();
  const std::string name = path.filename().string();
  const std::string pid = std::to_string(::getpid());
  staging_ =
      (fs::path(parent_) / ("." + name + ".coplanar-staging-" + pid)).string();
  aside_ = (fs::path(parent_) / ("." + name + ".coplanar-old-" + pid)).string();
  lock_path_ = (fs::path(parent_) / ("." + name + ".coplanar-lock")).string();

  if (fs::exists(path, ec) && !fs::is_directory(path, ec)) {
    ThrowInputError(dir, "output path exists and is not a folder");
  }
  // Inputs inside the folder would be deleted by the swap.
  const fs::path canonical_dir = fs::weakly_canonical(path, ec);
  for (const std::string& input : inputs) {
    if (input.empty()) continue;
    const std::string in =
        fs::weakly_canonical(fs::absolute(input, ec), ec).string();
    if (StartsWith(in, canonical_dir.string() + "/")) {
      ThrowInputError(input, "is inside the output folder " + dir +
                                 ", which a run replaces as a whole; choose "
                                 "another --out");
    }
  }
  const std::string foreign = ForeignEntry(path);
  if (!foreign.empty()) {
    ThrowInputError(dir, "holds '" + foreign +
                             "', which coplanar did not write; a run replaces "
                             "its output folder as a whole, so give a new or "
                             "empty folder (or one an earlier run wrote)");
  }

  const InterruptsHeld held;  // until everything made is registered
  // Parents first (the staging folder and the lock live beside `dir`).
  for (fs::path p = parent_; !p.empty() && !fs::exists(p, ec);
       p = p.parent_path()) {
    created_parents_.push_back(p.string());
    if (p == p.root_path()) break;
  }
  fs::create_directories(parent_, ec);
  if (ec) {
    created_parents_.clear();
    ThrowInputError(dir, "cannot create output folder: " + ec.message());
  }
  try {
    Lock();
    RemoveLeftovers();
    fs::create_directory(staging_, ec);
    if (ec || ::access(staging_.c_str(), W_OK) != 0) {
      ThrowInputError(dir, "output folder is not writable" +
                               (ec ? ": " + ec.message() : std::string()));
    }
    // What a signal handler removes when the run cannot unwind in time.
    cleanup_slots_.push_back(RegisterInterruptCleanup(staging_, 't'));
    cleanup_slots_.push_back(RegisterInterruptCleanup(lock_path_, 'f'));
    for (const std::string& p : created_parents_) {
      cleanup_slots_.push_back(RegisterInterruptCleanup(p, 'd'));
    }
  } catch (...) {
    Unlock();
    for (const std::string& p : created_parents_) fs::remove(p, ec);
    throw;
  }
}

void OutputDir::Lock() {
  for (int attempt = 0;; ++attempt) {
    const int fd =
        ::open(lock_path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) {
      ThrowInputError(dir_, "output folder is not writable (cannot create " +
                                lock_path_ + ": " + ErrnoText(errno) + ")");
    }
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      char pid[32] = {0};
      const ssize_t n = ::pread(fd, pid, sizeof(pid) - 1, 0);
      ::close(fd);
      std::string holder = n > 0 ? std::string(pid, n) : "";
      while (!holder.empty() &&
             (holder.back() == '\n' || holder.back() == ' ')) {
        holder.pop_back();
      }
      const std::string who = holder.empty() ? "" : " (pid " + holder + ")";
      ThrowInputError(dir_, "another coplanar run" + who +
                                " is writing this folder; wait for it to "
                                "finish or choose another --out");
    }
    // The holder before us may have removed the lock file while we opened
    // it: the lock is ours only when the path still names our file.
    struct stat held, named;
    if (::fstat(fd, &held) == 0 && ::stat(lock_path_.c_str(), &named) == 0 &&
        held.st_ino == named.st_ino && held.st_dev == named.st_dev) {
      const std::string pid = std::to_string(::getpid()) + "\n";
      if (::ftruncate(fd, 0) == 0) {
        [[maybe_unused]] ssize_t w = ::pwrite(fd, pid.data(), pid.size(), 0);
      }
      lock_fd_ = fd;
      return;
    }
    ::close(fd);
    if (attempt > 100) ThrowInputError(dir_, "cannot take the output lock");
  }
}

void OutputDir::Unlock() {
  if (lock_fd_ < 0) return;
  ::unlink(lock_path_.c_str());
  ::close(lock_fd_);
  lock_fd_ = -1;
}

// Staging and aside folders of runs that were killed (SIGKILL, power loss):
// we hold the lock, so no live run uses them.
void OutputDir::RemoveLeftovers() {
  std::error_code ec;
  const std::string name = fs::path(dir_).filename().string();
  const std::string staging_prefix = "." + name + ".coplanar-staging-";
  const std::string aside_prefix = "." + name + ".coplanar-old-";
  std::vector<fs::path> leftovers;
  for (const fs::directory_entry& e : fs::directory_iterator(parent_, ec)) {
    const std::string entry = e.path().filename().string();
    if (StartsWith(entry, staging_prefix) || StartsWith(entry, aside_prefix)) {
      leftovers.push_back(e.path());
    }
  }
  for (const fs::path& p : leftovers) {
    if (StartsWith(p.filename().string(), aside_prefix) &&
        !fs::exists(dir_, ec)) {
      // Killed between moving the old folder aside and the new one in.
      fs::rename(p, dir_, ec);
      if (!ec) continue;
    }
    fs::remove_all(p, ec);
  }
}

OutputDir::~OutputDir() {
  for (int slot : cleanup_slots_) UnregisterInterruptCleanup(slot);
  std::error_code ec;
  fs::remove_all(staging_, ec);
  Unlock();
  if (!committed_) {
    // Parents this run created, deepest first, when still empty.
    for (const std::string& p : created_parents_) {
      if (!fs::is_directory(p, ec) || !fs::is_empty(p, ec)) break;
      fs::remove(p, ec);
    }
  }
}

std::string OutputDir::Stage(const std::string& name) {
  if (std::find(names_.begin(), names_.end(), name) == names_.end()) {
    names_.push_back(name);
  }
  return (fs::path(staging_) / name).string();
}

std::string OutputDir::Final(const std::string& name) const {
  return (fs::path(dir_) / name).string();
}

void OutputDir::Commit() {
  if (committed_) return;
  std::error_code ec;
  // Manifest: what this run wrote, so the next run may replace it.
  std::string manifest;
  std::vector<std::string> entries;
  for (const fs::directory_entry& e : fs::directory_iterator(staging_)) {
    entries.push_back(e.path().filename().string());
  }
  std::sort(entries.begin(), entries.end());
  for (const std::string& e : entries) manifest += e + "\n";
  WriteTextFile((fs::path(staging_) / kManifest).string(), manifest);
  for (const fs::directory_entry& e :
       fs::recursive_directory_iterator(staging_)) {
    if (e.is_regular_file()) SyncPath(e.path().string(), false);
  }
  SyncPath(staging_, true);

  struct Hold {  // no cleanup from a signal handler during the swap
    Hold() { HoldInterruptCleanup(true); }
    ~Hold() { HoldInterruptCleanup(false); }
  } hold;
  // A signal that came before the swap stops the run here: the previous
  // result stays. One that comes during the swap is recorded only, and
  // cleared once the new result is in place (MarkResultCommitted).
  ThrowIfInterrupted();
  const bool had_old = fs::exists(dir_, ec);
  if (had_old) {
    const std::string foreign = ForeignEntry(dir_);
    if (!foreign.empty()) {
      ThrowInputError(dir_, "'" + foreign +
                                "' appeared in the folder during the run; "
                                "left everything as it was");
    }
    fs::rename(dir_, aside_, ec);
    if (ec) {
      ThrowInputError(dir_,
                      "cannot move the previous result aside: " + ec.message());
    }
  }
  if (g_fail_next_swap) {
    g_fail_next_swap = false;
    ec = std::make_error_code(std::errc::io_error);
  } else {
    fs::rename(staging_, dir_, ec);
  }
  if (ec) {
    std::error_code back;
    if (had_old) fs::rename(aside_, dir_, back);
    ThrowInputError(
        dir_, "cannot move the new result in: " + ec.message() +
                  (had_old && !back ? " (the previous result is back in place)"
                                    : ""));
  }
  committed_ = true;
  MarkResultCommitted();
  SyncPath(parent_, true);
  if (had_old) {
    fs::remove_all(aside_, ec);
    if (ec)
      Warn(aside_ + ": cannot remove the previous result: " + ec.message());
  }
}

OutputFile::OutputFile(const std::string& path) : path_(path) {
  errno = 0;
  open(path, std::ios::out | std::ios::trunc | std::ios::binary);
  if (!is_open())
    ThrowInputError(path, "cannot write file: " + ErrnoText(errno));
}

void OutputFile::Close() {
  errno = 0;
  if (is_open()) flush();
  int error = errno;
  const bool flushed = !fail();
  if (is_open()) close();
  if (error == 0) error = errno;
  if (!flushed || fail()) {
    ThrowInputError(path_, "write failed: " + ErrnoText(error));
  }
}

void WriteTextFile(const std::string& path, const std::string& text) {
  OutputFile out(path);
  out << text;
  out.Close();
}

void SyncFile(const std::string& path) { SyncPath(path, false); }

AtomicFile::AtomicFile(const std::string& path)
    : path_(path), temp_(path + ".tmp-" + std::to_string(::getpid())) {
  cleanup_slot_ = RegisterInterruptCleanup(temp_, 'f');
}

AtomicFile::~AtomicFile() {
  UnregisterInterruptCleanup(cleanup_slot_);
  if (!committed_) {
    std::error_code ec;
    fs::remove(temp_, ec);
  }
}

void AtomicFile::Commit() {
  SyncFile(temp_);
  std::error_code ec;
  fs::rename(temp_, path_, ec);
  if (ec) ThrowInputError(path_, "cannot rename: " + ec.message());
  committed_ = true;
}

}  // namespace coplanar
