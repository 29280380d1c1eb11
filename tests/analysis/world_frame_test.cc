#include "coplanar/analysis/world_frame.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "analysis/gait_test_util.h"

namespace coplanar {
namespace {

// A camera on the walker's left (world -z), 1.0 m above the floor,
// looking across the walkway (+z) and tilted 10 deg down.
struct SideCamera {
  Eigen::Matrix3d camera_from_world;
  Eigen::Vector3d centre{2.0, 1.0, -3.5};
  explicit SideCamera(double tilt_deg = 10) {
    const double a = tilt_deg * M_PI / 180;
    const Eigen::Vector3d f(0, -std::sin(a), std::cos(a));
    Eigen::Vector3d d = -Eigen::Vector3d::UnitY();
    d = (d - d.dot(f) * f).normalized();
    const Eigen::Vector3d r = d.cross(f);
    camera_from_world.row(0) = r.transpose();
    camera_from_world.row(1) = d.transpose();
    camera_from_world.row(2) = f.transpose();
  }
  Eigen::Vector3d ToCamera(const Eigen::Vector3d& w) const {
    return camera_from_world * (w - centre);
  }
};

TEST(EstimateWorldFrame, RecoversFloorAxesAndCameraPose) {
  testing::HandGait g;
  Trajectories3D t = testing::MakeHandGait(200, 60.0, g);
  const SideCamera cam(10);
  for (JointTrajectory& j : t.joints) {
    for (size_t i = 0; i < j.camera.size(); ++i)
      j.camera[i] = cam.ToCamera(j.world[i]);
  }
  WorldFrameOptions o;
  o.ankle_height = g.ankle_height;
  const WorldFrame f = EstimateWorldFrame(t, o);
  ASSERT_TRUE(f.valid) << f.note;
  const Eigen::Matrix3d est_from_true =
      f.world_from_camera * cam.camera_from_world;
  EXPECT_LT((est_from_true - Eigen::Matrix3d::Identity()).norm(), 1e-6)
      << est_from_true;
  EXPECT_NEAR(f.camera_height, 1.0, 1e-6);
  EXPECT_NEAR(f.camera_tilt_deg, 10.0, 1e-4);
  EXPECT_NEAR(f.camera_roll_deg, 0.0, 1e-4);
  EXPECT_LT(f.floor_rms, 1e-9);
  ApplyWorldFrame(f, &t);
  // Heights match the truth; the origin is on the floor under an ankle.
  for (const JointTrajectory& j : t.joints) {
    for (int i = 0; i < t.num_frames(); ++i) {
      const Eigen::Vector3d truth = testing::HandGaitPoint(
          g, j.leg == "right", j.joint.c_str(), t.time_s[i]);
      ASSERT_NEAR(j.world[i].y(), truth.y(), 1e-6);
    }
  }
}

TEST(EstimateWorldFrame, WalkingTheOtherWayKeepsXForwardAndZRight) {
  testing::HandGait g;
  Trajectories3D t = testing::MakeHandGait(200, 60.0, g);
  // Turn the walk 180 deg about the vertical before the camera sees it.
  const Eigen::Matrix3d turn =
      Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const SideCamera cam(0);
  for (JointTrajectory& j : t.joints) {
    for (size_t i = 0; i < j.camera.size(); ++i) {
      j.camera[i] = cam.ToCamera(turn * j.world[i]);
    }
  }
  const WorldFrame f = EstimateWorldFrame(t);
  ASSERT_TRUE(f.valid);
  const Eigen::Matrix3d est_from_walk =
      f.world_from_camera * cam.camera_from_world * turn;
  EXPECT_LT((est_from_walk - Eigen::Matrix3d::Identity()).norm(), 1e-6);
  ApplyWorldFrame(f, &t);
  // The right leg stays on +z.
  EXPECT_GT(t.Find("right", "ankle")->world[10].z(),
            t.Find("left", "ankle")->world[10].z());
}

TEST(EstimateWorldFrame, TooFewFramesIsNotValid) {
  Trajectories3D t = testing::MakeHandGait(3, 60.0);
  EXPECT_FALSE(EstimateWorldFrame(t).valid);
}

}  // namespace
}  // namespace coplanar
