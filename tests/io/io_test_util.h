#pragma once
// A hand-made planar two-leg walk for the io/render tests (no synth
// dependency): waist moves forward, thigh and shank swing in a vertical
// plane at depth ~3 m. Camera frame, metres.
#include <Eigen/Core>
#include <cmath>
#include <string>

#include "coplanar/core/trajectories.h"

namespace coplanar::testing {

inline Trajectories3D MakeWalk(int frames, double fps = 30.0,
                               double thigh = 0.44, double shank = 0.42) {
  Trajectories3D t;
  t.unit = "m";
  for (int i = 0; i < frames; ++i) {
    t.frame.push_back(i);
    t.time_s.push_back(i / fps);
  }
  for (int leg = 0; leg < 2; ++leg) {
    const char* name = leg == 0 ? "right" : "left";
    for (const char* joint : {"waist", "knee", "ankle"}) t.Add(name, joint);
  }
  for (int leg = 0; leg < 2; ++leg) {
    const char* name = leg == 0 ? "right" : "left";
    const double phase = leg == 0 ? 0.0 : M_PI;
    const double z = leg == 0 ? 3.0 : 3.2;
    for (int i = 0; i < frames; ++i) {
      const double s = t.time_s[i];
      const double hip = 0.45 * std::sin(2 * M_PI * s + phase);  // rad
      const double knee_flex =
          0.6 + 0.5 * std::sin(2 * M_PI * s + phase + 1.0);  // rad, > 0
      const Eigen::Vector3d waist(-0.8 + 1.2 * s, 0.0, z);
      // Angles measured from straight down (+y), forward is +x.
      const Eigen::Vector3d knee =
          waist + thigh * Eigen::Vector3d(std::sin(hip), std::cos(hip), 0);
      const double shank_angle = hip - knee_flex;
      const Eigen::Vector3d ankle =
          knee + shank * Eigen::Vector3d(std::sin(shank_angle),
                                         std::cos(shank_angle), 0);
      t.Find(name, "waist")->camera[i] = waist;
      t.Find(name, "knee")->camera[i] = knee;
      t.Find(name, "ankle")->camera[i] = ankle;
      for (const char* j : {"waist", "knee", "ankle"}) {
        t.Find(name, j)->source[i] = PointSource::kMeasured;
        t.Find(name, j)->window[i] = i / 20;
      }
    }
  }
  return t;
}

// The true knee flexion of MakeWalk in degrees.
inline double WalkKneeFlexionDeg(double time_s, bool right) {
  const double phase = right ? 0.0 : M_PI;
  return (0.6 + 0.5 * std::sin(2 * M_PI * time_s + phase + 1.0)) * 180.0 / M_PI;
}

// MakeWalk in a y-up world frame (JointTrajectory::world), legs apart along
// z, with a knee flexion that also turns the shank out of the thigh's plane
// a little; rigid links (shank 0.42), as a BVH skeleton can hold them.
inline Trajectories3D MakeWorldWalk(int frames, double fps) {
  Trajectories3D t = MakeWalk(frames, fps);
  for (JointTrajectory& j : t.joints) {
    j.world.resize(frames);
    for (int i = 0; i < frames; ++i) {
      const Eigen::Vector3d c = j.camera[i];
      j.world[i] = Eigen::Vector3d(c.x(), 1.0 - c.y(), c.z() - 3.1);
      if (j.joint == "ankle") j.world[i].z() += 0.03 * std::sin(0.2 * i);
    }
  }
  for (const std::string leg : {"right", "left"}) {
    const JointTrajectory* k = t.Find(leg, "knee");
    JointTrajectory* a = t.Find(leg, "ankle");
    for (int i = 0; i < frames; ++i) {
      a->world[i] =
          k->world[i] + 0.42 * (a->world[i] - k->world[i]).normalized();
    }
  }
  return t;
}

}  // namespace coplanar::testing
