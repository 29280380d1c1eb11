#pragma once
// The refinement's least-squares problem (refine.cc): one chain's
// prediction, its priors' residuals and the normal equations of the
// Levenberg-Marquardt steps, kept apart from the driver that iterates it.
#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "coplanar/solve/refine.h"
#include "jet.h"
#include "projection.h"

namespace coplanar::refine_internal {

inline constexpr double kInf = std::numeric_limits<double>::infinity();
// Points closer to the camera plane than this (plane units) are infeasible.
inline constexpr double kMinDepth = 1e-9;

// Predicted pixels of one frame's K+1 joints. g = [nx, ny, L_1..L_K, s,
// o_1..o_K] (in-plane lengths, reference scale, joint offsets along the
// unit normal), l = [a, b, theta_1..theta_K]. Returns the smallest depth.
template <int K, bool X, typename T>
double PredictFrame(const T* g, const T* l, const Camera& camera, T* uv) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  const T& nx = g[0];
  const T& ny = g[1];
  const T s2 = nx * nx + ny * ny + 1.0;
  const T inv_s2 = 1.0 / s2;
  const T q2 = nx * nx + 1.0;
  const T q = sqrt(q2);
  const T e1x = 1.0 / q, e1z = -nx / q;  // e1y = 0
  const T w = 1.0 / (sqrt(s2) * q);
  const T e2x = -nx * ny * w, e2y = q2 * w, e2z = -ny * w;
  T Xc = nx * inv_s2 + l[0] * e1x + l[1] * e2x;
  T Yc = ny * inv_s2 + l[1] * e2y;
  T Zc = inv_s2 + l[0] * e1z + l[1] * e2z;
  double min_depth = ValueOf(Zc);
  Project(camera, Xc, Yc, Zc, uv);
  T inv_norm = T(0.0);  // unit normal = (nx, ny, 1) / |n_u|
  if constexpr (X) inv_norm = 1.0 / sqrt(s2);
  for (int k = 0; k < K; ++k) {
    const T c = cos(l[2 + k]), s = sin(l[2 + k]);
    const T& length = g[2 + k];
    Xc = Xc + length * (c * e1x + s * e2x);
    Yc = Yc + length * (s * e2y);
    Zc = Zc + length * (c * e1z + s * e2z);
    if constexpr (X) {
      const T* offset = g + 3 + K;
      const T step = (offset[k] - (k > 0 ? offset[k - 1] : T(0.0))) * inv_norm;
      Xc = Xc + step * nx;
      Yc = Yc + step * ny;
      Zc = Zc + step;
    }
    min_depth = std::min(min_depth, ValueOf(Zc));
    Project(camera, Xc, Yc, Zc, uv + 2 * (k + 1));
  }
  return min_depth;
}

// A first-joint axis more than acos(this) (60 deg) from the plane's normal
// is not used (ChainPriors::first_joint_axis): the line would meet the
// plane far away.
constexpr double kMinAxisNormalCos = 0.5;

// Residuals of one frame's priors (see ChainPriors): rows 0-1 pull the
// first joint towards the foot of the perpendicular from s * target, rows
// 2.. pull each link's angle to its target. `w_origin` / `w_angle[k]` are 0
// for absent priors (the rows are then 0).
// With a finite `axis` the target is instead where the line through
// s * target along axis + own_weight * (the plane's unit normal) meets the
// plane (ChainPriors::first_joint_axis).
template <int K, typename T>
void PriorFrame(const T* g, const T* l, const Eigen::Vector3d& target,
                const Eigen::Vector3d& axis, double own_weight, double w_origin,
                const double* angle_target, const double* w_angle, T* r) {
  using std::sqrt;
  if (w_origin > 0.0) {
    const T& nx = g[0];
    const T& ny = g[1];
    const T& s = g[2 + K];
    const T s2 = nx * nx + ny * ny + 1.0;
    const T inv_s2 = 1.0 / s2;
    const T q2 = nx * nx + 1.0;
    const T q = sqrt(q2);
    const T e1x = 1.0 / q, e1z = -nx / q;
    const T w = 1.0 / (sqrt(s2) * q);
    const T e2x = -nx * ny * w, e2y = q2 * w, e2z = -ny * w;
    T px = s * target.x(), py = s * target.y(), pz = s * target.z();
    if (axis.allFinite()) {
      // n_u . (p + t axis) = 1; a line nearly in the plane (more than
      // acos(kMinAxisNormalCos) from its normal) falls back to the normal.
      const T own = own_weight / sqrt(s2);
      const T ax = axis.x() + own * nx, ay = axis.y() + own * ny,
              az = axis.z() + own;
      const T along = nx * ax + ny * ay + az;
      const T a2 = ax * ax + ay * ay + az * az;
      if (ValueOf(along) * ValueOf(along) >=
          kMinAxisNormalCos * kMinAxisNormalCos * ValueOf(s2) * ValueOf(a2)) {
        const T t = (1.0 - (nx * px + ny * py + pz)) / along;
        px = px + t * ax;
        py = py + t * ay;
        pz = pz + t * az;
      }
    }
    const T dx = px - nx * inv_s2;
    const T dy = py - ny * inv_s2;
    const T dz = pz - inv_s2;
    const T a_t = dx * e1x + dz * e1z;
    const T b_t = dx * e2x + dy * e2y + dz * e2z;
    r[0] = (l[0] - a_t) * w_origin;
    r[1] = (l[1] - b_t) * w_origin;
  } else {
    r[0] = T(0.0);
    r[1] = T(0.0);
  }
  for (int k = 0; k < K; ++k) {
    if (w_angle[k] > 0.0) {
      const double turns =
          std::round((ValueOf(l[2 + k]) - angle_target[k]) / (2.0 * M_PI));
      r[2 + k] =
          (l[2 + k] - (angle_target[k] + 2.0 * M_PI * turns)) * w_angle[k];
    } else {
      r[2 + k] = T(0.0);
    }
  }
}

