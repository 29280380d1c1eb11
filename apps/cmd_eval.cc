// coplanar eval: quality of trajectories.csv against synth's truth.csv.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "command.h"
#include "coplanar/core/camera.h"
#include "coplanar/core/error.h"
#include "coplanar/core/output_dir.h"
#include "coplanar/core/trajectories.h"
#include "coplanar/io/eval.h"
#include "coplanar/io/json.h"

namespace coplanar::cli {
namespace {

std::vector<std::string> SplitCommas(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream s(text);
  std::string item;
  while (std::getline(s, item, ',')) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

// The unit of a run's trajectories.csv is stated in the summary.json beside
// it; "unknown" without one.
std::string UnitFromSummary(const std::string& estimate_path) {
  const std::filesystem::path summary =
      std::filesystem::path(estimate_path).parent_path() / "summary.json";
  std::ifstream in(summary);
  if (!in) return "unknown";
  std::stringstream text;
  text << in.rdbuf();
  try {
    const Json j = Json::Parse(text.str());
    if (const Json* u = j.Get("units")) return u->string();
  } catch (const std::exception&) {
  }
  return "unknown";
}

// A file beside another (synth's camera.yml beside truth.csv, a run's
// planes.csv beside trajectories.csv); "" when there is none.
std::string Beside(const std::string& path, const char* name) {
  const std::filesystem::path p =
      std::filesystem::path(path).parent_path() / name;
  return std::filesystem::exists(p) ? p.string() : "";
}

int RunEval(int argc, char** argv) {
  std::string truth_path, estimate_path, json_path, legs, camera_path,
      planes_path;
  bool measured_only = false, table_only = false, json_only = false;
  ArgParser parser(
      "eval",
      "Compares 3D trajectories with the truth (docs/reference.md \"How "
      "quality is "
      "measured\"): per leg, P-MPJPE after one similarity alignment over the "
      "clip (% of the true thigh length and mm), knee-flexion RMSE (no "
      "alignment; also on the frames whose true knee is hidden), coverage "
      "(frames with every joint reconstructed, measured vs model, over the "
      "frames where the leg's markers are in the camera's image) and each "
      "window's plane error (the angle between the fitted plane and the best "
      "plane through the true markers). Prints JSON, then a short table.");
  parser.AddOption("truth", "FILE", &truth_path,
                   "truth.csv (frame,time_s,leg,joint,x,y,z,visible; metres)");
  parser.AddOption("estimate", "FILE", &estimate_path,
                   "trajectories.csv written by coplanar run/solve");
  parser.AddOption("camera", "FILE", &camera_path,
                   "the clip's camera: coverage counts the frames whose "
                   "markers project inside its image (default: camera.yml "
                   "beside the truth, else every frame)");
  parser.AddOption("planes", "FILE", &planes_path,
                   "planes.csv for the plane error (default: the one beside "
                   "the estimate, if any)");
  parser.AddOption("json", "FILE", &json_path,
                   "also write the JSON to this file");
  parser.AddOption("legs", "LIST", &legs,
                   "comma-separated legs (default: all)");
  parser.AddFlag("measured-only", &measured_only,
                 "compare only frames the estimate marks measured");
  parser.AddFlag("table", &table_only, "print only the table");
  parser.AddFlag("json-only", &json_only, "print only the JSON");
  if (!parser.Parse(argc, argv)) return kExitOk;
  if (truth_path.empty()) throw InputError("--truth is required");
  if (estimate_path.empty()) throw InputError("--estimate is required");

  Trajectories3D truth = ReadTrajectoriesCsv(truth_path);
  truth.unit = "m";  // synth's truth.csv is in metres
  Trajectories3D estimate = ReadTrajectoriesCsv(estimate_path);
  estimate.unit = UnitFromSummary(estimate_path);
  EvalOptions options;
  options.legs = SplitCommas(legs);
  options.measured_only = measured_only;
  if (camera_path.empty()) camera_path = Beside(truth_path, "camera.yml");
  if (!camera_path.empty()) options.camera = Camera::Load(camera_path);
  if (planes_path.empty()) planes_path = Beside(estimate_path, "planes.csv");
  const std::vector<WindowPlane> planes =
      planes_path.empty() ? std::vector<WindowPlane>{}
                          : ReadWindowPlanesCsv(planes_path);
  const EvalResult result = Evaluate(truth, estimate, options, planes);
  Json json = result.ToJson();
  json["truth"] = truth_path;
  json["estimate"] = estimate_path;
  json["camera"] = camera_path;
  json["planes_file"] = planes_path;
  if (!json_path.empty()) {
    AtomicFile file(json_path);
    WriteJsonFile(file.temp_path(), json);
    file.Commit();
  }
  if (!table_only) std::printf("%s\n", json.Dump(2).c_str());
  if (!json_only)
    std::printf("%s%s", table_only ? "" : "\n", result.Table().c_str());
  return kExitOk;
}

}  // namespace

COPLANAR_COMMAND("eval", "compare trajectories.csv with a truth.csv", RunEval);

}  // namespace coplanar::cli
