// Level 1: blob tracks (see tracker_impl.h).
#include <algorithm>

#include "tracker_impl.h"

namespace coplanar {

void MarkerTracker::Impl::AssociateBlobs(Leg& leg,
                                         const std::vector<Detection>& all,
                                         const std::vector<int>& dets) {
  struct Pair {
    double cost;
    int blob, det;
  };
  std::vector<Pair> pairs;
  std::vector<Vec2> pred(leg.blobs.size());
  std::vector<double> gate(leg.blobs.size());
  for (size_t b = 0; b < leg.blobs.size(); ++b) {
    Blob& blob = leg.blobs[b];
    blob.det = -1;
    pred[b] = blob.has_v ? Vec2(blob.p + blob.v) : blob.p;
    gate[b] = BaseGate(leg, blob.radius) *
              (1 + options.gate_growth * blob.misses) *
              (blob.has_v ? 1 : kNewTrackGateFactor);
    // Pairs are taken nearest first. (Not by distance / gate: a track
    // without a velocity or with misses has a wider gate, and a stale
    // duplicate would then take the blob from the track it belongs to.)
    for (int d : dets) {
      const double dist = (all[d].pixel - pred[b]).norm();
      if (dist <= gate[b]) pairs.push_back({dist, static_cast<int>(b), d});
    }
  }
  std::sort(pairs.begin(), pairs.end(),
            [](const Pair& a, const Pair& b) { return a.cost < b.cost; });
  std::vector<bool> det_used(all.size(), false);
  for (const Pair& pr : pairs) {
    Blob& blob = leg.blobs[pr.blob];
    if (blob.det >= 0 || det_used[pr.det]) continue;
    blob.det = pr.det;
    det_used[pr.det] = true;
  }
  for (size_t b = 0; b < leg.blobs.size(); ++b) {
    Blob& blob = leg.blobs[b];
    if (blob.det < 0) {
      ++blob.misses;
      if (blob.has_v) blob.p += blob.v;
      continue;
    }
    const Detection& d = all[blob.det];
    const Vec2 velocity = (d.pixel - blob.last) / (blob.misses + 1);
    if (blob.has_v) {
      const double res = (d.pixel - pred[b]).norm() / gate[b];
      blob.residual = Blend(blob.residual, res, kBlobMean);
      blob.v = options.velocity_gain * velocity +
               (1 - options.velocity_gain) * blob.v;
    } else {
      blob.v = velocity;
    }
    blob.has_v = true;
    blob.p = blob.last = d.pixel;
    blob.misses = 0;
    ++blob.hits;
    if (!d.partial) {  // a partial blob's area and shape are not the marker's
      blob.radius = Blend(blob.radius, d.radius_px, kBlobMean);
      blob.area = Blend(blob.area, d.area_px, kBlobMean);
      blob.circularity = Blend(blob.circularity, d.circularity, kBlobMean);
    }
    blob.moved = std::max(blob.moved, (d.pixel - blob.birth).norm());
    blob.history.push_back({frame, d.pixel, d.area_px, d.circularity,
                            d.edge_deficit_px, d.sd_px, d.radius_px, d.partial,
                            d.partial ? OutlineFit() : d.fit});
    while (static_cast<int>(blob.history.size()) > options.history_frames) {
      blob.history.pop_front();
    }
  }
  for (int d : dets) {
    if (det_used[d]) continue;
    Blob blob;
    blob.id = leg.next_id++;
    blob.p = blob.last = blob.birth = all[d].pixel;
    blob.birth_frame = frame;
    blob.hits = 1;
    blob.radius = all[d].radius_px;
    blob.area = all[d].area_px;
    blob.circularity = all[d].circularity;
    blob.det = d;
    if (options.history_frames > 0) {
      blob.history.push_back({frame, blob.p, all[d].area_px, all[d].circularity,
                              all[d].edge_deficit_px, all[d].sd_px,
                              all[d].radius_px, all[d].partial,
                              all[d].partial ? OutlineFit() : all[d].fit});
    }
    leg.blobs.push_back(std::move(blob));
  }
  // Drop tracks that have been missing too long.
  std::vector<Blob> kept;
  kept.reserve(leg.blobs.size());
  for (Blob& blob : leg.blobs) {
    const int limit = blob.slot >= 0 ? options.max_predicted_frames
                                     : options.clutter_max_misses;
    if (blob.misses > limit) {
      if (blob.slot >= 0) leg.slots[blob.slot].blob = -1;
      continue;
    }
    kept.push_back(std::move(blob));
  }
  leg.blobs = std::move(kept);
}

namespace tracking {

bool RigidChain(const std::vector<const Blob*>& chain, int frames,
                double tolerance) {
  const int k = static_cast<int>(chain.size());
  std::vector<int> pos(k);
  for (int j = 0; j < k; ++j) {
    pos[j] = static_cast<int>(chain[j]->history.size()) - 1;
    if (pos[j] < 0) return false;
  }
  std::vector<double> now(k - 1);
  for (int j = 0; j + 1 < k; ++j) {
    now[j] = (chain[j]->history[pos[j]].pixel -
              chain[j + 1]->history[pos[j + 1]].pixel)
                 .norm();
  }
  int common = 0;
  // Walk the histories backwards, frame by frame.
  for (int f = chain[0]->history[pos[0]].frame; f >= 0; --f) {
    bool all = true;
    for (int j = 0; j < k && all; ++j) {
      while (pos[j] >= 0 && chain[j]->history[pos[j]].frame > f) --pos[j];
      all = pos[j] >= 0 && chain[j]->history[pos[j]].frame == f;
    }
    bool any_left = true;
    for (int j = 0; j < k; ++j) any_left = any_left && pos[j] >= 0;
    if (!any_left) break;
    if (!all) continue;
    for (int j = 0; j + 1 < k; ++j) {
      const double length = (chain[j]->history[pos[j]].pixel -
                             chain[j + 1]->history[pos[j + 1]].pixel)
                                .norm();
      if (std::abs(length - now[j]) > tolerance * now[j]) return false;
    }
    if (++common >= frames) return true;
  }
  return false;
}

}  // namespace tracking

}  // namespace coplanar
