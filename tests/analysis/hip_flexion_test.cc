#include "coplanar/analysis/hip_flexion.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "analysis/gait_test_util.h"
#include "coplanar/io/c3d.h"
#include "coplanar/io/mot.h"
#include "test_util.h"

namespace coplanar {
namespace {

const Eigen::Vector3d kX = Eigen::Vector3d::UnitX(),
                      kY = Eigen::Vector3d::UnitY();

TEST(HipFlexionDeg, SignedFromTheDownwardVerticalInTheSagittalPlane) {
  const Eigen::Vector3d waist(0, 1, 0);
  const double a = 25 * M_PI / 180;
  // Knee ahead: flexion; behind: extension (negative); sideways: none.
  EXPECT_NEAR(
      HipFlexionDeg(
          waist, waist + Eigen::Vector3d(std::sin(a), -std::cos(a), 0), kX, kY),
      25, 1e-9);
  EXPECT_NEAR(
      HipFlexionDeg(waist,
                    waist + Eigen::Vector3d(-std::sin(a), -std::cos(a), 0.2),
                    kX, kY),
      -25, 1e-9);
  EXPECT_TRUE(std::isnan(
      HipFlexionDeg(waist, waist + Eigen::Vector3d(0.1, -0.1, 0.9), kX, kY)));
  EXPECT_TRUE(std::isnan(HipFlexionDeg(waist, waist, kX, kY)));
  EXPECT_TRUE(
      std::isnan(HipFlexionDeg(waist, Eigen::Vector3d::Constant(NAN), kX, kY)));
}

TEST(AddHipFlexion, HandMadeWalkAndItsMotColumns) {
  const Trajectories3D t = testing::MakeHandGait(120, 60.0);
  AnglesResult angles = ComputeAngles(t);
  AddHipFlexion(t, &angles);
  ASSERT_EQ(angles.legs.size(), 2u);
  for (const LegAngles& leg : angles.legs) {
    const JointTrajectory* w = t.Find(leg.leg, "waist");
    const JointTrajectory* k = t.Find(leg.leg, "knee");
    double lo = 1e9, hi = -1e9;
    for (size_t i = 0; i < leg.hip_flexion_deg.size(); ++i) {
      const Eigen::Vector3d d = k->world[i] - w->world[i];
      ASSERT_NEAR(leg.hip_flexion_deg[i],
                  std::atan2(d.x(), -d.y()) * 180 / M_PI, 1e-9);
      lo = std::min(lo, leg.hip_flexion_deg[i]);
      hi = std::max(hi, leg.hip_flexion_deg[i]);
    }
    EXPECT_GT(hi - lo, 15) << leg.leg;  // the thigh swings
    EXPECT_GT(hi, 15) << leg.leg;       // forward of the waist: flexion
  }
  testing::TempDir dir("mot");
  WriteMot(dir / "angles.mot", angles);
  const std::string text = testing::ReadText(dir / "angles.mot");
  EXPECT_NE(text.find("nColumns=5\n"), std::string::npos)
      << text.substr(0, 200);
  EXPECT_NE(
      text.find(
          "time\tknee_angle_r\tknee_angle_l\thip_flexion_r\thip_flexion_l\n"),
      std::string::npos);
}

// The definition on a real gait lab trial: Plug-in Gait's hip flexion
// (thigh relative to the pelvis, LHipAnglesV x) minus its pelvic tilt
// (LPelvisAnglesV x) is the thigh's angle from the vertical, which
// HipFlexionDeg gives from the hip and knee joint centres (LFEP, LFEO) in
// the sagittal plane of the walking direction.
TEST(HipFlexionDeg, PlugInGaitThighAngleIsHipFlexionMinusPelvicTilt) {
  const C3dFile f = ReadC3dFile(std::string(COPLANAR_TEST_DATA_DIR) +
                                "/mocap/btk_PiG_Motion3_FF.c3d");
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();  // Vicon: z up
  const int pelvis = f.Find("PELO");
  Eigen::Vector3d forward = f.points.back()[pelvis] - f.points.front()[pelvis];
  forward -= forward.dot(up) * up;
  forward.normalize();
  double worst = 0, sum = 0;
  int n = 0;
  for (const std::string side : {"L", "R"}) {
    const int hip = f.Find(side + "FEP"), knee = f.Find(side + "FEO"),
              hip_angles = f.Find(side + "HipAnglesV"),
              pelvis_angles = f.Find(side + "PelvisAnglesV");
    for (int frame = 0; frame < f.num_frames(); ++frame) {
      const auto& p = f.points[frame];
      const double ours = HipFlexionDeg(p[hip], p[knee], forward, up);
      const double pig = p[hip_angles].x() - p[pelvis_angles].x();
      worst = std::max(worst, std::abs(ours - pig));
      sum += std::abs(ours - pig);
      ++n;
    }
  }
  std::printf(
      "[hip] PiG: |thigh angle - (hip flexion - pelvic tilt)| mean %.2f max "
      "%.2f deg over %d frames\n",
      sum / n, worst, n);
  EXPECT_LT(sum / n, 2.0);
  EXPECT_LT(worst, 5.0);
}

}  // namespace
}  // namespace coplanar
