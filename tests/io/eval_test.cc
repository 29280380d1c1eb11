#include "coplanar/io/eval.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "coplanar/core/error.h"
#include "io/io_test_util.h"
#include "test_util.h"

namespace coplanar {
namespace {

constexpr double kExactTol = 1e-6;  // % thigh, exact data

// estimate = s R truth + t: P-MPJPE must vanish whatever the transform.
Trajectories3D Transformed(const Trajectories3D& truth, double scale,
                           const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  Trajectories3D e = truth;
  e.unit = "thigh";
  for (auto& j : e.joints) {
    for (auto& p : j.camera) p = scale * R * p + t;
  }
  return e;
}

TEST(Evaluate, SimilarityTransformedTruthGivesZeroError) {
  const Trajectories3D truth = testing::MakeWalk(90);
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized())
          .toRotationMatrix();
  const Trajectories3D estimate =
      Transformed(truth, 1 / 0.44, R, Eigen::Vector3d(0.3, -1, 2));
  EvalResult r = Evaluate(truth, estimate);
  ASSERT_EQ(r.legs.size(), 2u);
  for (const LegMetrics& m : r.legs) {
    EXPECT_NEAR(m.pmpjpe_pct_thigh, 0.0, kExactTol) << m.leg;
    EXPECT_NEAR(m.pmpjpe_mm, 0.0, 1e-6) << m.leg;
    EXPECT_NEAR(m.knee_rmse_deg, 0.0, 1e-6) << m.leg;
    EXPECT_NEAR(m.alignment_scale, 0.44, 1e-9) << m.leg;
    EXPECT_NEAR(m.true_thigh_length, 0.44, 1e-9);
    EXPECT_NEAR(m.estimated_thigh_length, 1.0, 1e-9);
    EXPECT_DOUBLE_EQ(m.coverage_pct, 100.0);
    EXPECT_EQ(m.points_compared, 270);
  }
}

TEST(Evaluate, NoiseOfKnownSizeGivesThatError) {
  // Each point moved by exactly 5 mm in a random direction: after the best
  // alignment the mean distance stays close to 5 mm (alignment can only
  // absorb a little of isotropic noise over 900 points).
  const Trajectories3D truth = testing::MakeWalk(150);
  Trajectories3D estimate = truth;
  std::mt19937 rng(7);
  std::normal_distribution<double> gauss(0, 1);
  const double noise_m = 0.005;
  for (auto& j : estimate.joints) {
    for (auto& p : j.camera) {
      Eigen::Vector3d d(gauss(rng), gauss(rng), gauss(rng));
      p += noise_m * d.normalized();
    }
  }
  EvalResult r = Evaluate(truth, estimate);
  for (const LegMetrics& m : r.legs) {
    EXPECT_NEAR(m.pmpjpe_mm, 5.0, 0.25) << m.leg;
    EXPECT_LE(m.pmpjpe_mm, 5.0 + 1e-9) << m.leg;  // alignment never hurts
    EXPECT_NEAR(m.pmpjpe_pct_thigh, 100 * m.pmpjpe_mm / 440.0, 1e-9);
    EXPECT_GT(m.knee_rmse_deg, 0.1);
  }
}

TEST(Evaluate, KneeErrorOfKnownSizeAndCoverageCounts) {
  const Trajectories3D truth = testing::MakeWalk(60);
  Trajectories3D estimate = truth;
  // Bend every right shank 2° further in the sagittal plane.
  auto* knee = estimate.Find("right", "knee");
  auto* ankle = estimate.Find("right", "ankle");
  const Eigen::Matrix3d bend =
      Eigen::AngleAxisd(-2 * M_PI / 180, Eigen::Vector3d::UnitZ())
          .toRotationMatrix();
  for (int i = 0; i < 60; ++i) {
    ankle->camera[i] =
        knee->camera[i] + bend * (ankle->camera[i] - knee->camera[i]);
  }
  // Left: 6 frames lost, 12 model-filled.
  auto* lw = estimate.Find("left", "waist");
  for (int i = 0; i < 6; ++i) {
    lw->camera[i] = Eigen::Vector3d::Constant(NAN);
    lw->source[i] = PointSource::kMissing;
  }
  for (int i = 10; i < 22; ++i) lw->source[i] = PointSource::kModel;
  EvalResult r = Evaluate(truth, estimate);
  const LegMetrics* right = r.Find("right");
  const LegMetrics* left = r.Find("left");
  ASSERT_TRUE(right && left);
  EXPECT_NEAR(right->knee_rmse_deg, 2.0, 1e-6);
  EXPECT_NEAR(std::fabs(right->knee_bias_deg), 2.0, 1e-6);
  EXPECT_GT(right->pmpjpe_mm, 0.1);
  EXPECT_EQ(left->frames_reconstructed, 54);
  EXPECT_EQ(left->frames_model, 12);
  EXPECT_EQ(left->frames_measured, 42);
  EXPECT_NEAR(left->coverage_pct, 90.0, 1e-9);
  EXPECT_NEAR(left->pmpjpe_mm, 0.0, 1e-6);

  EvalOptions measured;
  measured.measured_only = true;
  EvalResult rm = Evaluate(truth, estimate, measured);
  EXPECT_EQ(rm.Find("left")->knee_frames, 42);
}

TEST(Evaluate, FramesAreMatchedByNumber) {
  const Trajectories3D truth = testing::MakeWalk(30);
  Trajectories3D estimate = testing::MakeWalk(30);
  // The estimate covers frames 10..29 only.
  Trajectories3D tail;
  tail.unit = estimate.unit;
  for (int i = 10; i < 30; ++i) {
    tail.frame.push_back(i);
    tail.time_s.push_back(estimate.time_s[i]);
  }
  for (const auto& j : estimate.joints) {
    auto& k = tail.Add(j.leg, j.joint);
    for (int i = 10; i < 30; ++i) {
      k.camera[i - 10] = j.camera[i];
      k.source[i - 10] = j.source[i];
    }
  }
  EvalResult r = Evaluate(truth, tail);
  EXPECT_EQ(r.frames_compared, 20);
  EXPECT_NEAR(r.legs[0].coverage_pct, 100.0 * 20 / 30, 1e-9);
  EXPECT_NEAR(r.legs[0].pmpjpe_mm, 0.0, 1e-6);
}

TEST(Evaluate, MissingLegOrNoCommonFrameIsInputError) {
  const Trajectories3D truth = testing::MakeWalk(10);
  Trajectories3D estimate = truth;
  estimate.joints.resize(3);  // right only
  EXPECT_THROW(Evaluate(truth, estimate), InputError);
  EvalOptions right;
  right.legs = {"right"};
  EXPECT_NO_THROW(Evaluate(truth, estimate, right));
  Trajectories3D shifted = truth;
  for (int& f : shifted.frame) f += 100;
  EXPECT_THROW(Evaluate(truth, shifted), InputError);
}

// Rotates the ankle of `leg` about the knee in the walk's sagittal plane.
void BendShank(Trajectories3D* t, const std::string& leg, int frame,
               double degrees) {
  auto* knee = t->Find(leg, "knee");
  auto* ankle = t->Find(leg, "ankle");
  const Eigen::Matrix3d bend =
      Eigen::AngleAxisd(-degrees * M_PI / 180, Eigen::Vector3d::UnitZ())
          .toRotationMatrix();
  ankle->camera[frame] =
      knee->camera[frame] + bend * (ankle->camera[frame] - knee->camera[frame]);
}

TEST(Evaluate, HiddenKneeFramesAreReportedApart) {
  Trajectories3D truth = testing::MakeWalk(60);
  // truth.csv's visible = 0 on the right knee over frames 10..19.
  for (int i = 10; i < 20; ++i) {
    truth.Find("right", "knee")->source[i] = PointSource::kModel;
  }
  Trajectories3D estimate = truth;
  for (int i = 0; i < 60; ++i) {
    BendShank(&estimate, "right", i, i >= 10 && i < 20 ? 4.0 : 1.0);
  }
  const EvalResult all = Evaluate(truth, estimate);
  const LegMetrics* right = all.Find("right");
  ASSERT_TRUE(right);
  EXPECT_EQ(right->knee_frames_hidden, 10);
  EXPECT_NEAR(right->knee_rmse_hidden_deg, 4.0, 1e-6);
  EXPECT_NEAR(right->knee_rmse_visible_deg, 1.0, 1e-6);
  EXPECT_NEAR(right->knee_rmse_deg, std::sqrt((10 * 16.0 + 50 * 1.0) / 60),
              1e-6);
  const LegMetrics* left = all.Find("left");
  EXPECT_EQ(left->knee_frames_hidden, 0);
  EXPECT_TRUE(std::isnan(left->knee_rmse_hidden_deg));

  // With the camera, a knee outside the image (frames 10..14 moved out of
  // a 1280 px image) is not counted as hidden.
  for (Trajectories3D* t : {&truth, &estimate}) {
    for (auto& j : t->joints) {
      if (j.leg != "right") continue;
      for (int i = 10; i < 15; ++i) j.camera[i].x() += 10.0;
    }
  }
  EvalOptions in_image;
  in_image.camera = Camera::FromFocal(1280, 720, 1000);
  const EvalResult in_image_result = Evaluate(truth, estimate, in_image);
  const LegMetrics* seen = in_image_result.Find("right");
  EXPECT_EQ(seen->knee_frames_hidden, 5);
  EXPECT_NEAR(seen->knee_rmse_hidden_deg, 4.0, 1e-6);
  EXPECT_NEAR(seen->knee_rmse_visible_deg, 1.0, 1e-6);
}

TEST(Evaluate, CoverageCountsOnlyFramesWhoseMarkersAreInTheImage) {
  Trajectories3D truth = testing::MakeWalk(60);
  // The right leg is far outside a 1280 px wide image on frames 0..9.
  for (auto& j : truth.joints) {
    if (j.leg != "right") continue;
    for (int i = 0; i < 10; ++i) j.camera[i].x() += 10.0;
  }
  Trajectories3D estimate = truth;
  for (auto& j : estimate.joints) {
    if (j.leg != "right") continue;
    for (int i = 0; i < 25; ++i) {
      if (i >= 10 && i < 20) continue;  // frames 0..9 and 20..24 lost
      j.camera[i] = Eigen::Vector3d::Constant(NAN);
      j.source[i] = PointSource::kMissing;
    }
  }
  const LegMetrics every = *Evaluate(truth, estimate).Find("right");
  EXPECT_EQ(every.frames_in_image, 60);
  EXPECT_NEAR(every.coverage_pct, 100.0 * 45 / 60, 1e-9);

  EvalOptions in_image;
  in_image.camera = Camera::FromFocal(1280, 720, 1000);
  const EvalResult r = Evaluate(truth, estimate, in_image);
  EXPECT_TRUE(r.coverage_in_image);
  EXPECT_EQ(r.Find("right")->frames_in_image, 50);
  EXPECT_NEAR(r.Find("right")->coverage_pct, 100.0 * 45 / 50, 1e-9);
  EXPECT_EQ(r.Find("left")->frames_in_image, 60);
  EXPECT_NEAR(r.Find("left")->coverage_pct, 100.0, 1e-9);
}

TEST(Evaluate, PlaneErrorIsTheTiltOfEachWindowsPlane) {
  // MakeWalk moves each leg in a plane z = const.
  const Trajectories3D truth = testing::MakeWalk(60);
  const Eigen::Vector3d tilted =
      Eigen::AngleAxisd(3.0 * M_PI / 180, Eigen::Vector3d::UnitY()) *
      Eigen::Vector3d::UnitZ();
  std::vector<WindowPlane> planes = {
      {"right", 0, 0, 29, 2.0 * tilted},  // a normal need not be unit
      {"right", 1, 30, 59, -Eigen::Vector3d::UnitZ()},  // sign is free
      {"left", 2, 0, 59, Eigen::Vector3d::UnitX()},
  };
  const EvalResult r = Evaluate(truth, truth, {}, planes);
  const LegMetrics* right = r.Find("right");
  ASSERT_EQ(right->planes.size(), 2u);
  EXPECT_NEAR(right->planes[0].error_deg, 3.0, 1e-6);
  EXPECT_NEAR(right->planes[1].error_deg, 0.0, 1e-6);
  EXPECT_NEAR(right->planes[0].truth_planarity, 0.0, 1e-9);
  EXPECT_NEAR(right->plane_error_max_deg, 3.0, 1e-6);
  EXPECT_NEAR(right->plane_error_median_deg, 1.5, 1e-6);
  EXPECT_NEAR(r.Find("left")->plane_error_max_deg, 90.0, 1e-6);
  // Without planes there is no plane error.
  EXPECT_TRUE(
      std::isnan(Evaluate(truth, truth).Find("right")->plane_error_max_deg));
}

TEST(ReadWindowPlanesCsv, ReadsPlanesCsvAndNamesABadRow) {
  testing::TempDir dir("planes");
  testing::WriteText(dir / "planes.csv",
                     "leg,window,first_frame,last_frame,nx,ny,nz,d,rms_px,"
                     "normal_sd_deg\n"
                     "right,0,0,59,0.1,0.2,0.97,3,0.5,1\n"
                     "left,1,5,40,0,0,1,3.2,0.4,NaN\n");
  const std::vector<WindowPlane> planes =
      ReadWindowPlanesCsv(dir / "planes.csv");
  ASSERT_EQ(planes.size(), 2u);
  EXPECT_EQ(planes[1].leg, "left");
  EXPECT_EQ(planes[1].window, 1);
  EXPECT_EQ(planes[1].first_frame, 5);
  EXPECT_EQ(planes[1].last_frame, 40);
  EXPECT_DOUBLE_EQ(planes[0].normal.y(), 0.2);
  testing::WriteText(dir / "bad.csv",
                     "leg,window,first_frame,last_frame,nx,ny,nz\n"
                     "right,0,50,10,0,0,1\n");
  try {
    ReadWindowPlanesCsv(dir / "bad.csv");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.csv"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("before first_frame"),
              std::string::npos)
        << e.what();
  }
}

TEST(EvalResult, JsonAndTableNameEveryLeg) {
  const Trajectories3D truth = testing::MakeWalk(20);
  EvalResult r = Evaluate(truth, truth);
  Json j = Json::Parse(r.ToJson().Dump());
  ASSERT_EQ(j.Get("legs")->size(), 2u);
  EXPECT_EQ(j.Get("legs")->at(1).Get("leg")->string(), "left");
  EXPECT_NEAR(j.Get("legs")->at(0).Get("coverage_pct")->number(), 100, 1e-9);
  const std::string table = r.Table();
  EXPECT_NE(table.find("right"), std::string::npos);
  EXPECT_NE(table.find("left"), std::string::npos);
  EXPECT_NE(table.find("knee RMSE"), std::string::npos);
  EXPECT_NE(table.find("hidden knee"), std::string::npos);
  EXPECT_NE(table.find("plane max"), std::string::npos);
  EXPECT_EQ(j.Get("coverage_over")->string(), "every frame of the truth");
  EXPECT_EQ(j.Get("legs")->at(0).Get("frames_in_image")->number(), 20);
}

}  // namespace
}  // namespace coplanar
