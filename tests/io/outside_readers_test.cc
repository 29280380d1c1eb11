// The exports read by the field's own tools, not by our parsers: legs.bvh
// in Blender (its BVH importer, through tests/io/blender_bvh_positions.py)
// and in Assimp (`assimp info`). Both come from Debian (scripts/setup).
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "coplanar/io/bvh.h"
#include "io/io_test_util.h"
#include "test_util.h"

namespace coplanar {
namespace {

bool Installed(const std::string& program) {
  return testing::RunShell("command -v " + program + " >/dev/null").exit_code ==
         0;
}

// Bone heads as Blender's importer placed them: [frame][bone] -> point.
struct BlenderPose {
  std::vector<std::map<std::string, Eigen::Vector3d>> frames;
  double fps = NAN;
};

BlenderPose ReadBlenderCsv(const std::string& path) {
  BlenderPose pose;
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream s(line);
    if (line.rfind("# fps", 0) == 0) {
      std::string hash, key;
      s >> hash >> key >> pose.fps;
      continue;
    }
    size_t frame;
    std::string bone;
    Eigen::Vector3d p;
    s >> frame >> bone >> p.x() >> p.y() >> p.z();
    if (pose.frames.size() <= frame) pose.frames.resize(frame + 1);
    pose.frames[frame][bone] = p;
  }
  return pose;
}

TEST(BvhInBlender, TheImportedBonesSitOnThePoints) {
  ASSERT_TRUE(Installed("blender")) << "blender: scripts/setup installs it";
  const int frames = 40;
  const double fps = 50;
  const Trajectories3D t = testing::MakeWorldWalk(frames, fps);
  testing::TempDir dir("bvh-blender");
  BvhOptions o;
  o.frame_time_s = 1 / fps;
  WriteBvh(dir / "legs.bvh", t, o);
  const auto run = testing::RunShell(
      "blender -b --factory-startup --python-exit-code 3 --python '" +
      std::string(COPLANAR_TEST_SOURCE_DIR) +
      "/io/blender_bvh_positions.py' -- '" + dir / "legs.bvh" + "' '" +
      dir / "bones.csv" + "'");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const BlenderPose pose = ReadBlenderCsv(dir / "bones.csv");
  ASSERT_EQ(static_cast<int>(pose.frames.size()), frames);
  EXPECT_NEAR(pose.fps, fps, 1e-3);
  // Blender's importer turns the BVH's y-up frame into its z-up one:
  // (x, y, z) -> (x, -z, y).
  const double thigh = 0.44;
  double worst = 0;
  for (int f = 0; f < frames; ++f) {
    for (const std::string leg : {"right", "left"}) {
      const std::string prefix = leg == "right" ? "R_" : "L_";
      for (const auto& [joint, bone] : std::map<std::string, std::string>{
               {"waist", "Hip"}, {"knee", "Knee"}, {"ankle", "Ankle"}}) {
        const Eigen::Vector3d w = t.Find(leg, joint)->world[f];
        const Eigen::Vector3d want(w.x(), -w.z(), w.y());
        ASSERT_TRUE(pose.frames[f].count(prefix + bone)) << prefix + bone;
        const double err = (pose.frames[f].at(prefix + bone) - want).norm();
        worst = std::max(worst, err);
        EXPECT_LT(err, 1e-3 * thigh) << leg << " " << joint << " frame " << f;
      }
    }
  }
  std::printf("[blender] worst joint error %.2e thighs\n", worst / thigh);
}

TEST(BvhInAssimp, ImportsTheSkeletonAndOneAnimationOfEveryJoint) {
  ASSERT_TRUE(Installed("assimp"))
      << "assimp: scripts/setup installs assimp-utils";
  const Trajectories3D t = testing::MakeWorldWalk(30, 30);
  testing::TempDir dir("bvh-assimp");
  WriteBvh(dir / "legs.bvh", t, BvhOptions{});
  const auto run = testing::RunShell("assimp info '" + dir / "legs.bvh" + "'");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  auto count = [&](const std::string& key) {
    const size_t at = run.output.find(key);
    if (at == std::string::npos) return -1;
    return std::atoi(run.output.c_str() + at + key.size());
  };
  // Pelvis, 2 x (hip, knee, ankle), and each ankle's End Site.
  EXPECT_EQ(count("Nodes:"), 9) << run.output;
  EXPECT_EQ(count("Animations:"), 1) << run.output;
  EXPECT_EQ(count("Animation Channels:"), 7) << run.output;
  EXPECT_NE(run.output.find("L_Ankle"), std::string::npos) << run.output;
}

}  // namespace
}  // namespace coplanar
