#pragma once
// Shared test helpers: temporary folders, running the CLI, named tolerances.
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <tuple>

namespace coplanar::testing {

// Named tolerances (docs/reference.md "Style").
constexpr double kNoiseFreeRelTol = 1e-6;  // exact data, relative
constexpr double kPaperNormalTolDeg = 0.3;

// A fresh folder under the build tree, removed when the test ends.
class TempDir {
 public:
  explicit TempDir(const std::string& name = "tmp") {
    static int counter = 0;
    path_ = std::filesystem::temp_directory_path() /
            ("coplanar-test-" + name + "-" + std::to_string(::getpid()) + "-" +
             std::to_string(counter++));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::string operator/(const std::string& name) const {
    return (path_ / name).string();
  }
  std::string str() const { return path_.string(); }

 private:
  std::filesystem::path path_;
};

struct CommandResult {
  int exit_code;
  std::string output;  // stdout and stderr together
};

// Runs `command` in the shell; stdout and stderr together.
inline CommandResult RunShell(const std::string& command) {
  CommandResult result{-1, ""};
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (!pipe) return result;
  std::array<char, 4096> buffer;
  size_t n;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0) {
    result.output.append(buffer.data(), n);
  }
  int status = ::pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

// Runs the built `coplanar` binary with `args` (a shell-quoted string).
inline CommandResult RunCoplanar(const std::string& args) {
#ifdef COPLANAR_BINARY
  return RunShell(std::string(COPLANAR_BINARY) + " " + args);
#else
  return RunShell("coplanar " + args);
#endif
}

inline std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void WriteText(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

// Number of entries in a folder (0 when absent).
inline int CountEntries(const std::string& dir) {
  if (!std::filesystem::exists(dir)) return 0;
  int n = 0;
  for (auto& e : std::filesystem::directory_iterator(dir)) {
    (void)e;
    ++n;
  }
  return n;
}

// scripts/render-blender's visible.csv: (frame, leg, joint) -> the
// marker's own sphere is the first surface on the ray through its centre.
inline std::map<std::tuple<int, std::string, std::string>, bool> ReadVisibleCsv(
    const std::string& path) {
  std::map<std::tuple<int, std::string, std::string>, bool> out;
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream s(line);
    int frame = 0, visible = 0;
    std::string leg, joint;
    s >> frame >> leg >> joint >> visible;
    out[{frame, leg, joint}] = visible != 0;
  }
  return out;
}

}  // namespace coplanar::testing
