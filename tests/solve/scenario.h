#pragma once
// End-to-end accuracy scenarios for the solver alone: exact truth from
// synth's GenerateTruth (no rendering), seeded Gaussian pixel noise on the
// visible markers, hidden markers lost; SolveTracks; then the evaluation of
// docs/reference.md "How quality is measured" (io/eval.h: one similarity
// alignment per leg over the whole clip, P-MPJPE as % of the true thigh,
// knee-angle RMSE without alignment, coverage).
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "coplanar/io/eval.h"
#include "coplanar/solve/solver.h"
#include "coplanar/synth/synth.h"
#include "solve/synthetic_leg.h"

namespace coplanar::testing {

struct Scenario {
  std::string name;
  SynthOptions synth;
  double noise_px = 0.3;     // Gaussian pixel noise per coordinate, pixels
  uint64_t noise_seed = 11;  // seeds the pixel noise
  SolveOptions solve;
};

struct ScenarioOutcome {
  SynthTruth truth;
  Tracks2D tracks;  // what the solver saw
  SolveResult result;
  EvalResult eval;
  // Points output as measured where the marker was not detected (must be 0).
  int hidden_but_measured = 0;
  int hidden_points = 0;  // (leg, joint, frame) with the marker lost
  // Per leg (truth order): share of the leg's frames with a marker hidden.
  std::vector<double> occluded_pct;
  const LegMetrics& Leg(const std::string& leg) const {
    return *eval.Find(leg);
  }
};

// The solver's input: truth2d with noise on detected markers; hidden
// markers lost (pixel NaN).
inline Tracks2D NoisyTracks(const SynthTruth& truth, double noise_px,
                            uint64_t seed) {
  Tracks2D tracks = truth.truth2d;
  TestRandom random(seed);
  for (MarkerTrack& m : tracks.markers) {
    for (size_t f = 0; f < m.pixel.size(); ++f) {
      // Draw for every marker and frame so that hiding one marker does not
      // shift the noise of the others.
      const double du = noise_px * random.Normal();
      const double dv = noise_px * random.Normal();
      if (m.status[f] == MarkerStatus::kDetected) {
        m.pixel[f] += Eigen::Vector2d(du, dv);
      } else {
        m.status[f] = MarkerStatus::kLost;
        m.pixel[f] = Eigen::Vector2d::Constant(NAN);
      }
    }
  }
  return tracks;
}

inline ScenarioOutcome RunScenario(const Scenario& s) {
  ScenarioOutcome o;
  o.truth = GenerateTruth(s.synth);
  o.tracks = NoisyTracks(o.truth, s.noise_px, s.noise_seed);
  o.result = SolveTracks(o.tracks, o.truth.camera, s.solve);
  o.eval = Evaluate(o.truth.truth, o.result.trajectories);
  for (const std::string& leg : o.tracks.Legs()) {
    int hidden_frames = 0;
    for (int f = 0; f < o.tracks.num_frames(); ++f) {
      bool hidden = false;
      for (const MarkerTrack& m : o.tracks.markers) {
        if (m.leg != leg) continue;
        if (m.status[f] == MarkerStatus::kDetected) continue;
        hidden = true;
        ++o.hidden_points;
        const JointTrajectory* j = o.result.trajectories.Find(leg, m.joint);
        if (j && j->source[f] == PointSource::kMeasured) {
          ++o.hidden_but_measured;
        }
      }
      hidden_frames += hidden;
    }
    o.occluded_pct.push_back(100.0 * hidden_frames /
                             std::max(1, o.tracks.num_frames()));
  }
  return o;
}

// Mean of the estimated (scaled) thigh length over frames where waist and
// knee are finite, output units.
inline double MeanThighLength(const Trajectories3D& t, const std::string& leg) {
  const JointTrajectory* w = t.Find(leg, "waist");
  const JointTrajectory* k = t.Find(leg, "knee");
  if (!w || !k) return NAN;
  double sum = 0.0;
  int n = 0;
  for (int f = 0; f < t.num_frames(); ++f) {
    if (!w->camera[f].allFinite() || !k->camera[f].allFinite()) continue;
    sum += (w->camera[f] - k->camera[f]).norm();
    ++n;
  }
  return n ? sum / n : NAN;
}

// Per window: the angle between the chosen normal and the best plane through
// the true points of the window's fitted rows (total least squares), and the
// reported normal_sd_deg.
struct WindowCheck {
  std::string leg;
  int first = 0, last = 0;
  double error_deg = NAN;
  double sd_deg = NAN;
  double truth_planarity_mm = NAN;  // RMS distance of truth from its plane
  Eigen::Vector3d normal = Eigen::Vector3d::Constant(NAN);        // chosen
  Eigen::Vector3d truth_normal = Eigen::Vector3d::Constant(NAN);  // z > 0
};
inline std::vector<WindowCheck> CheckWindows(const ScenarioOutcome& o) {
  std::vector<WindowCheck> checks;
  for (const WindowSolution& w : o.result.windows) {
    std::vector<Eigen::Vector3d> points;
    for (int f = w.first_frame; f <= w.last_frame; ++f) {
      for (const char* joint : {"waist", "knee", "ankle"}) {
        const JointTrajectory* t = o.truth.truth.Find(w.leg, joint);
        if (t) points.push_back(t->camera[f]);
      }
    }
    WindowCheck c;
    c.leg = w.leg;
    c.first = w.first_frame_number;
    c.last = w.last_frame_number;
    c.sd_deg = w.normal_sd_deg;
    c.normal = w.normal;
    if (points.size() >= 3) {
      const FittedPlane truth_plane = FitPlane(points);
      c.truth_normal = truth_plane.normal.z() < 0
                           ? Eigen::Vector3d(-truth_plane.normal)
                           : truth_plane.normal;
      c.error_deg =
          std::acos(std::min(1.0, std::abs(truth_plane.normal.dot(w.normal)))) *
          180.0 / M_PI;
      c.truth_planarity_mm = 1000.0 * truth_plane.rms_distance;
    }
    checks.push_back(c);
  }
  return checks;
}

inline std::string ScenarioHeader() {
  return "scenario                         leg    frames occl%  cover%  "
         "meas%  P-MPJPE%  knee-RMSE  knee-bias  windows  time-s\n";
}

inline std::string ScenarioRow(const std::string& name,
                               const ScenarioOutcome& o) {
  std::string out;
  for (size_t i = 0; i < o.eval.legs.size(); ++i) {
    const LegMetrics& m = o.eval.legs[i];
    int windows = 0;
    for (const WindowSolution& w : o.result.windows) windows += w.leg == m.leg;
    char line[256];
    std::snprintf(line, sizeof(line),
                  "%-32s %-6s %6d %5.1f %7.1f %6.1f %9.3f %10.3f %10.3f "
                  "%8d %7.3f\n",
                  name.c_str(), m.leg.c_str(), m.frames_truth,
                  i < o.occluded_pct.size() ? o.occluded_pct[i] : NAN,
                  m.coverage_pct, m.measured_pct, m.pmpjpe_pct_thigh,
                  m.knee_rmse_deg, m.knee_bias_deg, windows, o.result.seconds);
    out += line;
  }
  return out;
}

// What a planar reconstruction can achieve at best: per window of
// `window_frames` frames (0 = the whole clip), the truth's own best plane
// (total least squares through the leg's true points; with `joint_offsets`
// one normal and a parallel plane per joint, as SolveOptions::joint_offsets
// models), every point its exact ray on its plane. Evaluated like the
// solver's output.
struct PlanarFloor {
  double pmpjpe_pct = NAN;
  double knee_rmse_deg = NAN;
};
inline PlanarFloor ComputePlanarFloor(const SynthTruth& t,
                                      const std::string& leg, int window_frames,
                                      bool joint_offsets = false) {
  Trajectories3D estimate = t.truth;
  const int n = t.truth.num_frames();
  const int w = window_frames > 0 ? window_frames : n;
  const char* joints[3] = {"waist", "knee", "ankle"};
  for (int a = 0; a < n; a += w) {
    const int b = std::min(n, a + w);
    Eigen::Vector3d mean[3], all = Eigen::Vector3d::Zero();
    for (int j = 0; j < 3; ++j) {
      mean[j].setZero();
      for (int f = a; f < b; ++f)
        mean[j] += t.truth.Find(leg, joints[j])->camera[f];
      mean[j] /= (b - a);
      all += mean[j] / 3.0;
    }
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (int j = 0; j < 3; ++j) {
      const Eigen::Vector3d& centre = joint_offsets ? mean[j] : all;
      for (int f = a; f < b; ++f) {
        const Eigen::Vector3d d =
            t.truth.Find(leg, joints[j])->camera[f] - centre;
        cov += d * d.transpose();
      }
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
    const Eigen::Vector3d normal = es.eigenvectors().col(0);
    for (int j = 0; j < 3; ++j) {
      const double d = normal.dot(joint_offsets ? mean[j] : all);
      JointTrajectory* e = estimate.Find(leg, joints[j]);
      const JointTrajectory* truth = t.truth.Find(leg, joints[j]);
      for (int f = a; f < b; ++f) {
        const Eigen::Vector3d ray = truth->camera[f] / truth->camera[f].z();
        e->camera[f] = ray * (d / normal.dot(ray));
      }
    }
  }
  EvalOptions options;
  options.legs = {leg};
  const EvalResult r = Evaluate(t.truth, estimate, options);
  return {r.legs[0].pmpjpe_pct_thigh, r.legs[0].knee_rmse_deg};
}

inline std::string FloorHeader() {
  return "planar floor (the truth's best plane(s), exact rays): "
         "P-MPJPE % / knee RMSE deg\n"
         "scenario                         leg    one plane: clip    15 fr"
         "   offset planes: clip    15 fr\n";
}
inline std::string FloorRow(const std::string& name, const SynthTruth& t) {
  std::string out;
  for (const char* leg : {"right", "left"}) {
    char line[256];
    const PlanarFloor a = ComputePlanarFloor(t, leg, 0);
    const PlanarFloor b = ComputePlanarFloor(t, leg, 15);
    const PlanarFloor c = ComputePlanarFloor(t, leg, 0, true);
    const PlanarFloor d = ComputePlanarFloor(t, leg, 15, true);
    std::snprintf(line, sizeof(line),
                  "%-32s %-6s %5.2f / %5.2f %5.2f / %5.2f   %5.2f / %5.2f "
                  "%5.2f / %5.2f\n",
                  name.c_str(), leg, a.pmpjpe_pct, a.knee_rmse_deg,
                  b.pmpjpe_pct, b.knee_rmse_deg, c.pmpjpe_pct, c.knee_rmse_deg,
                  d.pmpjpe_pct, d.knee_rmse_deg);
    out += line;
  }
  return out;
}

// The far leg's waist: per frame, the estimate's waist after the leg's
// similarity alignment (Umeyama over all of the leg's joints, as the
// P-MPJPE) against the truth, mm; split by whether the waist marker was
// detected. Also the knee-angle RMSE split by whether the knee was detected.
struct WaistErrors {
  double hidden_rms_mm = NAN, detected_rms_mm = NAN;
  int hidden = 0, detected = 0;
  double knee_hidden_rmse_deg = NAN, knee_detected_rmse_deg = NAN;
  int knee_hidden = 0, knee_detected = 0;
};
inline double KneeFlexionDeg(const Eigen::Vector3d& w, const Eigen::Vector3d& k,
                             const Eigen::Vector3d& a) {
  const Eigen::Vector3d u = (k - w).normalized(), v = (a - k).normalized();
  return std::acos(std::clamp(u.dot(v), -1.0, 1.0)) * 180.0 / M_PI;
}
inline WaistErrors MeasureWaist(const ScenarioOutcome& o,
                                const std::string& leg) {
  WaistErrors e;
  const char* joints[3] = {"waist", "knee", "ankle"};
  const JointTrajectory* est[3];
  const JointTrajectory* tru[3];
  const MarkerTrack* trk[3];
  for (int j = 0; j < 3; ++j) {
    est[j] = o.result.trajectories.Find(leg, joints[j]);
    tru[j] = o.truth.truth.Find(leg, joints[j]);
    trk[j] = o.tracks.Find(leg, joints[j]);
    if (!est[j] || !tru[j] || !trk[j]) return e;
  }
  std::vector<int> frames;
  for (int f = 0; f < o.tracks.num_frames(); ++f) {
    bool ok = true;
    for (int j = 0; j < 3; ++j) ok = ok && est[j]->camera[f].allFinite();
    if (ok) frames.push_back(f);
  }
  if (frames.size() < 3) return e;
  Eigen::Matrix3Xd src(3, 3 * frames.size()), dst(3, 3 * frames.size());
  for (size_t i = 0; i < frames.size(); ++i) {
    for (int j = 0; j < 3; ++j) {
      src.col(3 * i + j) = est[j]->camera[frames[i]];
      dst.col(3 * i + j) = tru[j]->camera[frames[i]];
    }
  }
  const Eigen::Matrix4d T = Eigen::umeyama(src, dst, true);
  auto aligned = [&](const Eigen::Vector3d& p) {
    return Eigen::Vector3d(T.topLeftCorner<3, 3>() * p +
                           T.topRightCorner<3, 1>());
  };
  double sh = 0, sd = 0, kh = 0, kd = 0;
  for (int f : frames) {
    const double d =
        1000.0 * (aligned(est[0]->camera[f]) - tru[0]->camera[f]).norm();
    const bool seen = trk[0]->status[f] == MarkerStatus::kDetected;
    (seen ? sd : sh) += d * d;
    ++(seen ? e.detected : e.hidden);
    const double ke =
        KneeFlexionDeg(est[0]->camera[f], est[1]->camera[f],
                       est[2]->camera[f]) -
        KneeFlexionDeg(tru[0]->camera[f], tru[1]->camera[f], tru[2]->camera[f]);
    const bool knee_seen = trk[1]->status[f] == MarkerStatus::kDetected;
    (knee_seen ? kd : kh) += ke * ke;
    ++(knee_seen ? e.knee_detected : e.knee_hidden);
  }
  if (e.hidden) e.hidden_rms_mm = std::sqrt(sh / e.hidden);
  if (e.detected) e.detected_rms_mm = std::sqrt(sd / e.detected);
  if (e.knee_hidden) e.knee_hidden_rmse_deg = std::sqrt(kh / e.knee_hidden);
  if (e.knee_detected)
    e.knee_detected_rmse_deg = std::sqrt(kd / e.knee_detected);
  return e;
}
inline std::string WaistHeader() {
  return "waist error after alignment (RMS mm: hidden n / detected n) and "
         "knee RMSE (deg: knee hidden n / detected n)\n";
}
inline std::string WaistRow(const std::string& name, const ScenarioOutcome& o) {
  std::string out;
  for (const char* leg : {"right", "left"}) {
    const WaistErrors e = MeasureWaist(o, leg);
    char line[256];
    std::snprintf(line, sizeof(line),
                  "%-32s %-6s waist %6.1f mm (%3d) / %6.1f mm (%3d)   knee "
                  "%5.2f (%3d) / %5.2f (%3d)\n",
                  name.c_str(), leg, e.hidden_rms_mm, e.hidden,
                  e.detected_rms_mm, e.detected, e.knee_hidden_rmse_deg,
                  e.knee_hidden, e.knee_detected_rmse_deg, e.knee_detected);
    out += line;
  }
  return out;
}

// The scenarios of the end-to-end issue.
inline Scenario DefaultClip() {
  Scenario s;
  s.name = "default (planar, 720p, 0 deg)";
  return s;
}

// `trochanter`: the waist marker on the lateral hip (MocapOptions::
// waist_at_trochanter, synth's default) or at the hip joint centre.
inline Scenario MocapClip(double walk_direction_deg, bool trochanter = true) {
  Scenario s;
  s.name = std::string(trochanter ? "mocap btk_Gait " : "mocap HJC waist ") +
           std::to_string(int(walk_direction_deg)) + " deg";
  s.synth.motion = MotionSource::kMocap;
  s.synth.mocap.waist_at_trochanter = trochanter;
#ifdef COPLANAR_TEST_DATA_DIR
  s.synth.mocap.path =
      std::string(COPLANAR_TEST_DATA_DIR) + "/mocap/btk_Gait.trc";
#endif
  s.synth.walk_direction_deg = walk_direction_deg;
  return s;
}

inline Scenario NonPlanarClip(double walk_direction_deg) {
  Scenario s;
  s.name =
      "non-planar 1080p k1 " + std::to_string(int(walk_direction_deg)) + " deg";
  s.synth.width = 1920;
  s.synth.height = 1080;
  s.synth.distortion = {-0.12, 0, 0, 0, 0};
  s.synth.gait.pelvis_rotation_deg = 5.0;
  s.synth.gait.pelvis_obliquity_deg = 3.0;
  s.synth.gait.hip_adduction_deg = 3.0;
  s.synth.walk_direction_deg = walk_direction_deg;
  return s;
}

}  // namespace coplanar::testing
