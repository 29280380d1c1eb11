// coplanar eval: quality of trajectories.csv against synth's truth.csv.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "command.h"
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

int RunEval(int argc, char** argv) {
  std::string truth_path, estimate_path, json_path, legs;
  bool measured_only = false, table_only = false, json_only = false;
  ArgParser parser(
      "eval",
      "Compares 3D trajectories with the truth (docs/reference.md \"How "
      "quality is "
      "measured\"): per leg, P-MPJPE after one similarity alignment over the "
      "clip (% of the true thigh length and mm), knee-flexion RMSE (no "
      "alignment) and coverage (frames with every joint reconstructed, "
      "measured vs model). Prints JSON, then a short table.");
  parser.AddOption("truth", "FILE", &truth_path,
                   "truth.csv (frame,time_s,leg,joint,x,y,z,visible; metres)");
  parser.AddOption("estimate", "FILE", &estimate_path,
                   "trajectories.csv written by coplanar run/solve");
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
  const EvalResult result = Evaluate(truth, estimate, options);
  Json json = result.ToJson();
  json["truth"] = truth_path;
  json["estimate"] = estimate_path;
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
