#include "coplanar/solve/refine.h"

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "coplanar/core/error.h"
#include "refine_problem.h"

namespace coplanar {

namespace {

using refine_internal::kInf;
using refine_internal::kMinDepth;
using refine_internal::PredictFrame;
using refine_internal::Problem;

constexpr double kDegPerRad = 180.0 / M_PI;
constexpr int kMaxLinks = 3;

template <typename T>
[[noreturn]] void Bad(const std::string& field, const T& value,
                      const std::string& rule) {
  ThrowBadOption("RefineOptions." + field, value, rule);
}

double NormalSdDeg(const Plane& plane, const Eigen::Matrix2d& cov) {
  if (!cov.allFinite()) return NAN;
  const Eigen::Vector3d nu = plane.ScaledNormal();
  const double norm = nu.norm();
  const Eigen::Vector3d n = nu / norm;
  // d n / d (nx, ny) = (I - n n^T) / |n_u| [e_x e_y].
  Eigen::Matrix<double, 3, 2> jac;
  const Eigen::Matrix3d P =
      (Eigen::Matrix3d::Identity() - n * n.transpose()) / norm;
  jac.col(0) = P.col(0);
  jac.col(1) = P.col(1);
  const double var = (jac * cov * jac.transpose()).trace();
  return std::sqrt(std::max(0.0, var)) * kDegPerRad;
}

// The priors' weights that scale with the starting lengths: a joint
// offset's and a kink's sd are fractions of the first link.
template <int K, bool X>
void ScalePriorsToLengths(const RefineOptions& options, const ChainModel& model,
                          const ChainPriors* priors, Problem<K, X>* problem) {
  if (problem->offset_weight > 0.0) {
    // sd of a joint offset: a fraction of the first link.
    problem->offset_weight =
        (priors ? priors->pixel_sd : 0.5) /
        std::max(options.offset_sd * std::abs(model.lengths[0]), 1e-9);
  }
  if (problem->kink_weight > 0.0) {
    problem->kink_weight =
        (priors ? priors->pixel_sd : 0.5) /
        std::max(options.kink_sd * std::abs(model.lengths[0]), 1e-9);
    double total = 0.0;
    for (int k = 0; k < K; ++k) total += std::abs(model.lengths[k]);
    double partial = 0.0;
    for (int k = 1; k < K; ++k) {
      partial += std::abs(model.lengths[k - 1]);
      problem->kink_coef[k] = total > 0.0 ? partial / total : 0.0;
    }
  }
}

// The Levenberg-Marquardt iterations from *state (whose normal equations
// and cost are *normal and *cost): each accepted step updates all three,
// and the summary gets the iterations and why they stopped.
template <int K, bool X>
void Iterate(const Problem<K, X>& problem, const RefineOptions& options,
             typename Problem<K, X>::State* state_ptr,
             typename Problem<K, X>::Normal* normal_ptr, double* cost_ptr,
             RefineSummary* summary_ptr) {
  using P = Problem<K, X>;
  typename P::State& state = *state_ptr;
  typename P::Normal& normal = *normal_ptr;
  double& cost = *cost_ptr;
  RefineSummary& summary = *summary_ptr;
  const int F = problem.frames();
  double lambda = options.initial_lambda;
  double nu = 2.0;
  typename P::State delta, trial;
  trial.local.resize(F);
  for (int it = 0; it < options.max_iterations; ++it) {
    double gmax = normal.gg.cwiseAbs().maxCoeff();
    for (int f = 0; f < F; ++f) {
      gmax = std::max(gmax, normal.gl[f].cwiseAbs().maxCoeff());
    }
    if (gmax < options.gradient_tolerance) {
      summary.termination = RefineTermination::kGradientTolerance;
      break;
    }
    bool accepted = false;
    while (!accepted) {
      double predicted = 0.0;
      if (!problem.Step(normal, lambda, &delta, &predicted)) {
        lambda *= nu;
        nu *= 2.0;
        if (lambda > 1e16) break;
        continue;
      }
      double step2 = delta.global.squaredNorm(),
             x2 = state.global.squaredNorm();
      for (int f = 0; f < F; ++f) {
        step2 += delta.local[f].squaredNorm();
        x2 += state.local[f].squaredNorm();
      }
      if (std::sqrt(step2) <
          options.parameter_tolerance *
              (std::sqrt(x2) + options.parameter_tolerance)) {
        summary.termination = RefineTermination::kParameterTolerance;
        break;
      }
      trial.global = state.global + delta.global;
      for (int f = 0; f < F; ++f) {
        trial.local[f] = state.local[f] + delta.local[f];
      }
      const double new_cost = problem.Cost(trial);
      const double rho = (cost - new_cost) / std::max(predicted, 1e-300);
      if (std::isfinite(new_cost) && new_cost < cost && rho > 0.0) {
        const double decrease = cost - new_cost;
        state = trial;
        cost = problem.BuildNormal(state, &normal);
        lambda *= std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * rho - 1.0, 3));
        nu = 2.0;
        accepted = true;
        summary.iterations = it + 1;
        if (decrease <= options.function_tolerance * cost || cost <= 1e-30) {
          summary.termination = RefineTermination::kFunctionTolerance;
        }
      } else {
        lambda *= nu;
        nu *= 2.0;
        if (lambda > 1e16) break;
      }
    }
    if (!accepted) {
      if (summary.termination != RefineTermination::kParameterTolerance) {
        summary.termination = RefineTermination::kNoProgress;
      }
      break;
    }
    if (summary.termination == RefineTermination::kFunctionTolerance) break;
  }
}

