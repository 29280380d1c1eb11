#include "coplanar/detect/circle_fit.h"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <random>

namespace coplanar {
namespace {

// Circle through three points; false when they are (nearly) collinear.
bool CircleThrough(const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                   const Eigen::Vector2d& c, Eigen::Vector2d* centre,
                   double* radius) {
  const Eigen::Vector2d ab = b - a, ac = c - a;
  const double d = 2 * (ab.x() * ac.y() - ab.y() * ac.x());
  if (std::abs(d) < 1e-6 * ab.squaredNorm() * ac.norm() + 1e-12) return false;
  const double b2 = ab.squaredNorm(), c2 = ac.squaredNorm();
  const Eigen::Vector2d o((ac.y() * b2 - ab.y() * c2) / d,
                          (ab.x() * c2 - ac.x() * b2) / d);
  *centre = a + o;
  *radius = o.norm();
  return true;
}

// 360 deg minus the largest angular gap between the points around `c`.
double ArcDeg(const std::vector<Eigen::Vector2d>& points,
              const std::vector<int>& which, const Eigen::Vector2d& c) {
  if (which.size() < 2) return 0;
  std::vector<double> a;
  a.reserve(which.size());
  for (int i : which) {
    const Eigen::Vector2d d = points[i] - c;
    a.push_back(std::atan2(d.y(), d.x()));
  }
  std::sort(a.begin(), a.end());
  double gap = a.front() + 2 * M_PI - a.back();
  for (size_t i = 1; i < a.size(); ++i) gap = std::max(gap, a[i] - a[i - 1]);
  return 360.0 - gap * 180.0 / M_PI;
}

}  // namespace

std::vector<Eigen::Vector2d> WeightContour(const std::vector<float>& weight,
                                           int width, int height,
                                           double level) {
  std::vector<Eigen::Vector2d> points;
  auto at = [&](int x, int y) { return weight[size_t(y) * width + x]; };
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x + 1 < width; ++x) {
      const double a = at(x, y) - level, b = at(x + 1, y) - level;
      if ((a < 0) != (b < 0) && a != b) points.emplace_back(x + a / (a - b), y);
    }
  }
  for (int y = 0; y + 1 < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const double a = at(x, y) - level, b = at(x, y + 1) - level;
      if ((a < 0) != (b < 0) && a != b) points.emplace_back(x, y + a / (a - b));
    }
  }
  return points;
}

CircleFit FitCircle(const std::vector<Eigen::Vector2d>& points,
                    double prior_radius, double min_radius, double max_radius,
                    const CircleFitOptions& options) {
  CircleFit fit;
  const int n = static_cast<int>(points.size());
  if (n < 6) return fit;
  const bool prior = prior_radius > 0;
  const double lo =
      prior ? prior_radius * (1 - options.radius_gate_fraction) : min_radius;
  const double hi =
      prior ? prior_radius * (1 + options.radius_gate_fraction) : max_radius;
  // RANSAC: the hypothesis with the most inliers (ties: the smaller sum of
  // residuals).
  std::mt19937_64 rng(options.seed);
  std::uniform_int_distribution<int> pick(0, n - 1);
  int best_count = 0;
  double best_sum = 0;
  Eigen::Vector2d best_c(0, 0);
  double best_r = 0;
  for (int h = 0; h < options.hypotheses; ++h) {
    const int i = pick(rng), j = pick(rng), k = pick(rng);
    if (i == j || j == k || i == k) continue;
    Eigen::Vector2d c;
    double r;
    if (!CircleThrough(points[i], points[j], points[k], &c, &r)) continue;
    if (r < lo || r > hi) continue;
    int count = 0;
    double sum = 0;
    for (const Eigen::Vector2d& p : points) {
      const double e = std::abs((p - c).norm() - r);
      if (e < options.inlier_px) ++count, sum += e;
    }
    if (count > best_count || (count == best_count && sum < best_sum)) {
      best_count = count, best_sum = sum, best_c = c, best_r = r;
    }
  }
  if (best_count < 6) return fit;
  // Gauss-Newton on (cx, cy, r): Huber-weighted geometric residuals of the
  // points near the circle, plus the radius prior.
  Eigen::Vector3d x(best_c.x(), best_c.y(), best_r);
  const double prior_sd = options.radius_prior_fraction * prior_radius;
  Eigen::Matrix3d jtj = Eigen::Matrix3d::Zero();
  std::vector<int> inliers;
  double ss = 0, wsum = 0;
  for (int iter = 0; iter < 8; ++iter) {
    jtj.setZero();
    Eigen::Vector3d jte = Eigen::Vector3d::Zero();
    inliers.clear();
    ss = wsum = 0;
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector2d d = points[i] - x.head<2>();
      const double dist = d.norm();
      if (dist < 1e-9) continue;
      const double e = dist - x[2];
      if (std::abs(e) > 2 * options.inlier_px) continue;
      inliers.push_back(i);
      const double w = std::abs(e) <= options.huber_px
                           ? 1.0
                           : options.huber_px / std::abs(e);
      const Eigen::Vector3d jac(-d.x() / dist, -d.y() / dist, -1.0);
      jtj += w * jac * jac.transpose();
      jte += w * jac * e;
      ss += w * e * e;
      wsum += w;
    }
    if (inliers.size() < 6) return fit;
    if (prior) {
      const double e = x[2] - prior_radius;
      jtj(2, 2) += 1 / (prior_sd * prior_sd) * options.min_edge_sd_px *
                   options.min_edge_sd_px;
      jte[2] += e / (prior_sd * prior_sd) * options.min_edge_sd_px *
                options.min_edge_sd_px;
    }
    const Eigen::Vector3d step = jtj.ldlt().solve(-jte);
    if (!step.allFinite()) return fit;
    x += step;
    if (step.norm() < 1e-4) break;
  }
  if (!(x[2] >= 0.5 * lo) || !(x[2] <= 1.5 * hi)) return fit;
  // Covariance: the inliers' residual variance (at least the edge noise
  // floor) over the normal matrix. Contour points along rows and columns
  // come in pairs from one stretch of edge: count them as half.
  const double var = std::max(options.min_edge_sd_px * options.min_edge_sd_px,
                              wsum > 0 ? ss / wsum : 0.0);
  Eigen::Matrix3d normal = jtj;
  if (prior) {
    normal(2, 2) -=
        options.min_edge_sd_px * options.min_edge_sd_px / (prior_sd * prior_sd);
    normal(2, 2) += var / (prior_sd * prior_sd);
  }
  const Eigen::Matrix3d cov = 2.0 * var * normal.inverse();
  if (!cov.allFinite()) return fit;
  fit.ok = true;
  fit.centre = x.head<2>();
  fit.radius = x[2];
  fit.sd_px = std::sqrt(std::max(0.0, 0.5 * (cov(0, 0) + cov(1, 1))));
  fit.inliers = static_cast<int>(inliers.size());
  fit.residual_sd_px = wsum > 0 ? std::sqrt(ss / wsum) : 0;
  fit.visible_arc_deg = ArcDeg(points, inliers, fit.centre);
  return fit;
}

}  // namespace coplanar
