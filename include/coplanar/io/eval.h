#pragma once
// Quality of a 3D estimate against the truth (docs/reference.md "How quality is
// measured"): per leg, one similarity transform over the whole clip
// (Umeyama, with scale) aligns the estimate to the truth; P-MPJPE is the
// mean joint distance after alignment, as % of the true thigh length and in
// mm. Knee-angle RMSE needs no alignment, and is also given apart for the
// frames whose true knee is hidden. Coverage counts frames whose joints are
// all reconstructed, split into measured and model-filled, over the frames
// where the leg's markers are in the image. Plane error: per window, the
// angle between the fitted plane and the best plane through the truth's
// markers over the same frames (the alignment hides a wrong tilt; this
// does not).
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "coplanar/core/camera.h"
#include "coplanar/core/trajectories.h"
#include "coplanar/io/json.h"

namespace coplanar {

struct EvalOptions {
  // Legs to compare; empty: every leg of the truth.
  std::vector<std::string> legs;
  // Joints top to bottom; the first two form the thigh, the last two the
  // shank (knee angle).
  std::vector<std::string> joints = {"waist", "knee", "ankle"};
  // Millimetres per truth unit (truth.csv is in metres).
  double truth_mm_per_unit = 1000.0;
  // Compare only frames whose estimate is measured (not model-filled).
  bool measured_only = false;
  // The camera that filmed the clip: coverage then counts only the frames
  // where every joint of the leg projects inside its image. Unset: every
  // frame of the truth.
  std::optional<Camera> camera;
  void Check() const;  // throws InputError naming the bad field
};

// One window's plane as planes.csv states it (camera frame).
struct WindowPlane {
  std::string leg;
  int window = -1;
  int first_frame = 0, last_frame = 0;  // frame numbers, inclusive
  Eigen::Vector3d normal = Eigen::Vector3d::Constant(NAN);
};
// Reads planes.csv (docs/reference.md "Files"); throws InputError naming the
// file and line.
std::vector<WindowPlane> ReadWindowPlanesCsv(const std::string& path);

struct WindowPlaneError {
  int window = -1;
  int first_frame = 0, last_frame = 0;
  // Angle between the window's normal and the truth's best plane (total
  // least squares through the leg's true markers over the window's frames).
  double error_deg = NAN;
  // RMS distance of those markers from their best plane, truth units: how
  // planar the true motion was.
  double truth_planarity = NAN;
};

struct LegMetrics {
  std::string leg;
  int frames_truth = 0;          // frames of the truth with this leg
  int frames_reconstructed = 0;  // all joints finite in the estimate
  int frames_measured = 0;       // ... and all of them measured
  int frames_model = 0;          // ... at least one from the model
  double coverage_pct = NAN;     // frames_reconstructed / frames_truth
  double measured_pct = NAN;
  double model_pct = NAN;
  int points_compared = 0;         // joint×frame pairs used by P-MPJPE
  double pmpjpe_pct_thigh = NAN;   // mean distance after alignment, % thigh
  double pmpjpe_mm = NAN;          // the same in mm
  double pmpjpe_max_mm = NAN;      // worst joint distance after alignment
  double alignment_scale = NAN;    // truth units per estimate unit
  double true_thigh_length = NAN;  // mean over frames, truth units
  double estimated_thigh_length = NAN;  // mean over frames, estimate units
  int knee_frames = 0;
  double knee_rmse_deg = NAN;
  double knee_max_error_deg = NAN;
  double knee_bias_deg = NAN;  // mean(estimate - truth)
  // Frames whose true knee is hidden (truth.csv visible = 0), and the knee
  // RMSE on them and on the others, over the frames in the image (with
  // EvalOptions::camera): a hidden knee is solved from the priors.
  int knee_frames_hidden = 0;
  double knee_rmse_hidden_deg = NAN;
  double knee_rmse_visible_deg = NAN;
  // Coverage's denominator: frames of the truth whose markers are all in the
  // image (every truth frame without EvalOptions::camera).
  int frames_in_image = 0;
  // Per window of this leg, when planes were given.
  std::vector<WindowPlaneError> planes;
  double plane_error_max_deg = NAN;
  double plane_error_median_deg = NAN;
};

struct EvalResult {
  std::string truth_unit = "m";
  std::string estimate_unit;
  int frames_compared = 0;         // frames present in both files
  bool coverage_in_image = false;  // frames_in_image came from a camera
  std::vector<LegMetrics> legs;
  const LegMetrics* Find(const std::string& leg) const;
  Json ToJson() const;
  // A short fixed-width table, one row per leg.
  std::string Table() const;
};

// Frames are matched by frame number. Throws InputError when the files share
// no frame or a requested leg/joint is missing from either. `planes` (from
// planes.csv, optional) gives each leg's plane error.
EvalResult Evaluate(const Trajectories3D& truth, const Trajectories3D& estimate,
                    const EvalOptions& options = {},
                    const std::vector<WindowPlane>& planes = {});

}  // namespace coplanar