// The summary's costs, rms and plane covariance at the end (`cost`, the
// final state's), against the start's.
template <int K, bool X>
void Summarise(const Problem<K, X>& problem, const ChainModel& start,
               const typename Problem<K, X>::State& state, double cost,
               const ChainModel& model, typename Problem<K, X>::Normal* normal,
               RefineSummary* summary) {
  using P = Problem<K, X>;
  summary->final_cost = cost;
  const int points = problem.num_visible;
  double initial_prior = 0.0, final_prior = 0.0;
  const double initial_total =
      problem.Cost(P::FromModel(start), &initial_prior);
  problem.Cost(state, &final_prior);
  summary->final_prior_cost = std::isfinite(cost) ? final_prior : 0.0;
  auto rms = [&](double total, double prior) {
    return points > 0 && std::isfinite(total)
               ? std::sqrt(std::max(0.0, 2.0 * (total - prior)) / points)
               : (points > 0 ? kInf : 0.0);
  };
  summary->initial_rms_px = rms(initial_total, initial_prior);
  summary->final_rms_px = rms(cost, final_prior);
  const int redundancy = summary->num_residuals - summary->num_parameters;
  if (redundancy > 0 && std::isfinite(cost)) {
    problem.BuildNormal(state, normal);
    const double sigma2 = 2.0 * cost / redundancy;
    summary->plane_covariance = problem.PlaneCovariance(*normal) * sigma2;
    summary->normal_sd_deg =
        NormalSdDeg(model.plane, summary->plane_covariance);
  } else {
    summary->plane_covariance = Eigen::Matrix2d::Constant(NAN);
    summary->normal_sd_deg = NAN;
  }
}

