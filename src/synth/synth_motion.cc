// Walker motion: the parametric gait and recorded (TRC/C3D) motion, as
// per-frame body poses in the camera frame.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "coplanar/core/error.h"
#include "coplanar/core/progress.h"
#include "coplanar/synth/mocap.h"
#include "synth_internal.h"

namespace coplanar::synth_internal {
namespace {

constexpr double kDeg = M_PI / 180.0;

// A periodic Gaussian bump on the unit circle of gait phase.
double Bump(double phase, double centre, double width) {
  double d = phase - centre;
  d -= std::round(d);
  return std::exp(-d * d / (2 * width * width));
}

double Wrap01(double x) { return x - std::floor(x); }

// Joint angles of normal walking (degrees) at gait phase `p` (0 = heel
// strike): hip flexion, knee flexion, ankle dorsiflexion.
struct LegAngles {
  double hip, knee, ankle;
};
LegAngles GaitAngles(double p, const GaitOptions& g) {
  LegAngles a;
  if (g.running) {
    // Running (after Novacheck 1998, "The biomechanics of running"):
    // contact at 0, toe-off at ~0.35; hip flexion peaks late in swing,
    // extension at toe-off; the knee flexes ~40 deg in stance (absorbing
    // the landing) and to its peak in mid swing; the ankle dorsiflexes in
    // stance and plantarflexes at toe-off.
    a.hip =
        15.0 + 0.5 * g.hip_flexion_range_deg * std::cos(2 * M_PI * (p - 0.85));
    const double swing = std::max(0.0, g.knee_flexion_peak_deg - 18.0);
    a.knee = 18.0 + 22.0 * Bump(p, 0.15, 0.07) + swing * Bump(p, 0.62, 0.13);
    a.ankle = 15.0 * Bump(p, 0.15, 0.08) - 22.0 * Bump(p, 0.38, 0.06) +
              5.0 * Bump(p, 0.75, 0.1);
    return a;
  }
  // Peak flexion late in swing, peak extension before toe-off.
  a.hip = 7.0 + 0.5 * g.hip_flexion_range_deg * std::cos(2 * M_PI * (p - 0.95));
  // Loading-response hump and the big swing hump.
  const double swing = std::max(0.0, g.knee_flexion_peak_deg - 5.0);
  a.knee = 4.0 + 14.0 * Bump(p, 0.15, 0.07) + swing * Bump(p, 0.73, 0.11);
  a.ankle = -3.0 * Bump(p, 0.03, 0.04) + 10.0 * Bump(p, 0.42, 0.12) -
            24.0 * Bump(p, 0.62, 0.05);
  return a;
}

Eigen::Matrix3d Rot(const Eigen::Vector3d& axis, double degrees) {
  return Eigen::AngleAxisd(degrees * kDeg, axis.normalized())
      .toRotationMatrix();
}

constexpr double kFootLength = 0.25;   // heel to toe, metres
constexpr double kHeelBack = 0.05;     // heel behind the ankle, metres
constexpr double kAnkleHeight = 0.07;  // ankle above the sole, metres
constexpr double kShoulderAboveHip = 0.50;
constexpr double kHeadAboveShoulder = 0.21;

}  // namespace

WalkerAxes AxesFor(const SynthOptions& options) {
  const double a = options.walk_direction_deg * kDeg;
  WalkerAxes axes;
  axes.forward = Eigen::Vector3d(std::cos(a), 0.0, std::sin(a));
  axes.up = Eigen::Vector3d(0.0, -1.0, 0.0);
  axes.right = axes.forward.cross(axes.up);
  return axes;
}

Eigen::Matrix3d CameraFromWorld(const SynthOptions& options) {
  const double p = options.camera_pitch_deg * kDeg;
  Eigen::Matrix3d r;
  r << 1, 0, 0, 0, std::cos(p), -std::sin(p), 0, std::sin(p), std::cos(p);
  return r;
}

void ToCamera(const Eigen::Matrix3d& r, SynthPose* pose) {
  for (SynthPose::Leg& leg : pose->legs) {
    leg.hip = r * leg.hip;
    leg.knee = r * leg.knee;
    leg.ankle = r * leg.ankle;
    leg.heel = r * leg.heel;
    leg.toe = r * leg.toe;
  }
  pose->pelvis = r * pose->pelvis;
  pose->torso_top = r * pose->torso_top;
  pose->head = r * pose->head;
  pose->walker_right = r * pose->walker_right;
  pose->walker_forward = r * pose->walker_forward;
}

std::vector<SynthPose> ParametricPoses(const SynthOptions& options) {
  const GaitOptions& g = options.gait;
  const WalkerAxes axes = AxesFor(options);
  const int n = options.NumFrames();
  const double fps = options.fps;
  const double stride_hz = g.cadence_steps_per_min / 120.0;
  const double speed = g.stride_m > 0 ? g.stride_m * stride_hz : g.speed_m_s;
  const double t_mid = (n - 1) / (2.0 * fps);
  const Eigen::Vector3d base(options.lateral_offset_m, FloorY(options),
                             options.distance_m);
  const Eigen::Matrix3d camera_from_world = CameraFromWorld(options);
  std::vector<SynthPose> poses(n);
  for (int i = 0; i < n; ++i) {
    const double t = i / fps;
    const double phase_r = Wrap01(g.phase + t * stride_hz);
    const double cycle = 2 * M_PI;
    const double psi = g.pelvis_rotation_deg * std::cos(cycle * phase_r);
    const double obliquity =
        g.pelvis_obliquity_deg * std::cos(cycle * (phase_r - 0.8));
    const Eigen::Matrix3d pelvis_rot =
        Rot(axes.up, psi) * Rot(axes.forward, obliquity);
    SynthPose& pose = poses[i];
    pose.legs.resize(2);
    Eigen::Vector3d foot_dir[2], shank_dir[2];
    double lowest = 0.0;  // lowest ankle's sole relative to the pelvis (up)
    for (int leg = 0; leg < 2; ++leg) {
      const double side = leg == 0 ? 1.0 : -1.0;  // right, left
      const double phase = Wrap01(phase_r + (leg == 0 ? 0.0 : 0.5));
      const LegAngles ang = GaitAngles(phase, g);
      const double adduction =
          g.hip_adduction_deg * std::cos(cycle * (phase - 0.2));
      const Eigen::Matrix3d abd = Rot(axes.forward, side * adduction);
      const Eigen::Vector3d thigh =
          pelvis_rot * Rot(axes.right, ang.hip) * abd * (-axes.up);
      shank_dir[leg] =
          pelvis_rot * Rot(axes.right, ang.hip - ang.knee) * abd * (-axes.up);
      foot_dir[leg] = pelvis_rot *
                      Rot(axes.right, ang.hip - ang.knee + ang.ankle) *
                      axes.forward;
      SynthPose::Leg& l = pose.legs[leg];
      l.hip = side * 0.5 * options.hip_width_m * (pelvis_rot * axes.right);
      l.knee = l.hip + options.thigh_length_m * thigh;
      l.ankle = l.knee + options.shank_length_m * shank_dir[leg];
      lowest = std::min(lowest, l.ankle.dot(axes.up) - kAnkleHeight);
    }
    // The lower ankle stands on the floor; a foot that would pierce the
    // floor pivots about its ankle (heel rises at push-off, toe at strike).
    const double floor_up = lowest;  // floor height relative to the pelvis
    for (int leg = 0; leg < 2; ++leg) {
      SynthPose::Leg& l = pose.legs[leg];
      const Eigen::Vector3d axis = pelvis_rot * axes.right;
      Eigen::Vector3d foot = foot_dir[leg];
      for (int step = 0; step < 120; ++step) {
        l.heel = l.ankle + kAnkleHeight * shank_dir[leg] - kHeelBack * foot;
        l.toe = l.heel + kFootLength * foot;
        const double h_heel = l.heel.dot(axes.up) - floor_up;
        const double h_toe = l.toe.dot(axes.up) - floor_up;
        if (h_heel >= -1e-4 && h_toe >= -1e-4) break;
        // Toe too low: lift it (rotate toes up); heel too low: lower toes.
        const double turn = h_toe < h_heel ? 0.5 : -0.5;
        foot = Rot(axis, turn) * foot;
      }
    }
    const Eigen::Vector3d pelvis =
        base + (t - t_mid) * speed * axes.forward - floor_up * axes.up;
    for (SynthPose::Leg& l : pose.legs) {
      l.hip += pelvis, l.knee += pelvis, l.ankle += pelvis;
      l.heel += pelvis, l.toe += pelvis;
    }
    pose.pelvis = pelvis;
    pose.walker_right = pelvis_rot * axes.right;
    pose.walker_forward = pelvis_rot * axes.forward;
    pose.torso_top = pelvis + kShoulderAboveHip * (pelvis_rot * axes.up) +
                     0.03 * pose.walker_forward;
    pose.head = pose.torso_top + kHeadAboveShoulder * axes.up;
    ToCamera(camera_from_world, &pose);
  }
  return poses;
}

void AddArms(const SynthOptions& options, std::vector<SynthPose>* poses) {
  if (!(options.arm_swing_deg > 0)) return;
  constexpr double kShoulderOut = 0.20;                // from the spine, metres
  constexpr double kUpperArm = 0.30, kForearm = 0.32;  // hand included
  constexpr double kThighSwing = 20.0;  // thigh angle giving a full arm swing
  for (SynthPose& pose : *poses) {
    if (pose.legs.size() < 2) continue;
    const Eigen::Vector3d up = (pose.torso_top - pose.pelvis).normalized();
    const Eigen::Vector3d right = pose.walker_right;
    const Eigen::Vector3d forward = up.cross(right).normalized();
    pose.arms.resize(2);
    for (int side = 0; side < 2; ++side) {
      const SynthPose::Leg& l = pose.legs[side];
      const Eigen::Vector3d thigh = l.knee - l.hip;
      const double thigh_deg =
          std::atan2(thigh.dot(forward), -thigh.dot(up)) / kDeg;
      // The arm swings against its own side's leg.
      const double swing = -options.arm_swing_deg *
                           std::clamp(thigh_deg / kThighSwing, -1.5, 1.5);
      const Eigen::Matrix3d about_right_upper = Rot(right, swing);
      const Eigen::Matrix3d about_right_fore =
          Rot(right, swing + 20.0 + 0.5 * std::max(0.0, swing));
      SynthPose::Arm& a = pose.arms[side];
      a.shoulder =
          pose.torso_top + (side == 0 ? 1.0 : -1.0) * kShoulderOut * right;
      // Rot about `right` turns down towards forward for positive angles
      // (as hip flexion does in GaitAngles).
      a.elbow = a.shoulder + kUpperArm * (about_right_upper * -up);
      a.hand = a.elbow + kForearm * (about_right_fore * -up);
    }
  }
}

}  // namespace coplanar::synth_internal
