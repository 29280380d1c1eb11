#include "coplanar/render/animation.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "coplanar/core/error.h"

namespace coplanar {

void AnimationOptions::Check() const {
  if (width < 16 || height < 16 || width % 2 || height % 2) {
    throw InputError("AnimationOptions: size must be even and >= 16, got " +
                     std::to_string(width) + "x" + std::to_string(height));
  }
  if (!(elevation_deg > -90 && elevation_deg < 90)) {
    throw InputError(
        "AnimationOptions.elevation_deg: must be in (-90, 90), got " +
        std::to_string(elevation_deg));
  }
  if (trail_frames < 0) {
    throw InputError("AnimationOptions.trail_frames: must be >= 0, got " +
                     std::to_string(trail_frames));
  }
  if (!(margin >= 0 && margin < 0.5)) {
    throw InputError("AnimationOptions.margin: must be in [0, 0.5), got " +
                     std::to_string(margin));
  }
}

AnimationRenderer::AnimationRenderer(const Trajectories3D& trajectories,
                                     const MarkerSet& markers,
                                     const AnimationOptions& options)
    : trajectories_(trajectories), markers_(markers), options_(options) {
  options_.Check();
  // View: turn about the camera's y (down) axis by the azimuth, then tilt
  // about the view's x axis by the elevation (y down: looking down = +).
  const double az = options_.azimuth_deg * M_PI / 180.0;
  const double el = options_.elevation_deg * M_PI / 180.0;
  const Eigen::Matrix3d yaw =
      Eigen::AngleAxisd(az, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Matrix3d pitch =
      Eigen::AngleAxisd(-el, Eigen::Vector3d::UnitX()).toRotationMatrix();
  view_from_camera_ = pitch * yaw.transpose();
  // The view follows the legs: each frame is centred on its own points
  // (held over frames without any), at one scale for the clip that fits
  // the largest single-frame extent.
  const int N = trajectories_.num_frames();
  centres_.assign(N, Eigen::Vector3d::Constant(NAN));
  floor_y_ = -std::numeric_limits<double>::infinity();
  double extent = 0;
  for (int i = 0; i < N; ++i) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int n = 0;
    for (const JointTrajectory& j : trajectories_.joints) {
      const Eigen::Vector3d& p = j.camera[i];
      if (!p.allFinite()) continue;
      sum += p;
      ++n;
      floor_y_ = std::max(floor_y_, p.y());
    }
    if (n == 0) continue;
    centres_[i] = sum / n;
    for (const JointTrajectory& j : trajectories_.joints) {
      const Eigen::Vector3d& p = j.camera[i];
      if (p.allFinite()) extent = std::max(extent, (p - centres_[i]).norm());
    }
  }
  empty_ = !(extent > 0);
  if (empty_) return;
  // Hold the last centre through frames without points.
  Eigen::Vector3d last = Eigen::Vector3d::Constant(NAN);
  for (int i = 0; i < N; ++i) {
    if (centres_[i].allFinite()) {
      last = centres_[i];
    } else {
      centres_[i] = last;
    }
  }
  for (int i = N - 1; i >= 0; --i) {
    if (centres_[i].allFinite()) {
      last = centres_[i];
    } else {
      centres_[i] = last;
    }
  }
  // Light smoothing so that the view does not jitter with the stride.
  std::vector<Eigen::Vector3d> smooth(N);
  const int half = 7;
  for (int i = 0; i < N; ++i) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int n = 0;
    for (int k = std::max(0, i - half); k <= std::min(N - 1, i + half); ++k) {
      sum += centres_[k];
      ++n;
    }
    smooth[i] = sum / n;
  }
  centres_ = smooth;
  const double usable = 1.0 - 2 * options_.margin;
  pixels_per_unit_ =
      0.5 * usable * std::min(options_.width, options_.height) / (1.4 * extent);
  grid_step_ = extent / 2;
}

Eigen::Vector2d AnimationRenderer::Project(const Eigen::Vector3d& p,
                                           int row) const {
  const Eigen::Vector3d v = view_from_camera_ * (p - centres_[row]);
  return {0.5 * options_.width + pixels_per_unit_ * v.x(),
          0.5 * options_.height + pixels_per_unit_ * v.y()};
}

