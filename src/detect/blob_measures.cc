// The outline deficit and the centroid's sd of a blob (see detector.h).
#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "coplanar/detect/detector.h"

namespace coplanar {
namespace {

// Sectors of the outline test (22.5 deg each) and the windows compared.
constexpr int kSectors = 16;
constexpr int kMinWindow = 3;  // 67.5 deg
constexpr int kMaxWindow = 6;  // 135 deg

// tan(22.5 deg), and cos / sin of 22.5 deg and 45 deg.
constexpr double kTan22 = 0.41421356237309503;
constexpr double kCos22 = 0.92387953251128674;
constexpr double kSin22 = 0.38268343236508978;
constexpr double kCos45 = 0.70710678118654757;

// Sector of direction (dx, dy) as floor((atan2(dy, dx) + pi) / 22.5 deg),
// without atan2: the bin q of the direction folded into the first quadrant
// (0..3), then the quadrant.
inline int SectorOf(double dx, double dy) {
  const double ax = std::abs(dx), ay = std::abs(dy);
  const int q = ay < kTan22 * ax ? 0 : ay < ax ? 1 : ax > kTan22 * ay ? 2 : 3;
  if (dy >= 0) return dx >= 0 ? 8 + q : 15 - q;
  return dx < 0 ? q : 7 - q;
}

// Distance of folded (ax, ay) to the nearer of the two rays bounding its
// bin q (at 22.5 q and 22.5 (q + 1) deg).
inline double BoundaryDistance(double ax, double ay) {
  const double d0 = ay;                                   // 0 deg
  const double d1 = std::abs(ax * kSin22 - ay * kCos22);  // 22.5 deg
  const double d2 = std::abs(ax - ay) * kCos45;           // 45 deg
  const double d3 = std::abs(ax * kCos22 - ay * kSin22);  // 67.5 deg
  const double d4 = ax;                                   // 90 deg
  return std::min(std::min(std::min(d0, d1), std::min(d2, d3)), d4);
}

}  // namespace

double PositionSd(double weight_noise, double free_moment, double m0,
                  double radius) {
  if (!(m0 > 0) || !(radius > 0)) return NAN;
  // Per-axis sd of the weighted centroid sum(w x) / m0 when each free
  // weight has sd `weight_noise`: sqrt(sum over free samples of dx^2 (or
  // dy^2, half of dx^2 + dy^2 on average)) * noise / m0. (The interior's
  // chroma spread in H.264 clips also holds slow variation -- light
  // gradient, ringing -- that moves the centroid less; taken as
  // independent noise, the sd is about right: sd_px against the errors of
  // the track_video_test clips.)
  const double noise =
      weight_noise * std::sqrt(std::max(0.0, 0.5 * free_moment)) / m0;
  // What noise does not explain: the edge's quantisation and the codec's
  // chroma rounding, about kEdgeNoisePx of edge displacement per pixel of
  // outline, independent along its 2 pi r pixels: sd = e / sqrt(pi r)
  // (the first moment of the displaced outline over the disc's area).
  // Calibrated on the track_video_test H.264 clips (radii 6-10 px).
  constexpr double kEdgeNoisePx = 0.2;
  const double edge = kEdgeNoisePx / std::sqrt(M_PI * radius);
  return std::sqrt(noise * noise + edge * edge);
}

double EdgeDeficit(const std::vector<std::array<double, 3>>& samples, double cx,
                   double cy, double m0, double radius) {
  if (!(m0 > 0) || !(radius > 0)) return 0.0;
  // Weight per angular sector around the centroid. A pixel within 0.75 px
  // of a sector boundary is split into 4x4 sub-pixels: whole-pixel binning
  // alone would add ~0.3 px of noise along each boundary ray. (No atan2:
  // the sector comes from comparisons, see SectorOf.)
  std::array<double, kSectors> weight{};
  for (const auto& p : samples) {
    const double dx = p[0] - cx, dy = p[1] - cy, w = p[2];
    if (BoundaryDistance(std::abs(dx), std::abs(dy)) >= 0.75) {
      weight[SectorOf(dx, dy)] += w;
      continue;
    }
    for (int sy = 0; sy < 4; ++sy) {
      for (int sx = 0; sx < 4; ++sx) {
        weight[SectorOf(dx + (sx - 1.5) / 4, dy + (sy - 1.5) / 4)] += w / 16;
      }
    }
  }
  // Worst window of adjacent sectors: the weight it lacks against an even
  // share, as a mean depth in pixels along its arc (area / arc length).
  double worst = 0;
  for (int n = kMinWindow; n <= kMaxWindow; ++n) {
    const double share = m0 * n / kSectors;
    const double arc = radius * 2 * M_PI * n / kSectors;
    for (int k = 0; k < kSectors; ++k) {
      double sum = 0;
      for (int i = 0; i < n; ++i) sum += weight[(k + i) % kSectors];
      worst = std::max(worst, (share - sum) / arc);
    }
  }
  return worst;
}

}  // namespace coplanar
