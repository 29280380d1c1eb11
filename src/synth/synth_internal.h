#pragma once
// Internals of the synth module shared between its .cc files.
#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "coplanar/synth/synth.h"

namespace coplanar::synth_internal {

// Walker axes in the world frame (= camera frame before pitch).
struct WalkerAxes {
  Eigen::Vector3d forward;  // direction of walking
  Eigen::Vector3d up;       // (0, -1, 0)
  Eigen::Vector3d right;    // forward x up
};
WalkerAxes AxesFor(const SynthOptions& options);
// camera_from_world rotation (pitch about x).
Eigen::Matrix3d CameraFromWorld(const SynthOptions& options);
// World y of the floor.
inline double FloorY(const SynthOptions& options) {
  return options.camera_height_m;
}

// Poses in the camera frame, one per frame; index 0 = right, 1 = left leg.
std::vector<SynthPose> ParametricPoses(const SynthOptions& options);
std::vector<SynthPose> MocapPoses(const SynthOptions& options);
// Arms swinging against the legs (SynthOptions::arm_swing_deg > 0).
void AddArms(const SynthOptions& options, std::vector<SynthPose>* poses);
// Applies camera_from_world to every point of a world-frame pose.
void ToCamera(const Eigen::Matrix3d& camera_from_world, SynthPose* pose);

// One drawable in image space, in painter's order (far to near).
struct Prim {
  enum class Kind { kCapsule, kPolygon, kDisc, kMarker };
  Kind kind = Kind::kDisc;
  Eigen::Vector2d a{0, 0}, b{0, 0};      // capsule ends; disc/marker centre = a
  double ra = 0, rb = 0;                 // capsule radii; disc radius = ra
  std::vector<Eigen::Vector2d> polygon;  // convex, for kPolygon
  cv::Scalar colour;                     // BGR before lighting
  int marker = -1;                       // truth2d marker index (kMarker)
  int leg = -1;                          // leg index, -1 for the body
};

// Body parts and markers of one frame. `marker_leg_joint[i]` gives leg and
// joint index (0 waist, 1 knee, 2 ankle) of truth2d marker i.
std::vector<Prim> BuildScene(const SynthPose& pose, const Camera& camera,
                             const SynthOptions& options,
                             const std::vector<std::pair<int, int>>& markers,
                             bool shirt_print);

// Signed distance-like overlap test: true when a disc (centre, radius)
// intersects the primitive grown by `margin` pixels.
bool Overlaps(const Prim& prim, const Eigen::Vector2d& centre, double radius,
              double margin);
// Bounding box (x0, y0, x1, y1) of a primitive.
Eigen::Vector4d Bounds(const Prim& prim);

// Clutter flags parsed from SynthOptions::clutter.
struct Clutter {
  bool poster = false, shirt = false, floor = false, sticker = false;
};
Clutter ParseClutter(const std::string& text);  // throws InputError

// Deterministic 64-bit mixing (SplitMix64).
inline std::uint64_t Mix(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

}  // namespace coplanar::synth_internal
