#pragma once
// A floor frame estimated from the walk itself (no calibration object):
// the ankles' stance stretches (their slowest frames) lie on the floor, the
// walker progresses along it and the legs swing in vertical planes.
//   x: walking direction (the stance ankles' main direction, signed by the
//      waists' progression), along the floor;
//   y: up (the mean waist-above-ankle direction, made normal to x);
//   z: right (x cross y), so the frame is right-handed as in OpenSim;
//   origin: on the floor under the first stance ankle. The floor lies
//      `ankle_height` below the stance ankles' plane.
#include <Eigen/Core>
#include <string>

#include "coplanar/core/trajectories.h"

namespace coplanar {

// Winter's anthropometric table: ankle (malleolus) height 0.039 and thigh
// (greater trochanter to knee) 0.245 of the body height.
constexpr double kAnkleHeightPerBodyHeight = 0.039;
constexpr double kThighPerBodyHeight = 0.245;
constexpr double kDefaultSubjectHeightM = 1.70;  // as Sports2D

struct WorldFrameOptions {
  std::string waist = "waist", ankle = "ankle";  // joint names
  // Fraction of each ankle's frames, the slowest, taken as stance. The
  // ankle is nearly still for about the middle 40 % of a stride's 60 %
  // stance; 0.3 keeps the stillest part of it.
  double stance_fraction = 0.3;
  // Height of the ankle marker above the floor, in the trajectories' unit
  // (metres: 0.039 x body height); 0 puts the floor through the ankles.
  double ankle_height = 0.0;
  void Check() const;  // throws InputError naming the field
};

struct WorldFrame {
  bool valid = false;
  std::string note;  // why not valid
  // world = rotation * camera + translation.
  Eigen::Matrix3d world_from_camera = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  int stance_frames = 0;         // ankle frames taken as stance
  double floor_rms = NAN;        // rms of stance ankle heights about their mean
  double camera_height = NAN;    // optical centre above the floor
  double camera_tilt_deg = NAN;  // optical axis below the horizon (+ = down)
  double camera_roll_deg = NAN;  // image x axis turned about the optical axis
  Eigen::Vector3d Apply(const Eigen::Vector3d& camera_point) const {
    return world_from_camera * camera_point + translation;
  }
};

// Estimates the frame from the camera-frame points (unit of `t`).
WorldFrame EstimateWorldFrame(const Trajectories3D& t,
                              const WorldFrameOptions& options = {});

// Fills every joint's `world` points (NaN where the camera point is).
void ApplyWorldFrame(const WorldFrame& frame, Trajectories3D* t);

}  // namespace coplanar
