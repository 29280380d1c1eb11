#include "coplanar/solve/clip_model.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>

#include "clip_residuals.h"
#include "clip_state.h"
#include "coplanar/core/error.h"
#include "coplanar/solve/solver.h"
#include "median.h"

namespace coplanar {

namespace {

// Where the legs' equal-length prior turns from normal to linear, in its
// sds (ClipModelOptions::leg_length_sd): chosen on c3d.org sample09 (legs'
// markers 14 % apart); at 1 sd (Cauchy) the treadmill's far leg drifts.
constexpr double kLegLengthHuberSd = 2.0;

using solve::Median;

using clip::kClipSize;
using clip::kFrameSize;
using clip::kJoints;
using clip::LegState;

template <typename T>
[[noreturn]] void Bad(const std::string& field, const T& value,
                      const std::string& rule) {
  ThrowBadOption("ClipModelOptions." + field, value, rule);
}

// Per-frame values known at some frames (NaN elsewhere): linear
// interpolation between known frames, held beyond the first and last.
// False when none is known.
bool FillByInterpolation(std::vector<double>* values) {
  std::vector<double>& v = *values;
  int previous = -1;
  for (int i = 0; i < int(v.size()); ++i) {
    if (!std::isfinite(v[i])) continue;
    if (previous < 0) {
      for (int k = 0; k < i; ++k) v[k] = v[i];
    } else {
      for (int k = previous + 1; k < i; ++k) {
        const double t = double(k - previous) / (i - previous);
        v[k] = (1.0 - t) * v[previous] + t * v[i];
      }
    }
    previous = i;
  }
  if (previous < 0) return false;
  for (int k = previous + 1; k < int(v.size()); ++k) v[k] = v[previous];
  return true;
}

// Known angles made continuous (the priors act on their differences).
void Unwrap(std::vector<double>* angles) {
  double last = NAN;
  for (double& a : *angles) {
    if (!std::isfinite(a)) continue;
    if (std::isfinite(last))
      a -= 2.0 * M_PI * std::round((a - last) / (2.0 * M_PI));
    last = a;
  }
}

using clip::Detected;

// The model's initial state from the windows' solution: each row's plane
// from its window, the hip and angles from its points; rows without them
// interpolated. False when the leg has too little to start from.
bool InitialLeg(const Trajectories3D& t,
                const std::vector<WindowSolution>& windows, LegState* leg) {
  const int R = t.num_frames();
  leg->first = R;
  leg->last = -1;
  for (int r = 0; r < R; ++r) {
    for (const MarkerTrack* m : leg->markers) {
      if (Detected(*m, r)) {
        leg->first = std::min(leg->first, r);
        leg->last = std::max(leg->last, r);
      }
    }
  }
  if (leg->last < leg->first) return false;
  const int n = leg->rows();
  std::vector<std::vector<double>> v(kFrameSize, std::vector<double>(n, NAN));
  std::vector<double> thigh, shank;
  for (int i = 0; i < n; ++i) {
    const int r = leg->first + i;
    int w = -1;
    for (const JointTrajectory* j : leg->out) w = w >= 0 ? w : j->window[r];
    if (w < 0 || w >= int(windows.size())) continue;
    const Eigen::Vector3d& normal = windows[w].normal;
    const double f_plane[3] = {normal.x() / normal.z(), normal.y() / normal.z(),
                               windows[w].d / normal.z()};
    const clip::PlaneFrameT<double> p(f_plane[0], f_plane[1], f_plane[2]);
    const Eigen::Map<const Eigen::Vector3d> e1(p.e1), e2(p.e2), o(p.origin);
    for (int k = 0; k < 3; ++k) v[k][i] = f_plane[k];
    const Eigen::Vector3d& W = leg->out[0]->camera[r];
    const Eigen::Vector3d& K = leg->out[1]->camera[r];
    const Eigen::Vector3d& A = leg->out[2]->camera[r];
    auto in_plane = [&](const Eigen::Vector3d& d) {
      return Eigen::Vector2d(d.dot(e1), d.dot(e2));
    };
    if (K.allFinite() && W.allFinite()) {
      const Eigen::Vector2d d = in_plane(K - W);
      v[5][i] = std::atan2(d.y(), d.x());
      thigh.push_back(d.norm());
    }
    if (K.allFinite() && A.allFinite()) {
      const Eigen::Vector2d d = in_plane(A - K);
      v[6][i] = std::atan2(d.y(), d.x());
      shank.push_back(d.norm());
    }
    if (W.allFinite()) {
      const Eigen::Vector2d h = in_plane(W - o);
      v[3][i] = h.x();
      v[4][i] = h.y();
    }
  }
  if (thigh.empty() || shank.empty()) return false;
  std::fill(v[7].begin(), v[7].end(), 0.0);
  std::fill(v[8].begin(), v[8].end(), 0.0);
  leg->clip = {Median(thigh), Median(shank), 0.0, 0.0, 0.0, 0.0, 0.0};
  // A hip without a detected waist: from the knee along the thigh.
  for (int i = 0; i < n; ++i) {
    const int r = leg->first + i;
    const Eigen::Vector3d& K = leg->out[1]->camera[r];
    if (std::isfinite(v[3][i]) || !K.allFinite() || !std::isfinite(v[0][i])) {
      continue;
    }
    const clip::PlaneFrameT<double> p(v[0][i], v[1][i], v[2][i]);
    const Eigen::Map<const Eigen::Vector3d> e1(p.e1), e2(p.e2), o(p.origin);
    if (!std::isfinite(v[5][i])) continue;
    const Eigen::Vector2d k((K - o).dot(e1), (K - o).dot(e2));
    const Eigen::Vector2d h =
        k -
        leg->clip[0] * Eigen::Vector2d(std::cos(v[5][i]), std::sin(v[5][i]));
    v[3][i] = h.x();
    v[4][i] = h.y();
  }
  Unwrap(&v[5]);
  Unwrap(&v[6]);
  for (auto& values : v) {
    if (!FillByInterpolation(&values)) return false;
  }
  leg->frames.resize(n);
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < kFrameSize; ++k) leg->frames[i][k] = v[k][i];
    // The hip from its in-plane position to the camera frame (the frame
    // block holds it in 3D: the plane passes through it).
    const clip::PlaneFrameT<double> p(v[0][i], v[1][i], v[2][i]);
    for (int a = 0; a < 3; ++a) {
      leg->frames[i][2 + a] =
          p.origin[a] + v[3][i] * p.e1[a] + v[4][i] * p.e2[a];
    }
  }
  return true;
}

