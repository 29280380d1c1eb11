#include "coplanar/solve/solver.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "coplanar/core/csv.h"
#include "coplanar/core/error.h"
#include "solve/synthetic_leg.h"
#include "test_util.h"

namespace coplanar {
namespace {

constexpr double kNoiseFreeTol = testing::kNoiseFreeRelTol;  // relative
constexpr double kNoisyMedianNormalTolDeg = 1.0;
constexpr double kDegPerRad = 180.0 / M_PI;

SolveOptions AllFrames(LegModel model = LegModel::kTwoLink) {
  SolveOptions o;
  o.model = model;
  o.window_mode = WindowMode::kAll;
  return o;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// Appends `b`'s frames after `a`'s (the same leg and joints).
Tracks2D Concatenate(const Tracks2D& a, const Tracks2D& b) {
  Tracks2D t = a;
  for (int i = 0; i < b.num_frames(); ++i) {
    const int row = t.AddFrame(a.num_frames() + i, (a.num_frames() + i) / 30.0);
    for (MarkerTrack& m : t.markers) {
      const MarkerTrack* src = b.Find(m.leg, m.joint);
      m.pixel[row] = src->pixel[i];
      m.status[row] = src->status[i];
    }
  }
  return t;
}

TEST(Solver, RecoversNoiseFreeTwoLinkLeg) {
  testing::SyntheticLegOptions o;
  const testing::SyntheticLeg leg = testing::MakeSyntheticLeg(o);
  SolveOptions options = AllFrames();
  options.known_thigh_length_m = o.thigh_m;
  const SolveResult r = SolveTracks(leg.tracks, o.camera, options);
  ASSERT_EQ(r.windows.size(), 1u);
  const WindowSolution& w = r.windows[0];
  EXPECT_LT(AngleBetweenDeg(w.normal, leg.normal) / kDegPerRad, kNoiseFreeTol);
  ASSERT_EQ(w.link_lengths.size(), 2u);
  EXPECT_NEAR(w.link_lengths[0] / o.thigh_m, 1.0, kNoiseFreeTol);
  EXPECT_NEAR(w.link_lengths[1] / o.shank_m, 1.0, kNoiseFreeTol);
  EXPECT_EQ(r.trajectories.unit, "m");
  const JointTrajectory* waist = r.trajectories.Find("right", "waist");
  const JointTrajectory* ankle = r.trajectories.Find("right", "ankle");
  ASSERT_TRUE(waist && ankle);
  for (int f = 0; f < o.frames; ++f) {
    EXPECT_LT((waist->camera[f] - leg.waist[f]).norm() / o.thigh_m,
              kNoiseFreeTol);
    EXPECT_LT((ankle->camera[f] - leg.ankle[f]).norm() / o.thigh_m,
              kNoiseFreeTol);
    EXPECT_EQ(waist->source[f], PointSource::kMeasured);
    EXPECT_EQ(waist->window[f], 0);
  }
  EXPECT_NEAR(w.normal.dot(waist->camera[3]), w.d, kNoiseFreeTol * w.d);
  EXPECT_LT(w.rms_px, 1e-6);
}

TEST(Solver, RecoversNoiseFreeSingleLinksAndReconcilesTheKnee) {
  testing::SyntheticLegOptions o;
  o.yaw_deg = -25.0;
  o.pitch_deg = 6.0;
  const testing::SyntheticLeg leg = testing::MakeSyntheticLeg(o);
  SolveOptions options = AllFrames(LegModel::kSingleLink);
  options.known_thigh_length_m = o.thigh_m;
  const SolveResult r = SolveTracks(leg.tracks, o.camera, options);
  ASSERT_EQ(r.windows.size(), 2u);  // thigh and shank planes
  EXPECT_EQ(r.windows[0].chain, "waist-knee");
  EXPECT_EQ(r.windows[1].chain, "knee-ankle");
  for (const WindowSolution& w : r.windows) {
    EXPECT_LT(AngleBetweenDeg(w.normal, leg.normal) / kDegPerRad,
              kNoiseFreeTol);
  }
  EXPECT_NEAR(r.windows[1].link_lengths[0] / o.shank_m, 1.0, kNoiseFreeTol);
  const JointTrajectory* ankle = r.trajectories.Find("right", "ankle");
  const JointTrajectory* knee = r.trajectories.Find("right", "knee");
  for (int f = 0; f < o.frames; ++f) {
    EXPECT_LT((ankle->camera[f] - leg.ankle[f]).norm() / o.thigh_m,
              kNoiseFreeTol);
    EXPECT_LT((knee->camera[f] - leg.knee[f]).norm() / o.thigh_m,
              kNoiseFreeTol);
    EXPECT_EQ(knee->window[f], 0);  // the knee is the thigh's
    EXPECT_EQ(ankle->window[f], 1);
  }
}

TEST(Solver, NoisyTwoLinkNormalWithinOneDegreeAndBeatsSingleLink) {
  // 0.5 px noise, 1280x720, f = 1000 px, leg 4 m away walking at 30 deg to
  // the image plane, 30 frames.
  constexpr int kSeeds = 30;
  std::vector<double> two, single;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    testing::SyntheticLegOptions o;
    o.noise_px = 0.5;
    o.seed = seed;
    o.phase = 0.2 * seed;
    const testing::SyntheticLeg leg = testing::MakeSyntheticLeg(o);
    SolveOptions options = AllFrames();
    options.seed = seed;
    const SolveResult r2 = SolveTracks(leg.tracks, o.camera, options);
    two.push_back(AngleBetweenDeg(r2.windows[0].normal, leg.normal));
    options.model = LegModel::kSingleLink;
    const SolveResult r1 = SolveTracks(leg.tracks, o.camera, options);
    for (const WindowSolution& w : r1.windows) {
      single.push_back(AngleBetweenDeg(w.normal, leg.normal));
    }
  }
  const double median_two = Median(two), median_single = Median(single);
  std::printf("normal error median: two-link %.3f deg, single-link %.3f deg\n",
              median_two, median_single);
  EXPECT_LE(median_two, kNoisyMedianNormalTolDeg);
  EXPECT_LT(median_two, median_single);
}

TEST(Solver, WeakPerspectiveKeepsTheMirrorAsSecondMinimum) {
  // A telephoto view (f = 10000 px, 40 m away): perspective barely tells
  // the plane from its mirror (-nx, -ny).
  testing::SyntheticLegOptions o;
  o.camera = Camera::FromFocal(1280, 720, 10000.0);
  o.depth_m = 40.0;
  o.noise_px = 0.5;
  o.seed = 3;
  const testing::SyntheticLeg leg = testing::MakeSyntheticLeg(o);
  const SolveResult r = SolveTracks(leg.tracks, o.camera, AllFrames());
  const WindowSolution& w = r.windows[0];
  ASSERT_TRUE(w.alternative_normal.allFinite());
  EXPECT_TRUE(std::isfinite(w.ambiguity_margin));
  EXPECT_GT(w.ambiguity_margin, 1.0);  // one window: chosen by cost
  const Plane chosen = Plane::FromNormal(w.normal);
  EXPECT_LT(AngleBetweenDeg(w.alternative_normal, chosen.Mirror().UnitNormal()),
            10.0);
  EXPECT_LT(AngleBetweenDeg(w.normal, leg.normal), 5.0);
}

TEST(Solver, AutoWindowsFollowATurnWithOneScale) {
  testing::SyntheticLegOptions a;
  a.frames = 40;
  a.yaw_deg = 20.0;
  a.noise_px = 0.5;
  a.seed = 5;
  testing::SyntheticLegOptions b = a;
  b.yaw_deg = 50.0;
  b.seed = 6;
  b.phase = 1.0;
  const testing::SyntheticLeg la = testing::MakeSyntheticLeg(a);
  const testing::SyntheticLeg lb = testing::MakeSyntheticLeg(b);
  const Tracks2D tracks = Concatenate(la.tracks, lb.tracks);
  SolveOptions options;  // auto windows
  const SolveResult r = SolveTracks(tracks, a.camera, options);
  ASSERT_GE(r.windows.size(), 2u);
  for (const WindowSolution& w : r.windows) {
    // No window mixes the two planes by more than a step.
    const bool first = w.last_frame < 40 + options.window.step_frames;
    const bool second = w.first_frame >= 40 - options.window.step_frames;
    EXPECT_TRUE(first || second) << w.first_frame << "-" << w.last_frame;
    const Eigen::Vector3d& truth = w.first_frame >= 40 ? lb.normal : la.normal;
    EXPECT_LT(AngleBetweenDeg(w.normal, truth), 3.0);
    // One scale: the thigh is 1 in every window (within the noise).
    EXPECT_NEAR(w.link_lengths[0], 1.0, 0.02);
    EXPECT_NEAR(w.link_lengths[1] / w.link_lengths[0], a.shank_m / a.thigh_m,
                0.03);
  }
  // Every frame got a point from some window.
  const JointTrajectory* knee = r.trajectories.Find("right", "knee");
  for (int f = 0; f < tracks.num_frames(); ++f) {
    EXPECT_TRUE(knee->camera[f].allFinite()) << f;
    EXPECT_GE(knee->window[f], 0);
  }
}

TEST(Solver, MarkerStatusDecidesPointSource) {
  testing::SyntheticLegOptions o;
  testing::SyntheticLeg leg = testing::MakeSyntheticLeg(o);
  MarkerTrack* ankle = leg.tracks.Find("right", "ankle");
  ankle->status[5] = MarkerStatus::kPredicted;  // pixel kept
  ankle->status[7] = MarkerStatus::kLost;
  ankle->pixel[7] = {NAN, NAN};
  SolveOptions options = AllFrames();
  options.known_thigh_length_m = o.thigh_m;
  const SolveResult r = SolveTracks(leg.tracks, o.camera, options);
  const WindowSolution& w = r.windows[0];
  // Frames 5 and 7 are fitted on waist and knee; the ankle's link angle is
  // interpolated there (the predicted pixel is not used).
  EXPECT_EQ(w.num_frames, o.frames);
  EXPECT_EQ(w.num_frames_all_detected, o.frames - 2);
  const JointTrajectory* a = r.trajectories.Find("right", "ankle");
  const JointTrajectory* k = r.trajectories.Find("right", "knee");
  for (int f : {5, 7}) {
    EXPECT_EQ(a->source[f], PointSource::kModel) << f;
    ASSERT_TRUE(a->camera[f].allFinite()) << f;
    EXPECT_NEAR(w.normal.dot(a->camera[f]), w.d, 1e-9 * w.d);  // on the plane
    // Interpolated between its neighbours: near the truth (noise-free).
    EXPECT_LT((a->camera[f] - leg.ankle[f]).norm() / o.thigh_m, 0.02) << f;
    EXPECT_EQ(k->source[f], PointSource::kMeasured) << f;
  }
  EXPECT_EQ(a->source[6], PointSource::kMeasured);
}

TEST(Solver, HiddenMarkerBeyondTheFillLimitIsLeftMissing) {
  testing::SyntheticLegOptions o;
  testing::SyntheticLeg leg = testing::MakeSyntheticLeg(o);
  MarkerTrack* ankle = leg.tracks.Find("right", "ankle");
  SolveOptions options = AllFrames();
  const int first = 10, last = first + options.max_fill_frames;  // one more
  for (int f = first; f <= last; ++f) {
    ankle->status[f] = MarkerStatus::kLost;
    ankle->pixel[f] = {NAN, NAN};
  }
  const SolveResult r = SolveTracks(leg.tracks, o.camera, options);
  const JointTrajectory* a = r.trajectories.Find("right", "ankle");
  const JointTrajectory* k = r.trajectories.Find("right", "knee");
  for (int f = first; f <= last; ++f) {
    EXPECT_EQ(a->source[f], PointSource::kMissing) << f;
    EXPECT_FALSE(a->camera[f].allFinite()) << f;
    // The detected knee is still its ray on the window's plane.
    EXPECT_EQ(k->source[f], PointSource::kMeasured) << f;
  }
  EXPECT_EQ(r.windows[0].num_frames, o.frames - (last - first + 1));
  // One frame shorter: filled.
  ankle->status[last] = MarkerStatus::kDetected;
  ankle->pixel[last] = o.camera.PixelFromCamera(leg.ankle[last]);
  const SolveResult filled = SolveTracks(leg.tracks, o.camera, options);
  a = filled.trajectories.Find("right", "ankle");
  for (int f = first; f < last; ++f) {
    EXPECT_EQ(a->source[f], PointSource::kModel) << f;
  }
}

TEST(Solver, TwoLegsGetEquallyLongThighs) {
  testing::SyntheticLegOptions right;
  right.noise_px = 0.3;
  testing::SyntheticLegOptions left = right;
  left.leg = "left";
  left.depth_m = 4.3;
  left.phase = M_PI;
  left.seed = 2;
  const testing::SyntheticLeg r_leg = testing::MakeSyntheticLeg(right);
  const testing::SyntheticLeg l_leg = testing::MakeSyntheticLeg(left);
  Tracks2D tracks = r_leg.tracks;
  for (const MarkerTrack& m : l_leg.tracks.markers) tracks.markers.push_back(m);
  const SolveResult r = SolveTracks(tracks, right.camera, AllFrames());
  ASSERT_EQ(r.windows.size(), 2u);
  EXPECT_EQ(r.windows[0].leg, "right");
  EXPECT_EQ(r.windows[1].leg, "left");
  EXPECT_NEAR(r.windows[0].link_lengths[0], 1.0, 1e-9);
  EXPECT_NEAR(r.windows[1].link_lengths[0], 1.0, 1e-9);
  EXPECT_EQ(r.trajectories.unit, "thigh");
  EXPECT_EQ(r.windows[1].window, 1);
  EXPECT_EQ(r.trajectories.Find("left", "ankle")->window[0], 1);
}

// A detected marker is reported where its ray meets its joint's plane, so
// it reprojects onto its own pixel; the rigid model's point (the option
// off) does not under noise.
TEST(Solver, DetectedMarkersAreReportedOnTheirRays) {
  testing::SyntheticLegOptions o;
  o.noise_px = 0.5;
  const testing::SyntheticLeg leg = testing::MakeSyntheticLeg(o);
  for (bool on_rays : {true, false}) {
    SolveOptions options = AllFrames();
    options.measured_on_rays = on_rays;
    const SolveResult r = SolveTracks(leg.tracks, o.camera, options);
    double sum2 = 0.0;
    int n = 0;
    for (const MarkerTrack& m : leg.tracks.markers) {
      const JointTrajectory* t = r.trajectories.Find(m.leg, m.joint);
      ASSERT_NE(t, nullptr);
      for (int f = 0; f < o.frames; ++f) {
        ASSERT_EQ(t->source[f], PointSource::kMeasured);
        const Eigen::Vector2d e =
            o.camera.PixelFromCamera(t->camera[f]) - m.pixel[f];
        sum2 += e.squaredNorm();
        ++n;
      }
    }
    const double rms_px = std::sqrt(sum2 / n);
    if (on_rays) {
      EXPECT_LT(rms_px, 1e-6);
    } else {
      EXPECT_GT(rms_px, 0.2);  // the model's residual, about the noise
    }
  }
}

// Markers offset along the normal (lateral knee and ankle markers beside
// the waist's plane) within SolveOptions::max_joint_offset are modelled by
// joint offsets; beyond it the refit is not kept.
TEST(Solver, JointOffsetsBeyondTheBoundAreNotKept) {
  testing::SyntheticLegOptions o;
  o.frames = 40;
  o.noise_px = 0.2;
  testing::SyntheticLeg leg = testing::MakeSyntheticLeg(o);
  // Knee 3 cm and ankle 6 cm off the waist's plane, towards the camera.
  const double knee_off = 0.03, ankle_off = 0.06;  // metres
  Tracks2D tracks = leg.tracks;
  testing::TestRandom random(7);
  for (int f = 0; f < o.frames; ++f) {
    const Eigen::Vector3d knee = leg.knee[f] - knee_off * leg.normal;
    const Eigen::Vector3d ankle = leg.ankle[f] - ankle_off * leg.normal;
    tracks.Find("right", "knee")->pixel[f] =
        o.camera.PixelFromCamera(knee) +
        o.noise_px * Eigen::Vector2d(random.Normal(), random.Normal());
    tracks.Find("right", "ankle")->pixel[f] =
        o.camera.PixelFromCamera(ankle) +
        o.noise_px * Eigen::Vector2d(random.Normal(), random.Normal());
  }
  SolveOptions options = AllFrames();
  options.known_thigh_length_m = o.thigh_m;
  const SolveResult kept = SolveTracks(tracks, o.camera, options);
  ASSERT_EQ(kept.windows.size(), 1u);
  ASSERT_EQ(kept.windows[0].joint_offsets.size(), 2u);
  // Offsets along the (z > 0) normal: towards the camera is negative.
  EXPECT_NEAR(kept.windows[0].joint_offsets[0], -knee_off, 0.015);
  EXPECT_NEAR(kept.windows[0].joint_offsets[1], -ankle_off, 0.015);
  // The ankle's offset is 0.13 thigh lengths: a bound below it drops them.
  // (One leg alone: no waist is placed by the pelvis prior, so the untied
  // bound holds; the tied one does not apply.)
  options.max_joint_offset = 0.1;
  const SolveResult tied_bound = SolveTracks(tracks, o.camera, options);
  EXPECT_NE(tied_bound.windows[0].joint_offsets[1], 0.0);
  options.max_untied_joint_offset = 0.1;
  const SolveResult dropped = SolveTracks(tracks, o.camera, options);
  for (double off : dropped.windows[0].joint_offsets) EXPECT_EQ(off, 0.0);
  options.max_joint_offset = 0.0;
  EXPECT_THROW(options.Check(), InputError);
  options.max_joint_offset = 0.3;
  options.max_untied_joint_offset = -1.0;
  EXPECT_THROW(options.Check(), InputError);
}

// A knee marker 3 cm out of line with the waist and ankle markers (a
// kink): the fit's kink is held towards the line by RefineOptions::kink_sd
// (0.02 thighs, 9 mm), since far legs otherwise kept kinks of 2-3 cm that
// the 3D knee angle reads as flexion; without the prior the data's kink is
// kept. (One prior sd weighs as half a pixel of one residual, so well-
// measured data still move it.)
TEST(Solver, KneeOutOfLineIsHeldTowardsTheLine) {
  testing::SyntheticLegOptions o;
  o.frames = 40;
  o.noise_px = 0.2;
  const testing::SyntheticLeg leg = testing::MakeSyntheticLeg(o);
  Tracks2D tracks = leg.tracks;
  testing::TestRandom random(9);
  for (int f = 0; f < o.frames; ++f) {
    tracks.Find("right", "knee")->pixel[f] =
        o.camera.PixelFromCamera(leg.knee[f] - 0.03 * leg.normal) +
        o.noise_px * Eigen::Vector2d(random.Normal(), random.Normal());
  }
  auto kink = [&](const SolveOptions& options) -> double {
    const SolveResult r = SolveTracks(tracks, o.camera, options);
    const std::vector<double>& off = r.windows.at(0).joint_offsets;
    if (off.size() != 2u) return NAN;
    const double l1 = r.windows[0].link_lengths[0];
    const double l2 = r.windows[0].link_lengths[1];
    return std::abs(off[0] - l1 / (l1 + l2) * off[1]);  // metres
  };
  SolveOptions options = AllFrames();
  options.known_thigh_length_m = o.thigh_m;
  options.refine.kink_sd = 1e3;
  const double free_kink = kink(options);
  options.refine.kink_sd = 0.02;
  const double held_kink = kink(options);
  EXPECT_NEAR(free_kink, 0.03, 0.005);     // the data's kink
  EXPECT_LT(held_kink, 0.85 * free_kink);  // measured: 2.2 against 3.0 cm
  options.refine.kink_sd = 0.0;
  EXPECT_THROW(options.Check(), InputError);
}

// The far leg's waist is never seen (placed by the pelvis prior) and its
// knee is hidden in the clip's last frames while the leg straightens: the
// knee's angle there is extrapolated from the frames before, not left to
// the link lengths alone, which a nearly straight leg turns into degrees of
// error for every millimetre of the placed waist's -- and the far hip bobs
// by 1.5 cm (pelvis obliquity) where the prior puts it on the near hip's
// line. Measured: 2.7 / 2.8 / 3.8 deg error in the 3 hidden frames; 10 /
// 12 / 17 deg from the lengths alone (the leg straight).
TEST(Solver, KneeHiddenAtTheEndBesideAPlacedWaistFollowsItsMotion) {
  testing::SyntheticLegOptions right;
  right.frames = 40;
  right.noise_px = 0.2;
  testing::SyntheticLegOptions left = right;
  left.leg = "left";
  left.phase = -1.3;  // the knee extends from 27 to 17 deg in the last frames
  left.seed = 2;
  right.phase = left.phase - M_PI;
  const testing::SyntheticLeg r_leg = testing::MakeSyntheticLeg(right);
  testing::SyntheticLeg l_leg = testing::MakeSyntheticLeg(left);
  // The left leg's plane 18 cm behind the right one's, along the normal,
  // bobbing up and down once a stride.
  Tracks2D tracks = r_leg.tracks;
  std::vector<Eigen::Vector3d>* points[3] = {&l_leg.waist, &l_leg.knee,
                                             &l_leg.ankle};
  for (int j = 0; j < 3; ++j) {
    MarkerTrack m = l_leg.tracks.markers[j];
    for (int f = 0; f < left.frames; ++f) {
      const double bob =
          0.015 *
          std::cos(2.0 * M_PI * left.stride_hz * f / left.fps + left.phase);
      (*points[j])[f] += 0.18 * r_leg.normal + Eigen::Vector3d(0, bob, 0);
      m.pixel[f] = left.camera.PixelFromCamera((*points[j])[f]);
    }
    tracks.markers.push_back(m);
  }
  MarkerTrack* waist = tracks.Find("left", "waist");
  for (int f = 0; f < left.frames; ++f) {
    waist->status[f] = MarkerStatus::kLost;
    waist->pixel[f] = Eigen::Vector2d::Constant(NAN);
  }
  MarkerTrack* knee = tracks.Find("left", "knee");
  const int first_hidden = left.frames - 3;
  for (int f = first_hidden; f < left.frames; ++f) {
    knee->status[f] = MarkerStatus::kLost;
    knee->pixel[f] = Eigen::Vector2d::Constant(NAN);
  }
  const SolveResult r = SolveTracks(tracks, right.camera, AllFrames());
  const JointTrajectory* w = r.trajectories.Find("left", "waist");
  const JointTrajectory* k = r.trajectories.Find("left", "knee");
  const JointTrajectory* a = r.trajectories.Find("left", "ankle");
  ASSERT_TRUE(w && k && a);
  auto flexion = [](const Eigen::Vector3d& w, const Eigen::Vector3d& k,
                    const Eigen::Vector3d& a) {
    const Eigen::Vector3d u = (k - w).normalized(), v = (a - k).normalized();
    return std::acos(std::clamp(u.dot(v), -1.0, 1.0)) * kDegPerRad;
  };
  for (int f = first_hidden; f < left.frames; ++f) {
    ASSERT_TRUE(k->camera[f].allFinite()) << f;
    EXPECT_EQ(k->source[f], PointSource::kModel) << f;
    const double truth = flexion(l_leg.waist[f], l_leg.knee[f], l_leg.ankle[f]);
    const double estimate = flexion(w->camera[f], k->camera[f], a->camera[f]);
    EXPECT_NEAR(estimate, truth, 5.0) << f;
  }
}

TEST(Solver, SpecialPlanesRecoverNoiseFreeLegs) {
  testing::SyntheticLegOptions o;
  o.yaw_deg = 0.0;
  const testing::SyntheticLeg side = testing::MakeSyntheticLeg(o);
  SolveOptions options = AllFrames();
  options.constraint = PlaneConstraint::kFrontoParallel;
  SolveResult r = SolveTracks(side.tracks, o.camera, options);
  EXPECT_EQ(r.windows[0].normal, Eigen::Vector3d::UnitZ());
  EXPECT_EQ(r.windows[0].genetic.termination, GeneticTermination::kNoGenes);
  EXPECT_LT(r.windows[0].rms_px, 1e-6);

  o.yaw_deg = 35.0;
  const testing::SyntheticLeg turned = testing::MakeSyntheticLeg(o);
  options.constraint = PlaneConstraint::kParallelToY;
  r = SolveTracks(turned.tracks, o.camera, options);
  EXPECT_EQ(r.windows[0].normal.y(), 0.0);
  EXPECT_LT(AngleBetweenDeg(r.windows[0].normal, turned.normal) / kDegPerRad,
            kNoiseFreeTol);
}

TEST(Solver, SameSeedGivesTheSameResult) {
  testing::SyntheticLegOptions o;
  o.noise_px = 0.5;
  const testing::SyntheticLeg leg = testing::MakeSyntheticLeg(o);
  const SolveResult a = SolveTracks(leg.tracks, o.camera, AllFrames());
  const SolveResult b = SolveTracks(leg.tracks, o.camera, AllFrames());
  EXPECT_EQ(a.windows[0].normal, b.windows[0].normal);
  EXPECT_EQ(a.windows[0].genetic.evaluations, b.windows[0].genetic.evaluations);
}

TEST(Solver, TooFewFramesIsAnInputErrorNamingTheNeed) {
  testing::SyntheticLegOptions o;
  o.frames = 3;
  const testing::SyntheticLeg leg = testing::MakeSyntheticLeg(o);
  try {
    SolveTracks(leg.tracks, o.camera, AllFrames(LegModel::kSingleLink));
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("3 frames"), std::string::npos) << m;
    EXPECT_NE(m.find("at least 4"), std::string::npos) << m;
  }
  // Two links need only 3.
  EXPECT_NO_THROW(SolveTracks(leg.tracks, o.camera, AllFrames()));
}

TEST(Solver, LegWithTooFewFramesIsLeftMissingBesideASolvableOne) {
  testing::SyntheticLegOptions o;
  const testing::SyntheticLeg right = testing::MakeSyntheticLeg(o);
  o.leg = "left";
  testing::SyntheticLeg left = testing::MakeSyntheticLeg(o);
  for (MarkerTrack& m : left.tracks.markers) {
    for (int f = 2; f < o.frames; ++f) {
      m.status[f] = MarkerStatus::kLost;
      m.pixel[f] = {NAN, NAN};
    }
  }
  Tracks2D tracks = right.tracks;
  for (const MarkerTrack& m : left.tracks.markers) tracks.markers.push_back(m);
  const SolveResult r = SolveTracks(tracks, o.camera, AllFrames());
  ASSERT_EQ(r.windows.size(), 1u);
  EXPECT_EQ(r.windows[0].leg, "right");
  const JointTrajectory* knee = r.trajectories.Find("left", "knee");
  ASSERT_TRUE(knee);
  EXPECT_EQ(knee->source[0], PointSource::kMissing);
}

TEST(Solver, MissingJointsAreAnInputErrorListingWhatIsThere) {
  testing::SyntheticLegOptions o;
  const testing::SyntheticLeg leg = testing::MakeSyntheticLeg(o);
  SolveOptions options = AllFrames();
  options.links = {{"hip", "knee"}, {"knee", "ankle"}};
  try {
    SolveTracks(leg.tracks, o.camera, options);
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("hip-knee"), std::string::npos) << m;
    EXPECT_NE(m.find("right: waist,knee,ankle"), std::string::npos) << m;
  }
}

