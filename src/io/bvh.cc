#include "coplanar/io/bvh.h"

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>

#include "coplanar/core/error.h"
#include "coplanar/core/output_dir.h"

namespace coplanar {

void BvhOptions::Check() const {
  if (!(frame_time_s > 0) || !std::isfinite(frame_time_s)) {
    ThrowBadOption("BvhOptions.frame_time_s", frame_time_s, "must be > 0 s");
  }
  if (!(foot_per_shank > 0)) {
    ThrowBadOption("BvhOptions.foot_per_shank", foot_per_shank, "must be > 0");
  }
}

namespace {

struct Leg {
  std::string name;  // "R", "L", or the leg's name
  const JointTrajectory *waist, *knee, *ankle;
  double thigh = 0, shank = 0;
};

const Eigen::Vector3d& At(const JointTrajectory* j, int i) {
  static const Eigen::Vector3d none = Eigen::Vector3d::Constant(NAN);
  return j->world.size() > static_cast<size_t>(i) ? j->world[i] : none;
}

// Global orientation of a bone that points along -y at rest: -y goes to
// `direction`, z as near the world z as possible.
Eigen::Matrix3d BoneFrame(const Eigen::Vector3d& direction) {
  const Eigen::Vector3d y = -direction.normalized();
  Eigen::Vector3d z = Eigen::Vector3d::UnitZ() - y.z() * y;
  if (z.norm() < 1e-9) z = Eigen::Vector3d::UnitX() - y.x() * y;
  z.normalize();
  Eigen::Matrix3d r;
  r.col(0) = y.cross(z);
  r.col(1) = y;
  r.col(2) = z;
  return r;
}

// Zrotation Xrotation Yrotation in degrees: R = Rz Rx Ry.
Eigen::Vector3d EulerZxyDeg(const Eigen::Matrix3d& r) {
  return r.eulerAngles(2, 0, 1) * (180.0 / M_PI);
}

std::string Num(double v) {
  char b[32];
  std::snprintf(b, sizeof(b), "%.6f", v);
  return b;
}

// Nine decimals: readers take the frame rate as 1 / frame time, and six
// would make 30 fps 30.0003 (29.97 fps 29.9700 instead of 29.9700030).
std::string FrameTime(double seconds) {
  char b[32];
  std::snprintf(b, sizeof(b), "%.9f", seconds);
  return b;
}

double MeanLength(const JointTrajectory* a, const JointTrajectory* b, int n) {
  double sum = 0;
  int count = 0;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d d = At(b, i) - At(a, i);
    if (d.allFinite()) sum += d.norm(), ++count;
  }
  return count ? sum / count : NAN;
}

}  // namespace

void WriteBvh(const std::string& path, const Trajectories3D& t,
              const BvhOptions& options) {
  options.Check();
  const int n = t.num_frames();
  std::vector<Leg> legs;
  for (const std::string& name : t.Legs()) {
    Leg leg;
    leg.name = name == "right" ? "R" : name == "left" ? "L" : name;
    leg.waist = t.Find(name, options.waist);
    leg.knee = t.Find(name, options.knee);
    leg.ankle = t.Find(name, options.ankle);
    if (!leg.waist || !leg.knee || !leg.ankle) continue;
    leg.thigh = MeanLength(leg.waist, leg.knee, n);
    leg.shank = MeanLength(leg.knee, leg.ankle, n);
    if (std::isfinite(leg.thigh) && std::isfinite(leg.shank))
      legs.push_back(leg);
  }
  if (legs.empty())
    ThrowInputError(path, "no leg with all three joints to write");
  OutputFile out(path);
  out << "HIERARCHY\nROOT Pelvis\n{\n  OFFSET 0 0 0\n"
         "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation "
         "Yrotation\n";
  for (const Leg& leg : legs) {
    out << "  JOINT " << leg.name << "_Hip\n  {\n    OFFSET 0 0 0\n"
        << "    CHANNELS 6 Xposition Yposition Zposition Zrotation "
           "Xrotation Yrotation\n"
        << "    JOINT " << leg.name << "_Knee\n    {\n      OFFSET 0 "
        << Num(-leg.thigh) << " 0\n"
        << "      CHANNELS 3 Zrotation Xrotation Yrotation\n"
        << "      JOINT " << leg.name << "_Ankle\n      {\n        OFFSET 0 "
        << Num(-leg.shank) << " 0\n"
        << "        CHANNELS 3 Zrotation Xrotation Yrotation\n"
        << "        End Site\n        {\n          OFFSET "
        << Num(options.foot_per_shank * leg.shank) << " 0 0\n        }\n"
        << "      }\n    }\n  }\n";
  }
  out << "}\nMOTION\nFrames: " << n
      << "\nFrame Time: " << FrameTime(options.frame_time_s) << "\n";
  // A frame is usable for a leg when its three joints are finite; others
  // take the nearest usable frame's pose.
  auto usable = [&](const Leg& leg, int i) {
    return At(leg.waist, i).allFinite() && At(leg.knee, i).allFinite() &&
           At(leg.ankle, i).allFinite();
  };
  std::vector<std::vector<int>> source(legs.size(), std::vector<int>(n, -1));
  for (size_t l = 0; l < legs.size(); ++l) {
    int last = -1;
    for (int i = 0; i < n; ++i) {
      if (usable(legs[l], i)) last = i;
      source[l][i] = last;
    }
    int next = -1;
    for (int i = n - 1; i >= 0; --i) {
      if (usable(legs[l], i)) next = i;
      const int prev = source[l][i];
      if (prev < 0 || (next >= 0 && next - i < i - prev)) source[l][i] = next;
    }
  }
  for (int i = 0; i < n; ++i) {
    // The waists' midpoint of the poses written.
    Eigen::Vector3d pelvis = Eigen::Vector3d::Zero();
    int count = 0;
    for (size_t l = 0; l < legs.size(); ++l) {
      if (source[l][i] >= 0) pelvis += At(legs[l].waist, source[l][i]), ++count;
    }
    if (count) pelvis /= count;
    out << Num(pelvis.x()) << ' ' << Num(pelvis.y()) << ' ' << Num(pelvis.z())
        << " 0 0 0";
    for (size_t l = 0; l < legs.size(); ++l) {
      const int s = source[l][i];
      if (s < 0) {  // a leg never seen: rest pose
        out << " 0 0 0 0 0 0 0 0 0 0 0 0";
        continue;
      }
      const Eigen::Vector3d w = At(legs[l].waist, s), k = At(legs[l].knee, s),
                            a = At(legs[l].ankle, s);
      const Eigen::Matrix3d hip = BoneFrame(k - w), knee = BoneFrame(a - k);
      const Eigen::Vector3d offset = w - pelvis;
      const Eigen::Vector3d e_hip = EulerZxyDeg(hip);
      const Eigen::Vector3d e_knee = EulerZxyDeg(hip.transpose() * knee);
      out << ' ' << Num(offset.x()) << ' ' << Num(offset.y()) << ' '
          << Num(offset.z());
      for (const Eigen::Vector3d& e : {e_hip, e_knee}) {
        out << ' ' << Num(e[0]) << ' ' << Num(e[1]) << ' ' << Num(e[2]);
      }
      out << " 0 0 0";  // ankle: no foot markers, it follows the shank
    }
    out << '\n';
  }
  out.Close();
}

}  // namespace coplanar