// Frame interval of each row, seconds (from time_s, else 1/fps, else 30
// fps).
std::vector<double> RowTimes(const Tracks2D& tracks) {
  const int R = tracks.num_frames();
  std::vector<double> t(R);
  const double dt = tracks.fps > 0.0 ? 1.0 / tracks.fps : 1.0 / 30.0;
  bool increasing = R == int(tracks.time_s.size());
  for (int r = 1; r < R && increasing; ++r) {
    increasing = tracks.time_s[r] > tracks.time_s[r - 1];
  }
  for (int r = 0; r < R; ++r) t[r] = increasing ? tracks.time_s[r] : r * dt;
  return t;
}

}  // namespace

void ClipModelOptions::Check() const {
  auto positive = [](const char* field, double value) {
    if (!(value > 0.0) || !std::isfinite(value)) {
      Bad(field, value, "must be > 0");
    }
  };
  positive("pixel_sd", pixel_sd);
  positive("robust_threshold_sd", robust_threshold_sd);
  positive("thigh_angle_acceleration_sd", thigh_angle_acceleration_sd);
  positive("shank_angle_acceleration_sd", shank_angle_acceleration_sd);
  positive("hip_acceleration_sd", hip_acceleration_sd);
  positive("plane_turn_rate_sd_deg", plane_turn_rate_sd_deg);
  positive("plane_shift_rate_sd", plane_shift_rate_sd);
  positive("offset_sd", offset_sd);
  positive("knee_marker_offset_sd", knee_marker_offset_sd);
  positive("pelvis_sd", pelvis_sd);
  positive("pelvis_width", pelvis_width);
  positive("pelvis_width_sd", pelvis_width_sd);
  positive("shank_to_thigh", shank_to_thigh);
  positive("shank_to_thigh_sd", shank_to_thigh_sd);
  positive("leg_length_sd", leg_length_sd);
  positive("link_length_sd", link_length_sd);
  positive("max_point_sd_thigh", max_point_sd_thigh);
  if (max_iterations < 1) Bad("max_iterations", max_iterations, "must be >= 1");
}

