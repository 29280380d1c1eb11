#include "coplanar/render/animation.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

#include "coplanar/core/error.h"
#include "coplanar/io/angles.h"

namespace coplanar {

void AnimationOptions::Check() const {
  if (width < 16 || height < 16 || width % 2 || height % 2) {
    throw InputError("AnimationOptions: size must be even and >= 16, got " +
                     std::to_string(width) + "x" + std::to_string(height));
  }
  if (!(elevation_deg > -90 && elevation_deg < 90)) {
    ThrowBadOption("AnimationOptions.elevation_deg", elevation_deg,
                   "must be in (-90, 90)");
  }
  if (!std::isfinite(azimuth_deg)) {
    ThrowBadOption("AnimationOptions.azimuth_deg", azimuth_deg,
                   "must be finite");
  }
  if (trail_frames < 0) {
    ThrowBadOption("AnimationOptions.trail_frames", trail_frames,
                   "must be >= 0");
  }
  if (!(margin >= 0 && margin < 0.5)) {
    ThrowBadOption("AnimationOptions.margin", margin, "must be in [0, 0.5)");
  }
  if (!(follow_s >= 0 && follow_s < 60)) {
    ThrowBadOption("AnimationOptions.follow_s", follow_s,
                   "must be in [0, 60) seconds");
  }
  if (!(floor_quantile >= 0.5 && floor_quantile <= 1)) {
    ThrowBadOption("AnimationOptions.floor_quantile", floor_quantile,
                   "must be in [0.5, 1]");
  }
}

namespace {

cv::Point Px(const Eigen::Vector2d& p) {
  return {static_cast<int>(std::lround(p.x() * 16)),
          static_cast<int>(std::lround(p.y() * 16))};
}

// The pixels a polygon of Px() points may touch, anti-aliasing included.
cv::Rect PixelBox(const std::vector<cv::Point>& polygon) {
  double x0 = HUGE_VAL, y0 = HUGE_VAL, x1 = -HUGE_VAL, y1 = -HUGE_VAL;
  for (const cv::Point& q : polygon) {
    x0 = std::min(x0, q.x / 16.0);
    y0 = std::min(y0, q.y / 16.0);
    x1 = std::max(x1, q.x / 16.0);
    y1 = std::max(y1, q.y / 16.0);
  }
  if (!(x0 <= x1 && y0 <= y1)) return {};
  const int left = static_cast<int>(std::floor(x0)) - 2;
  const int top = static_cast<int>(std::floor(y0)) - 2;
  return {left, top, static_cast<int>(std::ceil(x1)) + 3 - left,
          static_cast<int>(std::ceil(y1)) + 3 - top};
}

// 1, 2 or 5 times a power of ten, at most `limit`.
double NiceLengthBelow(double limit) {
  const double mag = std::pow(10.0, std::floor(std::log10(limit)));
  for (double m : {5.0, 2.0, 1.0}) {
    if (m * mag <= limit) return m * mag;
  }
  return mag;
}

std::string ScaleLabel(double length, const std::string& unit) {
  char buf[48];
  if (unit == "m") {
    if (length < 1) {
      std::snprintf(buf, sizeof(buf), "%g cm", length * 100);
    } else {
      std::snprintf(buf, sizeof(buf), "%g m", length);
    }
  } else if (unit == "thigh") {
    std::snprintf(buf, sizeof(buf), "%g thigh%s", length,
                  length == 1 ? "" : "s");
  } else {
    std::snprintf(buf, sizeof(buf), "%g %s", length, unit.c_str());
  }
  return buf;
}

// The floor's height along `up`: the world floor's, or else a low
// quantile of the lowest joints' heights (the ankles in stance).
double FloorHeight(const Trajectories3D& trajectories, const MarkerSet& markers,
                   const WorldFloor& floor, const Eigen::Vector3d& up,
                   double floor_quantile) {
  if (floor.valid()) return up.dot(floor.origin);
  std::vector<double> ankle_heights;
  for (const JointTrajectory& j : trajectories.joints) {
    const LegMarkers* lm = markers.FindLeg(j.leg);
    const bool lowest = lm ? !lm->joints.empty() && lm->joints.back() == j.joint
                           : j.joint == "ankle";
    if (!lowest) continue;
    for (const Eigen::Vector3d& p : j.camera) {
      if (p.allFinite()) ankle_heights.push_back(up.dot(p));
    }
  }
  if (ankle_heights.empty()) return 0.0;
  const size_t k = static_cast<size_t>(
      std::floor((1.0 - floor_quantile) * (ankle_heights.size() - 1)));
  std::nth_element(ankle_heights.begin(), ankle_heights.begin() + k,
                   ankle_heights.end());
  return ankle_heights[k];
}

// Level (x right, y down, z forward, from the camera's forward made
// horizontal), then turned about the vertical by the azimuth and tilted
// about the view's x axis by the elevation (y down: looking down = +).
Eigen::Matrix3d ViewFromCamera(const Eigen::Vector3d& up, double azimuth_deg,
                               double elevation_deg) {
  Eigen::Vector3d forward = Eigen::Vector3d::UnitZ();
  forward = (forward - forward.dot(up) * up).normalized();
  const Eigen::Vector3d right = forward.cross(up);
  Eigen::Matrix3d level_from_camera;
  level_from_camera.row(0) = right.transpose();
  level_from_camera.row(1) = -up.transpose();  // down
  level_from_camera.row(2) = forward.transpose();
  const double az = azimuth_deg * M_PI / 180.0;
  const double el = elevation_deg * M_PI / 180.0;
  const Eigen::Matrix3d yaw =
      Eigen::AngleAxisd(az, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Matrix3d pitch =
      Eigen::AngleAxisd(-el, Eigen::Vector3d::UnitX()).toRotationMatrix();
  return pitch * yaw.transpose() * level_from_camera;
}

// The view follows the walker: each frame's centroid (held over frames
// without any), smoothed over follow_s so that it does not bob with the
// stride. All NaN when no frame has a point.
std::vector<Eigen::Vector3d> FollowCentres(const Trajectories3D& trajectories,
                                           double follow_s) {
  const int N = trajectories.num_frames();
  std::vector<Eigen::Vector3d> centres(N, Eigen::Vector3d::Constant(NAN));
  for (int i = 0; i < N; ++i) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int n = 0;
    for (const JointTrajectory& j : trajectories.joints) {
      if (j.camera[i].allFinite()) {
        sum += j.camera[i];
        ++n;
      }
    }
    if (n > 0) centres[i] = sum / n;
  }
  Eigen::Vector3d last = Eigen::Vector3d::Constant(NAN);
  for (int pass = 0; pass < 2; ++pass) {
    for (int k = 0; k < N; ++k) {
      const int i = pass == 0 ? k : N - 1 - k;
      if (centres[i].allFinite()) {
        last = centres[i];
      } else {
        centres[i] = last;
      }
    }
  }
  if (N == 0 || !centres.front().allFinite()) return centres;
  double dt = 1.0 / 30;
  if (N > 1 && trajectories.time_s.back() > trajectories.time_s.front()) {
    dt = (trajectories.time_s.back() - trajectories.time_s.front()) / (N - 1);
  }
  const int half =
      std::max(0, static_cast<int>(std::lround(0.5 * follow_s / dt)));
  std::vector<Eigen::Vector3d> smooth(N);
  for (int i = 0; i < N; ++i) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int n = 0;
    for (int k = std::max(0, i - half); k <= std::min(N - 1, i + half); ++k) {
      sum += centres[k];
      ++n;
    }
    smooth[i] = sum / n;
  }
  return smooth;
}

}  // namespace

