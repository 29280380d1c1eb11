#include "coplanar/label/labeller.h"

#include <gtest/gtest.h>

#include "coplanar/core/error.h"

namespace coplanar {
namespace {

TrackedMarker At(double u, double v,
                 MarkerStatus status = MarkerStatus::kDetected) {
  TrackedMarker m;
  m.pixel = Eigen::Vector2d(u, v);
  m.status = status;
  return m;
}

// One frame: right leg as given, left leg lost.
TrackerFrame Frame(const std::vector<TrackedMarker>& right) {
  TrackerFrame f;
  f.legs = {right, std::vector<TrackedMarker>(3)};
  return f;
}

TEST(LegLinks, NamesThighAndShank) {
  const auto links = LegLinks(MarkerSet::Default().legs[0]);
  ASSERT_EQ(links.size(), 2u);
  EXPECT_EQ(links[0].name, "thigh");
  EXPECT_EQ(links[0].upper, 0);
  EXPECT_EQ(links[0].lower, 1);
  EXPECT_EQ(links[1].name, "shank");
  LegMarkers other;
  other.joints = {"hip", "knee", "heel"};
  EXPECT_EQ(LegLinks(other)[1].name, "knee-heel");
}

TEST(Labeller, WritesJointsInMarkerSetOrder) {
  Labeller labeller(MarkerSet::Default(), LabelOptions());
  Tracks2D tracks;
  labeller.AddMarkers(&tracks);
  ASSERT_EQ(tracks.markers.size(), 6u);
  EXPECT_EQ(tracks.markers[0].joint, "waist");
  EXPECT_EQ(tracks.markers[5].leg, "left");
  tracks.AddFrame(0, 0.0);
  labeller.Label(0, Frame({At(100, 100), At(110, 200), At(100, 300)}), &tracks);
  EXPECT_EQ(tracks.Find("right", "knee")->pixel[0].y(), 200);
  EXPECT_EQ(tracks.Find("right", "ankle")->status[0], MarkerStatus::kDetected);
  EXPECT_EQ(tracks.Find("left", "knee")->status[0], MarkerStatus::kLost);
  EXPECT_TRUE(labeller.implausible().at("right").empty());
}

TEST(Labeller, KneeAboveWaistIsFlaggedAndDroppedOnRequest) {
  LabelOptions drop;
  drop.drop_implausible = true;
  Labeller labeller(MarkerSet::Default(), drop);
  Tracks2D tracks;
  labeller.AddMarkers(&tracks);
  tracks.AddFrame(0, 0.0);
  tracks.AddFrame(1, 0.04);
  labeller.Label(0, Frame({At(100, 100), At(110, 200), At(100, 300)}), &tracks);
  labeller.Label(1, Frame({At(100, 210), At(110, 200), At(100, 300)}), &tracks);
  const auto& flags = labeller.implausible().at("right");
  ASSERT_EQ(flags.size(), 1u);
  EXPECT_EQ(flags.begin()->first, 1);
  EXPECT_NE(flags.begin()->second.find("knee above waist"), std::string::npos);
  for (const char* joint : {"waist", "knee", "ankle"}) {
    EXPECT_EQ(tracks.Find("right", joint)->status[1], MarkerStatus::kLost);
    EXPECT_EQ(tracks.Find("right", joint)->status[0], MarkerStatus::kDetected);
  }
  // Labelling the row again (a revision) replaces its flag.
  labeller.Label(1, Frame({At(100, 100), At(110, 200), At(100, 300)}), &tracks);
  EXPECT_TRUE(labeller.implausible().at("right").empty());
  EXPECT_EQ(tracks.Find("right", "knee")->status[1], MarkerStatus::kDetected);
}

TEST(Labeller, FlagOnlyKeepsTheMarkers) {
  LabelOptions options;
  options.drop_implausible = false;
  Labeller labeller(MarkerSet::Default(), options);
  Tracks2D tracks;
  labeller.AddMarkers(&tracks);
  tracks.AddFrame(0, 0.0);
  // Links 100 and 10 px: implausible proportions.
  labeller.Label(0, Frame({At(100, 100), At(100, 200), At(100, 210)}), &tracks);
  EXPECT_EQ(labeller.implausible().at("right").size(), 1u);
  EXPECT_EQ(tracks.Find("right", "ankle")->status[0], MarkerStatus::kDetected);
}

// Issue 11: by default an implausible frame is flagged, never dropped; an
// ankle above the knee (running swing) is not even implausible.
TEST(Labeller, ImplausibleFramesAreFlaggedNotDroppedByDefault) {
  Labeller labeller(MarkerSet::Default(), LabelOptions());
  Tracks2D tracks;
  labeller.AddMarkers(&tracks);
  tracks.AddFrame(0, 0.0);
  tracks.AddFrame(1, 0.04);
  labeller.Label(0, Frame({At(100, 100), At(110, 200), At(100, 300)}), &tracks);
  labeller.Label(1, Frame({At(100, 210), At(110, 200), At(100, 300)}), &tracks);
  EXPECT_EQ(labeller.implausible().at("right").size(), 1u);
  for (const char* joint : {"waist", "knee", "ankle"}) {
    EXPECT_EQ(tracks.Find("right", joint)->status[1], MarkerStatus::kDetected);
  }
  // Running swing: a detected ankle above the knee.
  labeller.Label(0, Frame({At(100, 100), At(130, 190), At(60, 170)}), &tracks);
  labeller.Label(1, Frame({At(100, 100), At(130, 190), At(60, 170)}), &tracks);
  EXPECT_TRUE(labeller.implausible().at("right").empty());
  EXPECT_EQ(tracks.Find("right", "ankle")->status[0], MarkerStatus::kDetected);
  EXPECT_EQ(tracks.Find("right", "ankle")->status[1], MarkerStatus::kDetected);
}

TEST(Labeller, PredictionOutOfOrderIsDroppedWithoutFlag) {
  Labeller labeller(MarkerSet::Default(), LabelOptions());
  Tracks2D tracks;
  labeller.AddMarkers(&tracks);
  tracks.AddFrame(0, 0.0);
  labeller.Label(0,
                 Frame({At(100, 100), At(110, 320, MarkerStatus::kPredicted),
                        At(100, 300)}),
                 &tracks);
  EXPECT_TRUE(labeller.implausible().at("right").empty());
  EXPECT_EQ(tracks.Find("right", "knee")->status[0], MarkerStatus::kLost);
  EXPECT_EQ(tracks.Find("right", "ankle")->status[0], MarkerStatus::kDetected);
  EXPECT_EQ(labeller.dropped_predictions(), 1);
}

TEST(LabelOptions, CheckNamesTheBadField) {
  LabelOptions o;
  o.max_link_ratio = 0.5;
  try {
    o.Check();
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("max_link_ratio"), std::string::npos);
  }
}

}  // namespace
}  // namespace coplanar
