#include "coplanar/detect/disc_fit.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace coplanar {
namespace {

constexpr double kInvSqrt2 = 0.70710678118654752;
constexpr double kInvSqrt2Pi = 0.39894228040143268;

// Coverage of a pixel at distance d from the centre by a disc of edge
// radius R blurred by s, and its derivatives by d, R and s.
struct Coverage {
  double c = 0, dd = 0, dr = 0, ds = 0;
};

Coverage PixelCoverage(double d, double radius, double blur) {
  Coverage p;
  const double z = (radius - d) / blur;
  p.c = 0.5 * std::erfc(-z * kInvSqrt2);
  const double g = kInvSqrt2Pi * std::exp(-0.5 * z * z);
  p.dd = -g / blur;
  p.dr = g / blur;
  p.ds = -g * z / blur;
  return p;
}

// The detector's weight of a coverage: (c - floor) / (1 - floor) in 0..1;
// *slope its derivative (0 where clamped).
double WeightOf(double coverage, double floor, double* slope) {
  const double w = (coverage - floor) / (1 - floor);
  *slope = w > 0 && w < 1 ? 1 / (1 - floor) : 0.0;
  return std::clamp(w, 0.0, 1.0);
}

// Whether the weights come in identical runs of 2 along x (dx = 1) or y
// (dy = 1) at even image coordinates: chroma decoded at half resolution
// (4:2:0 / 4:2:2) and upsampled by repetition.
bool Subsampled(const std::vector<float>& weight, int width, int height, int ox,
                int oy, int dx, int dy) {
  int same = 0, differ = 0;
  for (int y = 0; y + dy < height; ++y) {
    if (dy && ((y + oy) & 1)) continue;
    for (int x = 0; x + dx < width; ++x) {
      if (dx && ((x + ox) & 1)) continue;
      const float a = weight[size_t(y) * width + x];
      const float b = weight[size_t(y + dy) * width + x + dx];
      if (a <= 0 && b <= 0) continue;
      (a == b ? same : differ) += 1;
    }
  }
  return same >= 8 && differ * 20 <= same;
}

}  // namespace

double DiscWeightArea(double radius, double blur_px, double floor) {
  // The full disc inside R - 4 s, plus the radial integral of the edge's
  // weight profile, 2 pi d w(d) dd, over R -+ 4 s.
  const double inner = std::max(0.0, radius - 4 * blur_px);
  const double end = radius + 4 * blur_px;
  const int steps = 32;
  const double h = (end - inner) / steps;
  double sum = 0, slope;
  for (int i = 0; i < steps; ++i) {
    const double d = inner + (i + 0.5) * h;
    sum += d * WeightOf(PixelCoverage(d, radius, blur_px).c, floor, &slope);
  }
  return M_PI * inner * inner + 2 * M_PI * sum * h;
}

namespace {

// Adds the radius prior to the normal equations of a disc fit whose
// parameters start (cx, cy, R, s): the residual (sqrt(A(R, s) / pi) - rho)
// / sd in pixel-residual units (times the weights' noise sd, noise2 its
// square), numeric derivatives.
template <int N>
void AddRadiusPrior(const Eigen::Matrix<double, N, 1>& x, double floor,
                    double prior_area_radius, double prior_sd, double weight,
                    double noise2, Eigen::Matrix<double, N, N>* jtj,
                    Eigen::Matrix<double, N, 1>* jte) {
  auto area_radius = [&](double r, double s) {
    return std::sqrt(DiscWeightArea(r, s, floor) / M_PI);
  };
  const double a = area_radius(x[2], x[3]);
  const double hr = 1e-3, hs = 1e-3;
  const double da_dr = (area_radius(x[2] + hr, x[3]) - a) / hr;
  const double da_ds = (area_radius(x[2], x[3] + hs) - a) / hs;
  const double scale = weight * noise2 / (prior_sd * prior_sd);
  Eigen::Matrix<double, N, 1> jp = Eigen::Matrix<double, N, 1>::Zero();
  jp[2] = da_dr, jp[3] = da_ds;
  *jtj += scale * jp * jp.transpose();
  *jte += scale * jp * (a - prior_area_radius);
}

// The fit at the solution x (cx, cy, R, s, ...): its centre sd from the
// normal matrix and the weights' noise, its covered fraction from the
// observed weight against the model disc's.
template <int N>
DiscFit FitAtSolution(const Eigen::Matrix<double, N, 1>& x,
                      const Eigen::Matrix<double, N, N>& normal, double noise2,
                      double observed, double area_radius,
                      const DiscFitOptions& options) {
  DiscFit fit;
  const Eigen::Matrix<double, N, N> cov =
      options.correlated_pixels * noise2 * normal.inverse();
  if (!cov.allFinite() || cov(0, 0) < 0 || cov(1, 1) < 0) return fit;
  fit.ok = true;
  fit.centre = x.template head<2>();
  fit.radius = x[2];
  fit.blur_px = x[3];
  fit.area_radius = area_radius;
  fit.sd_px = std::sqrt(0.5 * (cov(0, 0) + cov(1, 1)));
  const double model = M_PI * fit.area_radius * fit.area_radius;
  fit.covered = std::clamp(1 - observed / model, 0.0, 1.0);
  return fit;
}

}  // namespace