AnimationRenderer::AnimationRenderer(const Trajectories3D& trajectories,
                                     const MarkerSet& markers,
                                     const AnimationOptions& options,
                                     const WorldFloor& floor)
    : trajectories_(trajectories), markers_(markers), options_(options) {
  options_.Check();
  blank_ =
      cv::Mat(options_.height, options_.width, CV_8UC3, cv::Scalar(40, 36, 32));
  const int N = trajectories_.num_frames();

  // The level frame: up from the world floor or the camera's vertical.
  if (floor.valid()) up_ = floor.up.normalized();
  const double floor_h =
      FloorHeight(trajectories_, markers_, floor, up_, options_.floor_quantile);
  floor_point_ = up_ * floor_h;
  view_from_camera_ =
      ViewFromCamera(up_, options_.azimuth_deg, options_.elevation_deg);
  centres_ = FollowCentres(trajectories_, options_.follow_s);
  empty_ = N == 0 || !centres_.front().allFinite();
  if (empty_) return;

  // One scale for the clip: the largest frame (its points and the floor
  // under them) fills the usable picture; the view's centre is shifted so
  // that this extent sits in the middle.
  double x_lo = 0, x_hi = 0, y_lo = 0, y_hi = 0;
  bool any = false;
  for (int i = 0; i < N; ++i) {
    auto include = [&](const Eigen::Vector3d& p) {
      const Eigen::Vector3d v = view_from_camera_ * (p - centres_[i]);
      if (!any) {
        x_lo = x_hi = v.x();
        y_lo = y_hi = v.y();
        any = true;
      }
      x_lo = std::min(x_lo, v.x());
      x_hi = std::max(x_hi, v.x());
      y_lo = std::min(y_lo, v.y());
      y_hi = std::max(y_hi, v.y());
    };
    for (const JointTrajectory& j : trajectories_.joints) {
      const Eigen::Vector3d& p = j.camera[i];
      if (!p.allFinite()) continue;
      include(p);
      include(p - (up_.dot(p) - floor_h) * up_);  // its foot on the floor
    }
  }
  const double usable = 1.0 - 2 * options_.margin;
  const double ext_x = std::max(x_hi - x_lo, 1e-9),
               ext_y = std::max(y_hi - y_lo, 1e-9);
  pixels_per_unit_ = std::min(usable * options_.width / ext_x,
                              usable * options_.height / ext_y);
  const Eigen::Vector3d shift =
      view_from_camera_.transpose() *
      Eigen::Vector3d(0.5 * (x_lo + x_hi), 0.5 * (y_lo + y_hi), 0);
  for (Eigen::Vector3d& c : centres_) c += shift;

  // Scale bar: a round length about a sixth of the picture's width.
  scale_bar_.length = NiceLengthBelow(options_.width / 6.0 / pixels_per_unit_);
  scale_bar_.pixels = scale_bar_.length * pixels_per_unit_;
  scale_bar_.label = ScaleLabel(scale_bar_.length, trajectories_.unit);

  if (options_.draw_planes) FitPlanePatches();
}