std::string ClipModelSummary::BriefReport() const {
  char line[512];
  std::snprintf(line, sizeof(line),
                "clip model: %d parameters, %d residuals, %d iterations, "
                "cost %.6g -> %.6g, rms %.3g px, %d points missing (sd), "
                "covariance %s, %.3f s; %s",
                num_parameters, num_residuals, iterations, initial_cost,
                final_cost, rms_px, points_missing,
                covariance_ok ? "ok" : "failed", seconds, termination.c_str());
  return line;
}

namespace {

// The legs the model fits: those with the three roles' markers and
// trajectories and a start from the windows.
std::vector<std::unique_ptr<LegState>> ModelledLegs(
    const Tracks2D& tracks, const JointRoles& roles,
    const std::vector<WindowSolution>& windows, Trajectories3D* trajectories) {
  const std::string joint_names[kJoints] = {roles.top, roles.middle,
                                            roles.bottom};
  std::vector<std::unique_ptr<LegState>> legs;
  for (const std::string& name : trajectories->Legs()) {
    auto leg = std::make_unique<LegState>();
    leg->leg = name;
    bool complete = true;
    for (int j = 0; j < kJoints; ++j) {
      leg->markers[j] = tracks.Find(name, joint_names[j]);
      leg->out[j] = trajectories->Find(name, joint_names[j]);
      complete = complete && leg->markers[j] && leg->out[j];
    }
    if (complete && InitialLeg(*trajectories, windows, leg.get())) {
      legs.push_back(std::move(leg));
    }
  }
  return legs;
}

// The reprojection of the leg's detected markers.
void AddReprojections(const Camera& camera, const ClipModelOptions& options,
                      LegState* leg, ceres::Problem* problem) {
  for (int j = 0; j < kJoints; ++j) {
    const MarkerTrack& m = *leg->markers[j];
    for (int r = leg->first; r <= leg->last; ++r) {
      if (!Detected(m, r)) continue;
      problem->AddResidualBlock(
          new ceres::AutoDiffCostFunction<clip::Reprojection, 2, kFrameSize,
                                          kClipSize>(new clip::Reprojection(
              &camera, j, m.pixel[r], clip::RowSd(m, r, options.pixel_sd))),
          new ceres::HuberLoss(options.robust_threshold_sd), leg->frame(r),
          leg->clip.data());
    }
  }
}

// The leg's temporal priors: the angles' and the hip's accelerations, the
// frames' link-length deviations and the plane's steps.
void AddTemporalPriors(const ClipModelOptions& options,
                       const std::vector<double>& times, double thigh,
                       LegState* leg, ceres::Problem* problem) {
  for (int r = leg->first + 1; r < leg->last; ++r) {
    const clip::SecondDifference d(times[r - 1], times[r], times[r + 1]);
    problem->AddResidualBlock(
        new ceres::AutoDiffCostFunction<clip::AngleAcceleration, 2, kFrameSize,
                                        kFrameSize, kFrameSize>(
            new clip::AngleAcceleration(d, options.thigh_angle_acceleration_sd,
                                        options.shank_angle_acceleration_sd)),
        nullptr, leg->frame(r - 1), leg->frame(r), leg->frame(r + 1));
    problem->AddResidualBlock(
        new ceres::AutoDiffCostFunction<clip::HipAcceleration, 3, kFrameSize,
                                        kFrameSize, kFrameSize>(
            new clip::HipAcceleration(d, options.hip_acceleration_sd * thigh)),
        nullptr, leg->frame(r - 1), leg->frame(r), leg->frame(r + 1));
  }
  for (int r = leg->first; r <= leg->last; ++r) {
    problem->AddResidualBlock(
        new ceres::AutoDiffCostFunction<clip::LengthDeviation, 2, kFrameSize>(
            new clip::LengthDeviation(options.link_length_sd * thigh)),
        nullptr, leg->frame(r));
  }
  for (int r = leg->first; r < leg->last; ++r) {
    const double step = times[r + 1] - times[r];
    problem->AddResidualBlock(
        new ceres::AutoDiffCostFunction<clip::PlaneStep, 4, kFrameSize,
                                        kFrameSize>(new clip::PlaneStep(
            options.plane_turn_rate_sd_deg * M_PI / 180.0 * step,
            options.plane_shift_rate_sd * thigh * step)),
        nullptr, leg->frame(r), leg->frame(r + 1));
  }
}

// The leg's clip priors: the markers' offsets, the shank-to-thigh ratio,
// the knee marker's offset from the flexion axis.
void AddClipPriors(const ClipModelOptions& options, double thigh, LegState* leg,
                   ceres::Problem* problem) {
  problem->AddResidualBlock(
      new ceres::AutoDiffCostFunction<clip::OffsetPrior, kJoints, kClipSize>(
          new clip::OffsetPrior(options.offset_sd * thigh)),
      nullptr, leg->clip.data());
  problem->AddResidualBlock(
      new ceres::AutoDiffCostFunction<clip::LinkRatio, 1, kClipSize>(
          new clip::LinkRatio(options.shank_to_thigh,
                              options.shank_to_thigh_sd)),
      nullptr, leg->clip.data());
  problem->AddResidualBlock(
      new ceres::AutoDiffCostFunction<clip::KneeMarkerPrior, 2, kClipSize>(
          new clip::KneeMarkerPrior(options.knee_marker_offset_sd * thigh)),
      nullptr, leg->clip.data());
}

// The pelvis between legs a and b over their common rows (its width one
// unknown, started at the windows' median, `pelvis_width`), and their
// equal thighs and shanks.
void AddPelvis(const ClipModelOptions& options, double thigh, LegState* a,
               LegState* b, std::vector<double>* pelvis_width,
               ceres::Problem* problem) {
  const int first = std::max(a->first, b->first);
  const int last = std::min(a->last, b->last);
  std::vector<double> widths;
  for (int r = first; r <= last; ++r) {
    const clip::PlaneFrameT<double> pa(a->frame(r)), pb(b->frame(r));
    double ha[3], hb[3];
    clip::Hip(pa, a->frame(r), ha);
    clip::Hip(pb, b->frame(r), hb);
    Eigen::Vector3d m = Eigen::Map<const Eigen::Vector3d>(pa.n) +
                        Eigen::Map<const Eigen::Vector3d>(pb.n);
    widths.push_back((Eigen::Map<const Eigen::Vector3d>(hb) -
                      Eigen::Map<const Eigen::Vector3d>(ha))
                         .dot(m.normalized()));
  }
  if (!widths.empty()) {
    pelvis_width->push_back(Median(widths));
    double* width = pelvis_width->data();
    problem->AddResidualBlock(
        new ceres::AutoDiffCostFunction<clip::PelvisWidth, 1, 1>(
            new clip::PelvisWidth(width[0] < 0.0 ? -1.0 : 1.0,
                                  options.pelvis_width * thigh,
                                  options.pelvis_width_sd * thigh)),
        nullptr, width);
    for (int r = first; r <= last; ++r) {
      problem->AddResidualBlock(
          new ceres::AutoDiffCostFunction<clip::Pelvis, 3, kFrameSize,
                                          kFrameSize, 1>(
              new clip::Pelvis(options.pelvis_sd * thigh)),
          nullptr, a->frame(r), b->frame(r), width);
    }
  }
  problem->AddResidualBlock(
      new ceres::AutoDiffCostFunction<clip::EqualLinks, 2, kClipSize,
                                      kClipSize>(
          new clip::EqualLinks(options.leg_length_sd * thigh)),
      // Huber at 2 sd: a real asymmetry of the markers (many sds) costs
      // linearly, not quadratically (ClipModelOptions::leg_length_sd).
      new ceres::HuberLoss(kLegLengthHuberSd), a->clip.data(), b->clip.data());
}

// The clip's unit: the legs' mean thigh stays `thigh`.
void AddScaleGauge(double thigh,
                   const std::vector<std::unique_ptr<LegState>>& legs,
                   ceres::Problem* problem) {
  auto* gauge = new ceres::DynamicAutoDiffCostFunction<clip::ScaleGauge>(
      new clip::ScaleGauge(thigh, int(legs.size()), 1e-4 * thigh));
  std::vector<double*> blocks;
  for (const auto& leg : legs) {
    gauge->AddParameterBlock(kClipSize);
    blocks.push_back(leg->clip.data());
  }
  gauge->SetNumResiduals(1);
  problem->AddResidualBlock(gauge, nullptr, blocks);
}

// Levenberg-Marquardt on the banded problem; the summary's fit fields.
void Solve(const ClipModelOptions& options, ceres::Problem* problem,
           ClipModelSummary* summary) {
  ceres::Solver::Options solver_options;
  solver_options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  // Eigen's simplicial Cholesky on this banded system: 21 ms a step for 600
  // frames against SuiteSparse's 44 (CHOLMOD's supernodes pay on denser
  // factors).
  if (ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::EIGEN_SPARSE)) {
    solver_options.sparse_linear_algebra_library_type = ceres::EIGEN_SPARSE;
  }
  solver_options.max_num_iterations = options.max_iterations;
  solver_options.num_threads = 1;  // same input, same output
  solver_options.function_tolerance = 1e-10;
  solver_options.parameter_tolerance = 1e-10;
  solver_options.logging_type = ceres::SILENT;
  ceres::Solver::Summary ceres_summary;
  ceres::Solve(solver_options, problem, &ceres_summary);
  summary->fitted = ceres_summary.IsSolutionUsable();
  summary->num_parameters = ceres_summary.num_parameters;
  summary->num_residuals = ceres_summary.num_residuals;
  summary->iterations = int(ceres_summary.iterations.size());
  summary->initial_cost = ceres_summary.initial_cost;
  summary->final_cost = ceres_summary.final_cost;
  summary->termination = ceres_summary.message;
}

}  // namespace