// X (extended): the reference scale s and the joint offsets are parameters
// too; without them the problem is smaller and faster.
template <int K, bool X>
struct Problem {
  // nx, ny, L_1..L_K [, s, o_1..o_K]
  static constexpr int G = X ? 3 + 2 * K : 2 + K;
  static constexpr int L = 2 + K;         // per-frame parameters
  static constexpr int RP = 2 * (K + 1);  // pixel residuals per frame
  static constexpr int R = RP + 2 + K;    // + prior residuals
  static constexpr int N = G + L;
  static constexpr int kScale = 2 + K;   // index of s in the globals
  static constexpr int kOffset = 3 + K;  // index of o_1
  using J = Jet<N>;
  using MatGG = Eigen::Matrix<double, G, G>;
  using MatGL = Eigen::Matrix<double, G, L>;
  using MatLL = Eigen::Matrix<double, L, L>;
  using VecG = Eigen::Matrix<double, G, 1>;
  using VecL = Eigen::Matrix<double, L, 1>;

  struct State {
    VecG global;
    std::vector<VecL> local;
  };
  struct Normal {
    MatGG A;
    VecG gg;
    std::vector<MatGL> B;
    std::vector<MatLL> D;
    std::vector<VecL> gl;
  };
  // Per frame: prior weights and targets (weights 0 = none).
  struct FramePrior {
    bool any = false;
    Eigen::Vector3d target = Eigen::Vector3d::Zero();
    Eigen::Vector3d axis = Eigen::Vector3d::Constant(NAN);
    double own_weight = 0.0;
    double w_origin = 0.0;
    double angle[K] = {};
    double w_angle[K] = {};
  };

  const ChainPixels& observed;
  const Camera& camera;
  bool free_global[G];
  std::vector<FramePrior> priors;  // empty = none
  int num_prior_terms = 0;
  int num_visible = 0;
  // Global prior lengths[0] = s * length_reference (0 = none).
  double length_reference = 0.0;
  double length_weight = 0.0;

  // The global prior's residual and its derivatives by the globals.
  double LengthResidual(const VecG& g, VecG* d = nullptr) const {
    if (length_weight <= 0.0) {
      if (d) d->setZero();
      return 0.0;
    }
    if constexpr (!X) return 0.0;
    const double s = g[kScale], o = g[kOffset];
    const double l = std::sqrt(g[2] * g[2] + o * o);  // 3D first link
    const double q = 1.0 / (s * length_reference);
    if (d) {
      d->setZero();
      (*d)[2] = length_weight * q * g[2] / l;
      (*d)[kOffset] = length_weight * q * o / l;
      (*d)[kScale] = -length_weight * l * q / s;
    }
    return length_weight * (l * q - 1.0);
  }

  // Joint offsets: free, with a prior of sd offset_sd (plane units) each.
  double offset_weight = 0.0;
  // And a prior of sd kink_sd on each middle joint's offset from the line
  // between the first and the last joint's: o_k - kink_coef[k] o_K, with
  // kink_coef[k] the chain's length up to joint k over its whole length.
  double kink_weight = 0.0;
  double kink_coef[K > 0 ? K : 1] = {};
  double KinkResidual(const VecG& g, int k) const {
    return kink_weight *
           (g[kOffset + k - 1] - kink_coef[k] * g[kOffset + K - 1]);
  }

