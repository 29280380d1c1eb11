#include "coplanar/solve/refine.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "coplanar/core/error.h"
#include "solve/synthetic_leg.h"

namespace coplanar {
namespace {

constexpr double kJacobianRelTol = 1e-6;  // analytic vs central differences
constexpr double kNoiseFreeTol = 1e-8;    // plane parameters, noise-free

struct Chain {
  ChainRays rays;
  ChainPixels pixels;
};

// The leg's joints `first`..`first + links` as a chain.
Chain MakeChain(const testing::SyntheticLeg& leg, const Camera& camera,
                int first = 0, int links = 2) {
  const char* names[3] = {"waist", "knee", "ankle"};
  Chain c;
  c.rays.num_joints = c.pixels.num_joints = links + 1;
  for (int f = 0; f < leg.tracks.num_frames(); ++f) {
    for (int j = first; j <= first + links; ++j) {
      const Eigen::Vector2d p = leg.tracks.Find("right", names[j])->pixel[f];
      c.pixels.pixels.push_back(p);
      c.rays.rays.push_back(RayFromNormalised(camera.NormalisedFromPixel(p)));
    }
  }
  return c;
}

Camera DistortedCamera() {
  Camera camera = Camera::FromFocal(1280, 720, 1000.0);
  camera.distortion = {-0.12, 0.03, 0.001, -0.0008, 0.002};
  return camera;
}

void CheckJacobian(int first, int links) {
  testing::SyntheticLegOptions o;
  o.frames = 6;
  o.noise_px = 1.0;
  o.camera = DistortedCamera();
  const testing::SyntheticLeg leg = testing::MakeSyntheticLeg(o);
  const Chain c = MakeChain(leg, o.camera, first, links);
  ChainModel model;
  ASSERT_TRUE(InitialChainModel(c.rays, Plane{0.45, -0.08}, &model));
  Eigen::VectorXd r;
  Eigen::MatrixXd J;
  ASSERT_TRUE(ChainResiduals(c.pixels, o.camera, model, &r, &J));
  const Eigen::VectorXd x = ChainParameters(model);
  ASSERT_EQ(J.cols(), x.size());
  ASSERT_EQ(J.rows(), 2 * (links + 1) * o.frames);
  for (int i = 0; i < x.size(); ++i) {
    const double h = 1e-6 * std::max(1.0, std::abs(x[i]));
    ChainModel plus = model, minus = model;
    Eigen::VectorXd xp = x, xm = x;
    xp[i] += h;
    xm[i] -= h;
    SetChainParameters(xp, &plus);
    SetChainParameters(xm, &minus);
    Eigen::VectorXd rp, rm;
    ChainResiduals(c.pixels, o.camera, plus, &rp);
    ChainResiduals(c.pixels, o.camera, minus, &rm);
    const Eigen::VectorXd numeric = (rp - rm) / (2 * h);
    const double scale = std::max(1.0, J.col(i).norm());
    EXPECT_LT((numeric - J.col(i)).norm() / scale, kJacobianRelTol)
        << "parameter " << i;
  }
}

TEST(Refine, TwoLinkJacobianMatchesFiniteDifferences) { CheckJacobian(0, 2); }

TEST(Refine, SingleLinkJacobianMatchesFiniteDifferences) {
  CheckJacobian(1, 1);
}

TEST(Refine, RecoversNoiseFreeModelFromPerturbedPlane) {
  testing::SyntheticLegOptions o;
  o.camera = DistortedCamera();
  const testing::SyntheticLeg leg = testing::MakeSyntheticLeg(o);
  const Chain c = MakeChain(leg, o.camera);
  const Plane truth = Plane::FromNormal(leg.normal);
  ChainModel model;
  ASSERT_TRUE(InitialChainModel(c.rays, Plane{truth.nx + 0.1, truth.ny - 0.08},
                                &model));
  const RefineSummary s = RefineChain(
      c.pixels, o.camera, PlaneConstraint::kGeneral, RefineOptions(), &model);
  EXPECT_TRUE(s.converged()) << s.BriefReport();
  EXPECT_NEAR(model.plane.nx, truth.nx, kNoiseFreeTol);
  EXPECT_NEAR(model.plane.ny, truth.ny, kNoiseFreeTol);
  EXPECT_LT(s.final_rms_px, 1e-6);
  EXPECT_GT(s.initial_rms_px, 1.0);
  EXPECT_NEAR(model.lengths[1] / model.lengths[0], o.shank_m / o.thigh_m,
              kNoiseFreeTol);
  EXPECT_EQ(s.num_residuals, 2 * 3 * o.frames);
  EXPECT_EQ(s.num_parameters, 2 + 2 + 4 * o.frames);
  // The model's points are the truth up to one scale.
  const double scale = o.thigh_m / model.lengths[0];
  for (int f = 0; f < o.frames; ++f) {
    const auto points = model.Points(f);
    EXPECT_LT((points[0] * scale - leg.waist[f]).norm(), 1e-6);
    EXPECT_LT((points[2] * scale - leg.ankle[f]).norm(), 1e-6);
  }
}

// The first-joint prior with an axis (the pelvis's lateral axis): a hidden
// waist lies where the line through the target along the axis meets the
// plane, not at the foot of the perpendicular from the target.
TEST(Refine, FirstJointPriorFollowsTheAxisLine) {
  testing::SyntheticLegOptions o;
  o.camera = DistortedCamera();
  const testing::SyntheticLeg leg = testing::MakeSyntheticLeg(o);
  Chain c = MakeChain(leg, o.camera);
  const Plane truth = Plane::FromNormal(leg.normal);
  ChainModel exact;
  ASSERT_TRUE(InitialChainModel(c.rays, truth, &exact));
  const double L = exact.lengths[0];
  // An axis 31 deg from the plane's normal; targets a quarter thigh back
  // along it from the true waist (plane units: reference_scale 1).
  const Eigen::Vector3d axis =
      (leg.normal + 0.6 * leg.normal.cross(Eigen::Vector3d::UnitY()))
          .normalized();
  ChainPriors priors;
  priors.first_joint_sd = 0.05 * L;
  priors.first_length_reference = L;
  priors.first_joint_target.assign(o.frames, Eigen::Vector3d::Constant(NAN));
  priors.first_joint_axis.assign(o.frames, axis);
  c.pixels.visible.assign(c.pixels.pixels.size(), 1);
  for (int f = 1; f < o.frames; f += 2) {
    c.pixels.visible[3 * f] = 0;  // waist hidden
    priors.first_joint_target[f] = exact.Points(f)[0] - 0.25 * L * axis;
  }
  auto worst_waist_error = [&](const ChainPriors& p) {
    ChainModel model = exact;
    for (int f = 1; f < o.frames; f += 2) {
      model.origin[f] += Eigen::Vector2d(0.05 * L, -0.03 * L);
    }
    RefineChain(c.pixels, o.camera, PlaneConstraint::kGeneral, RefineOptions(),
                &model, &p);
    double worst = 0.0;
    for (int f = 1; f < o.frames; f += 2) {
      worst =
          std::max(worst, (model.Points(f)[0] - exact.Points(f)[0]).norm() / L);
    }
    return worst;
  };
  EXPECT_LT(worst_waist_error(priors), 1e-4);
  ChainPriors no_axis = priors;
  no_axis.first_joint_axis.clear();  // the foot of the perpendicular
  EXPECT_GT(worst_waist_error(no_axis), 0.02);
  // Weight 0: the plane's own normal, as without an axis; halfway: the
  // line misses the true waist.
  ChainPriors weighted = priors;
  weighted.first_joint_axis_weight = 0.0;
  EXPECT_NEAR(worst_waist_error(weighted), worst_waist_error(no_axis), 1e-9);
  weighted.first_joint_axis_weight = 0.5;
  EXPECT_GT(worst_waist_error(weighted), 1e-3);
  weighted.first_joint_axis_weight = 1.5;
  EXPECT_THROW(worst_waist_error(weighted), std::invalid_argument);
}

TEST(Refine, NormalSdMatchesSpreadOverNoiseSeeds) {
  constexpr int kSeeds = 40;
  double sum_sq = 0.0, sum_sd = 0.0;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    testing::SyntheticLegOptions o;
    o.noise_px = 1.0;
    o.seed = seed;
    const testing::SyntheticLeg leg = testing::MakeSyntheticLeg(o);
    const Chain c = MakeChain(leg, o.camera);
    ChainModel model;
    ASSERT_TRUE(
        InitialChainModel(c.rays, Plane::FromNormal(leg.normal), &model));
    const RefineSummary s = RefineChain(
        c.pixels, o.camera, PlaneConstraint::kGeneral, RefineOptions(), &model);
    const double e = AngleBetweenDeg(model.plane.UnitNormal(), leg.normal);
    sum_sq += e * e;
    sum_sd += s.normal_sd_deg;
  }
  const double rms_error = std::sqrt(sum_sq / kSeeds);
  const double mean_sd = sum_sd / kSeeds;
  // The Gauss-Newton sd predicts the spread (generously: 40 samples).
  EXPECT_GT(mean_sd, 0.5 * rms_error);
  EXPECT_LT(mean_sd, 2.0 * rms_error);
}

TEST(Refine, ConstraintsKeepTheirPlaneParametersFixed) {
  testing::SyntheticLegOptions o;
  o.pitch_deg = 0.0;
  const testing::SyntheticLeg leg = testing::MakeSyntheticLeg(o);
  const Chain c = MakeChain(leg, o.camera);
  ChainModel model;
  ASSERT_TRUE(InitialChainModel(c.rays, Plane{0.3, 0.0}, &model));
  RefineSummary s =
      RefineChain(c.pixels, o.camera, PlaneConstraint::kParallelToY,
                  RefineOptions(), &model);
  EXPECT_EQ(model.plane.ny, 0.0);
  EXPECT_NEAR(model.plane.nx, std::tan(o.yaw_deg * M_PI / 180), kNoiseFreeTol);
  EXPECT_EQ(s.num_parameters, 1 + 2 + 4 * o.frames);
  EXPECT_EQ(s.plane_covariance(1, 1), 0.0);

  ASSERT_TRUE(InitialChainModel(c.rays, Plane{0.3, 0.1}, &model));
  s = RefineChain(c.pixels, o.camera, PlaneConstraint::kFrontoParallel,
                  RefineOptions(), &model);
  EXPECT_EQ(model.plane.nx, 0.3);
  EXPECT_EQ(model.plane.ny, 0.1);
  EXPECT_GT(s.final_rms_px, 0.1);  // the wrong plane cannot fit
}

TEST(Refine, DisabledRefinementKeepsThePlane) {
  testing::SyntheticLegOptions o;
  const testing::SyntheticLeg leg = testing::MakeSyntheticLeg(o);
  const Chain c = MakeChain(leg, o.camera);
  ChainModel model;
  ASSERT_TRUE(InitialChainModel(c.rays, Plane{0.5, 0.02}, &model));
  RefineOptions options;
  options.enabled = false;
  const RefineSummary s = RefineChain(
      c.pixels, o.camera, PlaneConstraint::kGeneral, options, &model);
  EXPECT_EQ(s.termination, RefineTermination::kSkipped);
  EXPECT_EQ(s.iterations, 0);
  EXPECT_EQ(model.plane.nx, 0.5);
  EXPECT_DOUBLE_EQ(s.final_cost, s.initial_cost);
}

TEST(PlaneFrame, IsOrthonormalAndSpansThePlane) {
  const Plane plane{-0.7, 0.4};
  const PlaneFrame f = PlaneFrame::Of(plane);
  EXPECT_NEAR(f.e1.norm(), 1.0, 1e-12);
  EXPECT_NEAR(f.e2.norm(), 1.0, 1e-12);
  EXPECT_NEAR(f.e1.dot(f.e2), 0.0, 1e-12);
  EXPECT_NEAR(f.e1.dot(f.normal), 0.0, 1e-12);
  EXPECT_NEAR(f.e2.dot(f.normal), 0.0, 1e-12);
  EXPECT_NEAR(f.e1.y(), 0.0, 1e-12);  // horizontal in the plane
  const Eigen::Vector3d x = f.CameraFromInPlane({0.3, -1.2});
  EXPECT_NEAR(plane.ScaledNormal().dot(x), 1.0, 1e-12);
  EXPECT_LT((f.InPlaneFromCamera(x) - Eigen::Vector2d(0.3, -1.2)).norm(),
            1e-12);
}

TEST(RefineOptions, CheckNamesTheBadFieldAndValue) {
  RefineOptions o;
  o.max_iterations = 0;
  try {
    o.Check();
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("max_iterations = 0"),
              std::string::npos);
  }
  o = RefineOptions();
  o.initial_lambda = -1;
  EXPECT_THROW(o.Check(), InputError);
  EXPECT_NO_THROW(RefineOptions().Check());
}

}  // namespace
}  // namespace coplanar
