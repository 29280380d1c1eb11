// Tracking on frames drawn here: a toy two-legged walker whose markers are
// hidden, and look-alikes placed, frame by frame.
#include "coplanar/track/tracker.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <opencv2/imgproc.hpp>
#include <set>

#include "coplanar/core/error.h"
#include "coplanar/detect/detector.h"
#include "tracking_test_util.h"

namespace coplanar {
namespace {

using testing::AddNoise;
using testing::DrawDisc;

constexpr double kDrawnTolPx = 0.2;  // centroid error on clean drawn frames

// Waist, knee, ankle of two legs swinging in opposite phase while the
// walker moves right; pixels.
struct ToyWalker {
  double speed = 5.0;  // pixels per frame
  double link = 100.0;
  double radius = 6.0;
  double leg_offset = 150.0;  // between the legs' waists, pixels
  // A walker going away obliquely: image sizes (links, radii) scale by
  // 1 / (1 + recede x frame) (perspective, depth growing linearly), and the
  // legs' swing is seen foreshortened by `oblique` (cos of the angle between
  // the legs' plane and the image plane).
  double recede = 0.0;
  double oblique = 1.0;
  // With depth_along_x, each marker's size follows its own depth, growing
  // with its image x (going away obliquely: depth grows along the walking
  // direction, as x does), by `recede` per `speed` pixels: a foot in swing,
  // moving faster than the hip, recedes faster; one in stance not at all.
  bool depth_along_x = false;
  // Legs seen steeply (walking away at 60 deg): a shank swinging in depth
  // shortens in the image by up to this fraction as the knee flexes.
  double shank_foreshortening = 0.0;
  // The knee's flexion, radians per unit of the bend cycle (0..2): 0.3
  // walks; above about 0.8 the ankle rises above the knee in swing
  // (running).
  double knee_bend = 0.3;
  double Scale(int frame) const { return 1.0 / (1.0 + recede * frame); }
  double Radius(int frame) const { return radius * Scale(frame); }
  double MarkerRadius(int frame, int leg, int joint) const {
    if (!depth_along_x) return Radius(frame);
    const double x = Joint(frame, leg, joint).x();
    return radius / (1.0 + recede / speed * (x - 100));
  }
  Eigen::Vector2d Joint(int frame, int leg, int joint) const {
    const double phase = 2 * M_PI * frame / 30.0 + leg * M_PI;
    const double scale = Scale(frame);
    const Eigen::Vector2d waist(100 + speed * frame + leg_offset * leg * scale,
                                120 + 3 * std::sin(2 * phase));
    if (joint == 0) return waist;
    const double l = link * scale;
    const double thigh = 0.35 * std::sin(phase);
    const Eigen::Vector2d knee =
        waist + l * Eigen::Vector2d(oblique * std::sin(thigh), std::cos(thigh));
    if (joint == 1) return knee;
    const double bend = 1 + std::sin(phase + 1.0);  // 0..2
    const double shank = thigh - knee_bend * bend;
    const double ls = l * (1 - 0.5 * shank_foreshortening * bend);
    return knee +
           ls * Eigen::Vector2d(oblique * std::sin(shank), std::cos(shank));
  }
};

const cv::Scalar kColour[2] = {cv::Scalar(0, 220, 0), cv::Scalar(220, 0, 220)};

// Runs detector + tracker over `frames` frames drawn by `draw`, applying
// revisions (backfill) as TrackVideo does. Returns [frame][leg][joint].
using Frames = std::vector<std::vector<std::vector<TrackedMarker>>>;
Frames RunTracker(int frames, const std::function<void(int, cv::Mat*)>& draw,
                  const TrackerOptions& options = {},
                  MarkerTracker** keep = nullptr) {
  static MarkerSet markers = MarkerSet::Default();
  MarkerDetector detector(markers, DetectOptions());
  auto* tracker = new MarkerTracker(markers, options);
  Frames out;
  for (int f = 0; f < frames; ++f) {
    cv::Mat img(480, 800, CV_8UC3, cv::Scalar(110, 118, 115));
    draw(f, &img);
    AddNoise(&img, 2.0, 1000 + f);
    bool full = true;
    const auto windows = tracker->SearchWindows(img.cols, img.rows, &full);
    const TrackerFrame& r =
        tracker->Update(detector.Detect(img, full ? nullptr : &windows));
    out.push_back(r.legs);
    const int from = tracker->first_revised_frame();
    for (int g = std::max(0, from); from >= 0 && g < f; ++g) {
      out[g] = tracker->Recent(g)->legs;
    }
  }
  tracker->Finish();
  for (int g = std::max(0, tracker->first_revised_frame());
       tracker->first_revised_frame() >= 0 && g < frames; ++g) {
    out[g] = tracker->Recent(g)->legs;
  }
  if (keep) {
    *keep = tracker;
  } else {
    delete tracker;
  }
  return out;
}

void DrawWalker(const ToyWalker& w, int f, cv::Mat* img,
                const std::set<std::pair<int, int>>& hidden = {}) {
  for (int leg = 0; leg < 2; ++leg) {
    for (int j = 0; j < 3; ++j) {
      if (hidden.count({leg, j})) continue;
      DrawDisc(img, w.Joint(f, leg, j), w.MarkerRadius(f, leg, j),
               kColour[leg]);
    }
  }
}

// Draws the walker with joint (leg, joint) hidden in frames [from, to].
std::function<void(int, cv::Mat*)> DrawHiding(const ToyWalker& w, int leg,
                                              int joint, int from, int to) {
  return [&w, leg, joint, from, to](int f, cv::Mat* img) {
    std::set<std::pair<int, int>> hidden;
    if (f >= from && f <= to) hidden.insert({leg, joint});
    DrawWalker(w, f, img, hidden);
  };
}

// Every marker of every frame is detected within kDrawnTolPx of the
// walker's joint, except `skip_leg`/`skip_joint` in frames [from, to].
void ExpectAllDetectedExcept(const Frames& out, const ToyWalker& w,
                             int skip_leg = -1, int skip_joint = -1,
                             int from = 0, int to = -1) {
  for (int f = 0; f < static_cast<int>(out.size()); ++f) {
    for (int leg = 0; leg < 2; ++leg) {
      for (int j = 0; j < 3; ++j) {
        if (leg == skip_leg && j == skip_joint && f >= from && f <= to) {
          continue;
        }
        const TrackedMarker& m = out[f][leg][j];
        ASSERT_EQ(m.status, MarkerStatus::kDetected)
            << "frame " << f << " leg " << leg << " joint " << j;
        EXPECT_LT((m.pixel - w.Joint(f, leg, j)).norm(), kDrawnTolPx);
      }
    }
  }
}

TEST(Tracker, FollowsBothLegsFromTheFirstFrame) {
  const ToyWalker w;
  const Frames out =
      RunTracker(60, [&](int f, cv::Mat* img) { DrawWalker(w, f, img); });
  ASSERT_EQ(out.size(), 60u);
  ExpectAllDetectedExcept(out, w);
}

TEST(Tracker, HiddenJointIsPredictedThenLostThenFoundAgain) {
  const ToyWalker w;
  TrackerOptions options;
  options.max_predicted_frames = 5;
  const int hide_from = 20, hide_to = 35;  // inclusive
  const Frames out =
      RunTracker(60, DrawHiding(w, 0, 1, hide_from, hide_to), options);
  for (int f = hide_from; f <= hide_to; ++f) {
    const TrackedMarker& knee = out[f][0][1];
    if (f < hide_from + 5) {
      EXPECT_EQ(knee.status, MarkerStatus::kPredicted) << "frame " << f;
    } else {
      EXPECT_EQ(knee.status, MarkerStatus::kLost) << "frame " << f;
      EXPECT_TRUE(std::isnan(knee.pixel.x()));
    }
  }
  // Found again (by geometry: between waist and ankle at the link lengths)
  // and the frames since it reappeared filled in.
  for (int f = hide_to + 1; f < 60; ++f) {
    const TrackedMarker& knee = out[f][0][1];
    ASSERT_EQ(knee.status, MarkerStatus::kDetected) << "frame " << f;
    EXPECT_LT((knee.pixel - w.Joint(f, 0, 1)).norm(), kDrawnTolPx);
  }
  // The other joints were never disturbed.
  for (int f = 0; f < 60; ++f) {
    EXPECT_EQ(out[f][0][0].status, MarkerStatus::kDetected);
    EXPECT_EQ(out[f][0][2].status, MarkerStatus::kDetected);
  }
}

// Issue 11: a joint back in the last two frames of the stream is too new
// for Update() to confirm; Finish() confirms it there, with backfill.
TEST(Tracker, LostJointBackInTheLastFramesIsConfirmedAtFinish) {
  const ToyWalker w;
  TrackerOptions options;
  options.max_predicted_frames = 5;
  const int frames = 50;
  for (int back : {1, 2}) {
    const Frames out =
        RunTracker(frames, DrawHiding(w, 0, 1, 20, frames - 1 - back), options);
    for (int f = frames - back; f < frames; ++f) {
      const TrackedMarker& knee = out[f][0][1];
      ASSERT_EQ(knee.status, MarkerStatus::kDetected)
          << "back " << back << " frame " << f;
      EXPECT_LT((knee.pixel - w.Joint(f, 0, 1)).norm(), kDrawnTolPx);
    }
    EXPECT_EQ(out[frames - back - 1][0][1].status, MarkerStatus::kLost);
  }
}

// Issue 11: a lost joint is named by continuity (its links' lengths now
// and in the frames before), not by image height. A running leg's ankle,
// lost for 10 frames, comes back above its knee (swing) and is found
// again there.
TEST(Tracker, LostAnkleBackAboveItsKneeIsFoundAgain) {
  ToyWalker w;
  w.knee_bend = 1.3;
  TrackerOptions options;
  options.max_predicted_frames = 5;
  // The frames of the second cycle where the ankle is above the knee.
  int above_from = -1, above_to = -1;
  for (int f = 30; f < 60; ++f) {
    if (w.Joint(f, 0, 2).y() < w.Joint(f, 0, 1).y() - 10) {
      if (above_from < 0) above_from = f;
      above_to = f;
    } else if (above_from >= 0) {
      break;
    }
  }
  ASSERT_GE(above_to - above_from, 6);
  const int hide_to = above_from;  // back in the first frame above
  const Frames out = RunTracker(
      above_to + 1, DrawHiding(w, 0, 2, hide_to - 10, hide_to), options);
  EXPECT_EQ(out[hide_to - 2][0][2].status, MarkerStatus::kLost);
  for (int f = hide_to + 1; f <= above_to; ++f) {
    const TrackedMarker& ankle = out[f][0][2];
    ASSERT_EQ(ankle.status, MarkerStatus::kDetected) << "frame " << f;
    EXPECT_LT((ankle.pixel - w.Joint(f, 0, 2)).norm(), kDrawnTolPx);
    EXPECT_LT(ankle.pixel.y(), out[f][0][1].pixel.y()) << "frame " << f;
  }
}

// A walker going away at 45 deg to the image plane: while the knee is
// hidden (and then lost), the walker's distance grows and the leg's links
// shrink in the image (from 74 to 57 % of their size at the start), far
// more than link_tolerance. The knee must be found again when it comes
// back (links compared with the lengths they were seen at, relative to the
// markers' size, which follows the distance).
TEST(Tracker, LostJointOfALegGoingAwayObliquelyIsFoundAgain) {
  ToyWalker w;
  w.recede = 0.018;
  w.oblique = std::cos(M_PI / 4);
  w.radius = 8.0;
  TrackerOptions options;
  options.max_predicted_frames = 5;
  const int frames = 55, hide_from = 15, hide_to = 36;  // inclusive
  const Frames out =
      RunTracker(frames, DrawHiding(w, 0, 1, hide_from, hide_to), options);
  for (int f = hide_from + 5; f <= hide_to; ++f) {
    EXPECT_EQ(out[f][0][1].status, MarkerStatus::kLost) << "frame " << f;
  }
  // Found again, with the frames since it came back filled in.
  for (int f = hide_to + 1; f < frames; ++f) {
    const TrackedMarker& knee = out[f][0][1];
    ASSERT_EQ(knee.status, MarkerStatus::kDetected) << "frame " << f;
    EXPECT_LT((knee.pixel - w.Joint(f, 0, 1)).norm(), kDrawnTolPx);
  }
  ASSERT_EQ(static_cast<int>(out.size()), frames);
  ExpectAllDetectedExcept(out, w, 0, 1, hide_from, hide_to);
}

// Legs seen steeply (walking away at 60 deg, tests/pipeline): a shank's
// image length changes by up to 5 % a frame, faster than the running link
// length follows (it lagged by more than link_tolerance, and the ankle was
// refused as a broken link in half the frames). A link measured in
// consecutive frames is held to its last length instead. And a link never
// measured yet (the second leg's ankle) is compared with the lengths the
// other leg's link was seen at, not with its current length: the legs
// swing in opposite phase, so here one shank is short while the other is
// long, and the second leg's ankle was never acquired.
TEST(Tracker, ShankShorteningFastInASteepViewStaysDetected) {
  ToyWalker w;
  w.shank_foreshortening = 0.5;
  const double l0 = (w.Joint(0, 0, 2) - w.Joint(0, 0, 1)).norm();
  double shortest = l0, longest = l0;
  for (int f = 0; f < 60; ++f) {
    const double l = (w.Joint(f, 0, 2) - w.Joint(f, 0, 1)).norm();
    shortest = std::min(shortest, l), longest = std::max(longest, l);
  }
  ASSERT_LT(shortest, 0.6 * longest);
  const Frames out =
      RunTracker(60, [&](int f, cv::Mat* img) { DrawWalker(w, f, img); });
  ExpectAllDetectedExcept(out, w);
}

// A joint lost while hidden comes back in a slow phase (the knee of a leg
// in stance moves ~2 px a frame here, the waist 5) shortly before the clip
// ends: its blob moves less than 5 % of the chain in the frames left, but
// the leg moves meanwhile. It must be found again (with backfill), as the
// far knee of the planar gait at 45 deg (tests/pipeline/accuracy_test.cc).
TEST(Tracker, LostJointBackInASlowPhaseIsFoundBeforeTheClipEnds) {
  const ToyWalker w;
  TrackerOptions options;
  options.max_predicted_frames = 4;
  const int frames = 18, hide_from = 7, hide_to = 13;  // inclusive
  const double chain = 2 * w.link;
  ASSERT_LT((w.Joint(frames - 1, 0, 1) - w.Joint(hide_to + 1, 0, 1)).norm(),
            0.05 * chain);
  const Frames out =
      RunTracker(frames, DrawHiding(w, 0, 1, hide_from, hide_to), options);
  EXPECT_EQ(out[hide_to][0][1].status, MarkerStatus::kLost);
  for (int f = hide_to + 1; f < frames; ++f) {
    const TrackedMarker& knee = out[f][0][1];
    ASSERT_EQ(knee.status, MarkerStatus::kDetected) << "frame " << f;
    EXPECT_LT((knee.pixel - w.Joint(f, 0, 1)).norm(), kDrawnTolPx);
  }
}

// A marker back after a gap is often still partly covered (coming out from
// behind the other leg): its blob must then look whole (size, roundness and
// outline: TrackerOptions::returning_cover_score). Here the knee, hidden for
// 3 frames, comes back for one frame with a quarter of its area missing (a
// blob the older shape test alone, whose area term counts less after a gap,
// takes).
TEST(Tracker, MarkerBackAfterAGapMustLookWhole) {
  const ToyWalker w;
  const int hide_from = 20, partial = 23;  // hidden 20-22, partial at 23
  auto draw = [&](int f, cv::Mat* img) {
    std::set<std::pair<int, int>> hidden;
    if (f >= hide_from && f <= partial) hidden.insert({0, 1});
    DrawWalker(w, f, img, hidden);
    if (f == partial) {
      DrawDisc(img, w.Joint(f, 0, 1), std::sqrt(0.75) * w.radius, kColour[0]);
    }
  };
  const Frames out = RunTracker(40, draw);
  for (int f = hide_from; f <= partial; ++f) {
    EXPECT_EQ(out[f][0][1].status, MarkerStatus::kPredicted) << "frame " << f;
  }
  for (int f = partial + 1; f < 40; ++f) {
    ASSERT_EQ(out[f][0][1].status, MarkerStatus::kDetected) << "frame " << f;
    EXPECT_LT((out[f][0][1].pixel - w.Joint(f, 0, 1)).norm(), kDrawnTolPx);
  }
  // Without the rule the partial blob is taken.
  TrackerOptions off;
  off.returning_cover_score = 0;
  EXPECT_EQ(RunTracker(40, draw, off)[partial][0][1].status,
            MarkerStatus::kDetected);
}

// A small marker (4 px radius, a walker far away) going into cover while
// tracked: 30 % of it still shows, as a blob of 2.3 px radius (drawn
// here as a smaller disc: round, as the far knee's sliver at 5 m measured,
// circularity 0.90). The shape tolerance, wider for small markers (their
// shapes are noisier), must follow the marker's size, not the blob's -- a
// partly hidden blob is small because it is hidden. (Taken, the far knee's
// prediction ran away with the blob's jump: recall 93.6 -> 100 % on that
// clip with the fix.)
TEST(Tracker, SmallMarkerGoingIntoCoverIsNotTakenForWhole) {
  ToyWalker w;
  w.radius = 4.2;
  w.link = 60.0;
  const int covered = 20;
  auto draw = [&](int f, cv::Mat* img) {
    std::set<std::pair<int, int>> hidden;
    if (f == covered) hidden.insert({0, 1});
    DrawWalker(w, f, img, hidden);
    if (f == covered) {
      DrawDisc(img, w.Joint(f, 0, 1), std::sqrt(0.3) * w.Radius(f), kColour[0]);
    }
  };
  const Frames out = RunTracker(30, draw);
  EXPECT_NE(out[covered][0][1].status, MarkerStatus::kDetected);
  for (int f = covered + 1; f < 30; ++f) {
    ASSERT_EQ(out[f][0][1].status, MarkerStatus::kDetected) << "frame " << f;
    EXPECT_LT((out[f][0][1].pixel - w.Joint(f, 0, 1)).norm(), kDrawnTolPx);
  }
}

// Going away obliquely, a foot in swing recedes faster than the rest of the
// leg: hidden for 4 frames of its swing, the ankle comes back whole with
// 23 % of its area gone (against 12 % for the waist). Its blob
// must be taken as soon as it is back, not refused as partly covered
// against its size before the gap (TrackerOptions::returning_cover_score;
// the leg's size change alone is not enough).
TEST(Tracker, RecedingMarkerBackAfterAGapSmallerIsDetected) {
  ToyWalker w;
  w.recede = 0.02;
  w.oblique = std::cos(M_PI / 4);
  w.radius = 8.0;
  w.depth_along_x = true;
  const int frames = 45, hide_from = 29, hide_to = 32;  // inclusive
  const double area_now = std::pow(
      w.MarkerRadius(hide_to + 1, 0, 2) / w.MarkerRadius(hide_from - 1, 0, 2),
      2);
  ASSERT_LT(area_now, 0.8);  // the ankle lost over 20 % of its area
  const Frames out =
      RunTracker(frames, DrawHiding(w, 0, 2, hide_from, hide_to));
  for (int f = hide_from; f <= hide_to; ++f) {
    EXPECT_EQ(out[f][0][2].status, MarkerStatus::kPredicted) << "frame " << f;
  }
  ASSERT_EQ(static_cast<int>(out.size()), frames);
  ExpectAllDetectedExcept(out, w, 0, 2, hide_from, hide_to);
}

void ExpectStickerNeverTaken(const ToyWalker& w) {
  const int hide_from = 20, hide_to = 34;
  // A marker-sized green sticker where the hidden knee passes.
  const Eigen::Vector2d sticker = w.Joint(27, 0, 1) + Eigen::Vector2d(0, 4);
  const Frames out = RunTracker(50, [&](int f, cv::Mat* img) {
    DrawDisc(img, sticker, w.radius, kColour[0]);
    std::set<std::pair<int, int>> hidden;
    if (f >= hide_from && f <= hide_to) hidden.insert({0, 1});
    DrawWalker(w, f, img, hidden);
  });
  int detected = 0;
  for (int f = 0; f < 50; ++f) {
    for (int j = 0; j < 3; ++j) {
      const TrackedMarker& m = out[f][0][j];
      if (m.status != MarkerStatus::kDetected) continue;
      ++detected;
      EXPECT_LT((m.pixel - w.Joint(f, 0, j)).norm(), kDrawnTolPx)
          << "frame " << f << " joint " << j;
    }
    if (f >= hide_from && f <= hide_to) {
      EXPECT_NE(out[f][0][1].status, MarkerStatus::kDetected) << f;
    }
  }
  EXPECT_GT(detected, 50);
}

TEST(Tracker, StaticLookAlikeIsNotTakenForAHiddenJoint) {
  ExpectStickerNeverTaken(ToyWalker());
}

TEST(Tracker, StaticLookAlikeIsNotTakenByALegSeenInPart) {
  // The legs' waists overlap: the green waist is always partly covered by
  // the magenta one, so the green leg is tracked from its knee and ankle
  // only (as the far leg's waist in a side view).
  ToyWalker w;
  w.leg_offset = 3;
  ExpectStickerNeverTaken(w);
}

TEST(Tracker, LookAlikeMovingWithTheBodyIsNotAMarker) {
  const ToyWalker w;
  // A marker-sized magenta print 45 px above the left waist, moving with it.
  const Frames out = RunTracker(40, [&](int f, cv::Mat* img) {
    DrawDisc(img, w.Joint(f, 1, 0) - Eigen::Vector2d(10, 45), w.radius,
             kColour[1]);
    DrawWalker(w, f, img);
  });
  for (int f = 0; f < 40; ++f) {
    for (int j = 0; j < 3; ++j) {
      const TrackedMarker& m = out[f][1][j];
      ASSERT_EQ(m.status, MarkerStatus::kDetected) << f << " " << j;
      EXPECT_LT((m.pixel - w.Joint(f, 1, j)).norm(), kDrawnTolPx);
    }
  }
}

TEST(Tracker, StaticChainIsNeverTakenForALeg) {
  MarkerTracker* tracker = nullptr;
  const Frames out = RunTracker(
      30,
      [&](int, cv::Mat* img) {
        for (int j = 0; j < 3; ++j) {
          DrawDisc(img, Eigen::Vector2d(400, 100 + 100 * j), 6, kColour[0]);
        }
      },
      {}, &tracker);
  EXPECT_FALSE(tracker->LegFound(0));
  EXPECT_FALSE(tracker->LegFound(1));
  for (const auto& frame : out) {
    for (const auto& leg : frame) {
      for (const TrackedMarker& m : leg) {
        EXPECT_EQ(m.status, MarkerStatus::kLost);
      }
    }
  }
  EXPECT_GT(tracker->stats().blobs_per_leg[0], 0);
  delete tracker;
}

TEST(Tracker, KeepsOnlyABoundedHistory) {
  const ToyWalker w;
  TrackerOptions options;
  options.history_frames = 10;
  MarkerTracker* tracker = nullptr;
  RunTracker(
      40, [&](int f, cv::Mat* img) { DrawWalker(w, f, img); }, options,
      &tracker);
  EXPECT_EQ(tracker->Recent(5), nullptr);
  ASSERT_NE(tracker->Recent(35), nullptr);
  EXPECT_EQ(tracker->Recent(35)->frame, 35);
  EXPECT_EQ(tracker->stats().frames, 40);
  delete tracker;
}

TEST(TrackerOptions, CheckNamesTheBadField) {
  TrackerOptions o;
  o.max_predicted_frames = -1;
  try {
    o.Check();
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("max_predicted_frames"),
              std::string::npos);
  }
  o = TrackerOptions();
  o.link_tolerance = 0;
  EXPECT_THROW(o.Check(), InputError);
}

}  // namespace
}  // namespace coplanar
