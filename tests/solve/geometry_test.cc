#include "coplanar/solve/geometry.h"

#include <gtest/gtest.h>

#include <cmath>

#include "coplanar/core/error.h"
#include "coplanar/core/tracks.h"
#include "solve/synthetic_leg.h"
#include "test_util.h"

namespace coplanar {
namespace {

// The paper's data are printed with 3 significant digits.
constexpr double kPaperDataRelTol = 1e-3;
constexpr double kExactRelTol = 1e-12;

ChainRays PaperRays() {
  const Tracks2D t = ReadTracksCsv(COPLANAR_SAMPLES_DIR "/paper_frames.csv");
  ChainRays rays;
  rays.num_joints = 2;
  for (int f = 0; f < t.num_frames(); ++f) {
    for (const char* joint : {"a1", "a2"}) {
      // f = 1, principal point 0: the image coordinates are normalised.
      rays.rays.push_back(RayFromNormalised(t.Find("sim", joint)->pixel[f]));
    }
  }
  return rays;
}

ChainRays LegRays(const testing::SyntheticLeg& leg, const Camera& camera) {
  ChainRays rays;
  rays.num_joints = 3;
  for (int f = 0; f < leg.tracks.num_frames(); ++f) {
    for (const char* joint : {"waist", "knee", "ankle"}) {
      rays.rays.push_back(RayFromNormalised(camera.NormalisedFromPixel(
          leg.tracks.Find("right", joint)->pixel[f])));
    }
  }
  return rays;
}

TEST(Geometry, PointOnPlaneLiesOnRayAndPlane) {
  const Plane plane{0.3, -0.7};
  const Eigen::Vector3d ray(0.2, -0.1, 1.0);
  Eigen::Vector3d x;
  ASSERT_TRUE(IntersectRayPlane(plane, ray, &x));
  EXPECT_NEAR(plane.ScaledNormal().dot(x), 1.0, kExactRelTol);
  EXPECT_NEAR(x.cross(ray).norm(), 0.0, kExactRelTol);
  EXPECT_NEAR(plane.UnitNormal().dot(x), plane.Distance(), kExactRelTol);
  EXPECT_GT(plane.UnitNormal().z(), 0.0);
}

TEST(Geometry, EdgeOnAndBehindPlanesAreInfeasible) {
  Eigen::Vector3d x(7, 7, 7);
  // n_u . r = 1 - 1 = 0: the ray runs parallel to the plane.
  EXPECT_FALSE(IntersectRayPlane(Plane{1.0, 0.0}, {-1.0, 0.0, 1.0}, &x));
  // n_u . r < 0: the plane is behind the camera along this ray.
  EXPECT_FALSE(IntersectRayPlane(Plane{2.0, 0.0}, {-1.0, 0.0, 1.0}, &x));
  // Nearly edge-on: the ray (45 deg from the axis) meets the plane at
  // 0.5 deg; rejected at the default 1 deg, accepted at 0.
  const double a = -44.5 * M_PI / 180.0;
  const Plane grazing =
      Plane::FromNormal(Eigen::Vector3d(std::sin(a), 0.0, std::cos(a)));
  const Eigen::Vector3d ray(1.0, 0.0, 1.0);
  EXPECT_FALSE(IntersectRayPlane(grazing, ray, &x));
  EXPECT_TRUE(IntersectRayPlane(grazing, ray, &x, 0.0));
  EXPECT_TRUE(x.allFinite());
  ChainRays chain;
  chain.num_joints = 2;
  chain.rays = {{-1.0, 0.0, 1.0}, {0.0, 0.0, 1.0}};
  EXPECT_TRUE(std::isinf(LengthCriterion(chain, Plane{1.0, 0.0})));
  EXPECT_TRUE(std::isinf(LengthCriterionEvaluator(chain)(Plane{1.0, 0.0})));
}

TEST(Geometry, PaperPlaneGivesEqualLinkLengthsOnPaperData) {
  const ChainRays rays = PaperRays();
  std::vector<double> lengths;
  ASSERT_TRUE(LinkLengthsOnPlane(rays, Plane{0.5, 0.5}, &lengths));
  ASSERT_EQ(lengths.size(), 4u);
  for (double l : lengths) {
    EXPECT_NEAR(l / lengths[0], 1.0, kPaperDataRelTol);
  }
  // Elsewhere the lengths disagree by far more: the mirror plane, the
  // fronto-parallel plane and a nearby plane.
  const double xi2 = LengthCriterion(rays, Plane{0.5, 0.5});
  EXPECT_LT(xi2, kPaperDataRelTol * kPaperDataRelTol);
  EXPECT_GT(LengthCriterion(rays, Plane{0.0, 0.0}), 100 * xi2);
  EXPECT_GT(LengthCriterion(rays, Plane{0.6, 0.4}), 100 * xi2);
  EXPECT_GT(LengthCriterion(rays, Plane{-0.5, -0.5}), 100 * xi2);
}

TEST(Geometry, LengthCriterionVanishesOnTruePlaneOnly) {
  testing::SyntheticLegOptions o;
  const testing::SyntheticLeg leg = testing::MakeSyntheticLeg(o);
  const ChainRays rays = LegRays(leg, o.camera);
  const Plane truth = Plane::FromNormal(leg.normal);
  EXPECT_LT(LengthCriterion(rays, truth), 1e-20);
  EXPECT_GT(LengthCriterion(rays, Plane{truth.nx + 0.05, truth.ny}), 1e-6);
  EXPECT_GT(LengthCriterion(rays, truth.Mirror()), 1e-6);
}

TEST(Geometry, EvaluatorMatchesReferenceCriterion) {
  testing::SyntheticLegOptions o;
  o.noise_px = 1.0;
  const testing::SyntheticLeg leg = testing::MakeSyntheticLeg(o);
  const ChainRays rays = LegRays(leg, o.camera);
  const LengthCriterionEvaluator fast(rays);
  testing::TestRandom random(3);
  for (int i = 0; i < 50; ++i) {
    const Plane p{random.Uniform(-2, 2), random.Uniform(-2, 2)};
    const double reference = LengthCriterion(rays, p);
    if (std::isinf(reference)) {
      EXPECT_TRUE(std::isinf(fast(p)));
    } else {
      EXPECT_NEAR(fast(p), reference, 1e-9 * reference + 1e-18);
    }
  }
}

TEST(Geometry, LengthCriterionIsScaleFree) {
  testing::SyntheticLegOptions o;
  o.noise_px = 1.0;
  const testing::SyntheticLeg leg = testing::MakeSyntheticLeg(o);
  const ChainRays rays = LegRays(leg, o.camera);
  std::vector<double> depths;
  ASSERT_TRUE(DepthsOnPlane(rays, Plane{0.4, 0.1}, &depths));
  const double xi2 = LengthCriterion(rays, depths);
  EXPECT_NEAR(xi2, LengthCriterion(rays, Plane{0.4, 0.1}), 1e-12);
  for (double& d : depths) d *= 3.7;
  EXPECT_NEAR(LengthCriterion(rays, depths), xi2, 1e-12 * xi2 + 1e-18);
}

TEST(Geometry, CoplanarityCriterionIsZeroOnPlaneAndGrowsWithFreeDepths) {
  const ChainRays rays = PaperRays();
  const Plane plane{0.5, 0.5};
  std::vector<double> depths;
  ASSERT_TRUE(DepthsOnPlane(rays, plane, &depths));
  EXPECT_NEAR(CoplanarityCriterion(rays, depths, plane), 0.0, 1e-24);
  // One depth 10% off the plane: (n_u . X - 1)^2 = 0.01 over 8 points.
  depths[3] *= 1.1;
  EXPECT_NEAR(CoplanarityCriterion(rays, depths, plane), 0.01 / 8, 1e-12);
  const double xi1 = CoplanarityCriterion(rays, depths, plane);
  const double xi2 = LengthCriterion(rays, depths);
  EXPECT_GT(xi2, 0.0);
  EXPECT_DOUBLE_EQ(CombinedCriterion(xi1, xi2, 2.0, 0.5),
                   2.0 * xi1 + 0.5 * xi2);
}

TEST(Geometry, CountsMatchPaperTable1) {
  // One link: 2n+1 unknowns vs 3n-2 equations.
  for (int n = 1; n <= 10; ++n) {
    const EquationCount c =
        CountUnknownsAndEquations(1, n, PlaneConstraint::kGeneral);
    EXPECT_EQ(c.unknowns, 2 * n + 1) << n;
    EXPECT_EQ(c.equations, 3 * n - 2) << n;
  }
  EXPECT_EQ(MinFramesForFiniteSolutions(1, PlaneConstraint::kGeneral), 3);
  EXPECT_EQ(MinFramesForUniqueSolution(1, PlaneConstraint::kGeneral), 4);
  // Two links sharing the knee: 3n+1 unknowns vs 5n-3 equations.
  for (int n = 1; n <= 10; ++n) {
    const EquationCount c =
        CountUnknownsAndEquations(2, n, PlaneConstraint::kGeneral);
    EXPECT_EQ(c.unknowns, 3 * n + 1) << n;
    EXPECT_EQ(c.equations, 5 * n - 3) << n;
  }
  EXPECT_EQ(MinFramesForFiniteSolutions(2, PlaneConstraint::kGeneral), 2);
  EXPECT_EQ(MinFramesForUniqueSolution(2, PlaneConstraint::kGeneral), 3);
}

TEST(Geometry, SpecialPlanesHaveFewerUnknowns) {
  for (int n = 1; n <= 6; ++n) {
    const EquationCount general =
        CountUnknownsAndEquations(1, n, PlaneConstraint::kGeneral);
    const EquationCount y =
        CountUnknownsAndEquations(1, n, PlaneConstraint::kParallelToY);
    const EquationCount fronto =
        CountUnknownsAndEquations(1, n, PlaneConstraint::kFrontoParallel);
    EXPECT_EQ(y.unknowns, general.unknowns - 1);
    EXPECT_EQ(fronto.unknowns, general.unknowns - 2);
    EXPECT_EQ(y.equations, general.equations);
    EXPECT_EQ(fronto.equations, general.equations);
  }
  EXPECT_EQ(MinFramesForUniqueSolution(1, PlaneConstraint::kParallelToY), 3);
  EXPECT_EQ(MinFramesForUniqueSolution(1, PlaneConstraint::kFrontoParallel), 2);
  EXPECT_EQ(NumPlaneUnknowns(PlaneConstraint::kGeneral), 2);
  EXPECT_EQ(NumPlaneUnknowns(PlaneConstraint::kParallelToY), 1);
  EXPECT_EQ(NumPlaneUnknowns(PlaneConstraint::kFrontoParallel), 0);
  // A plane per frame adds 2 unknowns a frame and loses one coplanarity
  // equation a frame but the first.
  const EquationCount fixed =
      CountUnknownsAndEquations(3, 5, PlaneConstraint::kGeneral);
  const EquationCount moving =
      CountUnknownsAndEquations(3, 5, PlaneConstraint::kGeneral, true);
  EXPECT_EQ(moving.unknowns, fixed.unknowns - 2 + 2 * 5);
  EXPECT_EQ(moving.equations, fixed.equations - (5 - 1));
}

TEST(Geometry, ConstraintNamesRoundTrip) {
  for (PlaneConstraint c :
       {PlaneConstraint::kGeneral, PlaneConstraint::kFrontoParallel,
        PlaneConstraint::kParallelToY}) {
    EXPECT_EQ(PlaneConstraintFromString(ToString(c)), c);
  }
  EXPECT_THROW(PlaneConstraintFromString("tilted"), InputError);
}

TEST(Geometry, MirrorAndAngle) {
  const Plane p{0.5, 0.5};
  EXPECT_NEAR(AngleBetweenDeg(p, p), 0.0, 1e-12);
  // (0.5, 0.5, 1) vs (-0.5, -0.5, 1): twice the 35.26 deg tilt.
  EXPECT_NEAR(AngleBetweenDeg(p, p.Mirror()),
              2.0 * std::atan(std::sqrt(0.5)) * 180.0 / M_PI, 1e-9);
  const Plane q = Plane::FromNormal(p.UnitNormal());
  EXPECT_NEAR(q.nx, 0.5, 1e-12);
  EXPECT_NEAR(q.ny, 0.5, 1e-12);
}

TEST(Geometry, FitPlaneFindsTheNormalAndTheSpread) {
  // A grid on the plane through c with normal n, every point pushed
  // +/- 0.01 along n alternately: RMS distance 0.01.
  const Eigen::Vector3d n = Eigen::Vector3d(0.3, -0.5, 0.8).normalized();
  const Eigen::Vector3d c(0.2, 1.0, 4.0);
  const Eigen::Vector3d u = n.unitOrthogonal(), v = n.cross(u);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 6; ++i) {
    for (int k = 0; k < 6; ++k) {
      const double off = (i + k) % 2 ? 0.01 : -0.01;
      points.push_back(c + (i - 2.5) * u + (k - 2.5) * v + off * n);
    }
  }
  const FittedPlane plane = FitPlane(points);
  EXPECT_NEAR(std::abs(plane.normal.dot(n)), 1.0, 1e-12);
  EXPECT_NEAR((plane.centroid - c).norm(), 0.0, 1e-12);
  EXPECT_NEAR(plane.rms_distance, 0.01, 1e-12);
  EXPECT_FALSE(FitPlane({c, c + u}).normal.allFinite());  // too few points
}

}  // namespace
}  // namespace coplanar
