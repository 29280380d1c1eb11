#include "coplanar/analysis/gait.h"

#include <gtest/gtest.h>

#include <cmath>

#include "analysis/gait_test_util.h"
#include "coplanar/io/angles.h"

namespace coplanar {
namespace {

constexpr double kFps = 60.0;

TEST(AnalyseGait, EventsCadenceStrideAndStanceOfAHandMadeWalk) {
  testing::HandGait g;
  const Trajectories3D t = testing::MakeHandGait(400, kFps, g);  // 6.7 s
  const AnglesResult angles = ComputeAngles(t);
  const GaitResult r = AnalyseGait(t, angles, kFps);
  // Heel strikes at phase 0, toe offs at 0.6 of each 1.1 s stride.
  int strikes = 0, offs = 0;
  for (const GaitEvent& e : r.events) {
    EXPECT_LE(
        g.FramesOff(e.leg == "right", e.event == "heel_strike", e.time_s, kFps),
        1.0)
        << e.leg << " " << e.event << " " << e.frame;
    strikes += e.event == "heel_strike";
    offs += e.event == "toe_off";
  }
  // 6.7 s: 6 strikes and 6 toe offs per leg, less those too near the ends.
  EXPECT_GE(strikes, 10);
  EXPECT_GE(offs, 10);
  const GaitParameters& p = r.parameters;
  EXPECT_GE(p.cycles, 8);
  EXPECT_NEAR(p.stride_time_s, g.stride_s, 1.0 / kFps);
  EXPECT_NEAR(p.cadence_steps_per_min, 120 / g.stride_s, 1.0);
  EXPECT_NEAR(p.stride_length, g.stride_m, 0.01);
  // The swinging ankle is 1.5 cm short of its footprint at Zeni's strike.
  EXPECT_NEAR(p.step_length, 0.5 * g.stride_m, 0.03);
  const double stance = g.ZeniPhase(false) - g.ZeniPhase(true);  // 0.657
  EXPECT_NEAR(p.stance_pct, 100 * stance, 2.0);
  EXPECT_NEAR(p.stance_pct + p.swing_pct, 100, 1e-9);
  EXPECT_NEAR(p.speed, g.stride_m / g.stride_s, 0.02);
  ASSERT_EQ(r.curves.size(), 2u);
  for (const LegCycleCurve& c : r.curves) {
    EXPECT_EQ(c.percent.size(), 101u);
    EXPECT_GE(c.cycles, 4);
    // The same walk every stride: sd near 0; flexion is largest in swing.
    EXPECT_LT(c.sd_deg[50], 0.5);
    double peak = 0;
    int at = 0;
    for (int k = 0; k < 101; ++k) {
      if (c.mean_deg[k] > peak) peak = c.mean_deg[k], at = k;
    }
    EXPECT_GT(at, 60) << c.leg;
  }
}

TEST(AnalyseGait, AGapMakesNoExtraEventsAndNoCycleAcrossIt) {
  testing::HandGait g;
  Trajectories3D t = testing::MakeHandGait(400, kFps, g);
  for (JointTrajectory& j : t.joints) {
    if (j.leg != "right") continue;
    for (int i = 150; i < 230; ++i) j.world[i] = Eigen::Vector3d::Constant(NAN);
  }
  const GaitResult r = AnalyseGait(t, ComputeAngles(t), kFps);
  for (const GaitEvent& e : r.events) {
    EXPECT_LE(
        g.FramesOff(e.leg == "right", e.event == "heel_strike", e.time_s, kFps),
        1.0)
        << e.leg << " " << e.event << " " << e.frame;
  }
  for (const GaitCycle& c : r.cycles) {
    EXPECT_NEAR(c.stride_time_s, g.stride_s, 1.0 / kFps) << c.leg;
  }
}

}  // namespace
}  // namespace coplanar
