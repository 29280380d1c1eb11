#pragma once
// All-or-nothing output: files are written into a hidden staging folder
// inside the output directory and renamed to their final names only by
// Commit(). If the command fails (exception, early return) the destructor
// removes the staging folder, so no half-written file ever carries a final
// name and nothing the user already had is touched.
#include <string>
#include <vector>

namespace coplanar {

class OutputDir {
 public:
  // Creates `dir` (and parents) if needed; throws InputError naming the
  // folder when it cannot be created or written.
  explicit OutputDir(const std::string& dir);
  ~OutputDir();
  OutputDir(const OutputDir&) = delete;
  OutputDir& operator=(const OutputDir&) = delete;

  // Where to write `name` now (inside the staging folder).
  std::string Stage(const std::string& name);
  // Final path of `name` (valid after Commit()).
  std::string Final(const std::string& name) const;
  // Renames every staged file to its final name.
  void Commit();

  const std::string& dir() const { return dir_; }

 private:
  std::string dir_;
  std::string staging_;
  std::vector<std::string> names_;
  bool committed_ = false;
};

// Writes one file atomically: write to PATH.tmp-PID, rename on Commit().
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
  bool committed_ = false;
};

}  // namespace coplanar