namespace {
cv::Point Px(const Eigen::Vector2d& p) {
  return {static_cast<int>(std::lround(p.x() * 16)),
          static_cast<int>(std::lround(p.y() * 16))};
}
}  // namespace

cv::Mat AnimationRenderer::Render(int row) const {
  cv::Mat img(options_.height, options_.width, CV_8UC3, cv::Scalar(40, 36, 32));
  if (empty_ || row < 0 || row >= trajectories_.num_frames()) return img;
  // Floor grid at the lowest point, fixed in the world: it scrolls as the
  // walker advances.
  const Eigen::Vector3d& c = centres_[row];
  const double step = grid_step_;
  const double x0 = std::floor(c.x() / step) * step;
  const double z0 = std::floor(c.z() / step) * step;
  const int lines = 10;
  for (int k = -lines; k <= lines; ++k) {
    const Eigen::Vector3d a(x0 + k * step, floor_y_, z0 - lines * step);
    const Eigen::Vector3d b(x0 + k * step, floor_y_, z0 + lines * step);
    const Eigen::Vector3d d(x0 - lines * step, floor_y_, z0 + k * step);
    const Eigen::Vector3d e(x0 + lines * step, floor_y_, z0 + k * step);
    cv::line(img, Px(Project(a, row)), Px(Project(b, row)),
             cv::Scalar(70, 66, 60), 1, cv::LINE_AA, 4);
    cv::line(img, Px(Project(d, row)), Px(Project(e, row)),
             cv::Scalar(70, 66, 60), 1, cv::LINE_AA, 4);
  }
  const int thick = std::max(2, options_.height / 160);
  for (const std::string& leg : trajectories_.Legs()) {
    const LegMarkers* lm = markers_.FindLeg(leg);
    const cv::Scalar colour =
        lm ? cv::Scalar(lm->paint_b, lm->paint_g, lm->paint_r)
           : cv::Scalar(0, 200, 255);
    const cv::Scalar dim = colour * 0.55;
    std::vector<const JointTrajectory*> chain;
    if (lm) {
      for (const std::string& j : lm->joints) {
        if (const JointTrajectory* t = trajectories_.Find(leg, j)) {
          chain.push_back(t);
        }
      }
    } else {
      for (const JointTrajectory& t : trajectories_.joints) {
        if (t.leg == leg) chain.push_back(&t);
      }
    }
    if (chain.empty()) continue;
    // Trail of the lowest joint (the ankle).
    const JointTrajectory* foot = chain.back();
    for (int i = std::max(1, row - options_.trail_frames + 1); i <= row; ++i) {
      const Eigen::Vector3d& a = foot->camera[i - 1];
      const Eigen::Vector3d& b = foot->camera[i];
      if (!a.allFinite() || !b.allFinite()) continue;
      cv::line(img, Px(Project(a, row)), Px(Project(b, row)), dim, 1,
               cv::LINE_AA, 4);
    }
    for (size_t k = 0; k + 1 < chain.size(); ++k) {
      const Eigen::Vector3d& a = chain[k]->camera[row];
      const Eigen::Vector3d& b = chain[k + 1]->camera[row];
      if (!a.allFinite() || !b.allFinite()) continue;
      const bool measured = chain[k]->source[row] == PointSource::kMeasured &&
                            chain[k + 1]->source[row] == PointSource::kMeasured;
      cv::line(img, Px(Project(a, row)), Px(Project(b, row)),
               measured ? colour : dim, thick, cv::LINE_AA, 4);
    }
    for (const JointTrajectory* j : chain) {
      const Eigen::Vector3d& p = j->camera[row];
      if (!p.allFinite()) continue;
      cv::circle(img, Px(Project(p, row)), 16 * (thick + 2),
                 j->source[row] == PointSource::kMeasured ? colour : dim, -1,
                 cv::LINE_AA, 4);
    }
  }
  char text[96];
  std::snprintf(text, sizeof(text), "frame %d  az %.0f el %.0f  unit %s",
                trajectories_.frame[row], options_.azimuth_deg,
                options_.elevation_deg, trajectories_.unit.c_str());
  cv::putText(img, text, {8, options_.height - 10}, cv::FONT_HERSHEY_SIMPLEX,
              0.45 * options_.height / 480.0, cv::Scalar(200, 200, 200), 1,
              cv::LINE_AA);
  return img;
}

}  // namespace coplanar