// Each leg's window plane: the least-squares plane of its points, drawn as
// the rectangle that covers them (the points lie on the solver's plane, so
// this is that plane without reading planes.csv).
void AnimationRenderer::FitPlanePatches() {
  const int N = trajectories_.num_frames();
  std::map<std::pair<std::string, int>, std::vector<Eigen::Vector3d>> pts;
  for (const JointTrajectory& j : trajectories_.joints) {
    for (int i = 0; i < N; ++i) {
      if (j.window[i] >= 0 && j.camera[i].allFinite()) {
        pts[{j.leg, j.window[i]}].push_back(j.camera[i]);
      }
    }
  }
  for (const auto& [key, p] : pts) {
    if (p.size() < 6) continue;
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const auto& q : p) c += q;
    c /= p.size();
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const auto& q : p) cov += (q - c) * (q - c).transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
    if (eig.eigenvalues()(1) <= 1e-12 * eig.eigenvalues()(2)) continue;
    const Eigen::Vector3d n = eig.eigenvectors().col(0);
    Eigen::Vector3d u = up_ - up_.dot(n) * n;
    if (u.norm() < 0.2) u = eig.eigenvectors().col(2);
    u.normalize();
    const Eigen::Vector3d v = n.cross(u);
    PlanePatch patch{c, u, v, 0, 0, 0, 0};
    for (const auto& q : p) {
      patch.u_lo = std::min(patch.u_lo, (q - c).dot(u));
      patch.u_hi = std::max(patch.u_hi, (q - c).dot(u));
      patch.v_lo = std::min(patch.v_lo, (q - c).dot(v));
      patch.v_hi = std::max(patch.v_hi, (q - c).dot(v));
    }
    const double pad = 0.1 * (patch.u_hi - patch.u_lo);
    patch.u_lo -= pad;
    patch.u_hi += pad;
    patch.v_lo -= pad;
    patch.v_hi += pad;
    planes_[key] = patch;
  }
}

Eigen::Vector2d AnimationRenderer::Project(const Eigen::Vector3d& p,
                                           int row) const {
  const Eigen::Vector3d v = view_from_camera_ * (p - centres_[row]);
  return {0.5 * options_.width + pixels_per_unit_ * v.x(),
          0.5 * options_.height + pixels_per_unit_ * v.y()};
}

