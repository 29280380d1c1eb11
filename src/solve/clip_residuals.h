#pragma once
// The clip model's parameter blocks and residuals (clip_model.h), templated
// for Ceres' automatic differentiation. Every residual is in units of its
// sd, so the cost is a negative log-posterior and the inverse of J^T J is
// the posterior covariance.
//
// Blocks, per leg: a frame block per frame (kFrameSize: the plane's normal
// n_u = (nx, ny, 1), the hip in the camera frame (the plane passes through
// it: turning the plane leaves the hip where it is, which the in-plane
// coordinates of an earlier version did not, and the fit crept along that
// curved valley), the thigh's and shank's in-plane angles), a clip block
// (kClipSize: the link lengths and the three markers' offsets along the
// plane's unit normal), and one pelvis width for the clip.
#include <ceres/ceres.h>

#include <Eigen/Core>
#include <cmath>

#include "coplanar/core/camera.h"
#include "projection.h"

namespace coplanar::clip {

// nx, ny, the hip (x, y, z), theta_thigh, theta_shank, and the frame's
// deviation of the thigh's and shank's marker-to-marker lengths from the
// clip's (skin motion).
constexpr int kFrameSize = 9;
// L_thigh, L_shank, offset_waist/knee/ankle along the normal, and the knee
// marker's in-plane offset from the knee's flexion axis (along the thigh,
// across it), rigid with the thigh.
constexpr int kClipSize = 7;
constexpr int kJoints = 3;  // waist, knee, ankle

// The plane's unit normal, its distance from the camera centre, its
// in-plane frame (e1 horizontal in the plane, e2 = n x e1) and the foot of
// the perpendicular from the camera centre (the in-plane origin).
template <typename T>
struct PlaneFrameT {
  T n[3], e1[3], e2[3], origin[3], distance;
  // A frame block: the plane through the hip (f[2..4]) with n_u = (f[0],
  // f[1], 1).
  explicit PlaneFrameT(const T* f)
      : PlaneFrameT(f[0], f[1], f[0] * f[2] + f[1] * f[3] + f[4]) {}
  PlaneFrameT(const T& nx, const T& ny, const T& c) {
    using std::sqrt;
    const T s2 = nx * nx + ny * ny + 1.0;
    const T s = sqrt(s2);
    n[0] = nx / s;
    n[1] = ny / s;
    n[2] = T(1.0) / s;
    distance = c / s;
    origin[0] = c * nx / s2;
    origin[1] = c * ny / s2;
    origin[2] = c / s2;
    const T q = sqrt(1.0 + nx * nx);
    e1[0] = T(1.0) / q;
    e1[1] = T(0.0);
    e1[2] = -nx / q;
    e2[0] = n[1] * e1[2] - n[2] * e1[1];
    e2[1] = n[2] * e1[0] - n[0] * e1[2];
    e2[2] = n[0] * e1[1] - n[1] * e1[0];
  }
};

// The hip (joint centre, on the plane), camera frame: its own parameters
// (the plane passes through it, so turning the plane leaves it in place).
template <typename T>
void Hip(const PlaneFrameT<T>& /*p*/, const T* f, T* hip) {
  for (int i = 0; i < 3; ++i) {
    hip[i] = f[2 + i];
  }
}

// The three markers (joint centres in the plane plus each marker's offset
// along the normal), camera frame: markers[3 * joint + axis].
// Only the first `joints` markers are written (a residual of one marker
// needs no more).
template <typename T>
void Markers(const T* f, const T* clip, T* markers, int joints = kJoints) {
  using std::cos;
  using std::sin;
  const PlaneFrameT<T> p(f);
  T joint[3];
  Hip(p, f, joint);
  for (int j = 0; j < joints; ++j) {
    T in_plane[3] = {T(0.0), T(0.0), T(0.0)};
    if (j > 0) {
      const T length = clip[j - 1] + f[6 + j];
      const T ca = cos(f[4 + j]), sa = sin(f[4 + j]);
      for (int i = 0; i < 3; ++i) {
        joint[i] += length * (ca * p.e1[i] + sa * p.e2[i]);
      }
      if (j == 1) {
        // The knee marker sits on the femur's epicondyle, off the flexion
        // axis: rigid with the thigh, so its distance to the ankle marker
        // changes with flexion.
        for (int i = 0; i < 3; ++i) {
          in_plane[i] = clip[5] * (ca * p.e1[i] + sa * p.e2[i]) +
                        clip[6] * (ca * p.e2[i] - sa * p.e1[i]);
        }
      }
    }
    for (int i = 0; i < 3; ++i) {
      markers[3 * j + i] = joint[i] + in_plane[i] + clip[2 + j] * p.n[i];
    }
  }
}

// A detected marker's pixel against the model's, in pixel sds.
struct Reprojection {
  Reprojection(const Camera* camera, int joint, Eigen::Vector2d pixel,
               double sd_px)
      : camera(camera), joint(joint), pixel(pixel), sd_px(sd_px) {}
  template <typename T>
  bool operator()(const T* f, const T* clip, T* residual) const {
    T markers[3 * kJoints];
    Markers(f, clip, markers, joint + 1);
    const T* X = markers + 3 * joint;
    if (!(X[2] > T(1e-9))) return false;  // behind the camera: infeasible
    T uv[2];
    Project(*camera, X[0], X[1], X[2], uv);
    residual[0] = (uv[0] - pixel.x()) / sd_px;
    residual[1] = (uv[1] - pixel.y()) / sd_px;
    return true;
  }
  const Camera* camera;
  int joint;
  Eigen::Vector2d pixel;
  double sd_px;
};

// Central second difference over three frames at times t0 < t1 < t2.
struct SecondDifference {
  double w0, w1, w2;  // acceleration = w0 x0 + w1 x1 + w2 x2
  SecondDifference(double t0, double t1, double t2) {
    const double d1 = t1 - t0, d2 = t2 - t1, s = 0.5 * (d1 + d2);
    w0 = 1.0 / (d1 * s);
    w2 = 1.0 / (d2 * s);
    w1 = -w0 - w2;
  }
  template <typename T>
  T operator()(const T& x0, const T& x1, const T& x2) const {
    return w0 * x0 + w1 * x1 + w2 * x2;
  }
};

// The thigh's and shank's angular accelerations, in their sd.
struct AngleAcceleration {
  AngleAcceleration(SecondDifference d, double thigh_sd, double shank_sd)
      : d(d), sd{thigh_sd, shank_sd} {}
  template <typename T>
  bool operator()(const T* f0, const T* f1, const T* f2, T* residual) const {
    for (int k = 0; k < 2; ++k) {
      residual[k] = d(f0[5 + k], f1[5 + k], f2[5 + k]) / sd[k];
    }
    return true;
  }
  SecondDifference d;
  double sd[2];  // thigh, shank: rad/s^2
};

// The hip's acceleration in 3D, in its sd.
struct HipAcceleration {
  HipAcceleration(SecondDifference d, double sd) : d(d), sd(sd) {}
  template <typename T>
  bool operator()(const T* f0, const T* f1, const T* f2, T* residual) const {
    T h0[3], h1[3], h2[3];
    Hip(PlaneFrameT<T>(f0), f0, h0);
    Hip(PlaneFrameT<T>(f1), f1, h1);
    Hip(PlaneFrameT<T>(f2), f2, h2);
    for (int i = 0; i < 3; ++i) residual[i] = d(h0[i], h1[i], h2[i]) / sd;
    return true;
  }
  SecondDifference d;
  double sd;  // output units / s^2
};

// The plane's change between consecutive frames: its normal's turn
// (radians) and its shift along the normal, each over its rate's sd times
// the frame interval.
struct PlaneStep {
  PlaneStep(double turn_sd_rad, double shift_sd)
      : turn_sd_rad(turn_sd_rad), shift_sd(shift_sd) {}
  template <typename T>
  bool operator()(const T* f0, const T* f1, T* residual) const {
    const PlaneFrameT<T> p0(f0), p1(f1);
    for (int i = 0; i < 3; ++i) residual[i] = (p1.n[i] - p0.n[i]) / turn_sd_rad;
    residual[3] = (p1.distance - p0.distance) / shift_sd;
    return true;
  }
  double turn_sd_rad;  // radians per frame interval
  double shift_sd;     // output units per frame interval
};

// The frame's link-length deviations (markers on the skin move over the
// bone: soft-tissue artefact), prior 0.
struct LengthDeviation {
  explicit LengthDeviation(double sd) : sd(sd) {}
  template <typename T>
  bool operator()(const T* f, T* residual) const {
    residual[0] = f[7] / sd;
    residual[1] = f[8] / sd;
    return true;
  }
  double sd;  // output units
};

// The markers' offsets from the plane, prior 0.
struct OffsetPrior {
  explicit OffsetPrior(double sd) : sd(sd) {}
  template <typename T>
  bool operator()(const T* clip, T* residual) const {
    for (int j = 0; j < kJoints; ++j) residual[j] = clip[2 + j] / sd;
    return true;
  }
  double sd;  // output units
};

// The knee marker's in-plane offset from the flexion axis, prior 0.
struct KneeMarkerPrior {
  explicit KneeMarkerPrior(double sd) : sd(sd) {}
  template <typename T>
  bool operator()(const T* clip, T* residual) const {
    residual[0] = clip[5] / sd;
    residual[1] = clip[6] / sd;
    return true;
  }
  double sd;  // output units
};

// The pelvis: the second leg's hip lies `width` along the legs' mean unit
// normal from the first leg's hip.
struct Pelvis {
  explicit Pelvis(double sd) : sd(sd) {}
  template <typename T>
  bool operator()(const T* f0, const T* f1, const T* width, T* residual) const {
    using std::sqrt;
    const PlaneFrameT<T> p0(f0), p1(f1);
    T h0[3], h1[3], m[3];
    Hip(p0, f0, h0);
    Hip(p1, f1, h1);
    for (int i = 0; i < 3; ++i) m[i] = p0.n[i] + p1.n[i];
    const T norm = sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);
    for (int i = 0; i < 3; ++i) {
      residual[i] = (h1[i] - h0[i] - width[0] * m[i] / norm) / sd;
    }
    return true;
  }
  double sd;  // output units
};