DiscFit FitDisc(const std::vector<float>& weight, int width, int height,
                int origin_x, int origin_y, double floor,
                const Eigen::Vector2d& init_centre, double init_radius,
                double prior_area_radius, const DiscFitOptions& options) {
  DiscFit fit;
  if (!(init_radius > 0) || width < 3 || height < 3) return fit;
  Eigen::Vector4d x(init_centre.x(), init_centre.y(), init_radius,
                    options.blur_px);
  const bool prior = prior_area_radius > 0;
  const double prior_sd = options.radius_prior_fraction * prior_area_radius;
  Eigen::Matrix4d normal = Eigen::Matrix4d::Zero();
  double noise2 = 0;
  double observed = 0;
  for (float w : weight) observed += w;
  const int bx =
      Subsampled(weight, width, height, origin_x, origin_y, 1, 0) ? 2 : 1;
  const int by =
      Subsampled(weight, width, height, origin_x, origin_y, 0, 1) ? 2 : 1;
  auto area_radius = [&](double r, double s) {
    return std::sqrt(DiscWeightArea(r, s, floor) / M_PI);
  };
  for (int iter = 0; iter < options.iterations; ++iter) {
    Eigen::Matrix4d jtj = Eigen::Matrix4d::Zero();
    Eigen::Vector4d jte = Eigen::Vector4d::Zero();
    double ss = 0, wsum = 0;
    const int y_start = by == 2 && (origin_y & 1) ? -1 : 0;
    const int x_start = bx == 2 && (origin_x & 1) ? -1 : 0;
    for (int py = y_start; py < height; py += by) {
      for (int px = x_start; px < width; px += bx) {
        // One residual per chroma block: its weight is that of the block's
        // mean coverage. A pixel's prediction falls as its distance d
        // grows; dd/dcx = -(x - cx) / d.
        double c = 0, dcx = 0, dcy = 0, dr = 0, ds = 0;
        int pixels = 0;
        for (int qy = std::max(0, py); qy < std::min(height, py + by); ++qy) {
          for (int qx = std::max(0, px); qx < std::min(width, px + bx); ++qx) {
            const double dx = qx - x[0], dy = qy - x[1];
            const double d = std::max(1e-9, std::hypot(dx, dy));
            const Coverage p = PixelCoverage(d, x[2], x[3]);
            c += p.c;
            dcx -= p.dd * dx / d;
            dcy -= p.dd * dy / d;
            dr += p.dr;
            ds += p.ds;
            ++pixels;
          }
        }
        double slope;
        const double k = 1.0 / pixels;
        const double predicted = WeightOf(c * k, floor, &slope);
        const double r =
            weight[size_t(std::max(0, py)) * width + std::max(0, px)] -
            predicted;
        // Residual r = observed - predicted: dr/dparam = -dpred/dparam.
        const Eigen::Vector4d jac =
            -k * slope * Eigen::Vector4d(dcx, dcy, dr, ds);
        double w;
        if (r >= 0) {
          w = r <= options.colour_huber ? 1.0 : options.colour_huber / r;
        } else {
          // Tukey's biweight: a pixel the occluder covers (r ~ -1) weighs 0.
          const double u = r / options.occlusion_scale;
          w = std::abs(u) < 1 ? (1 - u * u) * (1 - u * u) : 0.0;
        }
        jtj += w * jac * jac.transpose();
        jte += w * jac * r;
        ss += w * r * r;
        wsum += w;
      }
    }
    noise2 = std::max(1e-4, wsum > 0 ? ss / wsum : 0.0);
    normal = jtj;
    if (prior) {
      AddRadiusPrior<4>(x, floor, prior_area_radius, prior_sd,
                        options.radius_prior_weight, noise2, &jtj, &jte);
      normal = jtj;
    }
    // Levenberg damping keeps the blur and radius steps sane.
    Eigen::Matrix4d damped = jtj;
    for (int k = 0; k < 4; ++k) damped(k, k) *= 1.0 + 1e-3;
    damped(3, 3) += 1e-6;
    const Eigen::Vector4d step = damped.ldlt().solve(-jte);
    if (!step.allFinite()) return fit;
    Eigen::Vector4d next = x + step.cwiseMax(-1.0).cwiseMin(1.0);
    next[3] = std::clamp(next[3], options.min_blur_px, options.max_blur_px);
    next[2] = std::max(0.5, next[2]);
    const bool converged = (next - x).head<3>().norm() < 1e-3;
    x = next;
    if (converged) break;
  }
  return FitAtSolution<4>(x, normal, noise2, observed, area_radius(x[2], x[3]),
                          options);
}

