#pragma once
// All-or-nothing output (docs/reliability.md). An output folder belongs to
// one run: every file is written into a sibling staging folder
// (PARENT/.NAME.coplanar-staging-PID) and Commit() swaps it in as a whole:
// the old folder is renamed aside, the new one renamed in, the old one
// removed; when the swap fails the old folder is put back. A reader sees
// the old result or the new one, never a mix, and no stale file of an
// earlier run stays. A lock file beside the folder (flock) keeps a second
// run on the same folder out, with a clear message.
//
// Because the whole folder is replaced, a folder holding files coplanar
// did not write (no entry in its manifest, .coplanar-output) is refused, and
// so is a run whose input files lie inside its output folder.
#include <fstream>
#include <string>
#include <vector>

namespace coplanar {

class OutputDir {
 public:
  // Takes the lock, creates the parents of `dir` when absent (removed again
  // when the run fails) and the staging folder. Throws InputError naming the
  // folder when it is not a folder, holds files coplanar did not write, is
  // locked by another run, or cannot be written, and naming the input when
  // one of `inputs` (paths; empty ones ignored) lies inside `dir`.
  explicit OutputDir(const std::string& dir,
                     const std::vector<std::string>& inputs = {});
  // Without Commit(): removes the staging folder and the parents it created;
  // the previous folder is untouched.
  ~OutputDir();
  OutputDir(const OutputDir&) = delete;
  OutputDir& operator=(const OutputDir&) = delete;

  // Where to write `name` now (inside the staging folder).
  std::string Stage(const std::string& name);
  // Final path of `name` (valid after Commit()).
  std::string Final(const std::string& name) const;
  // fsyncs the staged files and swaps the staging folder in for `dir`.
  // Throws InputError naming the folder when the swap fails (the previous
  // folder is then back in place).
  void Commit();

  const std::string& dir() const { return dir_; }
  const std::string& staging() const { return staging_; }

  // Tests: make the next Commit() fail after the old folder was moved aside
  // (as a failed rename would), to show that it is put back.
  static void FailNextSwapForTesting();

 private:
  void Lock();
  void Unlock();
  void RemoveLeftovers();
  std::string dir_;  // absolute, normalised
  std::string parent_;
  std::string staging_;
  std::string aside_;  // where the old folder waits during the swap
  std::string lock_path_;
  int lock_fd_ = -1;
  std::vector<std::string> created_parents_;  // deepest first
  std::vector<std::string> names_;
  std::vector<int> cleanup_slots_;  // RegisterInterruptCleanup() slots
  bool committed_ = false;
};

// An output stream whose Close() flushes and closes it and throws
// InputError naming the file when any write failed (disk full, permission,
// I/O error): the one checked way to write a file. The constructor throws
// when the file cannot be created. Destroying it without Close() closes it
// silently (the failure path: the file is a temporary that is removed).
class OutputFile : public std::ofstream {
 public:
  explicit OutputFile(const std::string& path);
  void Close();
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

// Lists `name` in the manifest of the coplanar folder `dir` when it has one
// (a file added later by `coplanar report` or `animate`), so that the next
// run may still replace the folder. Throws InputError naming it on failure.
void AddToManifest(const std::string& dir, const std::string& name);

// Writes `text` to `path` through OutputFile (checked, throws naming it).
void WriteTextFile(const std::string& path, const std::string& text);

// Flushes a written file's data to the disk (fsync); throws InputError
// naming it on failure.
void SyncFile(const std::string& path);

// Writes one file atomically: write to PATH.tmp-PID, fsync and rename on
// Commit().
class AtomicFile {
 public:
  explicit AtomicFile(const std::string& path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  const std::string& temp_path() const { return temp_; }
  void Commit();

 private:
  std::string path_;
  std::string temp_;
  int cleanup_slot_ = -1;
  bool committed_ = false;
};

}  // namespace coplanar
