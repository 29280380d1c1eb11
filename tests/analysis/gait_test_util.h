#pragma once
// A hand-made walk in a known floor frame for the analysis tests: each
// ankle stands still on the floor for 60 % of a 1.1 s stride (stance) and
// swings forward by the stride length (1.0 m) in the rest, the waists move
// at constant speed. World frame: x walking direction, y up, z right,
// metres. Heel strike at cycle phase 0 (the ankle furthest ahead of the
// waists), toe off at 0.6 (furthest behind).
#include <Eigen/Core>
#include <cmath>

#include "coplanar/core/trajectories.h"

namespace coplanar::testing {

struct HandGait {
  double stride_s = 1.1, stride_m = 1.0, stance = 0.6;
  double ankle_height = 0.08, waist_height = 0.85;
  double thigh = 0.45, shank = 0.43;
  // Phase of the leg's foot contact (right 0, left 0.5).
  double Phase(bool right) const { return right ? 0.0 : 0.5; }
  // Where Zeni's extrema fall in the cycle: the ankle-waist distance along
  // x is extreme where the swinging ankle moves as fast as the waists
  // (smoothstep speed 6w(1-w) / (1 - stance) = 1 stride per stride time):
  // just before contact (heel strike) and just after lift-off (toe off).
  double ZeniPhase(bool heel_strike) const {
    const double r = std::sqrt(1 - 4 * (1 - stance) / 6);
    const double w = heel_strike ? (1 + r) / 2 : (1 - r) / 2;
    return stance + (1 - stance) * w - (heel_strike ? 1 : 0);
  }
  // Frames between an event at `time_s` of `leg` and the nearest of its
  // expected instants.
  double FramesOff(bool right, bool heel_strike, double time_s,
                   double fps) const {
    const double u = time_s / stride_s - Phase(right) - ZeniPhase(heel_strike);
    return std::abs(u - std::round(u)) * stride_s * fps;
  }
};

inline Eigen::Vector3d HandGaitPoint(const HandGait& g, bool right,
                                     const char* joint, double t) {
  const double v = g.stride_m / g.stride_s;
  const double phi = g.Phase(right);
  const double cycles = t / g.stride_s + 1.0 - phi;  // + 1: positive
  const double n = std::floor(cycles), u = cycles - n;
  double s = 0, lift = 0;
  if (u >= g.stance) {
    const double w = (u - g.stance) / (1 - g.stance);
    s = w * w * (3 - 2 * w);  // smoothstep: still at both ends
    lift = 0.1 * std::sin(M_PI * w);
  }
  const double side = right ? 0.1 : -0.1;  // z is to the right
  const Eigen::Vector3d ankle(
      g.stride_m * (n - 1 + s + phi) + 0.35 * g.stride_m, g.ankle_height + lift,
      side);
  const Eigen::Vector3d waist(v * t, g.waist_height, side);
  if (std::string(joint) == "ankle") return ankle;
  if (std::string(joint) == "waist") return waist;
  // Knee: two links from waist to ankle, bent forward (+x) in the leg's
  // vertical plane.
  const Eigen::Vector3d d = ankle - waist;
  const double len = std::min(d.norm(), g.thigh + g.shank - 1e-9);
  const double a =
      (g.thigh * g.thigh - g.shank * g.shank + len * len) / (2 * len);
  const double h = std::sqrt(std::max(0.0, g.thigh * g.thigh - a * a));
  const Eigen::Vector3d along = d.normalized();
  Eigen::Vector3d forward =
      Eigen::Vector3d::UnitX() - along.dot(Eigen::Vector3d::UnitX()) * along;
  forward.normalize();
  return waist + a * along + h * forward;
}

// Points in `world` (and camera = world) for `frames` frames at `fps`.
inline Trajectories3D MakeHandGait(int frames, double fps,
                                   const HandGait& g = {}) {
  Trajectories3D t;
  t.unit = "m";
  for (int i = 0; i < frames; ++i) {
    t.frame.push_back(i);
    t.time_s.push_back(i / fps);
  }
  for (bool right : {true, false}) {
    for (const char* joint : {"waist", "knee", "ankle"}) {
      JointTrajectory& j = t.Add(right ? "right" : "left", joint);
      j.world.resize(frames);
      for (int i = 0; i < frames; ++i) {
        j.world[i] = HandGaitPoint(g, right, joint, t.time_s[i]);
        j.camera[i] = j.world[i];
        j.source[i] = PointSource::kMeasured;
      }
    }
  }
  return t;
}

}  // namespace coplanar::testing
