#include "coplanar/io/angles.h"

#include <gtest/gtest.h>

#include <cmath>

#include "coplanar/core/csv.h"
#include "io/io_test_util.h"
#include "test_util.h"

namespace coplanar {
namespace {

constexpr double kAngleTolDeg = 1e-9;

TEST(KneeFlexion, StraightLegIsZeroAndRightAngleIsNinety) {
  const Eigen::Vector3d waist(0, 0, 3), knee(0, 0.4, 3);
  EXPECT_NEAR(KneeFlexionDeg(waist, knee, {0, 0.8, 3}), 0.0, kAngleTolDeg);
  EXPECT_NEAR(KneeFlexionDeg(waist, knee, {-0.4, 0.4, 3}), 90.0, kAngleTolDeg);
  // 30° flexion, any direction out of the line: scale does not matter.
  const double a = 30 * M_PI / 180;
  EXPECT_NEAR(KneeFlexionDeg(10 * waist, 10 * knee,
                             10 * Eigen::Vector3d(0.4 * std::sin(a),
                                                  0.4 + 0.4 * std::cos(a), 3)),
              30.0, 1e-9);
}

TEST(KneeFlexion, MissingOrDegenerateGivesNaN) {
  const Eigen::Vector3d p(0, 0, 3);
  EXPECT_TRUE(
      std::isnan(KneeFlexionDeg(p, Eigen::Vector3d::Constant(NAN), {0, 1, 3})));
  EXPECT_TRUE(std::isnan(KneeFlexionDeg(p, p, {0, 1, 3})));
}

TEST(ComputeAngles, MatchesTheWalkAndMarksModelFrames) {
  Trajectories3D t = testing::MakeWalk(40);
  t.Find("left", "knee")->source[5] = PointSource::kModel;
  t.Find("left", "ankle")->camera[6] = Eigen::Vector3d::Constant(NAN);
  t.Find("left", "ankle")->source[6] = PointSource::kMissing;
  AnglesResult angles = ComputeAngles(t);
  ASSERT_EQ(angles.legs.size(), 2u);
  const LegAngles* right = angles.Find("right");
  const LegAngles* left = angles.Find("left");
  ASSERT_TRUE(right && left);
  for (int i = 0; i < 40; ++i) {
    EXPECT_NEAR(right->knee_flexion_deg[i],
                testing::WalkKneeFlexionDeg(t.time_s[i], true), 1e-6);
  }
  EXPECT_EQ(left->source[4], PointSource::kMeasured);
  EXPECT_EQ(left->source[5], PointSource::kModel);
  EXPECT_EQ(left->source[6], PointSource::kMissing);
  EXPECT_TRUE(std::isnan(left->knee_flexion_deg[6]));
}

TEST(WriteAnglesCsv, OneRowPerFrameAndLegWithNaNForGaps) {
  Trajectories3D t = testing::MakeWalk(3);
  t.Find("right", "knee")->camera[1] = Eigen::Vector3d::Constant(NAN);
  testing::TempDir dir("angles");
  WriteAnglesCsv(dir / "angles.csv", ComputeAngles(t));
  CsvReader csv(dir / "angles.csv",
                {"frame", "time_s", "leg", "knee_flexion_deg"});
  int rows = 0, nans = 0;
  while (csv.Next()) {
    ++rows;
    if (std::isnan(csv.Number("knee_flexion_deg"))) ++nans;
  }
  EXPECT_EQ(rows, 6);
  EXPECT_EQ(nans, 1);
}

}  // namespace
}  // namespace coplanar
