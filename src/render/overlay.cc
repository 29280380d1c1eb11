#include "coplanar/render/overlay.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "coplanar/core/error.h"

namespace coplanar {

void OverlayOptions::Check() const {
  auto positive = [](const char* name, double v) {
    if (!(v > 0)) {
      throw InputError(std::string("OverlayOptions.") + name +
                       ": must be > 0, got " + std::to_string(v));
    }
  };
  positive("marker_radius_px", marker_radius_px);
  positive("line_width_px", line_width_px);
  positive("text_scale", text_scale);
  // Sizes are drawn as ints: bounded so that the scaled values fit.
  if (marker_radius_px > 100) {
    ThrowBadOption("OverlayOptions.marker_radius_px", marker_radius_px,
                   "at most 100 pixels at 720 rows");
  }
  if (line_width_px > 50) {
    ThrowBadOption("OverlayOptions.line_width_px", line_width_px,
                   "at most 50 pixels at 720 rows");
  }
  if (text_scale > 10) {
    ThrowBadOption("OverlayOptions.text_scale", text_scale, "at most 10");
  }
  auto fraction = [](const char* name, double v) {
    if (!(v > 0 && v <= 1)) {
      throw InputError(std::string("OverlayOptions.") + name +
                       ": must be in (0, 1], got " + std::to_string(v));
    }
  };
  fraction("plot_width_frac", plot_width_frac);
  fraction("plot_height_frac", plot_height_frac);
}

namespace {

bool Finite(const Eigen::Vector2d& p) { return p.allFinite(); }

cv::Point2d ToCv(const Eigen::Vector2d& p) { return {p.x(), p.y()}; }

// Anti-aliased drawing at sub-pixel precision (4 fractional bits).
constexpr int kShift = 4;
constexpr double kOne = 1 << kShift;
cv::Point Fixed(const cv::Point2d& p) {
  return {static_cast<int>(std::lround(p.x * kOne)),
          static_cast<int>(std::lround(p.y * kOne))};
}

void Line(cv::Mat* img, cv::Point2d a, cv::Point2d b, const cv::Scalar& c,
          int thickness) {
  cv::line(*img, Fixed(a), Fixed(b), c, thickness, cv::LINE_AA, kShift);
}

void Circle(cv::Mat* img, cv::Point2d p, double r, const cv::Scalar& c,
            int thickness) {
  cv::circle(*img, Fixed(p), static_cast<int>(std::lround(r * kOne)), c,
             thickness, cv::LINE_AA, kShift);
}

// Text with a dark halo so it reads on any background.
void Text(cv::Mat* img, const std::string& s, cv::Point org, double font,
          const cv::Scalar& colour, int thickness) {
  cv::putText(*img, s, org, cv::FONT_HERSHEY_SIMPLEX, font, cv::Scalar(0, 0, 0),
              thickness + 2, cv::LINE_AA);
  cv::putText(*img, s, org, cv::FONT_HERSHEY_SIMPLEX, font, colour, thickness,
              cv::LINE_AA);
}

// Darkens a rectangle (clipped to the image) for a readable panel.
void Shade(cv::Mat* img, cv::Rect r, double alpha = 0.55) {
  r &= cv::Rect(0, 0, img->cols, img->rows);
  if (r.area() <= 0) return;
  cv::Mat roi = (*img)(r);
  roi.convertTo(roi, -1, 1.0 - alpha, 0.0);
}

std::string Degrees(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.1f deg", v);
  return buffer;
}

cv::Scalar Dim(const cv::Scalar& c, double f) {
  return cv::Scalar(c[0] * f, c[1] * f, c[2] * f);
}

}  // namespace

OverlayRenderer::OverlayRenderer(const Tracks2D& tracks,
                                 const Trajectories3D* trajectories,
                                 const AnglesResult* angles,
                                 const Camera& camera, const MarkerSet& markers,
                                 const OverlayOptions& options)
    : tracks_(tracks),
      trajectories_(trajectories),
      angles_(angles),
      camera_(camera),
      markers_(markers),
      options_(options) {
  options_.Check();
  for (int i = 0; i < tracks_.num_frames(); ++i) {
    track_row_of_frame_[tracks_.frame[i]] = i;
  }
  if (trajectories_) {
    for (int i = 0; i < trajectories_->num_frames(); ++i) {
      traj_row_of_frame_[trajectories_->frame[i]] = i;
    }
  }
  if (angles_) {
    double peak = 0;
    for (const LegAngles& l : angles_->legs) {
      for (double v : l.knee_flexion_deg) {
        if (std::isfinite(v)) peak = std::max(peak, v);
      }
    }
    // Round the plot's range up to a multiple of 30°, at least 90°.
    plot_max_deg_ = std::max(90.0, 30.0 * std::ceil(peak / 30.0));
  }
}

OverlayRenderer::Scale OverlayRenderer::ScaleFor(const cv::Mat& bgr) const {
  Scale sc;
  sc.s = bgr.rows / 720.0;
  sc.radius = std::max(
      2, static_cast<int>(std::lround(options_.marker_radius_px * sc.s)));
  sc.line =
      std::max(1, static_cast<int>(std::lround(options_.line_width_px * sc.s)));
  sc.font = options_.text_scale * sc.s;
  sc.font_thickness = std::max(1, static_cast<int>(std::lround(1.3 * sc.s)));
  return sc;
}

cv::Scalar OverlayRenderer::LegColour(const std::string& leg) const {
  if (const LegMarkers* l = markers_.FindLeg(leg)) {
    return cv::Scalar(l->paint_b, l->paint_g, l->paint_r);
  }
  return cv::Scalar(0, 200, 255);
}

void OverlayRenderer::DrawLeg(const std::string& leg, int row, int traj_row,
                              const Scale& sc, cv::Mat* bgr) const {
  const cv::Scalar colour = LegColour(leg);
  std::vector<const MarkerTrack*> joints;
  for (const MarkerTrack& m : tracks_.markers) {
    if (m.leg == leg) joints.push_back(&m);
  }
  // Order top to bottom as the marker set says, when it knows the leg.
  if (const LegMarkers* l = markers_.FindLeg(leg)) {
    std::vector<const MarkerTrack*> ordered;
    for (const std::string& j : l->joints) {
      for (const MarkerTrack* m : joints) {
        if (m->joint == j) ordered.push_back(m);
      }
    }
    if (ordered.size() == joints.size()) joints = ordered;
  }
  // Reprojections of the 3D solution for this frame.
  std::vector<Eigen::Vector2d> reproj(joints.size(),
                                      Eigen::Vector2d::Constant(NAN));
  std::vector<PointSource> source(joints.size(), PointSource::kMissing);
  if (trajectories_ && traj_row >= 0) {
    for (size_t k = 0; k < joints.size(); ++k) {
      const JointTrajectory* j = trajectories_->Find(leg, joints[k]->joint);
      if (!j) continue;
      const Eigen::Vector3d& p = j->camera[traj_row];
      source[k] = j->source[traj_row];
      if (p.allFinite() && p.z() > 1e-9) reproj[k] = camera_.PixelFromCamera(p);
    }
  }
  // Links between consecutive joints (thigh, shank).
  if (options_.draw_links) {
    for (size_t k = 0; k + 1 < joints.size(); ++k) {
      const MarkerTrack& a = *joints[k];
      const MarkerTrack& b = *joints[k + 1];
      Eigen::Vector2d pa = a.pixel[row], pb = b.pixel[row];
      const bool both_detected = a.status[row] == MarkerStatus::kDetected &&
                                 b.status[row] == MarkerStatus::kDetected;
      // A lost end: join to where the model puts it, thinner.
      if (!Finite(pa) || a.status[row] == MarkerStatus::kLost) pa = reproj[k];
      if (!Finite(pb) || b.status[row] == MarkerStatus::kLost) {
        pb = reproj[k + 1];
      }
      if (!Finite(pa) || !Finite(pb)) continue;
      Line(bgr, ToCv(pa), ToCv(pb), colour,
           both_detected ? sc.line : std::max(1, sc.line / 2));
    }
  }
  // Markers by status.
  for (size_t k = 0; k < joints.size(); ++k) {
    const MarkerTrack& m = *joints[k];
    const MarkerStatus status = m.status[row];
    const Eigen::Vector2d& p = m.pixel[row];
    if (status == MarkerStatus::kDetected && Finite(p)) {
      Circle(bgr, ToCv(p), sc.radius + 1, cv::Scalar(0, 0, 0), -1);
      Circle(bgr, ToCv(p), sc.radius, colour, -1);
    } else if (status == MarkerStatus::kPredicted && Finite(p)) {
      Circle(bgr, ToCv(p), sc.radius, cv::Scalar(0, 0, 0), sc.line + 2);
      Circle(bgr, ToCv(p), sc.radius, colour, sc.line);
    } else {
      // Lost: a cross where the model puts it (or the last pixel given).
      Eigen::Vector2d at = Finite(reproj[k]) ? reproj[k] : p;
      if (!Finite(at)) continue;
      const double r = sc.radius;
      for (int pass = 0; pass < 2; ++pass) {
        const cv::Scalar c = pass ? colour : cv::Scalar(0, 0, 0);
        const int t = pass ? sc.line : sc.line + 2;
        Line(bgr, {at.x() - r, at.y() - r}, {at.x() + r, at.y() + r}, c, t);
        Line(bgr, {at.x() - r, at.y() + r}, {at.x() + r, at.y() - r}, c, t);
      }
    }
  }
  // The 3D solution reprojected: small "+" (white measured, grey model).
  if (options_.draw_reprojection) {
    const double r = std::max(3.0, 0.6 * sc.radius);
    for (size_t k = 0; k < joints.size(); ++k) {
      if (!Finite(reproj[k])) continue;
      const cv::Point2d c = ToCv(reproj[k]);
      const cv::Scalar col = source[k] == PointSource::kMeasured
                                 ? options_.reprojection_bgr
                                 : Dim(options_.reprojection_bgr, 0.6);
      Line(bgr, {c.x - r, c.y}, {c.x + r, c.y}, cv::Scalar(0, 0, 0), 3);
      Line(bgr, {c.x, c.y - r}, {c.x, c.y + r}, cv::Scalar(0, 0, 0), 3);
      Line(bgr, {c.x - r, c.y}, {c.x + r, c.y}, col, 1);
      Line(bgr, {c.x, c.y - r}, {c.x, c.y + r}, col, 1);
    }
  }
  // Knee angle beside the knee (the middle joint).
  if (options_.draw_text && angles_ && traj_row >= 0 && joints.size() >= 3) {
    const LegAngles* a = angles_->Find(leg);
    if (a && std::isfinite(a->knee_flexion_deg[traj_row])) {
      Eigen::Vector2d at = joints[1]->pixel[row];
      if (!Finite(at) || joints[1]->status[row] == MarkerStatus::kLost) {
        at = reproj[1];
      }
      if (Finite(at)) {
        char buffer[32];
        std::snprintf(buffer, sizeof(buffer), "%.0f",
                      a->knee_flexion_deg[traj_row]);
        // Every other leg's label on the left of its knee, so the labels
        // of two legs do not overprint when the knees pass each other.
        const std::vector<std::string> legs = tracks_.Legs();
        const bool left_side =
            (std::find(legs.begin(), legs.end(), leg) - legs.begin()) % 2 == 1;
        int baseline = 0;
        const int width =
            cv::getTextSize(buffer, cv::FONT_HERSHEY_SIMPLEX, 0.9 * sc.font,
                            sc.font_thickness + 2, &baseline)
                .width;
        const double x = left_side ? at.x() - 2.2 * sc.radius - width
                                   : at.x() + 2.2 * sc.radius;
        Text(bgr, buffer,
             cv::Point(static_cast<int>(x),
                       static_cast<int>(at.y() + 0.5 * sc.radius)),
             0.9 * sc.font, colour, sc.font_thickness);
      }
    }
  }
}

void OverlayRenderer::DrawText(int row, int traj_row, const Scale& sc,
                               cv::Mat* bgr) const {
  const std::vector<std::string> legs = tracks_.Legs();
  const int line_h =
      static_cast<int>(std::lround(26 * sc.s * options_.text_scale / 0.55));
  const int pad = static_cast<int>(std::lround(8 * sc.s));
  const int width =
      static_cast<int>(std::lround(430 * sc.s * options_.text_scale / 0.55));
  Shade(bgr, cv::Rect(0, 0, width,
                      pad * 2 + line_h * (1 + static_cast<int>(legs.size()))));
  char buffer[160];
  std::snprintf(buffer, sizeof(buffer), "frame %d   %.2f s", tracks_.frame[row],
                tracks_.time_s[row]);
  int y = pad + line_h - line_h / 4;
  Text(bgr, buffer, cv::Point(pad, y), sc.font, cv::Scalar(255, 255, 255),
       sc.font_thickness);
  for (const std::string& leg : legs) {
    y += line_h;
    int window = -1, joints = 0, missing = 0, model = 0;
    if (trajectories_ && traj_row >= 0) {
      for (const JointTrajectory& j : trajectories_->joints) {
        if (j.leg != leg) continue;
        ++joints;
        if (window < 0) window = j.window[traj_row];
        missing += j.source[traj_row] == PointSource::kMissing;
        model += j.source[traj_row] == PointSource::kModel;
      }
    }
    std::string knee = "knee --";
    if (angles_ && traj_row >= 0) {
      const LegAngles* a = angles_->Find(leg);
      if (a && std::isfinite(a->knee_flexion_deg[traj_row])) {
        knee = "knee " + Degrees(a->knee_flexion_deg[traj_row]);
      }
    }
    std::string win = window >= 0 ? "win " + std::to_string(window) : "win --";
    const char* state = joints == 0 || missing == joints ? "  (no 3D)"
                        : missing > 0                    ? "  (partial)"
                        : model > 0                      ? "  (model)"
                                                         : "";
    std::snprintf(buffer, sizeof(buffer), "%-5s  %s  %s%s", leg.c_str(),
                  win.c_str(), knee.c_str(), state);
    Text(bgr, buffer, cv::Point(pad, y), sc.font, LegColour(leg),
         sc.font_thickness);
  }
}

void OverlayRenderer::DrawLegend(const Scale& sc, cv::Mat* bgr) const {
  const int pad = static_cast<int>(std::lround(8 * sc.s));
  const int line_h = static_cast<int>(std::lround(22 * sc.s));
  const int h = pad * 2 + line_h;
  const int w = static_cast<int>(std::lround(560 * sc.s));
  const int top = bgr->rows - h;
  Shade(bgr, cv::Rect(0, top, w, h));
  const double font = 0.8 * sc.font;
  const cv::Scalar white(255, 255, 255), grey(190, 190, 190);
  const int cy = top + pad + line_h / 2;
  const double r = sc.radius * 0.8;
  double x = pad + r;
  Circle(bgr, {x, double(cy)}, r, white, -1);
  Text(bgr, "detected", cv::Point(int(x + 1.8 * r), cy + int(r)), font, grey,
       1);
  x += 125 * sc.s;
  Circle(bgr, {x, double(cy)}, r, white, std::max(1, sc.line));
  Text(bgr, "predicted", cv::Point(int(x + 1.8 * r), cy + int(r)), font, grey,
       1);
  x += 135 * sc.s;
  Line(bgr, {x - r, cy - r}, {x + r, cy + r}, white, sc.line);
  Line(bgr, {x - r, cy + r}, {x + r, cy - r}, white, sc.line);
  Text(bgr, "lost", cv::Point(int(x + 1.8 * r), cy + int(r)), font, grey, 1);
  x += 85 * sc.s;
  Line(bgr, {x - r, double(cy)}, {x + r, double(cy)}, white, 1);
  Line(bgr, {x, cy - r}, {x, cy + r}, white, 1);
  Text(bgr, "3D reprojected", cv::Point(int(x + 1.8 * r), cy + int(r)), font,
       grey, 1);
}

cv::Point2d OverlayRenderer::PlotPoint(const cv::Rect& area, double t,
                                       double deg) const {
  const double t0 = angles_->time_s.front();
  const double t1 = std::max(angles_->time_s.back(), t0 + 1e-6);
  return cv::Point2d(area.x + (t - t0) / (t1 - t0) * area.width,
                     area.y + area.height * (1.0 - deg / plot_max_deg_));
}

namespace {

// Draws with `draw(image, colour)` on a premultiplied layer: the colour
// onto `colour`, full coverage onto `coverage` (the same anti-aliased
// shape, so each keeps "over" compositing of what was drawn before).
template <typename DrawFn>
void OnLayer(cv::Mat* colour, cv::Mat* coverage, const cv::Scalar& c,
             DrawFn draw) {
  draw(colour, c);
  draw(coverage, cv::Scalar(255));
}

// frame = frame * (1 - coverage) + colour, over the box.
void Composite(const cv::Mat& colour, const cv::Mat& coverage,
               const cv::Rect& box, cv::Mat* frame) {
  const cv::Rect r = box & cv::Rect(0, 0, frame->cols, frame->rows);
  for (int y = r.y; y < r.br().y; ++y) {
    std::uint8_t* out = frame->ptr<std::uint8_t>(y) + 3 * r.x;
    const std::uint8_t* c =
        colour.ptr<std::uint8_t>(y - box.y) + 3 * (r.x - box.x);
    const std::uint8_t* a =
        coverage.ptr<std::uint8_t>(y - box.y) + (r.x - box.x);
    for (int x = 0; x < r.width; ++x, out += 3, c += 3) {
      const int keep = 255 - a[x];
      if (keep == 255) continue;
      for (int k = 0; k < 3; ++k) {
        const int v = (out[k] * keep + 127) / 255 + c[k];
        out[k] = static_cast<std::uint8_t>(std::min(v, 255));
      }
    }
  }
}

}  // namespace

void OverlayRenderer::UpdatePlotLayer(int traj_row, const Scale& sc,
                                      const cv::Size& image,
                                      const cv::Rect& box) const {
  PlotLayer& p = plot_;
  const int left_pad = static_cast<int>(std::lround(34 * sc.s));
  const int top_pad = static_cast<int>(std::lround(24 * sc.s));
  const int bottom_pad = static_cast<int>(std::lround(8 * sc.s));
  const int right_pad = static_cast<int>(std::lround(8 * sc.s));
  // Layer coordinates: the box's origin at (0, 0).
  const cv::Rect area(left_pad, top_pad, box.width - left_pad - right_pad,
                      box.height - top_pad - bottom_pad);
  if (p.image != image || p.box != box || traj_row < p.drawn_to) {
    p.image = image;
    p.box = box;
    p.area = area;
    p.colour = cv::Mat::zeros(box.size(), CV_8UC3);
    p.coverage = cv::Mat::zeros(box.size(), CV_8UC1);
    p.drawn_to = 0;
    const double font = 0.65 * sc.font;
    // As Text() with thickness 1: its dark halo (on the layer: black,
    // covering), then the letters.
    auto text = [&](const std::string& s, cv::Point org, double f,
                    const cv::Scalar& c) {
      for (int pass = 0; pass < 2; ++pass) {
        OnLayer(&p.colour, &p.coverage, pass == 0 ? cv::Scalar(0, 0, 0) : c,
                [&](cv::Mat* m, cv::Scalar v) {
                  cv::putText(*m, s, org, cv::FONT_HERSHEY_SIMPLEX, f, v,
                              pass == 0 ? 3 : 1, cv::LINE_AA);
                });
      }
    };
    text("knee flexion (deg)", cv::Point(left_pad, int(17 * sc.s)), font,
         cv::Scalar(255, 255, 255));
    for (double g = 0; g <= plot_max_deg_ + 1e-9; g += 30) {
      const cv::Point2d a = PlotPoint(area, angles_->time_s.front(), g);
      const cv::Point2d b = PlotPoint(area, angles_->time_s.back(), g);
      OnLayer(&p.colour, &p.coverage, cv::Scalar(90, 90, 90),
              [&](cv::Mat* m, cv::Scalar v) { Line(m, a, b, v, 1); });
      text(std::to_string(static_cast<int>(g)),
           cv::Point(int(4 * sc.s), int(a.y + 4 * sc.s)), 0.8 * font,
           cv::Scalar(200, 200, 200));
    }
  }
  // Curves up to the current frame: bright where measured, dim from model.
  const int last =
      std::min(traj_row, static_cast<int>(angles_->frame.size()) - 1);
  for (const LegAngles& l : angles_->legs) {
    const cv::Scalar colour = LegColour(l.leg);
    for (int i = std::max(1, p.drawn_to + 1); i <= last; ++i) {
      const double a = l.knee_flexion_deg[i - 1], b = l.knee_flexion_deg[i];
      if (!std::isfinite(a) || !std::isfinite(b)) continue;
      const bool measured = l.source[i] == PointSource::kMeasured &&
                            l.source[i - 1] == PointSource::kMeasured;
      const cv::Point2d pa =
          PlotPoint(p.area, angles_->time_s[i - 1], std::min(a, plot_max_deg_));
      const cv::Point2d pb =
          PlotPoint(p.area, angles_->time_s[i], std::min(b, plot_max_deg_));
      OnLayer(&p.colour, &p.coverage, measured ? colour : Dim(colour, 0.65),
              [&](cv::Mat* m, cv::Scalar v) {
                Line(m, pa, pb, v, std::max(1, sc.line - 1 + measured));
              });
    }
  }
  p.drawn_to = std::max(p.drawn_to, last);
}

void OverlayRenderer::DrawPlot(int traj_row, const Scale& sc,
                               cv::Mat* bgr) const {
  if (!angles_ || angles_->frame.empty() || traj_row < 0) return;
  const int w = static_cast<int>(bgr->cols * options_.plot_width_frac);
  const int h = static_cast<int>(bgr->rows * options_.plot_height_frac);
  const int margin = static_cast<int>(std::lround(10 * sc.s));
  const cv::Rect box(bgr->cols - w - margin, bgr->rows - h - margin, w, h);
  Shade(bgr, box, 0.6);
  const int left_pad = static_cast<int>(std::lround(34 * sc.s));
  const int top_pad = static_cast<int>(std::lround(24 * sc.s));
  const int bottom_pad = static_cast<int>(std::lround(8 * sc.s));
  const int right_pad = static_cast<int>(std::lround(8 * sc.s));
  const cv::Rect area(box.x + left_pad, box.y + top_pad,
                      box.width - left_pad - right_pad,
                      box.height - top_pad - bottom_pad);
  if (area.width < 10 || area.height < 10 || box.x < 0 || box.y < 0) return;
  UpdatePlotLayer(traj_row, sc, bgr->size(), box);
  Composite(plot_.colour, plot_.coverage, box, bgr);
  // The current values and the cursor, on top.
  for (const LegAngles& l : angles_->legs) {
    const double now = l.knee_flexion_deg[traj_row];
    if (std::isfinite(now)) {
      Circle(bgr,
             PlotPoint(area, angles_->time_s[traj_row],
                       std::min(now, plot_max_deg_)),
             std::max(2.0, 0.45 * sc.radius), LegColour(l.leg), -1);
    }
  }
  const double now_t = angles_->time_s[traj_row];
  Line(bgr, PlotPoint(area, now_t, 0), PlotPoint(area, now_t, plot_max_deg_),
       cv::Scalar(230, 230, 230), 1);
}

bool OverlayRenderer::Draw(int frame_index, cv::Mat* bgr) const {
  if (!bgr || bgr->empty() || bgr->type() != CV_8UC3) return false;
  auto it = track_row_of_frame_.find(frame_index);
  if (it == track_row_of_frame_.end()) return false;
  const int row = it->second;
  int traj_row = -1;
  auto jt = traj_row_of_frame_.find(frame_index);
  if (jt != traj_row_of_frame_.end()) traj_row = jt->second;
  const Scale sc = ScaleFor(*bgr);
  for (const std::string& leg : tracks_.Legs()) {
    DrawLeg(leg, row, traj_row, sc, bgr);
  }
  if (options_.draw_text) DrawText(row, traj_row, sc, bgr);
  if (options_.draw_legend) DrawLegend(sc, bgr);
  if (options_.draw_plot) DrawPlot(traj_row, sc, bgr);
  return true;
}

}  // namespace coplanar
