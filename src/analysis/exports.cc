#include "coplanar/analysis/exports.h"

#include <sstream>

#include "coplanar/analysis/c3d_export.h"
#include "coplanar/analysis/hip_flexion.h"
#include "coplanar/core/error.h"
#include "coplanar/io/bvh.h"
#include "coplanar/io/mot.h"

namespace coplanar {

void ExportOptions::SetExports(const std::string& list) {
  write_trc = write_c3d = write_mot = write_csv = write_bvh = false;
  std::stringstream s(list);
  std::string name;
  while (std::getline(s, name, ',')) {
    if (name == "trc") {
      write_trc = true;
    } else if (name == "c3d") {
      write_c3d = true;
    } else if (name == "mot") {
      write_mot = true;
    } else if (name == "csv") {
      write_csv = true;
    } else if (name == "bvh") {
      write_bvh = true;
    } else if (name == "all") {
      write_trc = write_c3d = write_mot = write_csv = write_bvh = true;
    } else if (!name.empty()) {
      throw InputError("--export: '" + name +
                       "' is not an export (trc, c3d, mot, csv, bvh, all)");
    }
  }
}

void ExportOptions::Check(double rate_hz) const {
  filter.Check(rate_hz);
  world.Check();
  gait.Check();
}

namespace {

Json GaitJson(const GaitResult& g, const std::string& unit) {
  Json j = Json::Object();
  const GaitParameters& p = g.parameters;
  j["cycles"] = p.cycles;
  j["cadence_steps_per_min"] = p.cadence_steps_per_min;
  j["stride_time_s"] = p.stride_time_s;
  j["stance_pct"] = p.stance_pct;
  j["swing_pct"] = p.swing_pct;
  j["stride_length"] = p.stride_length;
  j["step_length"] = p.step_length;
  j["speed_per_s"] = p.speed;
  j["length_unit"] = unit;
  int strikes = 0, offs = 0;
  for (const GaitEvent& e : g.events) {
    strikes += e.event == "heel_strike";
    offs += e.event == "toe_off";
  }
  j["heel_strikes"] = strikes;
  j["toe_offs"] = offs;
  j["method"] =
      "Zeni 2008 adapted: heel strike at the ankle's largest forward "
      "displacement from the waists' midpoint along the walking direction, "
      "toe off at its smallest";
  return j;
}

}  // namespace

ExportResult AnalyseForExport(Trajectories3D* t, double rate_hz,
                              const ExportOptions& options) {
  options.Check(rate_hz);
  ExportResult r;
  r.frame = EstimateWorldFrame(*t, options.world);
  ApplyWorldFrame(r.frame, t);
  Json& w = r.world_json;
  w["valid"] = r.frame.valid;
  if (!r.frame.valid) {
    w["note"] = r.frame.note;
    r.warnings.push_back("no world frame (" + r.frame.note +
                         "): exports are in the camera frame, y up");
  } else {
    w["axes"] =
        "x walking direction, y up, z right; origin on the floor "
        "under the first stance ankle";
    w["stance_frames"] = r.frame.stance_frames;
    w["floor_fit_rms"] = r.frame.floor_rms;
    w["ankle_height"] = options.world.ankle_height;
    w["camera_height"] = r.frame.camera_height;
    w["camera_tilt_deg"] = r.frame.camera_tilt_deg;
    w["camera_roll_deg"] = r.frame.camera_roll_deg;
    w["unit"] = t->unit;
    Json& rot = w["world_from_camera"] = Json::Array();
    for (int i = 0; i < 3; ++i) {
      rot.Push(Json::Numbers({r.frame.world_from_camera(i, 0),
                              r.frame.world_from_camera(i, 1),
                              r.frame.world_from_camera(i, 2)}));
    }
    w["translation"] =
        Json::Numbers({r.frame.translation.x(), r.frame.translation.y(),
                       r.frame.translation.z()});
  }
  r.filtered = *t;
  FilterTrajectories(&r.filtered, rate_hz, options.filter, /*camera=*/true);
  r.angles = ComputeAngles(r.filtered, options.angles);
  if (r.frame.valid) {
    GaitAnalysisOptions gait = options.gait;
    gait.waist = options.angles.waist;
    gait.knee = options.angles.knee;
    gait.ankle = options.angles.ankle;
    r.gait = AnalyseGait(r.filtered, r.angles, rate_hz, gait);
    HipFlexionOptions hip;
    hip.waist = options.angles.waist;
    hip.knee = options.angles.knee;
    AddHipFlexion(r.filtered, &r.angles, hip);
  }
  r.gait_json = GaitJson(r.gait, t->unit);
  Json& f = r.gait_json["filter"] = Json::Object();
  f["enabled"] = options.filter.enabled;
  f["type"] = "zero-lag Butterworth low-pass (forward-backward)";
  f["cutoff_hz"] = options.filter.cutoff_hz;
  f["order"] = options.filter.order;
  return r;
}

std::vector<std::string> WriteExports(
    const ExportResult& r, double rate_hz, const ExportOptions& options,
    const std::function<std::string(const std::string&)>& stage) {
  std::vector<std::string> names;
  auto path = [&](const std::string& name) {
    names.push_back(name);
    return stage(name);
  };
  const bool world = options.world_frame && r.frame.valid;
  if (options.write_trc) {
    TrcOptions trc = options.trc;
    trc.rate_hz = rate_hz;
    trc.axes = world ? TrcAxes::kWorld : TrcAxes::kYUp;
    WriteTrc(path("trajectories.trc"), r.filtered, trc);
  }
  if (options.write_c3d) {
    TrcOptions c3d = options.trc;
    c3d.axes = world ? TrcAxes::kWorld : TrcAxes::kYUp;
    WriteTrajectoriesC3d(path("trajectories.c3d"), r.filtered, r.gait, rate_hz,
                         c3d);
  }
  if (options.write_mot) WriteMot(path("angles.mot"), r.angles);
  if (options.write_bvh && world) {
    BvhOptions bvh;
    bvh.frame_time_s = 1.0 / rate_hz;
    bvh.waist = options.angles.waist;
    bvh.knee = options.angles.knee;
    bvh.ankle = options.angles.ankle;
    WriteBvh(path("legs.bvh"), r.filtered, bvh);
  }
  if (options.write_csv) {
    WriteEventsCsv(path("events.csv"), r.gait);
    WriteCyclesCsv(path("cycles.csv"), r.gait);
  }
  return names;
}

}  // namespace coplanar