cv::Mat AnimationRenderer::Render(int row) const {
  cv::Mat img = blank_.clone();
  DrawOn(row, &img);
  return img;
}

void AnimationRenderer::RenderInto(int row, cv::Mat* out) const {
  if (!out || out->type() != CV_8UC3 || out->size() != blank_.size()) {
    throw std::invalid_argument("AnimationRenderer::RenderInto: not a " +
                                std::to_string(blank_.cols) + "x" +
                                std::to_string(blank_.rows) + " BGR image");
  }
  blank_.copyTo(*out);
  DrawOn(row, out);
}

void AnimationRenderer::DrawOn(int row, cv::Mat* img) const {
  if (empty_ || row < 0 || row >= trajectories_.num_frames()) return;
  const int thick = std::max(2, options_.height / 150);
  DrawFloorGrid(img, row);
  const std::vector<DrawnLeg> legs = LegsFarToNear(row);
  if (!planes_.empty()) DrawPlanes(img, row, legs);
  DrawFigure(img, row, legs, thick);
  DrawLabels(img, row, legs, thick);
}

// The floor grid at the scale bar's spacing, fixed in the world: it
// scrolls as the walker advances.
void AnimationRenderer::DrawFloorGrid(cv::Mat* img, int row) const {
  const Eigen::Vector3d right = view_from_camera_.transpose().col(0);
  Eigen::Vector3d e_r = right - right.dot(up_) * up_;
  if (e_r.norm() < 1e-6) e_r = Eigen::Vector3d::UnitX();
  e_r.normalize();
  const Eigen::Vector3d e_f = up_.cross(e_r);
  const Eigen::Vector3d& c = centres_[row];
  const double step = scale_bar_.length;
  const double half_span =
      0.75 * std::max(options_.width, options_.height) / pixels_per_unit_;
  const int lines = std::min(60, static_cast<int>(half_span / step) + 1);
  const double r0 = std::floor(c.dot(e_r) / step) * step;
  const double f0 = std::floor(c.dot(e_f) / step) * step;
  for (int k = -lines; k <= lines; ++k) {
    const double r = r0 + k * step, f = f0 + k * step;
    const Eigen::Vector3d a =
        floor_point_ + r * e_r + (f0 - lines * step) * e_f;
    const Eigen::Vector3d b =
        floor_point_ + r * e_r + (f0 + lines * step) * e_f;
    const Eigen::Vector3d d =
        floor_point_ + (r0 - lines * step) * e_r + f * e_f;
    const Eigen::Vector3d e =
        floor_point_ + (r0 + lines * step) * e_r + f * e_f;
    cv::line(*img, Px(Project(a, row)), Px(Project(b, row)),
             cv::Scalar(78, 72, 66), 1, cv::LINE_AA, 4);
    cv::line(*img, Px(Project(d, row)), Px(Project(e, row)),
             cv::Scalar(78, 72, 66), 1, cv::LINE_AA, 4);
  }
}

// Each leg's chain and colours, the far leg first so that the near one is
// drawn over it.
std::vector<AnimationRenderer::DrawnLeg> AnimationRenderer::LegsFarToNear(
    int row) const {
  std::vector<DrawnLeg> legs;
  for (const std::string& name : trajectories_.Legs()) {
    DrawnLeg leg;
    leg.markers = markers_.FindLeg(name);
    leg.colour = leg.markers
                     ? cv::Scalar(leg.markers->paint_b, leg.markers->paint_g,
                                  leg.markers->paint_r)
                     : cv::Scalar(0, 200, 255);
    leg.dim = leg.colour * 0.5;
    if (leg.markers) {
      for (const std::string& j : leg.markers->joints) {
        if (const JointTrajectory* t = trajectories_.Find(name, j)) {
          leg.chain.push_back(t);
        }
      }
    } else {
      for (const JointTrajectory& t : trajectories_.joints) {
        if (t.leg == name) leg.chain.push_back(&t);
      }
    }
    if (leg.chain.empty()) continue;
    leg.depth = 0;
    int n = 0;
    for (const JointTrajectory* j : leg.chain) {
      if (!j->camera[row].allFinite()) continue;
      leg.depth += (view_from_camera_ * (j->camera[row] - centres_[row])).z();
      ++n;
    }
    leg.depth = n ? leg.depth / n : 0;
    legs.push_back(leg);
  }
  std::sort(legs.begin(), legs.end(), [](const DrawnLeg& a, const DrawnLeg& b) {
    return a.depth > b.depth;
  });

  return legs;
}

