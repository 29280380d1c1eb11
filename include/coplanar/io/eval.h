#pragma once
// Quality of a 3D estimate against the truth (docs/reference.md "How quality is
// measured"): per leg, one similarity transform over the whole clip
// (Umeyama, with scale) aligns the estimate to the truth; P-MPJPE is the
// mean joint distance after alignment, as % of the true thigh length and in
// mm. Knee-angle RMSE needs no alignment. Coverage counts frames whose
// joints are all reconstructed, split into measured and model-filled.
#include <string>
#include <vector>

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
  void Check() const;  // throws InputError naming the bad field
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
};

struct EvalResult {
  std::string truth_unit = "m";
  std::string estimate_unit;
  int frames_compared = 0;  // frames present in both files
  std::vector<LegMetrics> legs;
  const LegMetrics* Find(const std::string& leg) const;
  Json ToJson() const;
  // A short fixed-width table, one row per leg.
  std::string Table() const;
};

// Frames are matched by frame number. Throws InputError when the files share
// no frame or a requested leg/joint is missing from either.
EvalResult Evaluate(const Trajectories3D& truth, const Trajectories3D& estimate,
                    const EvalOptions& options = {});

}  // namespace coplanar