namespace {

// The fitted parameters: centre, edge radius, blur, and the occluder's
// edge: the half-plane n . (p - c) > o, n = (cos theta, sin theta), hides
// the disc (blurred alike).
using Params = Eigen::Matrix<double, 6, 1>;
constexpr int kTheta = 4, kOffset = 5;
constexpr int kParams = 6;
// The occluded fit's numeric-derivative step (pixels, radians).
constexpr double kOccludedStep = 1e-5;

// Covered fraction of a disc cut by a chord at signed distance t radii
// from its centre (the part beyond the chord).
double ChordCover(double t) {
  t = std::clamp(t, -1.0, 1.0);
  return (std::acos(t) - t * std::sqrt(1 - t * t)) / M_PI;
}

// Coverage of pixel (qx, qy) by the visible part of the disc.
double VisibleCoverage(double qx, double qy, const Params& x) {
  const double dx = qx - x[0], dy = qy - x[1];
  const double d = std::hypot(dx, dy);
  const double disc = PixelCoverage(d, x[2], x[3]).c;
  const double along = std::cos(x[kTheta]) * dx + std::sin(x[kTheta]) * dy;
  const double open = 0.5 * std::erfc(-(x[kOffset] - along) / x[3] * kInvSqrt2);
  return disc * open;
}

}  // namespace

namespace {

// The occluded disc's first parameters: the circle where it was seen, and
// the occluder opposite the blob's weight centroid from the circle's
// centre, its chord where it hides the weight missing (of a whole disc of
// radius whole_radius). `observed` receives the blob's total weight.
Params OccluderStart(const std::vector<float>& weight, int width, int height,
                     double floor, const Eigen::Vector2d& init_centre,
                     double init_radius, double whole_radius,
                     const DiscFitOptions& options, double* observed) {
  double mx = 0, my = 0;
  *observed = 0;
  for (int y = 0; y < height; ++y) {
    for (int xx = 0; xx < width; ++xx) {
      const float w = weight[size_t(y) * width + xx];
      *observed += w, mx += w * xx, my += w * y;
    }
  }
  Params x;
  x << init_centre.x(), init_centre.y(), init_radius, options.blur_px, 0.0,
      init_radius + 4 * options.max_blur_px;
  if (*observed > 0) {
    const Eigen::Vector2d u =
        Eigen::Vector2d(mx / *observed, my / *observed) - init_centre;
    const double whole = DiscWeightArea(whole_radius, options.blur_px, floor);
    const double covered = std::clamp(1 - *observed / whole, 0.0, 0.9);
    if (u.norm() > 0.02 * init_radius && covered > 0.01) {
      x[kTheta] = std::atan2(-u.y(), -u.x());
      double lo = -1, hi = 1;
      for (int i = 0; i < 30; ++i) {
        const double mid = 0.5 * (lo + hi);
        (ChordCover(mid) > covered ? lo : hi) = mid;
      }
      x[kOffset] = 0.5 * (lo + hi) * init_radius;
    }
  }
  return x;
}

// The fit at the solution x, its sd from the normal matrix and the noise.
DiscFit OccludedFit(const Params& x,
                    Eigen::Matrix<double, kParams, kParams> normal,
                    double noise2, double observed, double area_radius,
                    const DiscFitOptions& options) {
  for (int k = 0; k < kParams; ++k) normal(k, k) += 1e-9;
  return FitAtSolution<kParams>(x, normal, noise2, observed, area_radius,
                                options);
}

}  // namespace

