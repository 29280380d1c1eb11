#include "coplanar/core/lens_check.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "coplanar/core/camera.h"
#include "coplanar/core/error.h"

namespace coplanar {

void CheckDistortionMonotonic(const Camera& camera, const std::string& what) {
  if (camera.width <= 0 || camera.height <= 0) return;
  const double k1 = camera.distortion[0], k2 = camera.distortion[1],
               k3 = camera.distortion[4];
  if (k1 == 0 && k2 == 0 && k3 == 0) return;
  // Farthest image corner in distorted normalised coordinates.
  double corner = 0;
  for (double u : {0.0, static_cast<double>(camera.width)}) {
    for (double v : {0.0, static_cast<double>(camera.height)}) {
      corner = std::max(corner, std::hypot((u - camera.cx) / camera.fx,
                                           (v - camera.cy) / camera.fy));
    }
  }
  auto radial = [&](double r) {
    const double r2 = r * r;
    return r * (1 + r2 * (k1 + r2 * (k2 + r2 * k3)));
  };
  auto slope = [&](double r) {
    const double r2 = r * r;
    return 1 + r2 * (3 * k1 + r2 * (5 * k2 + r2 * 7 * k3));
  };
  // Walk r outwards until the map covers the corner; it must keep growing.
  // Steps of 1/2000 of the corner radius resolve a fold within the frame;
  // the walk stops at 4 x the corner radius (a strong barrel lens maps that
  // far in; beyond it the map is outside any real lens's range).
  const int steps = 8000;
  const double dr = corner / 2000;
  for (int i = 1; i <= steps; ++i) {
    const double r = i * dr;
    if (radial(r) >= corner) return;
    if (!(slope(r) > 0)) {
      std::ostringstream s;
      s << "distortion folds back inside the image (k1=" << k1 << ", k2=" << k2
        << ", k3=" << k3 << "): the radial map peaks at "
        << std::lround(radial(r) * camera.fx) << " px from the centre, "
        << "before the farthest corner at " << std::lround(corner * camera.fx)
        << " px; not a lens model that undistorts uniquely";
      ThrowInputError(what, s.str());
    }
  }
  ThrowInputError(what,
                  "distortion maps no radius within 4x the image's onto its "
                  "farthest corner: not a usable lens model");
}

}  // namespace coplanar
