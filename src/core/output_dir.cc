#include "coplanar/core/output_dir.h"

#include <unistd.h>

#include <filesystem>
#include <system_error>

#include "coplanar/core/error.h"

namespace coplanar {
namespace fs = std::filesystem;

OutputDir::OutputDir(const std::string& dir) : dir_(dir) {
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec)) {
    ThrowInputError(dir, "output path exists and is not a folder");
  }
  fs::create_directories(dir, ec);
  if (ec) ThrowInputError(dir, "cannot create output folder: " + ec.message());
  staging_ = (fs::path(dir) /
              (".coplanar-staging-" + std::to_string(::getpid())))
                 .string();
  fs::create_directories(staging_, ec);
  if (ec || ::access(staging_.c_str(), W_OK) != 0) {
    ThrowInputError(dir, "output folder is not writable");
  }
}

OutputDir::~OutputDir() {
  std::error_code ec;
  fs::remove_all(staging_, ec);
}

std::string OutputDir::Stage(const std::string& name) {
  names_.push_back(name);
  return (fs::path(staging_) / name).string();
}

std::string OutputDir::Final(const std::string& name) const {
  return (fs::path(dir_) / name).string();
}

void OutputDir::Commit() {
  if (committed_) return;
  for (const std::string& name : names_) {
    fs::path from = fs::path(staging_) / name;
    std::error_code ec;
    if (!fs::exists(from, ec)) continue;  // staged but never written
    fs::rename(from, Final(name), ec);
    if (ec) ThrowInputError(Final(name), "cannot rename: " + ec.message());
  }
  committed_ = true;
}

AtomicFile::AtomicFile(const std::string& path)
    : path_(path), temp_(path + ".tmp-" + std::to_string(::getpid())) {}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    std::error_code ec;
    fs::remove(temp_, ec);
  }
}

void AtomicFile::Commit() {
  std::error_code ec;
  fs::rename(temp_, path_, ec);
  if (ec) ThrowInputError(path_, "cannot rename: " + ec.message());
  committed_ = true;
}

}  // namespace coplanar
