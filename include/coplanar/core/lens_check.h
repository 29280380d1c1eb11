#pragma once
// Validation of a camera's distortion (docs/reliability.md, issue 15 case
// 10): the radial map of OpenCV's model, r_d = r (1 + k1 r^2 + k2 r^4 +
// k3 r^6), must grow with r over the whole image. Coefficients such as
// k1 = 50, k2 = -900 fold it back inside the frame: two image radii then
// undistort to one, and undistortPoints converges to the wrong one.
#include <string>

namespace coplanar {

struct Camera;

// Throws InputError naming `what` when the radial map stops growing before
// it reaches the farthest image corner. Skipped when the image size is
// unknown (0).
void CheckDistortionMonotonic(const Camera& camera, const std::string& what);

}  // namespace coplanar
