#pragma once
// Pinhole camera with OpenCV distortion (k1, k2, p1, p2, k3). Points are
// named by their space: `pixel` (distorted image), `normalised` (undistorted,
// z = 1), `camera` (3D, x right, y down, z forward).
#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

namespace coplanar {

struct Camera {
  double fx = 1000.0;  // focal length, pixels
  double fy = 1000.0;  // focal length, pixels
  double cx = 640.0;   // principal point, pixels
  double cy = 360.0;   // principal point, pixels
  std::array<double, 5> distortion = {0, 0, 0, 0, 0};  // k1 k2 p1 p2 k3
  int width = 1280;  // image size, pixels (0 = unknown)
  int height = 720;

  // Principal point at the centre, no distortion.
  static Camera FromFocal(int width, int height, double focal_px);
  // Focal from a horizontal field of view in degrees.
  static Camera FromHorizontalFov(int width, int height, double hfov_deg);

  // OpenCV FileStorage YAML/XML: camera_matrix, distortion_coefficients,
  // image_width, image_height (Camera_Matrix / Distortion_Coefficients too).
  // Throws InputError naming the file and the missing/bad field. Other
  // models are refused, never truncated: 8/12/14 coefficients with a
  // non-zero k4.. (rational, thin prism, tilted), `fisheye_model: 1`, or a
  // `distortion_model` other than plumb_bob.
  static Camera Load(const std::string& path);
  void Save(const std::string& path) const;

  // Throws InputError (prefixed with `what`) on focal <= 0 etc.
  void Check(const std::string& what) const;
  bool HasDistortion() const;

  Eigen::Vector2d NormalisedFromPixel(const Eigen::Vector2d& pixel) const;
  std::vector<Eigen::Vector2d> NormalisedFromPixel(
      const std::vector<Eigen::Vector2d>& pixels) const;
  Eigen::Vector2d PixelFromNormalised(const Eigen::Vector2d& normalised) const;
  // Projects a camera-frame point (z > 0) with distortion.
  Eigen::Vector2d PixelFromCamera(const Eigen::Vector3d& camera) const;
};

}  // namespace coplanar
