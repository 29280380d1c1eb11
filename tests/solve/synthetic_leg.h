#pragma once
// A seeded synthetic walking leg for the solver's tests and benchmark: the
// waist moves along a walking direction in the leg's (sagittal) plane, the
// thigh swings and the knee flexes; the plane's normal is turned by `yaw`
// about the camera's Y axis (walking at `yaw` to the image plane) and by
// `pitch` about X. Pixels through a Camera, plus Gaussian noise.
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "coplanar/core/camera.h"
#include "coplanar/core/tracks.h"

namespace coplanar::testing {

// Portable seeded normal numbers (SplitMix64 + Box-Muller).
class TestRandom {
 public:
  explicit TestRandom(uint64_t seed)
      : state_(seed * 0x9E3779B97F4A7C15ull + 1) {}
  double Uniform() {
    uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return ((z >> 11) + 0.5) * 0x1.0p-53;
  }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  double Normal() {
    const double u = Uniform(), v = Uniform();
    return std::sqrt(-2.0 * std::log(u)) * std::cos(2.0 * M_PI * v);
  }

 private:
  uint64_t state_;
};

struct SyntheticLegOptions {
  int frames = 30;
  double fps = 30.0;
  double yaw_deg = 30.0;    // walking direction vs image plane, degrees
  double pitch_deg = 0.0;   // plane tilt about the camera X axis, degrees
  double depth_m = 4.0;     // waist depth at mid-clip, metres
  double waist_y_m = -0.1;  // waist height in camera Y at mid-clip, metres
  double thigh_m = 0.45;
  double shank_m = 0.43;
  double speed_mps = 1.2;
  double stride_hz = 1.0;  // gait cycles per second
  double phase = 0.0;      // gait phase at frame 0, radians
  double noise_px = 0.0;   // Gaussian pixel noise per coordinate, pixels
  std::string leg = "right";
  Camera camera = Camera::FromFocal(1280, 720, 1000.0);
  uint64_t seed = 1;
};

struct SyntheticLeg {
  Tracks2D tracks;
  Eigen::Vector3d normal;                           // true unit normal, z > 0
  std::vector<Eigen::Vector3d> waist, knee, ankle;  // metres, camera frame
};

inline SyntheticLeg MakeSyntheticLeg(const SyntheticLegOptions& o) {
  const double deg = M_PI / 180.0;
  const Eigen::Matrix3d R =
      (Eigen::AngleAxisd(o.pitch_deg * deg, Eigen::Vector3d::UnitX()) *
       Eigen::AngleAxisd(o.yaw_deg * deg, Eigen::Vector3d::UnitY()))
          .toRotationMatrix();
  const Eigen::Vector3d forward = R * Eigen::Vector3d::UnitX();
  const Eigen::Vector3d down = R * Eigen::Vector3d::UnitY();
  SyntheticLeg leg;
  leg.normal = R * Eigen::Vector3d::UnitZ();
  if (leg.normal.z() < 0) leg.normal = -leg.normal;
  const Eigen::Vector3d centre(0.0, o.waist_y_m, o.depth_m);
  TestRandom random(o.seed);
  auto& t = leg.tracks;
  t.fps = o.fps;
  t.image_width = o.camera.width;
  t.image_height = o.camera.height;
  for (int i = 0; i < o.frames; ++i) t.AddFrame(i, i / o.fps);
  t.AddMarker(o.leg, "waist");
  t.AddMarker(o.leg, "knee");
  t.AddMarker(o.leg, "ankle");
  MarkerTrack* m[3] = {t.Find(o.leg, "waist"), t.Find(o.leg, "knee"),
                       t.Find(o.leg, "ankle")};
  for (int i = 0; i < o.frames; ++i) {
    const double time = (i - 0.5 * (o.frames - 1)) / o.fps;
    const double w = 2.0 * M_PI * o.stride_hz * time + o.phase;
    const double hip = 22.0 * deg * std::sin(w);
    const double flexion = (8.0 + 28.0 * (1.0 + std::sin(w + 1.1))) * deg;
    const Eigen::Vector3d waist = centre + forward * (o.speed_mps * time) +
                                  down * (0.02 * std::cos(2.0 * w));
    const Eigen::Vector3d knee =
        waist + o.thigh_m * (std::cos(hip) * down + std::sin(hip) * forward);
    const double shank = hip - flexion;
    const Eigen::Vector3d ankle =
        knee + o.shank_m * (std::cos(shank) * down + std::sin(shank) * forward);
    leg.waist.push_back(waist);
    leg.knee.push_back(knee);
    leg.ankle.push_back(ankle);
    const Eigen::Vector3d points[3] = {waist, knee, ankle};
    for (int j = 0; j < 3; ++j) {
      Eigen::Vector2d pixel = o.camera.PixelFromCamera(points[j]);
      pixel.x() += o.noise_px * random.Normal();
      pixel.y() += o.noise_px * random.Normal();
      m[j]->pixel[i] = pixel;
      m[j]->status[i] = MarkerStatus::kDetected;
    }
  }
  return leg;
}

}  // namespace coplanar::testing