  Problem(const ChainPixels& obs, const Camera& cam, PlaneConstraint constraint,
          const ChainPriors* prior, const RefineOptions* options = nullptr)
      : observed(obs), camera(cam) {
    for (int i = 0; i < G; ++i) free_global[i] = true;
    if (constraint == PlaneConstraint::kFrontoParallel) {
      free_global[0] = free_global[1] = false;
    } else if (constraint == PlaneConstraint::kParallelToY) {
      free_global[1] = false;
    }
    if constexpr (X) {
      free_global[kScale] = false;
      const bool offsets = options && options->joint_offsets;
      for (int k = 0; k < K; ++k) free_global[kOffset + k] = offsets;
      if (offsets) offset_weight = 1.0;  // set from the lengths in Refine
      if (offsets && K > 1) kink_weight = 1.0;
      num_prior_terms += offsets ? 2 * K - 1 : 0;
    }
    const int F = obs.num_frames();
    for (int f = 0; f < F; ++f) {
      for (int j = 0; j <= K; ++j) num_visible += obs.Visible(f, j);
    }
    if (!prior) return;
    const bool has_origin =
        static_cast<int>(prior->first_joint_target.size()) == F;
    const bool has_axis = static_cast<int>(prior->first_joint_axis.size()) == F;
    const bool has_angle =
        static_cast<int>(prior->angle_target.size()) == F * K;
    const bool has_angle_sd =
        static_cast<int>(prior->angle_target_sd.size()) == F * K;
    if (!has_origin && !has_angle) return;
    priors.resize(F);
    const double w_origin = prior->pixel_sd / prior->first_joint_sd;
    const double w_angle = prior->pixel_sd / prior->angle_sd_rad;
    for (int f = 0; f < F; ++f) {
      FramePrior& p = priors[f];
      if (has_origin && prior->first_joint_target[f].allFinite()) {
        if constexpr (X) {
          p.any = true;
          p.target = prior->first_joint_target[f];
          if (has_axis && prior->first_joint_axis[f].allFinite()) {
            p.axis = prior->first_joint_axis_weight *
                     prior->first_joint_axis[f].normalized();
            p.own_weight = 1.0 - prior->first_joint_axis_weight;
          }
          p.w_origin = w_origin;
          free_global[kScale] = true;
          num_prior_terms += 2;
        }
      }
      for (int k = 0; k < K; ++k) {
        const double t = has_angle ? prior->angle_target[f * K + k] : NAN;
        if (std::isfinite(t)) {
          const double sd =
              has_angle_sd ? prior->angle_target_sd[f * K + k] : NAN;
          p.any = true;
          p.angle[k] = t;
          p.w_angle[k] =
              std::isfinite(sd) && sd > 0.0 ? prior->pixel_sd / sd : w_angle;
          ++num_prior_terms;
        }
      }
    }
  }

  int frames() const { return observed.num_frames(); }

  void SetLengthPrior(const ChainPriors* prior) {
    if constexpr (!X) return;
    if (!prior || !free_global[kScale] ||
        !(prior->first_length_reference > 0.0) ||
        !(prior->first_length_sd > 0.0)) {
      return;
    }
    length_reference = prior->first_length_reference;
    length_weight = prior->pixel_sd / prior->first_length_sd;
    ++num_prior_terms;
  }

  static State FromModel(const ChainModel& m) {
    State s;
    s.global[0] = m.plane.nx;
    s.global[1] = m.plane.ny;
    for (int k = 0; k < K; ++k) s.global[2 + k] = m.lengths[k];
    if constexpr (X) {
      s.global[kScale] = m.reference_scale;
      for (int k = 0; k < K; ++k) {
        s.global[kOffset + k] =
            static_cast<int>(m.offsets.size()) == K ? m.offsets[k] : 0.0;
      }
    }
    s.local.resize(m.num_frames());
    for (int f = 0; f < m.num_frames(); ++f) {
      s.local[f][0] = m.origin[f].x();
      s.local[f][1] = m.origin[f].y();
      for (int k = 0; k < K; ++k) s.local[f][2 + k] = m.angles[f * K + k];
    }
    return s;
  }
  static void ToModel(const State& s, ChainModel* m) {
    m->plane = {s.global[0], s.global[1]};
    m->lengths.resize(K);
    if constexpr (X) {
      m->reference_scale = s.global[kScale];
      m->offsets.resize(K);
      for (int k = 0; k < K; ++k) m->offsets[k] = s.global[kOffset + k];
    }
    m->origin.resize(s.local.size());
    m->angles.resize(s.local.size() * K);
    for (int k = 0; k < K; ++k) m->lengths[k] = s.global[2 + k];
    for (size_t f = 0; f < s.local.size(); ++f) {
      m->origin[f] = {s.local[f][0], s.local[f][1]};
      for (int k = 0; k < K; ++k) m->angles[f * K + k] = s.local[f][2 + k];
    }
  }

