// The walker as image-space primitives (shared by truth visibility and the
// renderer, so "visible" means exactly what is drawn), and the renderer.
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>
#include <sstream>

#include "coplanar/core/error.h"
#include "synth_internal.h"

namespace coplanar::synth_internal {
namespace {

// Body part sizes (radii, metres) and colours (BGR).
constexpr double kThighRadiusHip = 0.075, kThighRadiusKnee = 0.055;
constexpr double kShankRadiusKnee = 0.052, kShankRadiusAnkle = 0.040;
constexpr double kFootRadiusHeel = 0.036, kFootRadiusToe = 0.028;
constexpr double kTorsoHalfWidth = 0.17, kTorsoHalfDepth = 0.11;
constexpr double kTorsoBottomAboveHip = 0.07;
constexpr double kHeadRadius = 0.11;
constexpr double kUpperArmRadius = 0.045, kElbowRadius = 0.038;
constexpr double kHandRadius = 0.04;
const cv::Scalar kTrousers(88, 66, 52);
const cv::Scalar kShoes(34, 32, 30);
const cv::Scalar kShirt(168, 122, 74);
const cv::Scalar kSkin(122, 150, 196);

Eigen::Vector2d Project(const Camera& camera, const Eigen::Vector3d& p) {
  return camera.PixelFromCamera(p);
}

double Focal(const Camera& camera) { return 0.5 * (camera.fx + camera.fy); }

Prim Capsule(const Camera& camera, const Eigen::Vector3d& a,
             const Eigen::Vector3d& b, double ra_m, double rb_m,
             const cv::Scalar& colour, int leg) {
  Prim p;
  p.kind = Prim::Kind::kCapsule;
  p.a = Project(camera, a);
  p.b = Project(camera, b);
  p.ra = Focal(camera) * ra_m / std::max(a.z(), 1e-3);
  p.rb = Focal(camera) * rb_m / std::max(b.z(), 1e-3);
  p.colour = colour;
  p.leg = leg;
  return p;
}

double Cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

double SegmentDistance(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                       const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  double t = len2 > 0 ? (p - a).dot(ab) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return (a + t * ab - p).norm();
}

}  // namespace

Clutter ParseClutter(const std::string& text) {
  Clutter c;
  std::stringstream s(text);
  std::string item;
  while (std::getline(s, item, ',')) {
    item.erase(0, item.find_first_not_of(' '));
    item.erase(item.find_last_not_of(' ') + 1);
    if (item.empty() || item == "none") continue;
    if (item == "all") {
      c.poster = c.shirt = c.floor = c.sticker = true;
    } else if (item == "poster") {
      c.poster = true;
    } else if (item == "shirt") {
      c.shirt = true;
    } else if (item == "floor") {
      c.floor = true;
    } else if (item == "sticker") {
      c.sticker = true;
    } else {
      throw InputError("clutter: unknown item '" + item +
                       "' (use poster,shirt,floor,sticker, all or none)");
    }
  }
  return c;
}

std::vector<Prim> BuildScene(const SynthPose& pose, const Camera& camera,
                             const SynthOptions& options,
                             const std::vector<std::pair<int, int>>& markers,
                             bool shirt_print) {
  std::vector<Prim> prims;
  prims.reserve(24);
  const int num_legs = static_cast<int>(pose.legs.size());
  // Legs far to near by hip depth.
  std::vector<int> order(num_legs);
  for (int i = 0; i < num_legs; ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    return pose.legs[a].hip.z() > pose.legs[b].hip.z();
  });
  auto add_leg = [&](int leg, bool far) {
    const SynthPose::Leg& l = pose.legs[leg];
    const double shade = far ? 0.78 : 1.0;
    const cv::Scalar trousers = kTrousers * shade, shoes = kShoes * shade;
    prims.push_back(Capsule(camera, l.hip, l.knee, kThighRadiusHip,
                            kThighRadiusKnee, trousers, leg));
    prims.push_back(Capsule(camera, l.knee, l.ankle, kShankRadiusKnee,
                            kShankRadiusAnkle, trousers, leg));
    prims.push_back(Capsule(camera, l.heel, l.toe, kFootRadiusHeel,
                            kFootRadiusToe, shoes, leg));
    for (size_t m = 0; m < markers.size(); ++m) {
      if (markers[m].first != leg) continue;
      const int joint = markers[m].second;
      const Eigen::Vector3d& p = joint == 0   ? l.hip
                                 : joint == 1 ? l.knee
                                              : l.ankle;
      Prim d;
      d.kind = Prim::Kind::kMarker;
      d.a = p.z() > 1e-3 ? Project(camera, p)
                         : Eigen::Vector2d(std::nan(""), std::nan(""));
      d.ra = Focal(camera) * options.marker_radius_m / std::max(p.z(), 1e-3);
      d.marker = static_cast<int>(m);
      d.leg = leg;
      prims.push_back(d);
    }
  };
  auto add_body = [&]() {
    const Eigen::Vector3d up = (pose.torso_top - pose.pelvis).normalized();
    const Eigen::Vector3d r = pose.walker_right, f = pose.walker_forward;
    const Eigen::Vector3d bottom = pose.pelvis + kTorsoBottomAboveHip * up;
    std::vector<cv::Point2f> pts;
    for (const Eigen::Vector3d& level : {bottom, pose.torso_top}) {
      for (double sr : {-1.0, 1.0}) {
        for (double sf : {-1.0, 1.0}) {
          const Eigen::Vector3d c =
              level + sr * kTorsoHalfWidth * r + sf * kTorsoHalfDepth * f;
          const Eigen::Vector2d q = Project(camera, c);
          pts.emplace_back(static_cast<float>(q.x()),
                           static_cast<float>(q.y()));
        }
      }
    }
    std::vector<cv::Point2f> hull;
    cv::convexHull(pts, hull);
    Prim torso;
    torso.kind = Prim::Kind::kPolygon;
    for (const cv::Point2f& h : hull) torso.polygon.emplace_back(h.x, h.y);
    torso.colour = kShirt;
    prims.push_back(torso);
    Prim head;
    head.kind = Prim::Kind::kDisc;
    head.a = Project(camera, pose.head);
    head.ra = Focal(camera) * kHeadRadius / std::max(pose.head.z(), 1e-3);
    head.colour = kSkin;
    prims.push_back(head);
    if (shirt_print) {
      // A marker-coloured print on the side of the shirt facing the camera.
      const Eigen::Vector3d centre = 0.5 * (bottom + pose.torso_top);
      const Eigen::Vector3d to_camera = -centre.normalized();
      const Eigen::Vector3d face =
          (r.dot(to_camera) > 0 ? 1.0 : -1.0) * kTorsoHalfWidth * r;
      const Eigen::Vector3d c = centre + 0.9 * face + 0.05 * up;
      const auto& legs = options.markers.legs;
      Prim spot;
      spot.kind = Prim::Kind::kDisc;
      spot.a = Project(camera, c);
      spot.ra = Focal(camera) * 0.03 / std::max(c.z(), 1e-3);
      const LegMarkers& m = legs.size() > 1 ? legs[1] : legs[0];
      spot.colour = cv::Scalar(m.paint_b, m.paint_g, m.paint_r);
      prims.push_back(spot);
      Prim stripe = Capsule(
          camera, c - 0.12 * up + 0.06 * f, c - 0.12 * up - 0.06 * f, 0.012,
          0.012, cv::Scalar(legs[0].paint_b, legs[0].paint_g, legs[0].paint_r),
          -1);
      prims.push_back(stripe);
    }
  };
  // Arms: the far one behind the torso, the near one in front of all.
  int near_arm = -1;
  if (pose.arms.size() == 2) {
    near_arm = pose.arms[0].shoulder.z() < pose.arms[1].shoulder.z() ? 0 : 1;
  }
  auto add_arm = [&](int side, bool far) {
    const SynthPose::Arm& a = pose.arms[side];
    const double shade = far ? 0.78 : 1.0;
    prims.push_back(Capsule(camera, a.shoulder, a.elbow, kUpperArmRadius,
                            kElbowRadius, kShirt * shade, -1));
    prims.push_back(Capsule(camera, a.elbow, a.hand, kElbowRadius, kHandRadius,
                            kSkin * shade, -1));
  };
  for (int k = 0; k < num_legs; ++k) {
    if (k == num_legs / 2) {
      if (near_arm >= 0) add_arm(1 - near_arm, true);
      add_body();
    }
    add_leg(order[k], k < num_legs / 2);
  }
  if (num_legs < 2) add_body();
  if (near_arm >= 0) add_arm(near_arm, false);
  return prims;
}