// The planes of the current windows, faintly.
void AnimationRenderer::DrawPlanes(cv::Mat* img, int row,
                                   const std::vector<DrawnLeg>& legs) const {
  cv::Mat layer;  // the planes' bounding box only: blending the whole
  cv::Rect box;   // frame cost as much as drawing everything else
  std::vector<std::pair<std::vector<cv::Point>, cv::Scalar>> quads;
  for (const DrawnLeg& leg : legs) {
    const int w = leg.chain.front()->window[row];
    auto it = planes_.find({leg.chain.front()->leg, w});
    if (w < 0 || it == planes_.end()) continue;
    const PlanePatch& p = it->second;
    // Around the leg as it is now (a window may span the whole walk): as
    // wide as the plane is tall, centred on the leg's points.
    Eigen::Vector3d now = Eigen::Vector3d::Zero();
    int n = 0;
    for (const JointTrajectory* j : leg.chain) {
      if (j->camera[row].allFinite()) {
        now += j->camera[row];
        ++n;
      }
    }
    if (n == 0) continue;
    const double v_mid = (now / n - p.centre).dot(p.v);
    const double half = 0.5 * (p.u_hi - p.u_lo);
    const double v_lo = std::max(p.v_lo, v_mid - half);
    const double v_hi = std::min(p.v_hi, v_mid + half);
    std::vector<cv::Point> quad;
    for (const auto& [a, b] : {std::pair{p.u_lo, v_lo},
                               {p.u_hi, v_lo},
                               {p.u_hi, v_hi},
                               {p.u_lo, v_hi}}) {
      quad.push_back(Px(Project(p.centre + a * p.u + b * p.v, row)));
    }
    quads.emplace_back(quad, leg.colour);
    box |= PixelBox(quad);
  }
  box &= cv::Rect(0, 0, img->cols, img->rows);
  if (!quads.empty() && box.area() > 0) {
    cv::Mat roi = (*img)(box);
    layer = roi.clone();
    for (auto& [quad, colour] : quads) {
      for (cv::Point& q : quad) q -= box.tl() * 16;  // shift 4: 1/16 px
      cv::fillConvexPoly(layer, quad, colour, cv::LINE_AA, 4);
    }
    cv::addWeighted(layer, 0.14, roi, 0.86, 0, roi);
  }
}

// Ankle trails, the pelvis line, links and joints (dim where the model
// placed them).
void AnimationRenderer::DrawFigure(cv::Mat* img, int row,
                                   const std::vector<DrawnLeg>& legs,
                                   int thick) const {
  // Ankle trails.
  for (const DrawnLeg& leg : legs) {
    const JointTrajectory* foot = leg.chain.back();
    for (int i = std::max(1, row - options_.trail_frames + 1); i <= row; ++i) {
      const Eigen::Vector3d& a = foot->camera[i - 1];
      const Eigen::Vector3d& b = foot->camera[i];
      if (!a.allFinite() || !b.allFinite()) continue;
      const double fade = 0.35 + 0.65 * (i - row + options_.trail_frames) /
                                     std::max(1, options_.trail_frames);
      cv::line(*img, Px(Project(a, row)), Px(Project(b, row)),
               leg.colour * (0.6 * fade), std::max(1, thick / 2), cv::LINE_AA,
               4);
    }
  }

  // Pelvis line between the legs' top joints.
  if (legs.size() >= 2) {
    const Eigen::Vector3d& a = legs[0].chain.front()->camera[row];
    const Eigen::Vector3d& b = legs[1].chain.front()->camera[row];
    if (a.allFinite() && b.allFinite()) {
      cv::line(*img, Px(Project(a, row)), Px(Project(b, row)),
               cv::Scalar(210, 210, 210), thick, cv::LINE_AA, 4);
    }
  }

  // Links and joints; the knee angle beside the knee.
  for (const DrawnLeg& leg : legs) {
    const auto& chain = leg.chain;
    for (size_t k = 0; k + 1 < chain.size(); ++k) {
      const Eigen::Vector3d& a = chain[k]->camera[row];
      const Eigen::Vector3d& b = chain[k + 1]->camera[row];
      if (!a.allFinite() || !b.allFinite()) continue;
      const bool measured = chain[k]->source[row] == PointSource::kMeasured &&
                            chain[k + 1]->source[row] == PointSource::kMeasured;
      cv::line(*img, Px(Project(a, row)), Px(Project(b, row)),
               measured ? leg.colour : leg.dim, 2 * thick, cv::LINE_AA, 4);
    }
    for (const JointTrajectory* j : chain) {
      const Eigen::Vector3d& p = j->camera[row];
      if (!p.allFinite()) continue;
      cv::circle(
          *img, Px(Project(p, row)), 16 * (2 * thick),
          j->source[row] == PointSource::kMeasured ? leg.colour : leg.dim, -1,
          cv::LINE_AA, 4);
    }
  }
}