  // All residuals of frame f; returns the smallest depth.
  template <typename T>
  double FrameResiduals(const T* g, const T* l, int f, T* r) const {
    T uv[RP];
    const double min_depth = PredictFrame<K, X, T>(g, l, camera, uv);
    for (int j = 0; j <= K; ++j) {
      if (observed.Visible(f, j)) {
        const Eigen::Vector2d& p = observed.pixel(f, j);
        r[2 * j] = uv[2 * j] - p.x();
        r[2 * j + 1] = uv[2 * j + 1] - p.y();
      } else {
        r[2 * j] = T(0.0);
        r[2 * j + 1] = T(0.0);
      }
    }
    if (!priors.empty() && priors[f].any) {
      const FramePrior& p = priors[f];
      // (The origin prior reads s = g[2 + K]: only with X.)
      PriorFrame<K, T>(g, l, p.target, p.axis, p.own_weight,
                       X ? p.w_origin : 0.0, p.angle, p.w_angle, r + RP);
    } else {
      for (int i = RP; i < R; ++i) r[i] = T(0.0);
    }
    return min_depth;
  }

  // 1/2 sum of squared residuals; +inf when a point is behind the camera.
  // `prior_cost` (optional) gets the priors' part.
  double Cost(const State& s, double* prior_cost = nullptr) const {
    double cost = 0.0, prior = 0.0;
    double r[R];
    for (int f = 0; f < frames(); ++f) {
      if (FrameResiduals<double>(s.global.data(), s.local[f].data(), f, r) <
          kMinDepth) {
        return kInf;
      }
      for (int i = 0; i < RP; ++i) cost += r[i] * r[i];
      for (int i = RP; i < R; ++i) prior += r[i] * r[i];
    }
    const double lr = LengthResidual(s.global);
    prior += lr * lr;
    if constexpr (X) {
      if (offset_weight > 0.0) {
        for (int k = 0; k < K; ++k) {
          const double r = offset_weight * s.global[kOffset + k];
          prior += r * r;
        }
      }
      if (kink_weight > 0.0) {
        for (int k = 1; k < K; ++k) {
          const double r = KinkResidual(s.global, k);
          prior += r * r;
        }
      }
    }
    if (prior_cost) *prior_cost = 0.5 * prior;
    return 0.5 * (cost + prior);
  }

  // Residuals and Jacobian blocks of one frame.
  void FrameJacobian(const State& s, int f, Eigen::Matrix<double, R, 1>* r,
                     Eigen::Matrix<double, R, G>* jg,
                     Eigen::Matrix<double, R, L>* jl) const {
    J g[G], l[L], res[R];
    for (int i = 0; i < G; ++i) g[i] = J(s.global[i], i);
    for (int i = 0; i < L; ++i) l[i] = J(s.local[f][i], G + i);
    FrameResiduals<J>(g, l, f, res);
    for (int i = 0; i < R; ++i) {
      (*r)[i] = res[i].a;
      jg->row(i) = res[i].v.template head<G>().transpose();
      jl->row(i) = res[i].v.template tail<L>().transpose();
    }
    for (int i = 0; i < G; ++i) {
      if (!free_global[i]) jg->col(i).setZero();
    }
  }

