#pragma once
// The files the field opens, made from the solved trajectories: the world
// (floor) frame, the zero-lag filter, gait events and cycles, and the
// exports (TRC, C3D, .mot, BVH, events.csv / cycles.csv). See
// docs/files.md and docs/gait.md.
#include <functional>
#include <string>
#include <vector>

#include "coplanar/analysis/filter.h"
#include "coplanar/analysis/gait.h"
#include "coplanar/analysis/world_frame.h"
#include "coplanar/io/angles.h"
#include "coplanar/io/json.h"
#include "coplanar/io/trc.h"

namespace coplanar {

struct ExportOptions {
  // Which exports to write (--export trc,c3d,bvh,mot,csv; default all).
  bool write_trc = true;  // trajectories.trc
  bool write_c3d = true;  // trajectories.c3d (points and gait events)
  bool write_mot = true;  // angles.mot
  bool write_csv = true;  // events.csv, cycles.csv
  bool write_bvh = true;  // legs.bvh
  // Exports in the world frame (--frame world) or in the camera frame
  // turned 180 deg about x, y up (--frame camera).
  bool world_frame = true;
  TrcOptions trc;  // units, digits (axes and rate are set from the above)
  ButterworthOptions filter;
  WorldFrameOptions world;
  GaitAnalysisOptions gait;
  AnglesOptions angles;
  // Parses "trc,mot,csv" into the switches; throws InputError naming
  // --export and the unknown name.
  void SetExports(const std::string& list);
  void Check(double rate_hz) const;  // throws InputError naming the field
};

struct ExportResult {
  WorldFrame frame;
  Trajectories3D filtered;  // world (and camera) points filtered
  AnglesResult angles;      // knee angles of the filtered points
  GaitResult gait;
  std::vector<std::string> warnings;
  Json world_json = Json::Object();  // summary.json "world_frame"
  Json gait_json = Json::Object();   // summary.json "gait"
};

// Estimates the world frame and fills `trajectories`' world points (raw),
// filters a copy, computes its angles and the gait analysis.
ExportResult AnalyseForExport(Trajectories3D* trajectories, double rate_hz,
                              const ExportOptions& options);

// Writes the chosen exports; `stage(name)` returns the path to write
// `name` to (OutputDir::Stage). Returns the names written.
std::vector<std::string> WriteExports(
    const ExportResult& result, double rate_hz, const ExportOptions& options,
    const std::function<std::string(const std::string&)>& stage);

}  // namespace coplanar
