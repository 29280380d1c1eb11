#pragma once
// Robust circle fit to the visible part of a marker's outline (issue 11):
// a marker partly covered by a nearer body part, or cut by the image
// border, keeps part of its circular outline; the rest of its blob's edge
// borders the occluder (a chord, or the occluder's own outline) or is
// missing. RANSAC on triples of edge points finds the circle most of the
// edge agrees with; a Huber-weighted geometric (Gauss-Newton) fit on its
// inliers, with the radius tied to the marker's recent size when known,
// gives the centre, the radius and their covariance.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace coplanar {

struct CircleFitOptions {
  // Edge points within this distance of a circle are its inliers, pixels.
  double inlier_px = 0.6;
  // RANSAC hypotheses (triples of edge points, seeded: deterministic).
  int hypotheses = 48;
  // Huber threshold of the refinement, pixels.
  double huber_px = 0.3;
  // The prior radius's sd as a fraction of it (a marker's size changes
  // little from frame to frame; its running radius lags by ~2 %).
  double radius_prior_fraction = 0.04;
  // Hypotheses whose radius is this far (fraction) from the prior's are
  // dropped.
  double radius_gate_fraction = 0.3;
  // Edge noise floor, pixels: the residual sd used for the covariance is
  // at least this (a few inliers can fit better than their noise).
  double min_edge_sd_px = 0.12;
  std::uint64_t seed = 1;
};

struct CircleFit {
  bool ok = false;
  Eigen::Vector2d centre{0, 0};
  double radius = 0;
  double sd_px = 0;  // centre sd per axis, pixels (from covariance)
  double visible_arc_deg =
      0;  // angle spanned by the inliers (360 - largest gap)
  int inliers = 0;
  double residual_sd_px = 0;  // RMS geometric residual of the inliers
};

// Sub-pixel points of the contour where `weight` (row-major, width x
// height, 0..1) crosses `level`, along rows and columns.
std::vector<Eigen::Vector2d> WeightContour(const std::vector<float>& weight,
                                           int width, int height, double level);

// `prior_radius` <= 0: the radius is free within [min_radius, max_radius].
CircleFit FitCircle(const std::vector<Eigen::Vector2d>& points,
                    double prior_radius, double min_radius, double max_radius,
                    const CircleFitOptions& options = {});

}  // namespace coplanar
