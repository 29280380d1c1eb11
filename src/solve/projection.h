#pragma once
// Pixel of a camera-frame point through the full distortion model
// (Camera::PixelFromNormalised), written for any scalar type so that the
// refinement and the clip model can differentiate it automatically.
#include "coplanar/core/camera.h"

namespace coplanar {

template <typename T>
void Project(const Camera& c, const T& X, const T& Y, const T& Z, T* uv) {
  const T x = X / Z, y = Y / Z;
  if (!c.HasDistortion()) {
    uv[0] = c.fx * x + c.cx;
    uv[1] = c.fy * y + c.cy;
    return;
  }
  const double k1 = c.distortion[0], k2 = c.distortion[1], p1 = c.distortion[2],
               p2 = c.distortion[3], k3 = c.distortion[4];
  const T r2 = x * x + y * y;
  const T radial = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
  const T xd = x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x);
  const T yd = y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y;
  uv[0] = c.fx * xd + c.cx;
  uv[1] = c.fy * yd + c.cy;
}

}  // namespace coplanar
