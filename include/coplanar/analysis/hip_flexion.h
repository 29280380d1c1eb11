#pragma once
// Hip flexion from waist, knee and ankle markers in the world frame: the
// thigh's (waist -> knee) angle from the downward vertical, in the
// sagittal plane (spanned by the walking direction x and the vertical y),
// positive when the knee is ahead of the waist. The coplanar model puts
// each leg in one plane; walking straight that plane is this one, so the
// angle is the thigh's in the leg's plane relative to the vertical.
//
// A gait lab's hip flexion (Plug-in Gait, OpenSim's hip_flexion) is the
// thigh relative to the pelvis: this angle plus the pelvis's anterior tilt
// (about 10 deg in normal walking), which two waist markers cannot
// measure. See docs/gait.md.
#include <Eigen/Core>
#include <string>

#include "coplanar/core/trajectories.h"
#include "coplanar/io/angles.h"

namespace coplanar {

struct HipFlexionOptions {
  std::string waist = "waist", knee = "knee";  // joint names
  // The angle is undefined (NaN) where the thigh's projection on the
  // sagittal plane is shorter than this fraction of its length (the thigh
  // pointing sideways, at the camera's depth error for instance).
  double min_sagittal_fraction = 0.5;
};

// Degrees; NaN when a point is missing, the thigh has no length, or its
// sagittal projection is shorter than `min_sagittal_fraction` of it.
// `forward` and `up` are unit vectors, `forward` normal to `up`.
double HipFlexionDeg(const Eigen::Vector3d& waist, const Eigen::Vector3d& knee,
                     const Eigen::Vector3d& forward, const Eigen::Vector3d& up,
                     double min_sagittal_fraction = 0.5);

// Fills LegAngles::hip_flexion_deg of every leg of `angles` from the world
// points of `t` (x forward, y up; same rows as `angles`).
void AddHipFlexion(const Trajectories3D& t, AnglesResult* angles,
                   const HipFlexionOptions& options = {});

}  // namespace coplanar
