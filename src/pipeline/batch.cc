#include "coplanar/pipeline/batch.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "coplanar/core/csv.h"
#include "coplanar/core/error.h"
#include "coplanar/core/output_dir.h"
#include "coplanar/io/json.h"

extern char** environ;

namespace coplanar {
namespace fs = std::filesystem;

namespace {

constexpr int kMaxJobs = 256;
constexpr const char* kStateFolder = ".batch";  // per-clip logs and states

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// A folder name from a file stem: letters, digits, '.', '-', '_' only.
std::string SafeName(const std::string& stem) {
  std::string name;
  for (char c : stem) {
    const bool ok = std::isalnum(static_cast<unsigned char>(c)) || c == '.' ||
                    c == '-' || c == '_';
    name += ok ? c : '_';
  }
  if (name.empty() || name[0] == '.') name = "clip" + name;
  return name;
}

// batch.csv has no quoting (the file contract): commas and line breaks in a
// free text become ';' and ' '.
std::string CsvText(std::string text) {
  for (char& c : text) {
    if (c == ',') c = ';';
    if (c == '\n' || c == '\r') c = ' ';
  }
  return text;
}

std::string ReadWhole(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// What a finished run left: OUT/.batch/NAME.state holds "EXIT SECONDS" on
// its first line and the error line (if any) on the second.
struct ClipState {
  bool exists = false;
  int exit_code = -1;
  double seconds = NAN;
  std::string error;
};

fs::path StatePath(const std::string& out, const std::string& name) {
  return fs::path(out) / kStateFolder / (name + ".state");
}
fs::path LogPath(const std::string& out, const std::string& name) {
  return fs::path(out) / kStateFolder / (name + ".log");
}
fs::path SummaryPath(const std::string& out, const std::string& name) {
  return fs::path(out) / name / "summary.json";
}

ClipState ReadState(const std::string& out, const std::string& name) {
  ClipState state;
  std::ifstream in(StatePath(out, name));
  if (!in) return state;
  std::string first;
  if (!std::getline(in, first)) return state;
  std::istringstream s(first);
  if (!(s >> state.exit_code)) return state;
  s >> state.seconds;
  std::getline(in, state.error);
  state.exists = true;
  return state;
}

void WriteState(const std::string& out, const std::string& name,
                const ClipState& state) {
  const fs::path path = StatePath(out, name);
  AtomicFile file(path.string());
  {
    OutputFile o(file.temp_path());
    o << state.exit_code << ' ' << CsvNumber(state.seconds, 4) << '\n'
      << state.error << '\n';
    o.Close();
  }
  file.Commit();
}

bool IsDone(const std::string& out, const BatchClip& clip) {
  const ClipState state = ReadState(out, clip.name);
  if (state.exists && state.exit_code != 0) return false;
  return fs::exists(SummaryPath(out, clip.name));
}

// The run's own message: the last "...: error: ..." line of its log.
std::string ErrorLine(const fs::path& log, int exit_code, int signal) {
  std::ifstream in(log);
  std::string line, found;
  while (std::getline(in, line)) {
    const size_t at = line.find("error: ");
    if (at != std::string::npos) found = line.substr(at + 7);
  }
  if (!found.empty()) return found;
  if (signal > 0) return "killed by signal " + std::to_string(signal);
  return "exit status " + std::to_string(exit_code) + " (see " + log.string() +
         ")";
}

BatchRow RowOf(const std::string& out, const BatchClip& clip) {
  BatchRow row;
  row.clip = clip.name;
  row.video = clip.video;
  const ClipState state = ReadState(out, clip.name);
  row.exit_code = state.exists ? state.exit_code : -1;
  row.seconds = state.seconds;
  row.min_leg_coverage_pct = NAN;
  row.max_leg_median_rms_px = NAN;
  if (!IsDone(out, clip)) {
    row.status = state.exists ? "failed" : "pending";
    row.error = state.error;
    return row;
  }
  row.status = "done";
  if (!state.exists)
    row.exit_code = 0;  // done by another means (a run by hand)
  try {
    const Json summary = Json::Parse(ReadWhole(SummaryPath(out, clip.name)));
    if (const Json* input = summary.Get("input")) {
      if (const Json* frames = input->Get("frames")) {
        row.frames = static_cast<int>(frames->number());
      }
    }
    if (const Json* legs = summary.Get("legs")) {
      for (size_t i = 0; i < legs->size(); ++i) {
        const Json& leg = legs->at(i);
        const Json* frames = leg.Get("frames");
        const Json* done = leg.Get("frames_reconstructed");
        const Json* rms = leg.Get("median_rms_px");
        if (frames && done && frames->number() > 0) {
          const double pct = 100.0 * done->number() / frames->number();
          if (!(pct >= row.min_leg_coverage_pct))
            row.min_leg_coverage_pct = pct;
        }
        if (rms && rms->type() == Json::Type::kNumber &&
            !(rms->number() <= row.max_leg_median_rms_px)) {
          row.max_leg_median_rms_px = rms->number();
        }
      }
    }
    if (const Json* warnings = summary.Get("warnings")) {
      row.warnings = static_cast<int>(warnings->size());
    }
  } catch (const std::exception& e) {
    row.status = "failed";
    row.error = SummaryPath(out, clip.name).string() +
                ": unreadable summary (" + e.what() + ")";
  }
  return row;
}

// Holds an exclusive flock on OUT/.batch/lock while it lives.
class BatchLock {
 public:
  explicit BatchLock(const std::string& out) {
    const std::string path = (fs::path(out) / kStateFolder / "lock").string();
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) ThrowInputError(path, "cannot open the batch lock");
    if (::flock(fd_, LOCK_EX) != 0) {
      ::close(fd_);
      ThrowInputError(path, "cannot lock");
    }
  }
  ~BatchLock() {
    ::flock(fd_, LOCK_UN);
    ::close(fd_);
  }
  BatchLock(const BatchLock&) = delete;
  BatchLock& operator=(const BatchLock&) = delete;

 private:
  int fd_ = -1;
};

void WriteBatchCsv(const std::string& path, const std::vector<BatchRow>& rows) {
  AtomicFile file(path);
  {
    OutputFile o(file.temp_path());
    o << "clip,video,status,exit_code,seconds,frames,min_leg_coverage_pct,"
         "max_leg_median_rms_px,warnings,error\n";
    for (const BatchRow& r : rows) {
      o << CsvText(r.clip) << ',' << CsvText(r.video) << ',' << r.status << ','
        << r.exit_code << ',' << CsvNumber(r.seconds, 4) << ',' << r.frames
        << ',' << CsvNumber(r.min_leg_coverage_pct, 4) << ','
        << CsvNumber(r.max_leg_median_rms_px, 4) << ',' << r.warnings << ','
        << CsvText(r.error) << '\n';
    }
    o.Close();
  }
  file.Commit();
}

std::vector<BatchRow> RewriteCsv(const BatchOptions& options,
                                 const std::vector<BatchClip>& clips,
                                 const std::string& csv_path) {
  BatchLock lock(options.out_dir);
  std::vector<BatchRow> rows;
  for (const BatchClip& clip : clips)
    rows.push_back(RowOf(options.out_dir, clip));
  WriteBatchCsv(csv_path, rows);
  return rows;
}

std::vector<std::string> RunArguments(const BatchOptions& options,
                                      const BatchClip& clip) {
  std::vector<std::string> args = {
      options.coplanar_exe,
      "run",
      clip.video,
      "--out",
      (fs::path(options.out_dir) / clip.name).string(),
      "--quiet"};
  args.insert(args.end(), options.run_args.begin(), options.run_args.end());
  const std::string camera =
      clip.camera.empty() ? options.camera_path : clip.camera;
  if (!camera.empty()) {
    args.push_back("--camera");
    args.push_back(camera);
  }
  if (clip.thigh_length_m > 0) {
    args.push_back("--thigh-length");
    args.push_back(CsvNumber(clip.thigh_length_m, 9));
  }
  return args;
}

pid_t Spawn(const std::vector<std::string>& args, const fs::path& log) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  std::vector<char*> argv;
  for (const std::string& a : args)
    argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, args[0].c_str(), &actions, nullptr,
                             argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) {
    throw std::runtime_error(args[0] + ": cannot start (" + std::strerror(rc) +
                             ")");
  }
  return pid;
}

}  // namespace

