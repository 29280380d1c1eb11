// Level 2: a leg found from a chain of blob tracks (see tracker_impl.h).
#include <algorithm>
#include <cmath>
#include <limits>

#include "tracker_impl.h"

namespace coplanar {

MarkerTracker::Impl::RefLeg MarkerTracker::Impl::ReferenceLeg(
    int leg_index) const {
  const Leg& leg = legs[leg_index];
  const int n = static_cast<int>(leg.slots.size());
  // A reference leg already tracked (with known links and >= 2 markers in
  // place) gives the chain's scale and each joint's height; without one
  // only a complete chain is accepted.
  RefLeg ref;
  ref.y.assign(n, NAN);
  for (size_t l = 0; l < legs.size() && !ref.leg; ++l) {
    if (static_cast<int>(l) == leg_index) continue;
    const Leg& o = legs[l];
    if (o.slots.size() != leg.slots.size()) continue;
    const double c = ChainLength(o);
    int placed = 0;
    for (const Slot& s : o.slots) placed += s.has_pos;
    if (!(c > 0) || placed < 2) continue;
    ref.leg = &o;
    ref.chain = c;
    for (int j = 0; j < n; ++j) {
      if (o.slots[j].has_pos) ref.y[j] = o.slots[j].p.y();
    }
  }
  return ref;
}

bool MarkerTracker::Impl::ChainScore(const Leg& leg,
                                     const std::vector<const Blob*>& members,
                                     const std::vector<int>& slots,
                                     const std::vector<Detection>& all,
                                     const RefLeg& ref,
                                     double* score_out) const {
  const int n = static_cast<int>(leg.slots.size());
  const int k = static_cast<int>(members.size());
  const double max_tan = std::tan(options.max_link_angle_deg * M_PI / 180.0);
  std::vector<Vec2> p(k);
  double rmin = 1e18, rmax = 0, moved_max = 0, moved_min = 1e18;
  for (int j = 0; j < k; ++j) {
    const Blob& blob = *members[j];
    const Detection& d = all[blob.det];
    p[j] = d.pixel;
    rmin = std::min(rmin, d.radius_px);
    rmax = std::max(rmax, d.radius_px);
    moved_max = std::max(moved_max, blob.moved);
    moved_min = std::min(moved_min, blob.moved);
  }
  bool ok = rmax <= options.radius_ratio_max * rmin;
  // Markers look alike: one much less round than the others is
  // partly hidden.
  double cmax = 0;
  for (int j = 0; j < k; ++j) {
    cmax = std::max(cmax, all[members[j]->det].circularity);
  }
  for (int j = 0; j < k && ok; ++j) {
    const Detection& d = all[members[j]->det];
    ok = d.circularity >= cmax * (1 - ShapeTolerance(d.radius_px));
  }
  double own_chain = 0, lmin = 1e18, lmax = 0, score = 0;
  for (int j = 0; j + 1 < k && ok; ++j) {
    const Vec2 d = p[j + 1] - p[j];
    const double len = d.norm();
    // The chain's first link (the thigh) hangs from its top joint;
    // the links below swing freely, limited by the bend.
    ok = (j > 0 || (d.y() > 0 && std::abs(d.x()) <= max_tan * d.y())) &&
         len >= options.min_link_radii * 0.5 * (rmin + rmax) *
                    (slots[j + 1] - slots[j]);
    const double per_link = len / (slots[j + 1] - slots[j]);
    lmin = std::min(lmin, per_link);
    lmax = std::max(lmax, per_link);
    own_chain += len;
    if (ref.leg) {
      double expected = 0;
      for (int q = slots[j]; q < slots[j + 1]; ++q) {
        expected += ref.leg->link[q];
      }
      const double ratio = len / expected;
      ok = ok && ratio <= kRefLinkRatioMax && ratio >= 1 / kRefLinkRatioMax;
      score += std::pow(std::log(ratio), 2);
    }
  }
  ok = ok && lmax <= options.link_ratio_max * lmin;
  // Consecutive links bend by at most max_bend_deg (knee flexion).
  for (int j = 0; j + 2 < k && ok; ++j) {
    if (slots[j + 1] - slots[j] != 1 || slots[j + 2] - slots[j + 1] != 1) {
      continue;
    }
    const Vec2 a = (p[j + 1] - p[j]).normalized();
    const Vec2 b = (p[j + 2] - p[j + 1]).normalized();
    ok = a.dot(b) >= std::cos(options.max_bend_deg * M_PI / 180.0);
  }
  const double chain = k == n ? own_chain : ref.chain;
  ok = ok && moved_max >= options.confirm_motion * chain &&
       moved_min >= kChainMemberMotionMin * chain;
  // A leg is rigid: over the frames its blobs were all seen, each
  // link kept its length (blobs of foliage or noise that flicker
  // between neighbours do not).
  if (ok) {
    // Without another leg to compare with, or with joints missing,
    // ask for longer proof: which joints a partial chain's blobs
    // are is told by a link keeping its length (waist to ankle
    // does not, as the knee flexes), and backfill recovers the
    // frames waited.
    ok = RigidChain(members,
                    ref.leg && k == n
                        ? options.confirm_frames
                        : kUnsureChainConfirmFactor * options.confirm_frames,
                    kRigidToleranceFraction * options.link_tolerance);
  }
  if (ok && ref.leg) {
    ok = own_chain <= kMaxChainRatioToRef * ref.chain;
    for (int j = 0; j < k && ok; ++j) {
      if (std::isnan(ref.y[slots[j]])) continue;
      // The waists share the pelvis; a lower joint of the leg in
      // swing rises above the other leg's (a running ankle by up
      // to half the chain).
      const double dy = (p[j].y() - ref.y[slots[j]]) / ref.chain;
      ok = std::abs(dy) <=
           kRefHeightTolerance *
               (1 + kRefHeightGrowth * slots[j] / std::max(1, n - 1));
      score += dy * dy * kHeightScoreWeight;
    }
  }
  if (ok) {
    if (k >= 3) {
      const double mean = own_chain / (slots[k - 1] - slots[0]);
      for (int j = 0; j + 1 < k; ++j) {
        const double per_link =
            (p[j + 1] - p[j]).norm() / (slots[j + 1] - slots[j]);
        score += std::pow(std::log(per_link / mean), 2);
      }
    }
    score += std::pow(std::log(rmax / rmin), 2);
    *score_out = score;
    return true;
  }
  return false;
}

void MarkerTracker::Impl::Acquire(int leg_index,
                                  const std::vector<Detection>& all) {
  Leg& leg = legs[leg_index];
  const int n = static_cast<int>(leg.slots.size());
  std::vector<size_t> cand;
  for (size_t b = 0; b < leg.blobs.size(); ++b) {
    const Blob& blob = leg.blobs[b];
    if (blob.det < 0 || blob.slot >= 0 || blob.clutter) continue;
    if (blob.hits < options.confirm_frames ||
        blob.residual > kMaxCandidateResidual)
      continue;
    if (all[blob.det].partial) continue;  // a chain is found from whole markers
    cand.push_back(b);
  }
  if (cand.size() < 2) return;
  std::sort(cand.begin(), cand.end(), [&](size_t a, size_t b) {
    return all[leg.blobs[a].det].pixel.y() < all[leg.blobs[b].det].pixel.y();
  });
  if (cand.size() > kMaxAcquireCandidates) {
    cand.resize(kMaxAcquireCandidates);
  }
  const int m = static_cast<int>(cand.size());

  const RefLeg ref = ReferenceLeg(leg_index);
  double best = std::numeric_limits<double>::infinity();
  std::vector<int> best_slots;
  std::vector<size_t> best_blobs;

  for (int k = n; k >= 2 && best_blobs.empty(); --k) {
    if (k < n && !ref.leg) break;
    if (k > m) continue;
    // Every subset of k slots (in order), every k candidates (in order).
    std::vector<int> slots(k), idx(k);
    for (int j = 0; j < k; ++j) slots[j] = j;
    for (;;) {
      for (int j = 0; j < k; ++j) idx[j] = j;
      for (;;) {
        // The combination in image order, then every order of its members
        // below the topmost: a lower joint may rise above the one before it
        // (the ankle above the knee in running swing, on stairs).
        std::vector<int> order = idx;
        do {
          std::vector<const Blob*> members(k);
          for (int j = 0; j < k; ++j) members[j] = &leg.blobs[cand[order[j]]];
          double score;
          if (ChainScore(leg, members, slots, all, ref, &score) &&
              score < best) {
            best = score;
            best_slots = slots;
            best_blobs.clear();
            for (int j = 0; j < k; ++j) best_blobs.push_back(cand[order[j]]);
          }
        } while (k > 2 &&
                 std::next_permutation(order.begin() + 1, order.end()));
        int j = k - 1;
        while (j >= 0 && idx[j] == m - k + j) --j;
        if (j < 0) break;
        ++idx[j];
        for (int q = j + 1; q < k; ++q) idx[q] = idx[q - 1] + 1;
      }
      int j = k - 1;
      while (j >= 0 && slots[j] == n - k + j) --j;
      if (j < 0) break;
      ++slots[j];
      for (int q = j + 1; q < k; ++q) slots[q] = slots[q - 1] + 1;
    }
  }
  if (best_blobs.empty()) return;
  // Bind, initialise the links, and backfill the blobs' earlier frames.
  const int k = static_cast<int>(best_slots.size());
  for (int q = 0; q < k; ++q) {
    Blob& blob = leg.blobs[best_blobs[q]];
    Slot& s = leg.slots[best_slots[q]];
    s.blob = blob.id;
    s.det = blob.det;
    s.has_pos = false;  // initialised from the measurement in Update()
    s.area = blob.area;
    s.circularity = blob.circularity;
    s.radius = blob.radius;
    blob.slot = best_slots[q];
  }
  for (int j = 0; j + 1 < n; ++j) {
    const Slot& a = leg.slots[j];
    const Slot& b = leg.slots[j + 1];
    if (a.det >= 0 && b.det >= 0) {
      leg.link[j] = (all[a.det].pixel - all[b.det].pixel).norm();
    } else if (!(leg.link[j] > 0) && ref.leg) {
      leg.link[j] = ref.leg->link[j];  // borrowed until measured
      leg.borrowed[j] = true;
    }
  }
  for (int q = 0; q < k; ++q) {
    Backfill(leg_index, best_slots[q], leg.blobs[best_blobs[q]]);
  }
  leg.found = true;
  ++stats.acquisitions[leg_index];
}

}  // namespace coplanar
