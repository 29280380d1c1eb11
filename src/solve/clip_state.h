#pragma once
// The clip model's state between its fit (clip_model.cc) and its outputs
// (clip_outputs.cc).
#include <ceres/ceres.h>

#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "clip_residuals.h"
#include "coplanar/core/tracks.h"
#include "coplanar/core/trajectories.h"
#include "coplanar/solve/clip_model.h"

namespace coplanar::clip {

inline bool Detected(const MarkerTrack& m, int row) {
  return m.status[row] == MarkerStatus::kDetected && m.pixel[row].allFinite();
}

// A detected row's reprojection sd, pixels: the detector's own sd for the
// row (tracks2d.csv sd_px: a partly covered marker's circle fit is less
// sure than a whole marker's centroid) added in quadrature to `pixel_sd`,
// what the detector's sd does not hold (the marker's centre against the
// model's point: blur, shading, the marker's radius off the skin).
inline double RowSd(const MarkerTrack& m, int row, double pixel_sd) {
  const double detector = m.Sd(row);
  return std::isfinite(detector) && detector > 0.0
             ? std::hypot(pixel_sd, detector)
             : pixel_sd;
}

// One leg of the model.
struct LegState {
  std::string leg;
  int first = 0, last = -1;  // rows modelled (first to last detection)
  std::vector<std::array<double, kFrameSize>> frames;  // per modelled row
  std::array<double, kClipSize> clip{};
  const MarkerTrack* markers[kJoints] = {nullptr, nullptr, nullptr};
  JointTrajectory* out[kJoints] = {nullptr, nullptr, nullptr};
  int rows() const { return last - first + 1; }
  double* frame(int row) { return frames[row - first].data(); }
  bool Covers(int row) const { return row >= first && row <= last; }
};

// Replaces the legs' trajectories with the fitted model's points (detected
// markers where their ray meets their plane), their sd and their knee's
// flexion sd from the covariance; points too uncertain become missing.
void WriteOutputs(const Camera& camera, const ClipModelOptions& options,
                  double thigh, ceres::Problem* problem,
                  const std::vector<LegState*>& legs,
                  ClipModelSummary* summary);

}  // namespace coplanar::clip