void BatchOptions::Check() const {
  if (inputs.empty()) {
    throw InputError("no clips given: name video files or a manifest CSV");
  }
  if (out_dir.empty()) throw InputError("--out is required");
  if (jobs < 1 || jobs > kMaxJobs) ThrowBadOption("-j", jobs, "must be 1..256");
  if (shard_count < 1 || shard_index < 0 || shard_index >= shard_count) {
    ThrowBadOption(
        "--shard",
        std::to_string(shard_index) + "/" + std::to_string(shard_count),
        "must be I/N with 0 <= I < N");
  }
}

void ParseShard(const std::string& text, int* index, int* count) {
  const size_t slash = text.find('/');
  size_t used_i = 0, used_n = 0;
  try {
    if (slash == std::string::npos) throw std::invalid_argument("no slash");
    const std::string i = text.substr(0, slash), n = text.substr(slash + 1);
    *index = std::stoi(i, &used_i);
    *count = std::stoi(n, &used_n);
    if (used_i != i.size() || used_n != n.size()) {
      throw std::invalid_argument("trailing text");
    }
  } catch (const std::exception&) {
    ThrowBadOption("--shard", text,
                   "must be I/N, e.g. 0/4 (Slurm: "
                   "$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT)");
  }
  if (*count < 1 || *index < 0 || *index >= *count) {
    ThrowBadOption("--shard", text, "must be I/N with 0 <= I < N");
  }
}