// The knee angles (beside each knee and in the corner panel), the scale bar
// and the frame's caption.
void AnimationRenderer::DrawLabels(cv::Mat* img, int row,
                                   const std::vector<DrawnLeg>& legs,
                                   int thick) const {
  const double text_scale = options_.height / 720.0;
  int panel_y = static_cast<int>(34 * text_scale);
  // Knee numbers: beside each knee, and in the corner panel.
  std::vector<const DrawnLeg*> by_name;
  for (const DrawnLeg& leg : legs) by_name.push_back(&leg);
  std::sort(by_name.begin(), by_name.end(),
            [](const DrawnLeg* a, const DrawnLeg* b) {
              return a->chain.front()->leg < b->chain.front()->leg;
            });
  for (const DrawnLeg* leg : by_name) {
    if (leg->chain.size() < 3) continue;
    const double knee =
        KneeFlexionDeg(leg->chain[0]->camera[row], leg->chain[1]->camera[row],
                       leg->chain[2]->camera[row]);
    char text[64];
    const std::string& name = leg->chain.front()->leg;
    if (std::isfinite(knee)) {
      std::snprintf(text, sizeof(text), "%s knee %5.1f deg", name.c_str(),
                    knee);
      const Eigen::Vector2d k = Project(leg->chain[1]->camera[row], row);
      char small[16];
      std::snprintf(small, sizeof(small), "%.0f", knee);
      cv::putText(*img, small,
                  cv::Point(static_cast<int>(k.x() + 3 * thick),
                            static_cast<int>(k.y() - 2 * thick)),
                  cv::FONT_HERSHEY_SIMPLEX, 0.7 * text_scale, leg->colour,
                  std::max(1, thick / 2), cv::LINE_AA);
    } else {
      std::snprintf(text, sizeof(text), "%s knee    -", name.c_str());
    }
    cv::putText(*img, text, {static_cast<int>(16 * text_scale), panel_y},
                cv::FONT_HERSHEY_SIMPLEX, 0.8 * text_scale, leg->colour,
                std::max(1, thick / 2), cv::LINE_AA);
    panel_y += static_cast<int>(32 * text_scale);
  }

  // Scale bar, bottom left.
  {
    const int x0 = static_cast<int>(20 * text_scale);
    const int y0 = options_.height - static_cast<int>(44 * text_scale);
    const int x1 = x0 + static_cast<int>(std::lround(scale_bar_.pixels));
    const cv::Scalar white(235, 235, 235);
    cv::line(*img, {x0, y0}, {x1, y0}, white, thick, cv::LINE_AA);
    cv::line(*img, {x0, y0 - 2 * thick}, {x0, y0 + 2 * thick}, white, thick);
    cv::line(*img, {x1, y0 - 2 * thick}, {x1, y0 + 2 * thick}, white, thick);
    cv::putText(*img, scale_bar_.label, {x1 + 3 * thick, y0 + thick},
                cv::FONT_HERSHEY_SIMPLEX, 0.65 * text_scale, white, 1,
                cv::LINE_AA);
  }
  char text[128];
  std::snprintf(
      text, sizeof(text), "frame %d  %.2f s   view az %.0f el %.0f   unit %s",
      trajectories_.frame[row],
      row < static_cast<int>(trajectories_.time_s.size())
          ? trajectories_.time_s[row]
          : 0.0,
      options_.azimuth_deg, options_.elevation_deg, trajectories_.unit.c_str());
  cv::putText(*img, text,
              {static_cast<int>(20 * text_scale),
               options_.height - static_cast<int>(12 * text_scale)},
              cv::FONT_HERSHEY_SIMPLEX, 0.55 * text_scale,
              cv::Scalar(190, 190, 190), 1, cv::LINE_AA);
}

}  // namespace coplanar
