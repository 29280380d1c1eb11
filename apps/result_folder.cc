#include "result_folder.h"

#include <Eigen/Core>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "coplanar/core/error.h"
#include "coplanar/core/output_dir.h"

namespace coplanar::cli {
namespace fs = std::filesystem;

void RequireResultFolder(const std::string& dir) {
  if (!fs::is_directory(dir)) ThrowInputError(dir, "not a folder");
}

Json ReadResultSummary(const std::string& dir) {
  std::ifstream in(fs::path(dir) / "summary.json");
  if (!in) return Json();
  std::stringstream text;
  text << in.rdbuf();
  try {
    return Json::Parse(text.str());
  } catch (const std::exception&) {
    return Json();
  }
}

namespace {
// `n` numbers of a JSON array into `out`; false when it is anything else.
bool Numbers(const Json* array, int n, double* out) {
  if (!array || !array->is_array() || array->size() != static_cast<size_t>(n)) {
    return false;
  }
  for (int i = 0; i < n; ++i) {
    if (array->at(i).type() != Json::Type::kNumber) return false;
    out[i] = array->at(i).number();
  }
  return true;
}
}  // namespace

WorldFloor FloorFromSummary(const Json& summary) {
  const Json* frame =
      summary.is_object() ? summary.Get("world_frame") : nullptr;
  const Json* valid = frame ? frame->Get("valid") : nullptr;
  if (!valid || valid->type() != Json::Type::kBool || !valid->boolean()) {
    return {};
  }
  Eigen::Matrix3d rotation;
  Eigen::Vector3d translation;
  const Json* rows = frame->Get("world_from_camera");
  if (!rows || !rows->is_array() || rows->size() != 3 ||
      !Numbers(frame->Get("translation"), 3, translation.data())) {
    return {};
  }
  for (int r = 0; r < 3; ++r) {
    double row[3];
    if (!Numbers(&rows->at(r), 3, row)) return {};
    rotation.row(r) << row[0], row[1], row[2];
  }
  return WorldFloor::FromWorldFrame(rotation, translation);
}

void AddToFolderWhenInside(const std::string& dir, const std::string& path) {
  const fs::path parent = fs::path(path).parent_path().empty()
                              ? fs::path(".")
                              : fs::path(path).parent_path();
  std::error_code ec;
  if (fs::equivalent(parent, dir, ec)) {
    AddToManifest(dir, fs::path(path).filename().string());
  }
}

}  // namespace coplanar::cli