std::vector<BatchClip> ReadBatchClips(const std::vector<std::string>& inputs) {
  std::vector<BatchClip> clips;
  for (const std::string& input : inputs) {
    if (!EndsWith(input, ".csv")) {
      if (!fs::exists(input)) ThrowInputError(input, "no such file");
      BatchClip clip;
      clip.video = input;
      clips.push_back(clip);
      continue;
    }
    CsvReader csv(input, {"video"});
    const fs::path base = fs::path(input).parent_path();
    auto resolve = [&](const std::string& p) {
      if (p.empty() || fs::path(p).is_absolute()) return p;
      return (base / p).lexically_normal().string();
    };
    while (csv.Next()) {
      BatchClip clip;
      clip.video = resolve(csv.Text("video"));
      if (clip.video.empty()) csv.Fail("empty video");
      if (csv.Has("camera")) clip.camera = resolve(csv.Text("camera"));
      if (csv.Has("name")) clip.name = csv.Text("name");
      if (csv.Has("thigh_length") && !csv.Text("thigh_length").empty()) {
        const double t = csv.Number("thigh_length");
        if (!std::isnan(t)) {
          if (!(t > 0 && t < 10)) csv.Fail("thigh_length must be 0..10 metres");
          clip.thigh_length_m = t;
        }
      }
      clips.push_back(clip);
    }
  }
  // Unique folder names in list order, so every shard names a clip alike:
  // the video's stem, with its folder's name where one stem comes from
  // several folders (cam1/walk.mp4, cam2/walk.mp4 -> cam1_walk, cam2_walk),
  // then _2, _3 for a video listed again.
  std::map<std::string, std::set<std::string>> folders_of_stem;
  for (const BatchClip& clip : clips) {
    const fs::path video(clip.video);
    folders_of_stem[video.stem().string()].insert(video.parent_path().string());
  }
  std::set<std::string> used;
  for (BatchClip& clip : clips) {
    const fs::path video(clip.video);
    std::string base = video.stem().string();
    const std::string folder = video.parent_path().filename().string();
    if (folders_of_stem[base].size() > 1 && !folder.empty() && folder != "." &&
        folder != "..") {
      base = folder + "_" + base;
    }
    const std::string stem = SafeName(clip.name.empty() ? base : clip.name);
    std::string name = stem;
    for (int k = 2; used.count(name); ++k)
      name = stem + "_" + std::to_string(k);
    used.insert(name);
    clip.name = name;
  }
  return clips;
}