TEST(SolveOptions, CheckNamesTheBadFieldAndValue) {
  auto message = [](const SolveOptions& o) {
    try {
      o.Check();
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  SolveOptions o;
  o.model = LegModel::kPerFramePlane;
  EXPECT_NE(message(o).find("model = per-frame-plane"), std::string::npos);
  o = SolveOptions();
  o.links = {{"waist", "knee"}, {"ankle", "toe"}};
  EXPECT_NE(message(o).find("links = waist-knee,ankle-toe"), std::string::npos);
  o.model = LegModel::kSingleLink;  // separate links need no chain
  EXPECT_EQ(message(o), "");
  o = SolveOptions();
  o.beta = 0;
  EXPECT_NE(message(o).find("beta = 0"), std::string::npos);
  o = SolveOptions();
  o.genetic.population_size = 1;
  EXPECT_NE(message(o).find("population_size = 1"), std::string::npos);
  o = SolveOptions();
  o.known_thigh_length_m = -0.4;
  EXPECT_NE(message(o).find("known_thigh_length_m = -0.4"), std::string::npos);
  o = SolveOptions();
  o.max_fill_frames = -1;
  EXPECT_NE(message(o).find("max_fill_frames = -1"), std::string::npos);
  o = SolveOptions();
  o.pelvis_sd_thigh = 0;
  EXPECT_NE(message(o).find("pelvis_sd_thigh = 0"), std::string::npos);
  o = SolveOptions();
  o.pelvis_axis_weight = 1.5;
  EXPECT_NE(message(o).find("pelvis_axis_weight = 1.5"), std::string::npos);
  o = SolveOptions();
  o.length_ratio_sd = -1;
  EXPECT_NE(message(o).find("length_ratio_sd = -1"), std::string::npos);
  o = SolveOptions();
  o.refine.offset_sd = 0;
  EXPECT_NE(message(o).find("offset_sd = 0"), std::string::npos);
  EXPECT_EQ(message(SolveOptions()), "");
}

TEST(Solver, LinksParseAndFormat) {
  const auto links = ParseLinks("waist-knee,knee-ankle");
  ASSERT_EQ(links.size(), 2u);
  EXPECT_EQ(links[1].first, "knee");
  EXPECT_EQ(links[1].second, "ankle");
  EXPECT_EQ(FormatLinks(links), "waist-knee,knee-ankle");
  EXPECT_THROW(ParseLinks("waist"), InputError);
  EXPECT_THROW(ParseLinks("a-b-c"), InputError);
  EXPECT_THROW(ParseLinks("a-a"), InputError);
  EXPECT_THROW(ParseLinks(""), InputError);
}

TEST(Solver, PlanesCsvFollowsTheContract) {
  testing::SyntheticLegOptions o;
  o.noise_px = 0.5;
  testing::SyntheticLeg leg = testing::MakeSyntheticLeg(o);
  for (int i = 0; i < leg.tracks.num_frames(); ++i) leg.tracks.frame[i] += 100;
  const SolveResult r = SolveTracks(leg.tracks, o.camera, AllFrames());
  testing::TempDir dir("planes");
  WritePlanesCsv(dir / "planes.csv", r.windows);
  CsvReader csv(dir / "planes.csv",
                {"leg", "window", "first_frame", "last_frame", "nx", "ny", "nz",
                 "d", "rms_px", "normal_sd_deg"});
  ASSERT_TRUE(csv.Next());
  EXPECT_EQ(csv.Text("leg"), "right");
  EXPECT_EQ(csv.Integer("first_frame"), 100);  // frame numbers, not rows
  EXPECT_EQ(csv.Integer("last_frame"), 100 + o.frames - 1);
  const Eigen::Vector3d n(csv.Number("nx"), csv.Number("ny"), csv.Number("nz"));
  EXPECT_NEAR(n.norm(), 1.0, 1e-9);
  EXPECT_GT(csv.Number("d"), 0.0);
  EXPECT_GT(csv.Number("normal_sd_deg"), 0.0);
  EXPECT_FALSE(csv.Next());
  const std::string report = r.BriefReport();
  EXPECT_NE(report.find("right w0"), std::string::npos) << report;
  EXPECT_NE(report.find("GA:"), std::string::npos) << report;
  EXPECT_NE(report.find("LM:"), std::string::npos) << report;
}

}  // namespace
}  // namespace coplanar