// The two legs' links equally long: thighs and shanks, each in its sd.
struct EqualLinks {
  explicit EqualLinks(double sd) : sd(sd) {}
  template <typename T>
  bool operator()(const T* c0, const T* c1, T* residual) const {
    residual[0] = (c0[0] - c1[0]) / sd;
    residual[1] = (c0[1] - c1[1]) / sd;
    return true;
  }
  double sd;  // output units
};

// The pelvis width (from the first leg's hip to the second's along the
// planes' mean normal; its sign says which leg is nearer the camera) near
// an anthropometric width.
struct PelvisWidth {
  PelvisWidth(double sign, double width, double sd)
      : sign(sign), width(width), sd(sd) {}
  template <typename T>
  bool operator()(const T* w, T* residual) const {
    residual[0] = (sign * w[0] - width) / sd;
    return true;
  }
  double sign;   // +1 or -1
  double width;  // output units
  double sd;     // output units
};

// The shank's length over the thigh's near an anthropometric ratio.
struct LinkRatio {
  LinkRatio(double ratio, double sd) : ratio(ratio), sd(sd) {}
  template <typename T>
  bool operator()(const T* clip, T* residual) const {
    residual[0] = (clip[1] / clip[0] - ratio) / sd;
    return true;
  }
  double ratio;  // shank / thigh
  double sd;     // of the ratio
};

// The unit of the clip (monocular: only the scale's product with depth is
// seen): the legs' mean thigh stays `thigh` long.
struct ScaleGauge {
  ScaleGauge(double thigh, int legs, double sd)
      : thigh(thigh), legs(legs), sd(sd) {}
  template <typename T>
  bool operator()(T const* const* clips, T* residual) const {
    using std::sqrt;
    T sum(0.0);
    for (int i = 0; i < legs; ++i) {
      // The waist-to-knee *marker* distance (the knee marker sits off the
      // flexion axis): the unit the windows and --thigh-length use.
      const T along = clips[i][0] + clips[i][5];
      sum += sqrt(along * along + clips[i][6] * clips[i][6]);
    }
    residual[0] = (sum / double(legs) - thigh) / sd;
    return true;
  }
  double thigh;
  int legs;
  double sd;
};

}  // namespace coplanar::clip
