#include "coplanar/track/tracker.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "coplanar/core/error.h"
#include "tracker_impl.h"

namespace coplanar {
namespace {

[[noreturn]] void BadOption(const std::string& field, double value,
                            const std::string& need) {
  ThrowBadOption("TrackerOptions." + field, value, need);
}

}  // namespace

void TrackerOptions::Check() const {
  if (max_predicted_frames < 0 || max_predicted_frames > 1000) {
    BadOption("max_predicted_frames", max_predicted_frames, "need 0 .. 1000");
  }
  if (!(gate_min_px > 0)) BadOption("gate_min_px", gate_min_px, "need > 0");
  if (!(gate_leg_fraction > 0) || gate_leg_fraction > 2) {
    BadOption("gate_leg_fraction", gate_leg_fraction, "need 0 < f <= 2");
  }
  if (!(gate_radii > 0)) BadOption("gate_radii", gate_radii, "need > 0");
  if (!(gate_growth >= 0) || gate_growth > 5) {
    BadOption("gate_growth", gate_growth, "need 0 .. 5");
  }
  if (!(velocity_gain > 0) || velocity_gain > 1) {
    BadOption("velocity_gain", velocity_gain, "need 0 < g <= 1");
  }
  if (!(link_tolerance > 0) || link_tolerance >= 1) {
    BadOption("link_tolerance", link_tolerance, "need 0 < t < 1");
  }
  if (!(partial_shape_loss >= 0)) {
    BadOption("partial_shape_loss", partial_shape_loss, "need >= 0");
  }
  if (!(returning_cover_score >= 0)) {
    BadOption("returning_cover_score", returning_cover_score,
              "need >= 0 (0 disables)");
  }
  if (!(merged_area_ratio >= 1)) {
    BadOption("merged_area_ratio", merged_area_ratio, "need >= 1");
  }
  if (!(link_ratio_max >= 1)) {
    BadOption("link_ratio_max", link_ratio_max, "need >= 1");
  }
  if (!(max_link_angle_deg > 0) || max_link_angle_deg > 90) {
    BadOption("max_link_angle_deg", max_link_angle_deg, "need 0 < a <= 90");
  }
  if (!(max_bend_deg > 0) || max_bend_deg > 180) {
    BadOption("max_bend_deg", max_bend_deg, "need 0 < a <= 180");
  }
  if (!(min_link_radii >= 0)) {
    BadOption("min_link_radii", min_link_radii, "need >= 0");
  }
  if (!(radius_ratio_max >= 1)) {
    BadOption("radius_ratio_max", radius_ratio_max, "need >= 1");
  }
  if (confirm_frames < 1 || confirm_frames > 1000) {
    BadOption("confirm_frames", confirm_frames, "need 1 .. 1000");
  }
  if (!(confirm_motion >= 0)) {
    BadOption("confirm_motion", confirm_motion, "need >= 0");
  }
  if (history_frames < 0 || history_frames > 100000) {
    BadOption("history_frames", history_frames, "need 0 .. 100000");
  }
  if (clutter_max_misses < 0 || clutter_max_misses > 1000) {
    BadOption("clutter_max_misses", clutter_max_misses, "need 0 .. 1000");
  }
}

MarkerTracker::MarkerTracker(const MarkerSet& markers,
                             const TrackerOptions& options)
    : impl_(std::make_unique<Impl>()) {
  options.Check();
  markers.Check("marker set");
  impl_->markers = markers;
  impl_->options = options;
  for (const LegMarkers& lm : markers.legs) {
    Leg leg;
    leg.slots.resize(lm.joints.size());
    leg.link.assign(lm.joints.size() - 1, 0.0);
    leg.borrowed.assign(lm.joints.size() - 1, false);
    leg.link_lo.assign(lm.joints.size() - 1, 0.0);
    leg.link_hi.assign(lm.joints.size() - 1, 0.0);
    leg.link_last.assign(lm.joints.size() - 1, 0.0);
    impl_->legs.push_back(std::move(leg));
  }
  impl_->stats.blobs_per_leg.assign(markers.legs.size(), 0);
  impl_->stats.acquisitions.assign(markers.legs.size(), 0);
}

MarkerTracker::~MarkerTracker() = default;

void MarkerTracker::Impl::UpdateJoints(
    int leg_index, const std::vector<Detection>& detections) {
  Leg& leg = legs[leg_index];
  const int n = static_cast<int>(leg.slots.size());
  for (int j = 0; j < n; ++j) {
    Slot& s = leg.slots[j];
    TrackedMarker& tm = recent.back().legs[leg_index][j];
    if (s.det >= 0) {
      const Detection& d = detections[s.det];
      if (s.has_pos) {
        const Vec2 velocity = (d.pixel - s.last) / (s.misses + 1);
        s.v = options.velocity_gain * velocity +
              (1 - options.velocity_gain) * s.v;
      } else {
        const Blob* blob = FindBlob(leg, s.blob);
        s.v = blob && blob->has_v ? blob->v : Vec2(0, 0);
      }
      s.p = s.last = d.pixel;
      s.last_seen = frame;
      // Signs of a cover: partial, or a whole-looking blob whose size,
      // roundness and outline score as a returning marker's would be
      // refused (see TrackerOptions::returning_cover_score).
      s.last_covered =
          d.partial ||
          (s.area > 0 && options.returning_cover_score > 0 &&
           CoverScore(d.area_px, d.circularity, d.edge_deficit_px, s.area,
                      s.circularity) > options.returning_cover_score);
      s.has_pos = true;
      s.misses = 0;
      // A partly covered marker's area and shape are not its own; its
      // size follows the walker's (FollowDepth).
      if (!d.partial) {
        s.area =
            s.area > 0 ? Blend(s.area, d.area_px, kSlotAreaMean) : d.area_px;
        s.circularity = s.circularity > 0 ? Blend(s.circularity, d.circularity,
                                                  kSlotShapeMean)
                                          : d.circularity;
        s.radius = s.radius > 0 ? Blend(s.radius, d.radius_px, kSlotShapeMean)
                                : d.radius_px;
        s.area_seen = s.area;
      }
      tm.pixel = d.pixel;
      tm.status = MarkerStatus::kDetected;
      tm.sd_px = d.sd_px;
      tm.detection = s.det;

    } else {
      if (s.has_pos) {
        ++s.misses;
        if (s.misses > options.max_predicted_frames) {
          s.has_pos = false;
          s.v = Vec2(0, 0);
        } else {
          s.p += s.v;
        }
      }
      if (s.has_pos) {
        tm.pixel = s.p;
        tm.status = MarkerStatus::kPredicted;
      } else {
        tm.pixel = Vec2(NAN, NAN);
        tm.status = MarkerStatus::kLost;
      }
      tm.sd_px = NAN;
      tm.detection = -1;
    }
    tm.radius_px = s.radius;
  }
}

void MarkerTracker::Impl::UpdateLinks(
    Leg& leg, const std::vector<Detection>& detections) {
  const int n = static_cast<int>(leg.slots.size());
  for (int k = 0; k + 1 < n; ++k) {
    const Slot& a = leg.slots[k];
    const Slot& b = leg.slots[k + 1];
    leg.link_last[k] = 0.0;
    if (a.det < 0 || b.det < 0) continue;
    const double length =
        (detections[a.det].pixel - detections[b.det].pixel).norm();
    leg.link_last[k] = length;
    leg.link[k] = leg.link[k] > 0 && !leg.borrowed[k]
                      ? Blend(leg.link[k], length, kLinkMean)
                      : length;
    leg.borrowed[k] = false;
    const double radius = MeanRadius(leg);
    if (radius > 0) {
      const double q = length / radius;
      leg.link_lo[k] = leg.link_hi[k] > 0 ? std::min(leg.link_lo[k], q) : q;
      leg.link_hi[k] = std::max(leg.link_hi[k], q);
    }
  }
}

void MarkerTracker::Impl::FollowDepth(
    const std::vector<std::vector<double>>& area_before,
    const std::vector<Detection>& detections) {
  // The walker's distance changes the size of every marker alike: markers
  // not seen this frame follow the size change of those seen.
  double before = 0, after = 0;
  for (size_t l = 0; l < legs.size(); ++l) {
    for (size_t j = 0; j < legs[l].slots.size(); ++j) {
      const Slot& s = legs[l].slots[j];
      if (s.det >= 0 && !detections[s.det].partial && area_before[l][j] > 0) {
        before += area_before[l][j];
        after += s.area;
      }
    }
  }
  if (before > 0 && after > 0) {
    const double factor = after / before;
    depth_rate = Blend(depth_rate, factor, kDepthRateMean);
    for (Leg& leg : legs) {
      for (Slot& s : leg.slots) {
        if ((s.det >= 0 && !detections[s.det].partial) || !(s.area > 0)) {
          continue;
        }
        s.area *= factor;
        s.radius *= std::sqrt(factor);
      }
      // So do the links not measured this frame.
      for (size_t k = 0; k + 1 < leg.slots.size(); ++k) {
        if (leg.slots[k].det >= 0 && leg.slots[k + 1].det >= 0) continue;
        leg.link[k] *= std::sqrt(factor);
      }
    }
  }
}

const TrackerFrame& MarkerTracker::Update(const std::vector<Detection>& input) {
  Impl& m = *impl_;
  // A copy: a whole-looking blob judged partly covered becomes its circle's
  // measurement (see MeasurementOk).
  std::vector<Detection> detections = input;
  ++m.frame;
  m.first_revised = -1;
  ++m.stats.frames;
  m.stats.detections += static_cast<long>(detections.size());
  TrackerFrame out;
  out.frame = m.frame;
  out.legs.resize(m.legs.size());
  // The new frame joins the history first so that backfill can reach it.
  for (size_t l = 0; l < m.legs.size(); ++l) {
    out.legs[l].resize(m.legs[l].slots.size());
  }
  m.recent.push_back(out);
  while (static_cast<int>(m.recent.size()) > m.options.history_frames + 1) {
    m.recent.pop_front();
  }
  std::vector<std::vector<double>> area_before(m.legs.size());
  for (size_t l = 0; l < m.legs.size(); ++l) {
    for (const Slot& s : m.legs[l].slots) area_before[l].push_back(s.area);
  }
  for (size_t l = 0; l < m.legs.size(); ++l) {
    Leg& leg = m.legs[l];
    std::vector<int> dets;
    for (size_t d = 0; d < detections.size(); ++d) {
      if (detections[d].leg == static_cast<int>(l)) {
        dets.push_back(static_cast<int>(d));
      }
    }
    m.stats.blobs_per_leg[l] += static_cast<long>(dets.size());
    m.AssociateBlobs(leg, detections, dets);
    m.AcceptMeasurements(leg, detections);
    m.Rebind(static_cast<int>(l), detections);
    bool any = false;
    for (const Slot& s : leg.slots) any = any || s.has_pos || s.det >= 0;
    if (!any) m.Acquire(static_cast<int>(l), detections);

    m.UpdateJoints(static_cast<int>(l), detections);
    m.UpdateLinks(leg, detections);
    m.UpdateBorrowed(static_cast<int>(l));
    // Clutter: blobs beside a leg whose every marker is measured.
    int measured = 0;
    for (const Slot& s : leg.slots) measured += s.det >= 0;
    if (measured == static_cast<int>(leg.slots.size())) {
      for (Blob& blob : leg.blobs) {
        if (blob.det >= 0 && blob.slot < 0) blob.clutter = true;
      }
    }
  }
  m.FollowDepth(area_before, detections);
  m.last_detections = std::move(detections);
  return m.recent.back();
}

void MarkerTracker::Finish() {
  Impl& m = *impl_;
  m.first_revised = -1;
  if (m.recent.empty()) return;
  m.finishing = true;
  TrackerFrame& last = m.recent.back();
  for (size_t l = 0; l < m.legs.size(); ++l) {
    Leg& leg = m.legs[l];
    if (!leg.found) continue;
    std::vector<bool> had(leg.slots.size());
    for (size_t j = 0; j < leg.slots.size(); ++j) {
      had[j] = leg.slots[j].det >= 0;
    }
    m.Rebind(static_cast<int>(l), m.last_detections);
    for (size_t j = 0; j < leg.slots.size(); ++j) {
      const Slot& s = leg.slots[j];
      if (had[j] || s.det < 0) continue;
      const Detection& d = m.last_detections[s.det];
      TrackedMarker& tm = last.legs[l][j];
      tm.pixel = d.pixel;
      tm.status = MarkerStatus::kDetected;
      tm.sd_px = d.sd_px;
      tm.detection = s.det;
      m.first_revised =
          m.first_revised < 0 ? m.frame : std::min(m.first_revised, m.frame);
    }
  }
  m.finishing = false;
}

std::vector<SearchWindow> MarkerTracker::SearchWindows(int width, int height,
                                                       bool* full_frame) const {
  const Impl& m = *impl_;
  std::vector<SearchWindow> windows;
  const cv::Rect image(0, 0, width, height);
  auto rect_of = [](double x0, double y0, double x1, double y1) {
    const int ix0 = static_cast<int>(std::floor(x0));
    const int iy0 = static_cast<int>(std::floor(y0));
    return cv::Rect(ix0, iy0, static_cast<int>(std::ceil(x1)) - ix0 + 1,
                    static_cast<int>(std::ceil(y1)) - iy0 + 1);
  };
  bool all_full = true;
  for (size_t l = 0; l < m.legs.size(); ++l) {
    const Leg& leg = m.legs[l];
    const int n = static_cast<int>(leg.slots.size());
    bool any = false;
    for (const Slot& s : leg.slots) any = any || s.has_pos;
    if (!any) {
      windows.push_back({static_cast<int>(l), image});
      continue;
    }
    all_full = false;
    const double radius =
        m.MeanRadius(leg) > 0 ? m.MeanRadius(leg) : m.markers.max_radius_px;
    for (int j = 0; j < n; ++j) {
      const Slot& s = leg.slots[j];
      if (s.has_pos) {
        // Twice the gate: clutter next to the gate is tracked before a
        // marker's prediction reaches it.
        const Vec2 c = s.p + s.v;
        const double half = kWindowGates * m.SlotGate(leg, s) +
                            kWindowMarginRadii * radius + kWindowMarginPx;
        // A joint not measured in the last frame comes back, one measured
        // with signs of a cover is likely still covered: its blob may be
        // judged partly covered (ShapeOk) and is then measured by its disc.
        // Only blobs the joint may take (within its gate) are fitted.
        windows.push_back(
            {static_cast<int>(l),
             rect_of(c.x() - half, c.y() - half, c.x() + half, c.y() + half) &
                 image,
             s.radius > 0 ? s.radius : m.MeanRadius(leg), c,
             s.misses > 0 || s.last_covered ? m.SlotGate(leg, s) : 0.0});
        continue;
      }
      // A lost joint lies within reach of every placed joint of its leg,
      // below those listed above it and above those listed below it.
      cv::Rect area = image;
      bool bounded = false;
      for (int k = 0; k < n; ++k) {
        const Slot& a = leg.slots[k];
        if (k == j || !a.has_pos) continue;
        double reach = 0;
        bool known = true;
        for (int q = std::min(j, k); q < std::max(j, k); ++q) {
          known = known && leg.link[q] > 0;
          reach += leg.link[q];
        }
        if (!known) continue;
        reach = reach * (1 + m.options.link_tolerance) +
                kWindowMarginRadii * radius + kWindowMarginPx +
                m.SlotGate(leg, a);
        const Vec2 c = a.p + a.v;
        const double margin = kWindowMarginRadii * radius + kWindowMarginPx;
        const double y0 = k < j ? c.y() - margin : c.y() - reach;
        const double y1 = k < j ? c.y() + reach : c.y() + margin;
        area &= rect_of(c.x() - reach, y0, c.x() + reach, y1);
        bounded = true;
      }
      if (!bounded) area = image;
      if (!area.empty()) {
        windows.push_back({static_cast<int>(l), area,
                           s.radius > 0 ? s.radius : m.MeanRadius(leg)});
      }
    }
  }
  if (full_frame) *full_frame = all_full;
  return windows;
}

int MarkerTracker::first_revised_frame() const { return impl_->first_revised; }

const TrackerFrame* MarkerTracker::Recent(int frame) const {
  return impl_->RecentFrame(frame);
}

bool MarkerTracker::LegFound(int leg) const {
  return leg >= 0 && leg < static_cast<int>(impl_->legs.size()) &&
         impl_->legs[leg].found;
}

const TrackerStats& MarkerTracker::stats() const { return impl_->stats; }
const MarkerSet& MarkerTracker::markers() const { return impl_->markers; }

}  // namespace coplanar