bool Overlaps(const Prim& prim, const Eigen::Vector2d& c, double radius,
              double margin) {
  const double reach = radius + margin;
  switch (prim.kind) {
    case Prim::Kind::kDisc:
    case Prim::Kind::kMarker:
      return (c - prim.a).norm() < reach + prim.ra;
    case Prim::Kind::kCapsule: {
      if ((c - prim.a).norm() < reach + prim.ra) return true;
      if ((c - prim.b).norm() < reach + prim.rb) return true;
      const Eigen::Vector2d ab = prim.b - prim.a;
      const double len2 = ab.squaredNorm();
      if (len2 <= 0) return false;
      const double t = (c - prim.a).dot(ab) / len2;
      if (t < 0 || t > 1) return false;
      const double perp = (prim.a + t * ab - c).norm();
      return perp < reach + prim.ra + t * (prim.rb - prim.ra);
    }
    case Prim::Kind::kPolygon: {
      const auto& poly = prim.polygon;
      const size_t n = poly.size();
      if (n < 3) return false;
      bool inside = true;
      double orientation = 0;
      for (size_t i = 0; i < n; ++i) {
        const double cr = Cross(poly[(i + 1) % n] - poly[i], c - poly[i]);
        if (orientation == 0) orientation = cr;
        if (cr * orientation < 0) inside = false;
      }
      if (inside) return true;
      for (size_t i = 0; i < n; ++i) {
        if (SegmentDistance(c, poly[i], poly[(i + 1) % n]) < reach) return true;
      }
      return false;
    }
  }
  return false;
}

Eigen::Vector4d Bounds(const Prim& prim) {
  switch (prim.kind) {
    case Prim::Kind::kDisc:
    case Prim::Kind::kMarker:
      return {prim.a.x() - prim.ra, prim.a.y() - prim.ra, prim.a.x() + prim.ra,
              prim.a.y() + prim.ra};
    case Prim::Kind::kCapsule:
      return {std::min(prim.a.x() - prim.ra, prim.b.x() - prim.rb),
              std::min(prim.a.y() - prim.ra, prim.b.y() - prim.rb),
              std::max(prim.a.x() + prim.ra, prim.b.x() + prim.rb),
              std::max(prim.a.y() + prim.ra, prim.b.y() + prim.rb)};
    case Prim::Kind::kPolygon: {
      Eigen::Vector4d b(1e18, 1e18, -1e18, -1e18);
      for (const auto& p : prim.polygon) {
        b[0] = std::min(b[0], p.x()), b[1] = std::min(b[1], p.y());
        b[2] = std::max(b[2], p.x()), b[3] = std::max(b[3], p.y());
      }
      return b;
    }
  }
  return {0, 0, 0, 0};
}

}  // namespace coplanar::synth_internal