DiscFit FitOccludedDisc(const std::vector<float>& weight, int width, int height,
                        int origin_x, int origin_y, double floor,
                        const Eigen::Vector2d& init_centre, double init_radius,
                        double prior_area_radius,
                        const DiscFitOptions& options) {
  DiscFit fit;
  if (!(init_radius > 0) || width < 3 || height < 3) return fit;
  const bool prior = prior_area_radius > 0;
  const double prior_sd = options.radius_prior_fraction * prior_area_radius;
  double observed = 0;
  Params x = OccluderStart(weight, width, height, floor, init_centre,
                           init_radius, prior ? prior_area_radius : init_radius,
                           options, &observed);
  auto area_radius = [&](double r, double s) {
    return std::sqrt(DiscWeightArea(r, s, floor) / M_PI);
  };
  const int bx =
      Subsampled(weight, width, height, origin_x, origin_y, 1, 0) ? 2 : 1;
  const int by =
      Subsampled(weight, width, height, origin_x, origin_y, 0, 1) ? 2 : 1;
  const int y_start = by == 2 && (origin_y & 1) ? -1 : 0;
  const int x_start = bx == 2 && (origin_x & 1) ? -1 : 0;
  // One residual per chroma block: the block's mean coverage.
  auto block = [&](int px, int py, const Params& p) {
    double c = 0;
    int pixels = 0;
    for (int qy = std::max(0, py); qy < std::min(height, py + by); ++qy) {
      for (int qx = std::max(0, px); qx < std::min(width, px + bx); ++qx) {
        c += VisibleCoverage(qx, qy, p);
        ++pixels;
      }
    }
    return c / pixels;
  };
  // Levenberg-Marquardt from x (numeric derivatives: the model is only
  // fitted to blobs judged partly covered).
  struct Solution {
    Params x;
    Eigen::Matrix<double, kParams, kParams> normal =
        Eigen::Matrix<double, kParams, kParams>::Zero();
    double noise2 = 0;
    bool failed = false;  // a step was not finite
  };
  auto solve = [&](Params x) {
    Solution out;
    Eigen::Matrix<double, kParams, kParams>& normal = out.normal;
    double& noise2 = out.noise2;
    for (int iter = 0; iter < options.iterations; ++iter) {
      Eigen::Matrix<double, kParams, kParams> jtj =
          Eigen::Matrix<double, kParams, kParams>::Zero();
      Params jte = Params::Zero();
      double ss = 0, wsum = 0;
      for (int py = y_start; py < height; py += by) {
        for (int px = x_start; px < width; px += bx) {
          double slope;
          const double c = block(px, py, x);
          const double predicted = WeightOf(c, floor, &slope);
          const double r =
              weight[size_t(std::max(0, py)) * width + std::max(0, px)] -
              predicted;
          Params jac = Params::Zero();
          if (slope > 0) {
            for (int k = 0; k < kParams; ++k) {
              Params xk = x;
              xk[k] += kOccludedStep;
              jac[k] = -slope * (block(px, py, xk) - c) / kOccludedStep;
            }
          }
          // Colour missing where the model predicts it costs as colour the
          // model does not explain: the occluder's half-plane explains it.
          const double w = std::abs(r) <= options.colour_huber
                               ? 1.0
                               : options.colour_huber / std::abs(r);
          jtj += w * jac * jac.transpose();
          jte += w * jac * r;
          ss += w * r * r;
          wsum += w;
        }
      }
      noise2 = std::max(1e-4, wsum > 0 ? ss / wsum : 0.0);
      normal = jtj;
      if (prior) {
        AddRadiusPrior<kParams>(x, floor, prior_area_radius, prior_sd,
                                options.radius_prior_weight, noise2, &jtj,
                                &jte);
        normal = jtj;
      }
      Eigen::Matrix<double, kParams, kParams> damped = jtj;
      for (int k = 0; k < kParams; ++k) {
        damped(k, k) = damped(k, k) * (1.0 + 1e-3) + 1e-6;
      }
      const Params step = damped.ldlt().solve(-jte);
      if (!step.allFinite()) {
        out.failed = true;
        return out;
      }
      Params next = x + step.cwiseMax(-1.0).cwiseMin(1.0);
      next[3] = std::clamp(next[3], options.min_blur_px, options.max_blur_px);
      next[2] = std::max(0.5, next[2]);
      next[kOffset] =
          std::min(next[kOffset], next[2] + 4 * options.max_blur_px);
      const bool converged = (next - x).head<3>().norm() < 1e-3;
      x = next;
      if (converged) break;
    }
    out.x = x;
    return out;
  };
  const Solution best = solve(x);
  if (best.failed) return fit;
  return OccludedFit(best.x, best.normal, best.noise2, observed,
                     area_radius(best.x[2], best.x[3]), options);
}

}  // namespace coplanar