  double BuildNormal(const State& s, Normal* n) const {
    const int F = frames();
    n->A.setZero();
    n->gg.setZero();
    n->B.resize(F);
    n->D.resize(F);
    n->gl.resize(F);
    double cost = 0.0;
    Eigen::Matrix<double, R, 1> r;
    Eigen::Matrix<double, R, G> jg;
    Eigen::Matrix<double, R, L> jl;
    for (int f = 0; f < F; ++f) {
      FrameJacobian(s, f, &r, &jg, &jl);
      cost += 0.5 * r.squaredNorm();
      n->A.noalias() += jg.transpose() * jg;
      n->gg.noalias() += jg.transpose() * r;
      n->B[f].noalias() = jg.transpose() * jl;
      n->D[f].noalias() = jl.transpose() * jl;
      n->gl[f].noalias() = jl.transpose() * r;
    }
    if (length_weight > 0.0) {
      VecG d;
      const double lr = LengthResidual(s.global, &d);
      for (int i = 0; i < G; ++i) {
        if (!free_global[i]) d[i] = 0.0;
      }
      cost += 0.5 * lr * lr;
      n->A.noalias() += d * d.transpose();
      n->gg.noalias() += d * lr;
    }
    if (X && offset_weight > 0.0) {
      for (int k = 0; k < K; ++k) {
        const int i = std::min(kOffset + k, G - 1);
        const double r = offset_weight * s.global[i];
        cost += 0.5 * r * r;
        n->A(i, i) += offset_weight * offset_weight;
        n->gg[i] += offset_weight * r;
      }
    }
    if (X && kink_weight > 0.0) {
      for (int k = 1; k < K; ++k) {
        const int a = std::min(kOffset + k - 1, G - 1);
        const int b = std::min(kOffset + K - 1, G - 1);
        const double r = KinkResidual(s.global, k);
        const double da = kink_weight, db = -kink_weight * kink_coef[k];
        cost += 0.5 * r * r;
        n->A(a, a) += da * da;
        n->A(a, b) += da * db;
        n->A(b, a) += da * db;
        n->A(b, b) += db * db;
        n->gg[a] += da * r;
        n->gg[b] += db * r;
      }
    }
    return cost;
  }

  // Solves the damped normal equations by the Schur complement; false when
  // singular. Returns the predicted cost decrease in *predicted.
  bool Step(const Normal& n, double lambda, State* delta,
            double* predicted) const {
    const int F = frames();
    MatGG S = n.A;
    VecG rhs = -n.gg;
    for (int i = 0; i < G; ++i) S(i, i) += lambda * std::max(n.A(i, i), 1e-12);
    std::vector<Eigen::LDLT<MatLL>> dinv(F);
    delta->local.resize(F);
    for (int f = 0; f < F; ++f) {
      MatLL Dd = n.D[f];
      for (int i = 0; i < L; ++i) {
        Dd(i, i) += lambda * std::max(n.D[f](i, i), 1e-12);
      }
      dinv[f].compute(Dd);
      if (dinv[f].info() != Eigen::Success) return false;
      const MatGL BDi = dinv[f].solve(n.B[f].transpose()).transpose();
      S.noalias() -= BDi * n.B[f].transpose();
      rhs.noalias() += BDi * n.gl[f];
    }
    for (int i = 0; i < G; ++i) {
      if (!free_global[i]) {
        S.row(i).setZero();
        S.col(i).setZero();
        S(i, i) = 1.0;
        rhs[i] = 0.0;
      }
    }
    Eigen::LDLT<MatGG> ldlt(S);
    if (ldlt.info() != Eigen::Success) return false;
    delta->global = ldlt.solve(rhs);
    if (!delta->global.allFinite()) return false;
    // Predicted decrease: -g^T d - 1/2 d^T H d (undamped H).
    double pred =
        -n.gg.dot(delta->global) - 0.5 * delta->global.dot(n.A * delta->global);
    for (int f = 0; f < F; ++f) {
      delta->local[f] =
          dinv[f].solve(-n.gl[f] - n.B[f].transpose() * delta->global);
      const VecL& dl = delta->local[f];
      if (!dl.allFinite()) return false;
      pred -= n.gl[f].dot(dl) + delta->global.dot(n.B[f] * dl) +
              0.5 * dl.dot(n.D[f] * dl);
    }
    *predicted = pred;
    return true;
  }

  // Covariance of (nx, ny) from the undamped normal equations, unscaled.
  Eigen::Matrix2d PlaneCovariance(const Normal& n) const {
    MatGG S = n.A;
    for (int f = 0; f < frames(); ++f) {
      Eigen::LDLT<MatLL> d(n.D[f]);
      S.noalias() -= n.B[f] * d.solve(n.B[f].transpose());
    }
    int free[G], m = 0;
    for (int i = 0; i < G; ++i) {
      if (free_global[i]) free[m++] = i;
    }
    Eigen::MatrixXd Sf(m, m);
    for (int i = 0; i < m; ++i) {
      for (int j = 0; j < m; ++j) Sf(i, j) = S(free[i], free[j]);
    }
    Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
    if (m == 0) return cov;
    Eigen::FullPivLU<Eigen::MatrixXd> lu(Sf);
    if (!lu.isInvertible()) return Eigen::Matrix2d::Constant(NAN);
    const Eigen::MatrixXd inv = lu.inverse();
    for (int i = 0; i < m; ++i) {
      for (int j = 0; j < m; ++j) {
        if (free[i] < 2 && free[j] < 2) cov(free[i], free[j]) = inv(i, j);
      }
    }
    return cov;
  }
};

}  // namespace coplanar::refine_internal
