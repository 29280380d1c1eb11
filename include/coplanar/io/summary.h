#pragma once
// summary.json of `coplanar run` (docs/reference.md "Files"): version, input,
// camera, units, per leg (frames reconstructed, windows, median RMS px,
// knee range) and timings per stage.
#include <array>
#include <string>
#include <vector>

#include "coplanar/core/camera.h"
#include "coplanar/core/trajectories.h"
#include "coplanar/io/angles.h"
#include "coplanar/io/json.h"

namespace coplanar {

struct StageTiming {
  std::string stage;  // "decode+detect+track", "solve", "render", ...
  double seconds = 0.0;
  long frames = 0;  // frames processed (0 when not per frame)
};

struct LegSummary {
  std::string leg;
  int frames = 0;                // frames in the clip
  int frames_reconstructed = 0;  // every joint of the leg finite
  int frames_measured = 0;       // ... and every joint measured
  int frames_model = 0;          // ... at least one joint from the model
  int windows = 0;               // solver windows of this leg
  double median_rms_px = NAN;    // median over windows of RMS reprojection
  double knee_min_deg = NAN;     // knee flexion range over the clip
  double knee_max_deg = NAN;
  double thigh_length = NAN;  // mean over frames, in the output unit
  double shank_length = NAN;
  // Largest over the leg's windows: the plane's angle to the line of sight
  // (WindowSolution::view_angle_deg) and the normal's sd, degrees.
  double view_angle_deg = NAN;
  double normal_sd_deg = NAN;
};

struct RunSummary {
  std::string version;
  std::string command;  // the command line, for repeating the run
  // Input video.
  std::string input_path;
  int width = 0, height = 0;
  double fps = 0.0;
  long frames = 0;
  // Camera and where it came from ("file", "focal-px", "hfov").
  std::string camera_source;
  std::string camera_path;
  Camera camera;
  // Unit of trajectories.csv / .trc ("m", "thigh", ...) and how it was set.
  std::string units;
  std::string units_note;
  // Where the metres come from: "thigh-length", "subject-height" or
  // "default-height" (empty: not scaled).
  std::string scale_source;
  std::string model;
  unsigned long long seed = 0;
  std::vector<LegSummary> legs;
  std::vector<StageTiming> timings;
  std::vector<std::string> warnings;
  std::vector<std::string> outputs;  // file names written into the folder
  std::string solver_report;         // the solver's BriefReport()
  Json extra = Json::Object();       // stage reports (tracking, solver...)

  Json ToJson() const;
};

// Per-leg counts from the trajectories and angles, with the RMS
// reprojection errors of the leg's windows.
LegSummary SummariseLeg(const Trajectories3D& trajectories,
                        const AnglesResult& angles, const std::string& leg,
                        const std::vector<double>& window_rms_px,
                        const std::string& waist = "waist",
                        const std::string& knee = "knee",
                        const std::string& ankle = "ankle");

Json CameraToJson(const Camera& camera);

// Writes summary.json; throws InputError naming the file on failure.
void WriteSummaryJson(const std::string& path, const RunSummary& summary);

}  // namespace coplanar
