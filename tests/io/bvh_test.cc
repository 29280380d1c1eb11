#include "coplanar/io/bvh.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "coplanar/core/error.h"
#include "io/io_test_util.h"
#include "test_util.h"

namespace coplanar {
namespace {

// A minimal BVH reader and forward kinematics: joints with OFFSET and
// CHANNELS (positions add to the offset; rotations in the listed order,
// R = R1 R2 R3), End Sites, MOTION.
struct BvhJoint {
  std::string name;
  int parent = -1;
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
  std::vector<std::string> channels;
};

struct Bvh {
  std::vector<BvhJoint> joints;
  int frames = 0;
  double frame_time = 0;
  std::vector<std::vector<double>> motion;
  // Global joint positions of one frame.
  std::map<std::string, Eigen::Vector3d> Positions(int f) const {
    std::map<std::string, Eigen::Vector3d> out;
    std::vector<Eigen::Matrix3d> rot(joints.size());
    std::vector<Eigen::Vector3d> pos(joints.size());
    size_t c = 0;
    for (size_t j = 0; j < joints.size(); ++j) {
      Eigen::Vector3d local = joints[j].offset;
      Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
      for (const std::string& ch : joints[j].channels) {
        const double v = motion[f][c++];
        const double a = v * M_PI / 180;
        if (ch == "Xposition") local.x() += v;
        if (ch == "Yposition") local.y() += v;
        if (ch == "Zposition") local.z() += v;
        if (ch == "Xrotation")
          r = r * Eigen::AngleAxisd(a, Eigen::Vector3d::UnitX());
        if (ch == "Yrotation")
          r = r * Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY());
        if (ch == "Zrotation")
          r = r * Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ());
      }
      const int p = joints[j].parent;
      pos[j] = p < 0 ? local : pos[p] + rot[p] * local;
      rot[j] = p < 0 ? r : rot[p] * r;
      out[joints[j].name] = pos[j];
    }
    return out;
  }
};

Bvh ParseBvh(const std::string& path) {
  std::ifstream in(path);
  Bvh b;
  std::string word;
  std::vector<int> stack;
  bool end_site = false;
  in >> word;
  EXPECT_EQ(word, "HIERARCHY");
  while (in >> word) {
    if (word == "ROOT" || word == "JOINT") {
      BvhJoint j;
      in >> j.name;
      j.parent = stack.empty() ? -1 : stack.back();
      b.joints.push_back(j);
      stack.push_back(static_cast<int>(b.joints.size()) - 1);
    } else if (word == "End") {
      in >> word;  // Site
      end_site = true;
    } else if (word == "OFFSET") {
      Eigen::Vector3d o;
      in >> o.x() >> o.y() >> o.z();
      if (!end_site) b.joints[stack.back()].offset = o;
    } else if (word == "CHANNELS") {
      int n;
      in >> n;
      for (int k = 0; k < n; ++k) {
        in >> word;
        b.joints[stack.back()].channels.push_back(word);
      }
    } else if (word == "}") {
      if (end_site) {
        end_site = false;
      } else {
        stack.pop_back();
      }
    } else if (word == "MOTION") {
      break;
    }
  }
  in >> word >> b.frames;              // Frames:
  in >> word >> word >> b.frame_time;  // Frame Time:
  size_t channels = 0;
  for (const BvhJoint& j : b.joints) channels += j.channels.size();
  for (int f = 0; f < b.frames; ++f) {
    std::vector<double> row(channels);
    for (double& v : row) in >> v;
    b.motion.push_back(row);
  }
  EXPECT_TRUE(static_cast<bool>(in)) << "motion shorter than declared";
  return b;
}

TEST(WriteBvh, JointPositionsRecomputedFromTheFileMatchThePoints) {
  const double fps = 50;
  Trajectories3D t = testing::MakeWorldWalk(40, fps);
  t.Find("left", "knee")->world[7] = Eigen::Vector3d::Constant(NAN);  // a gap
  testing::TempDir dir("bvh");
  BvhOptions o;
  o.frame_time_s = 1 / fps;
  WriteBvh(dir / "legs.bvh", t, o);
  const Bvh b = ParseBvh(dir / "legs.bvh");
  ASSERT_EQ(b.frames, 40);
  EXPECT_NEAR(b.frame_time, 0.02, 1e-9);
  ASSERT_EQ(b.joints.size(), 7u);  // pelvis, 2 x (hip, knee, ankle)
  EXPECT_EQ(b.joints[1].name, "R_Hip");
  EXPECT_EQ(b.joints[6].name, "L_Ankle");
  const double thigh = 0.44;
  double worst = 0;
  for (int f = 0; f < 40; ++f) {
    const auto p = b.Positions(f);
    for (const std::string leg : {"right", "left"}) {
      const std::string prefix = leg == "right" ? "R_" : "L_";
      if (leg == "left" && f == 7)
        continue;  // the gap holds a neighbour's pose
      for (const auto& [joint, name] : std::map<std::string, std::string>{
               {"waist", "Hip"}, {"knee", "Knee"}, {"ankle", "Ankle"}}) {
        const Eigen::Vector3d want = t.Find(leg, joint)->world[f];
        const double err = (p.at(prefix + name) - want).norm();
        worst = std::max(worst, err);
        EXPECT_LT(err, 1e-3 * thigh) << leg << " " << joint << " frame " << f;
      }
    }
  }
  std::printf("[bvh] worst joint error %.2e thighs\n", worst / thigh);
}

TEST(WriteBvh, NoCompleteLegIsAnInputError) {
  Trajectories3D t = testing::MakeWalk(5);  // no world points
  testing::TempDir dir("bvh");
  EXPECT_THROW(WriteBvh(dir / "x.bvh", t), InputError);
}

}  // namespace
}  // namespace coplanar