ClipModelSummary FitClipModel(const Tracks2D& tracks, const Camera& camera,
                              const ClipModelOptions& options,
                              const JointRoles& roles,
                              const std::vector<WindowSolution>& windows,
                              Trajectories3D* trajectories) {
  const auto start_time = std::chrono::steady_clock::now();
  options.Check();
  ClipModelSummary summary;
  if (!roles.complete()) return summary;
  std::vector<std::unique_ptr<LegState>> legs =
      ModelledLegs(tracks, roles, windows, trajectories);
  if (legs.empty()) return summary;
  double thigh = 0.0;
  for (const auto& leg : legs) thigh += leg->clip[0] / legs.size();

  const std::vector<double> times = RowTimes(tracks);
  ceres::Problem::Options problem_options;
  problem_options.enable_fast_removal = false;
  ceres::Problem problem(problem_options);
  for (auto& leg : legs) {
    for (int r = leg->first; r <= leg->last; ++r) {
      problem.AddParameterBlock(leg->frame(r), kFrameSize);
    }
    problem.AddParameterBlock(leg->clip.data(), kClipSize);
    AddReprojections(camera, options, leg.get(), &problem);
    AddTemporalPriors(options, times, thigh, leg.get(), &problem);
    AddClipPriors(options, thigh, leg.get(), &problem);
  }
  // The pelvis and the legs' equal thighs (the first two legs).
  std::vector<double> pelvis_width;
  pelvis_width.reserve(1);
  if (legs.size() >= 2) {
    AddPelvis(options, thigh, legs[0].get(), legs[1].get(), &pelvis_width,
              &problem);
  }
  AddScaleGauge(thigh, legs, &problem);
  Solve(options, &problem, &summary);
  if (summary.fitted) {
    std::vector<LegState*> raw;
    for (auto& leg : legs) raw.push_back(leg.get());
    clip::WriteOutputs(camera, options, thigh, &problem, raw, &summary);
  }
  summary.seconds = std::chrono::duration<double>(
                        std::chrono::steady_clock::now() - start_time)
                        .count();
  return summary;
}

}  // namespace coplanar