template <int K, bool X>
RefineSummary Refine(const ChainPixels& observed, const Camera& camera,
                     PlaneConstraint constraint, const RefineOptions& options,
                     ChainModel* model, const ChainPriors* priors) {
  using P = Problem<K, X>;
  P problem(observed, camera, constraint, priors, &options);
  problem.SetLengthPrior(priors);
  ScalePriorsToLengths<K, X>(options, *model, priors, &problem);
  RefineSummary summary;
  const int F = observed.num_frames();
  summary.num_residuals = 2 * problem.num_visible + problem.num_prior_terms;
  int free_globals = 0;
  for (int i = 0; i < P::G; ++i) free_globals += problem.free_global[i];
  summary.num_parameters = free_globals + P::L * F;

  const ChainModel start = *model;
  typename P::State state = P::FromModel(*model);
  typename P::Normal normal;
  double cost = problem.BuildNormal(state, &normal);
  summary.initial_cost = cost;
  summary.termination = RefineTermination::kMaxIterations;
  if (!options.enabled) {
    summary.termination = RefineTermination::kSkipped;
  } else if (!std::isfinite(cost)) {
    summary.termination = RefineTermination::kNoProgress;
  } else {
    Iterate<K, X>(problem, options, &state, &normal, &cost, &summary);
  }
  // Positive lengths: a negative length is the same link turned by pi.
  for (int k = 0; k < K; ++k) {
    if (state.global[2 + k] < 0.0) {
      state.global[2 + k] = -state.global[2 + k];
      for (int f = 0; f < F; ++f) state.local[f][2 + k] += M_PI;
    }
  }
  P::ToModel(state, model);
  Summarise<K, X>(problem, start, state, cost, *model, &normal, &summary);
  return summary;
}

template <int K>
RefineSummary Refine(const ChainPixels& observed, const Camera& camera,
                     PlaneConstraint constraint, const RefineOptions& options,
                     ChainModel* model, const ChainPriors* priors) {
  bool offsets = false;  // the model's (fixed unless joint_offsets)
  for (double o : model->offsets) offsets = offsets || o != 0.0;
  const bool extended = options.joint_offsets || offsets ||
                        (priors && priors->HasFirstJointTargets());
  if (extended) {
    return Refine<K, true>(observed, camera, constraint, options, model,
                           priors);
  }
  return Refine<K, false>(observed, camera, constraint, options, model, priors);
}

template <int K>
bool Residuals(const ChainPixels& observed, const Camera& camera,
               const ChainModel& model, Eigen::VectorXd* residuals,
               Eigen::MatrixXd* jacobian) {
  using P = Problem<K, false>;
  P problem(observed, camera, PlaneConstraint::kGeneral, nullptr);
  const typename P::State s = P::FromModel(model);
  const int F = observed.num_frames();
  constexpr int RP = P::RP;  // pixel residuals per frame
  constexpr int GP = 2 + K;  // public globals: nx, ny, L_1..L_K
  residuals->resize(RP * F);
  if (jacobian) jacobian->setZero(RP * F, GP + P::L * F);
  bool ok = true;
  Eigen::Matrix<double, P::R, 1> r;
  Eigen::Matrix<double, P::R, P::G> jg;
  Eigen::Matrix<double, P::R, P::L> jl;
  for (int f = 0; f < F; ++f) {
    double uv[RP];
    ok = ok && PredictFrame<K, false, double>(
                   s.global.data(), s.local[f].data(), camera, uv) >= kMinDepth;
    problem.FrameJacobian(s, f, &r, &jg, &jl);
    residuals->segment<RP>(RP * f) = r.template head<RP>();
    if (jacobian) {
      jacobian->block<RP, GP>(RP * f, 0) = jg.template topLeftCorner<RP, GP>();
      jacobian->block<RP, P::L>(RP * f, GP + P::L * f) =
          jl.template topRows<RP>();
    }
  }
  return ok;
}

void CheckModel(const ChainPixels& observed, const ChainModel& model) {
  const int k = model.num_links();
  if (k < 1 || k > kMaxLinks) {
    throw InputError("refinement supports chains of 1 to 3 links, not " +
                     std::to_string(k));
  }
  if (observed.num_joints != k + 1 ||
      observed.num_frames() != model.num_frames() ||
      (!observed.visible.empty() &&
       observed.visible.size() != observed.pixels.size()) ||
      static_cast<int>(model.angles.size()) != k * model.num_frames()) {
    throw std::invalid_argument("ChainModel and ChainPixels do not match");
  }
}

}  // namespace

