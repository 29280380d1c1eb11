#include "coplanar/label/labeller.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "coplanar/core/error.h"

namespace coplanar {

void LabelOptions::Check() const {
  if (!(order_tolerance >= 0) || order_tolerance > 1) {
    ThrowBadOption("LabelOptions.order_tolerance", order_tolerance,
                   "need 0 <= t <= 1");
  }
  if (!(max_link_ratio >= 1)) {
    ThrowBadOption("LabelOptions.max_link_ratio", max_link_ratio, "need >= 1");
  }
}

std::vector<Link> LegLinks(const LegMarkers& leg) {
  std::vector<Link> links;
  for (size_t j = 0; j + 1 < leg.joints.size(); ++j) {
    Link link;
    link.upper = static_cast<int>(j);
    link.lower = static_cast<int>(j + 1);
    const std::string& a = leg.joints[j];
    const std::string& b = leg.joints[j + 1];
    if ((a == "waist" || a == "hip") && b == "knee") {
      link.name = "thigh";
    } else if (a == "knee" && b == "ankle") {
      link.name = "shank";
    } else {
      link.name = a + "-" + b;
    }
    links.push_back(link);
  }
  return links;
}

Labeller::Labeller(const MarkerSet& markers, const LabelOptions& options)
    : markers_(markers), options_(options) {
  options.Check();
  markers.Check("marker set");
}

void Labeller::AddMarkers(Tracks2D* tracks) const {
  for (const LegMarkers& leg : markers_.legs) {
    for (const std::string& joint : leg.joints) {
      if (!tracks->Find(leg.name, joint)) tracks->AddMarker(leg.name, joint);
    }
  }
}

long Labeller::dropped_predictions() const {
  long n = 0;
  for (const auto& [key, count] : dropped_) n += count;
  return n;
}

void Labeller::Label(int row, const TrackerFrame& frame, Tracks2D* tracks) {
  for (size_t l = 0; l < markers_.legs.size(); ++l) {
    const LegMarkers& leg = markers_.legs[l];
    const int n = static_cast<int>(leg.joints.size());
    std::vector<TrackedMarker> m =
        l < frame.legs.size() ? frame.legs[l] : std::vector<TrackedMarker>();
    m.resize(n);
    auto placed = [&](int j) { return m[j].status != MarkerStatus::kLost; };
    auto detected = [&](int j) {
      return m[j].status == MarkerStatus::kDetected;
    };
    // Vertical order between two placed joints i < k (i above k); the last
    // joint may rise above the one before it (running swing, stairs).
    auto inverted = [&](int i, int k, bool detected_pair = true) {
      if (detected_pair && i == n - 2 && k == n - 1) return false;
      const double length = (m[i].pixel - m[k].pixel).norm();
      return m[k].pixel.y() <
             m[i].pixel.y() - options_.order_tolerance * length;
    };
    // Predicted joints out of order with a neighbour are dropped.
    int dropped = 0;
    for (int j = 0; j < n; ++j) {
      if (m[j].status != MarkerStatus::kPredicted) continue;
      bool bad = false;
      for (int k = 0; k < n && !bad; ++k) {
        if (k == j || !placed(k)) continue;
        bad = k < j ? inverted(k, j, false) : inverted(j, k, false);
      }
      if (bad) {
        m[j].status = MarkerStatus::kLost;
        m[j].pixel = Eigen::Vector2d(NAN, NAN);
        ++dropped;
      }
    }
    if (dropped) {
      dropped_[{static_cast<int>(l), row}] = dropped;
    } else {
      dropped_.erase({static_cast<int>(l), row});
    }
    // Detected joints: order (nearest detected pairs) and link proportions.
    std::string reason;
    int last = -1;
    for (int j = 0; j < n && reason.empty(); ++j) {
      if (!detected(j)) continue;
      if (last >= 0 && inverted(last, j)) {
        reason = leg.joints[j] + " above " + leg.joints[last];
      }
      last = j;
    }
    if (reason.empty()) {
      double lmin = 1e300, lmax = 0;
      int count = 0;
      for (const Link& link : LegLinks(leg)) {
        if (!detected(link.upper) || !detected(link.lower)) continue;
        const double length =
            (m[link.upper].pixel - m[link.lower].pixel).norm();
        lmin = std::min(lmin, length);
        lmax = std::max(lmax, length);
        ++count;
      }
      if (count >= 2 && lmax > options_.max_link_ratio * lmin) {
        std::ostringstream s;
        s.precision(2);
        s << "link lengths in ratio " << lmax / std::max(lmin, 1e-9);
        reason = s.str();
      }
    }
    auto& flags = implausible_[leg.name];
    if (!reason.empty()) {
      flags[row] = reason;
      if (options_.drop_implausible) {
        for (TrackedMarker& t : m) {
          t.status = MarkerStatus::kLost;
          t.pixel = Eigen::Vector2d(NAN, NAN);
        }
      }
    } else {
      flags.erase(row);
    }
    for (int j = 0; j < n; ++j) {
      MarkerTrack* track = tracks->Find(leg.name, leg.joints[j]);
      if (!track || row < 0 || row >= static_cast<int>(track->pixel.size())) {
        continue;
      }
      track->pixel[row] = m[j].status == MarkerStatus::kLost
                              ? Eigen::Vector2d(NAN, NAN)
                              : m[j].pixel;
      track->status[row] = m[j].status;
      track->SetSd(row,
                   m[j].status == MarkerStatus::kDetected ? m[j].sd_px : NAN);
    }
  }
}

}  // namespace coplanar