std::vector<BatchClip> ShardOf(const std::vector<BatchClip>& clips, int index,
                               int count) {
  std::vector<BatchClip> share;
  for (size_t k = 0; k < clips.size(); ++k) {
    if (static_cast<int>(k % count) == index) share.push_back(clips[k]);
  }
  return share;
}

BatchResult RunBatch(const BatchOptions& options) {
  options.Check();
  const std::vector<BatchClip> clips = ReadBatchClips(options.inputs);
  if (clips.empty()) throw InputError("the manifest lists no clips");
  std::error_code ec;
  fs::create_directories(fs::path(options.out_dir) / kStateFolder, ec);
  if (ec)
    ThrowInputError(options.out_dir, "cannot create (" + ec.message() + ")");

  BatchResult result;
  result.csv_path = (fs::path(options.out_dir) / "batch.csv").string();
  std::vector<BatchClip> queue;
  for (const BatchClip& clip :
       ShardOf(clips, options.shard_index, options.shard_count)) {
    if (!options.force && IsDone(options.out_dir, clip)) {
      ++result.skipped;
      if (options.progress) {
        std::fprintf(stderr, "%s: already done (--force redoes it)\n",
                     clip.name.c_str());
      }
    } else {
      queue.push_back(clip);
    }
  }

  struct Running {
    BatchClip clip;
    std::chrono::steady_clock::time_point start;
  };
  std::map<pid_t, Running> running;
  size_t next = 0;
  while (next < queue.size() || !running.empty()) {
    if (InterruptSignal() != 0) {
      // SIGINT/SIGTERM: no new clip; the running ones get the signal (they
      // clean up after themselves) and stay pending for a rerun.
      for (const auto& [child, r] : running) ::kill(child, InterruptSignal());
      for (const auto& [child, r] : running) ::waitpid(child, nullptr, 0);
      ThrowIfInterrupted();
    }
    while (next < queue.size() &&
           static_cast<int>(running.size()) < options.jobs) {
      const BatchClip& clip = queue[next++];
      const pid_t pid = Spawn(RunArguments(options, clip),
                              LogPath(options.out_dir, clip.name));
      running[pid] = {clip, std::chrono::steady_clock::now()};
    }
    int status = 0;
    const pid_t pid = ::waitpid(-1, &status, 0);
    if (pid < 0) {
      if (errno == EINTR) continue;
      throw std::runtime_error(std::string("waitpid: ") + std::strerror(errno));
    }
    auto it = running.find(pid);
    if (it == running.end()) continue;  // not one of ours
    const Running done = it->second;
    running.erase(it);
    ClipState state;
    state.exists = true;
    state.seconds = std::chrono::duration<double>(
                        std::chrono::steady_clock::now() - done.start)
                        .count();
    const int signal = WIFSIGNALED(status) ? WTERMSIG(status) : 0;
    state.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + signal;
    if (state.exit_code != 0) {
      state.error = ErrorLine(LogPath(options.out_dir, done.clip.name),
                              state.exit_code, signal);
    }
    WriteState(options.out_dir, done.clip.name, state);
    ++result.ran;
    if (options.progress) {
      std::fprintf(stderr, "%s: %s (%.1f s)%s%s\n", done.clip.name.c_str(),
                   state.exit_code == 0 ? "done" : "failed", state.seconds,
                   state.error.empty() ? "" : ": ", state.error.c_str());
    }
    RewriteCsv(options, clips, result.csv_path);  // progress visible as it goes
  }

  result.rows = RewriteCsv(options, clips, result.csv_path);
  for (size_t k = 0; k < result.rows.size(); ++k) {
    const BatchRow& row = result.rows[k];
    if (row.status == "failed") {
      ++result.failed;
      if (static_cast<int>(k % options.shard_count) == options.shard_index) {
        ++result.failed_in_shard;
      }
    }
    if (row.status == "pending") ++result.pending;
  }
  return result;
}

}  // namespace coplanar