void RefineOptions::Check() const {
  if (max_iterations < 1) Bad("max_iterations", max_iterations, "must be >= 1");
  if (!(offset_sd > 0.0) || !std::isfinite(offset_sd)) {
    Bad("offset_sd", offset_sd, "must be > 0 (first-link lengths)");
  }
  if (!(kink_sd > 0.0) || !std::isfinite(kink_sd)) {
    Bad("kink_sd", kink_sd, "must be > 0 (first-link lengths)");
  }
  if (!(function_tolerance >= 0.0)) {
    Bad("function_tolerance", function_tolerance, "must be >= 0");
  }
  if (!(parameter_tolerance >= 0.0)) {
    Bad("parameter_tolerance", parameter_tolerance, "must be >= 0");
  }
  if (!(gradient_tolerance >= 0.0)) {
    Bad("gradient_tolerance", gradient_tolerance, "must be >= 0");
  }
  if (!(initial_lambda > 0.0) || !std::isfinite(initial_lambda)) {
    Bad("initial_lambda", initial_lambda, "must be > 0");
  }
}

const char* ToString(RefineTermination termination) {
  switch (termination) {
    case RefineTermination::kFunctionTolerance:
      return "converged (cost)";
    case RefineTermination::kParameterTolerance:
      return "converged (step)";
    case RefineTermination::kGradientTolerance:
      return "converged (gradient)";
    case RefineTermination::kMaxIterations:
      return "iteration limit";
    case RefineTermination::kNoProgress:
      return "no progress";
    case RefineTermination::kSkipped:
      return "skipped";
  }
  return "?";
}

std::string RefineSummary::BriefReport() const {
  std::ostringstream s;
  s.precision(4);
  s << "LM: " << iterations << " iterations, RMS " << initial_rms_px << " -> "
    << final_rms_px << " px (" << num_residuals << " residuals, "
    << num_parameters << " parameters, " << ToString(termination)
    << "), normal sd " << normal_sd_deg << " deg";
  return s.str();
}

PlaneFrame PlaneFrame::Of(const Plane& plane) {
  PlaneFrame f;
  const Eigen::Vector3d nu = plane.ScaledNormal();
  f.origin = nu / nu.squaredNorm();
  f.normal = nu.normalized();
  f.e1 = Eigen::Vector3d(1.0, 0.0, -plane.nx).normalized();
  f.e2 = f.normal.cross(f.e1);
  return f;
}

Eigen::Vector2d PlaneFrame::InPlaneFromCamera(
    const Eigen::Vector3d& camera) const {
  const Eigen::Vector3d d = camera - origin;
  return {d.dot(e1), d.dot(e2)};
}

Eigen::Vector3d PlaneFrame::CameraFromInPlane(
    const Eigen::Vector2d& in_plane) const {
  return origin + in_plane.x() * e1 + in_plane.y() * e2;
}

std::vector<Eigen::Vector3d> ChainModel::Points(int frame) const {
  const PlaneFrame pf = PlaneFrame::Of(plane);
  const int k = num_links();
  std::vector<Eigen::Vector3d> points(k + 1);
  Eigen::Vector2d p = origin[frame];
  points[0] = pf.CameraFromInPlane(p);
  for (int i = 0; i < k; ++i) {
    const double a = angles[static_cast<size_t>(frame) * k + i];
    p += lengths[i] * Eigen::Vector2d(std::cos(a), std::sin(a));
    points[i + 1] = pf.CameraFromInPlane(p) + Offset(i + 1) * pf.normal;
  }
  return points;
}

double ChainModel::Offset(int joint) const {
  return joint > 0 && joint <= static_cast<int>(offsets.size())
             ? offsets[joint - 1]
             : 0.0;
}

double ChainModel::LinkLength(int link) const {
  const double o = Offset(link + 1) - Offset(link);
  return std::sqrt(lengths[link] * lengths[link] + o * o);
}

