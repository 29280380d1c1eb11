#include "coplanar/analysis/world_frame.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "coplanar/core/error.h"

namespace coplanar {

void WorldFrameOptions::Check() const {
  if (!(stance_fraction > 0 && stance_fraction < 1)) {
    ThrowBadOption("WorldFrameOptions.stance_fraction", stance_fraction,
                   "must be in (0, 1)");
  }
  if (!(ankle_height >= 0) || !std::isfinite(ankle_height)) {
    ThrowBadOption("WorldFrameOptions.ankle_height", ankle_height,
                   "must be >= 0");
  }
}

namespace {

// Frames of `p` whose speed (central difference) is among the lowest
// `fraction` of its finite speeds.
std::vector<int> SlowestFrames(const std::vector<Eigen::Vector3d>& p,
                               double fraction) {
  const int n = static_cast<int>(p.size());
  std::vector<std::pair<double, int>> speeds;
  for (int i = 1; i + 1 < n; ++i) {
    if (!p[i - 1].allFinite() || !p[i].allFinite() || !p[i + 1].allFinite()) {
      continue;
    }
    speeds.push_back({(p[i + 1] - p[i - 1]).norm(), i});
  }
  std::sort(speeds.begin(), speeds.end());
  const size_t keep = static_cast<size_t>(std::ceil(fraction * speeds.size()));
  std::vector<int> frames;
  for (size_t k = 0; k < keep && k < speeds.size(); ++k) {
    frames.push_back(speeds[k].second);
  }
  std::sort(frames.begin(), frames.end());
  return frames;
}

}  // namespace

WorldFrame EstimateWorldFrame(const Trajectories3D& t,
                              const WorldFrameOptions& options) {
  options.Check();
  WorldFrame frame;
  std::vector<Eigen::Vector3d> stance;  // stance ankle points
  std::vector<int> stance_row;
  // Scatter of the stance ankles about their own leg's mean: the two
  // footprint lines are apart by the step width, which must not turn the
  // walking direction.
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  Eigen::Vector3d up_sum = Eigen::Vector3d::Zero();
  int up_count = 0;
  for (const std::string& leg : t.Legs()) {
    const JointTrajectory* waist = t.Find(leg, options.waist);
    const JointTrajectory* ankle = t.Find(leg, options.ankle);
    if (!waist || !ankle) continue;
    const size_t begin = stance.size();
    for (int i : SlowestFrames(ankle->camera, options.stance_fraction)) {
      stance.push_back(ankle->camera[i]);
      stance_row.push_back(i);
    }
    if (stance.size() > begin) {
      Eigen::Vector3d leg_mean = Eigen::Vector3d::Zero();
      for (size_t k = begin; k < stance.size(); ++k) leg_mean += stance[k];
      leg_mean /= stance.size() - begin;
      for (size_t k = begin; k < stance.size(); ++k) {
        cov += (stance[k] - leg_mean) * (stance[k] - leg_mean).transpose();
      }
    }
    for (int i = 0; i < t.num_frames(); ++i) {
      const Eigen::Vector3d d = waist->camera[i] - ankle->camera[i];
      if (d.allFinite() && d.norm() > 0) {
        up_sum += d.normalized();
        ++up_count;
      }
    }
  }
  frame.stance_frames = static_cast<int>(stance.size());
  if (stance.size() < 6 || up_count < 3) {
    frame.note = "too few frames with both waist and ankle to find the floor";
    return frame;
  }
  // Walking direction: the main axis of the stance ankles (the footprints
  // lie along the walkway).
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : stance) mean += p;
  mean /= stance.size();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  Eigen::Vector3d x = eig.eigenvectors().col(2);
  Eigen::Vector3d up = up_sum / up_count;
  up -= up.dot(x) * x;
  if (!(up.norm() > 1e-6)) {
    frame.note = "the legs do not stand above the walking direction";
    return frame;
  }
  up.normalize();
  // Sign of x: the walker progresses along +x (later stance ankles ahead
  // of earlier ones).
  double progress = 0;
  for (size_t k = 0; k < stance.size(); ++k) {
    progress +=
        (stance_row[k] - 0.5 * t.num_frames()) * (stance[k] - mean).dot(x);
  }
  if (progress < 0) x = -x;
  const Eigen::Vector3d z = x.cross(up);
  frame.world_from_camera.row(0) = x.transpose();
  frame.world_from_camera.row(1) = up.transpose();
  frame.world_from_camera.row(2) = z.transpose();
  // Heights of the stance ankles along up: the floor lies ankle_height
  // below their mean.
  double h_mean = 0;
  for (const auto& p : stance) h_mean += up.dot(p);
  h_mean /= stance.size();
  double ss = 0;
  for (const auto& p : stance) ss += std::pow(up.dot(p) - h_mean, 2);
  frame.floor_rms = std::sqrt(ss / stance.size());
  // Origin under the first stance ankle (earliest row).
  const size_t first = std::min_element(stance_row.begin(), stance_row.end()) -
                       stance_row.begin();
  const Eigen::Vector3d origin_cam = stance[first] -
                                     (up.dot(stance[first]) - h_mean) * up -
                                     options.ankle_height * up;
  frame.translation = -frame.world_from_camera * origin_cam;
  frame.valid = true;
  // The camera seen from the floor: its centre is the camera origin.
  frame.camera_height = frame.translation.y();
  const Eigen::Vector3d axis = frame.world_from_camera.col(2);  // optical
  const Eigen::Vector3d image_x = frame.world_from_camera.col(0);
  frame.camera_tilt_deg =
      std::asin(std::clamp(-axis.y(), -1.0, 1.0)) * 180 / M_PI;
  frame.camera_roll_deg =
      std::asin(std::clamp(image_x.y(), -1.0, 1.0)) * 180 / M_PI;
  return frame;
}

void ApplyWorldFrame(const WorldFrame& frame, Trajectories3D* t) {
  for (JointTrajectory& j : t->joints) {
    j.world.resize(j.camera.size());
    for (size_t i = 0; i < j.camera.size(); ++i) {
      j.world[i] = frame.valid && j.camera[i].allFinite()
                       ? frame.Apply(j.camera[i])
                       : Eigen::Vector3d(Eigen::Vector3d::Constant(NAN));
    }
  }
}

}  // namespace coplanar