bool InitialChainModel(const ChainRays& rays, const Plane& plane,
                       ChainModel* model) {
  const int k = rays.num_links();
  const int F = rays.num_frames();
  if (k < 1) return false;
  const PlaneFrame pf = PlaneFrame::Of(plane);
  model->plane = plane;
  model->lengths.assign(k, 0.0);
  model->origin.resize(F);
  model->angles.resize(static_cast<size_t>(F) * k);
  std::vector<Eigen::Vector2d> in_plane(k + 1);
  Eigen::Vector3d x;
  for (int f = 0; f < F; ++f) {
    for (int j = 0; j <= k; ++j) {
      // No angle limit here: the GA already rejected edge-on planes.
      if (!IntersectRayPlane(plane, rays.ray(f, j), &x, 0.0)) return false;
      in_plane[j] = pf.InPlaneFromCamera(x);
    }
    model->origin[f] = in_plane[0];
    for (int i = 0; i < k; ++i) {
      const Eigen::Vector2d d = in_plane[i + 1] - in_plane[i];
      model->angles[static_cast<size_t>(f) * k + i] = std::atan2(d.y(), d.x());
      model->lengths[i] += d.norm() / F;
    }
  }
  return true;
}

bool ChainPriors::HasFirstJointTargets() const {
  for (const Eigen::Vector3d& t : first_joint_target) {
    if (t.allFinite()) return true;
  }
  return false;
}

RefineSummary RefineChain(const ChainPixels& observed, const Camera& camera,
                          PlaneConstraint constraint,
                          const RefineOptions& options, ChainModel* model,
                          const ChainPriors* priors) {
  options.Check();
  CheckModel(observed, *model);
  if (priors && (!(priors->first_joint_sd > 0.0) ||
                 !(priors->angle_sd_rad > 0.0) || !(priors->pixel_sd > 0.0))) {
    throw std::invalid_argument("ChainPriors: standard deviations must be > 0");
  }
  if (priors && !(priors->first_joint_axis_weight >= 0.0 &&
                  priors->first_joint_axis_weight <= 1.0)) {
    throw std::invalid_argument(
        "ChainPriors: first_joint_axis_weight must be in [0, 1]");
  }
  switch (model->num_links()) {
    case 1:
      return Refine<1>(observed, camera, constraint, options, model, priors);
    case 2:
      return Refine<2>(observed, camera, constraint, options, model, priors);
    default:
      return Refine<3>(observed, camera, constraint, options, model, priors);
  }
}

Eigen::VectorXd ChainParameters(const ChainModel& model) {
  const int k = model.num_links(), F = model.num_frames();
  Eigen::VectorXd p(2 + k + F * (2 + k));
  p[0] = model.plane.nx;
  p[1] = model.plane.ny;
  for (int i = 0; i < k; ++i) p[2 + i] = model.lengths[i];
  for (int f = 0; f < F; ++f) {
    const int o = 2 + k + f * (2 + k);
    p[o] = model.origin[f].x();
    p[o + 1] = model.origin[f].y();
    for (int i = 0; i < k; ++i) p[o + 2 + i] = model.angles[f * k + i];
  }
  return p;
}

void SetChainParameters(const Eigen::VectorXd& p, ChainModel* model) {
  const int k = model->num_links(), F = model->num_frames();
  model->plane = {p[0], p[1]};
  for (int i = 0; i < k; ++i) model->lengths[i] = p[2 + i];
  for (int f = 0; f < F; ++f) {
    const int o = 2 + k + f * (2 + k);
    model->origin[f] = {p[o], p[o + 1]};
    for (int i = 0; i < k; ++i) model->angles[f * k + i] = p[o + 2 + i];
  }
}

bool ChainResiduals(const ChainPixels& observed, const Camera& camera,
                    const ChainModel& model, Eigen::VectorXd* residuals,
                    Eigen::MatrixXd* jacobian) {
  CheckModel(observed, model);
  switch (model.num_links()) {
    case 1:
      return Residuals<1>(observed, camera, model, residuals, jacobian);
    case 2:
      return Residuals<2>(observed, camera, model, residuals, jacobian);
    default:
      return Residuals<3>(observed, camera, model, residuals, jacobian);
  }
}

}  // namespace coplanar
