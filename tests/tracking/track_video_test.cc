// Pass 1 end to end on synthetic clips (H.264, with occlusion of the far
// leg, noise, blur, clutter) and on a real video without markers.
#include "coplanar/pipeline/track_video.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <memory>

#include "coplanar/core/error.h"
#include "coplanar/core/progress.h"
#include "coplanar/synth/synth.h"
#include "test_util.h"
#include "tracking_test_util.h"

namespace coplanar {
namespace {

// Acceptance criteria of issue 5 ("Must show").
constexpr double kMaxCentroidRmsePx = 0.3;
constexpr double kMinRecall = 0.99;
constexpr double kMaxDetectedErrorPx = 2.0;
// The detector's sd_px against the actual errors (issue 11): within a
// factor 2 either way, so the solver weighs rows about right.
constexpr double kMinNormalisedError = 0.5;
constexpr double kMaxNormalisedError = 2.0;

struct Clip {
  SynthOptions options;
  std::string dir;
  SynthTruth truth;
};

SynthOptions ClipOptions(int width, int frames, double direction,
                         const std::string& clutter, std::uint64_t seed) {
  SynthOptions o;
  o.width = width;
  o.height = width * 9 / 16;
  o.frames = frames;
  o.walk_direction_deg = direction;
  o.clutter = clutter;
  o.seed = seed;
  return o;
}

// Clips are rendered once for the whole suite.
class TrackVideoTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    SetQuiet(true);
    dir_ = std::make_unique<testing::TempDir>("track");
    auto add = [](const std::string& name, SynthOptions o) {
      Clip c;
      c.options = o;
      c.dir = *dir_ / name;
      WriteSynthClip(o, c.dir);
      c.truth = GenerateTruth(o);
      clips_[name] = c;
    };
    // Side view, the far (left) leg hidden behind the near one at times.
    add("720p", ClipOptions(1280, 60, 0, "", 11));
    // Walking right to left (the green leg is the far one), more noise and
    // blur.
    SynthOptions o = ClipOptions(1920, 60, 180, "", 12);
    o.noise_sigma = 3.0;
    o.blur_sigma_px = 1.0;
    add("1080p", o);
    // Marker-coloured poster, shirt print, floor stripe and a green sticker
    // where the (far, green) leg passes.
    add("720p-clutter", ClipOptions(1280, 90, 180, "all", 13));
    add("1080p-clutter", ClipOptions(1920, 60, 20, "all", 14));
  }
  static void TearDownTestSuite() {
    clips_.clear();
    dir_.reset();
    SetQuiet(false);
  }

  // The whole-marker path: partly covered markers are refused (the
  // default; their scores are coverage_test.cc's and
  // PartlyCoveredMarkersTakeNoClutter's below).
  static TrackVideoOptions Options() {
    TrackVideoOptions o;
    o.progress = false;
    o.detect.fit_partial = false;
    return o;
  }

  // Runs TrackVideo on a clip and checks the acceptance criteria.
  static testing::TrackScore Check(const std::string& name,
                                   const TrackVideoOptions& options) {
    const Clip& clip = clips_.at(name);
    const TrackVideoResult r = TrackVideo(clip.dir + "/clip.mp4", options);
    EXPECT_EQ(r.tracks.num_frames(), clip.options.frames);
    EXPECT_EQ(r.tracks.image_width, clip.options.width);
    EXPECT_NEAR(r.tracks.fps, clip.options.fps, 1e-6);
    const testing::TrackScore s = testing::ScoreTracks(clip.truth, r.tracks);
    std::printf("[ %s ] %s\n", name.c_str(), s.ToString().c_str());
    EXPECT_GT(s.visible, 4 * clip.options.frames) << name;
    EXPECT_LE(s.rmse_px, kMaxCentroidRmsePx) << name;
    EXPECT_GE(s.recall(), kMinRecall) << name;
    EXPECT_EQ(s.identity_switches, 0) << name;
    // Every detected row, hidden in the truth or not, is the marker itself.
    EXPECT_LE(s.max_error_px, kMaxDetectedErrorPx) << name;
    EXPECT_EQ(s.far_rows, 0) << name;
    // Hidden markers (synth: >= 5 % of the disc covered by a nearer body
    // part as drawn) are predicted or lost, never detected (partly covered
    // ones are measured only with DetectOptions::fit_partial, off here:
    // see coverage_test.cc).
    EXPECT_EQ(s.hidden_detected, 0) << name;
    EXPECT_EQ(s.gone_detected, 0) << name;
    EXPECT_EQ(r.report.legs_found.size(), 2u) << name;
    // Every detected row has its position sd, and it is the error's: the
    // normalised error sqrt(mean(e^2 / 2 sd^2)) near 1.
    EXPECT_EQ(s.without_sd, 0) << name;
    EXPECT_GT(s.normalised_error, kMinNormalisedError) << name;
    EXPECT_LT(s.normalised_error, kMaxNormalisedError) << name;
    return s;
  }

  static std::unique_ptr<testing::TempDir> dir_;
  static std::map<std::string, Clip> clips_;
};
std::unique_ptr<testing::TempDir> TrackVideoTest::dir_;
std::map<std::string, Clip> TrackVideoTest::clips_;

TEST_F(TrackVideoTest, SideView720pMeetsTheAccuracyCriteria) {
  Check("720p", Options());
}

TEST_F(TrackVideoTest, NoisyBlurred1080pMeetsTheAccuracyCriteria) {
  Check("1080p", Options());
}

TEST_F(TrackVideoTest, ClutterDoesNotBecomeMarkers720p) {
  Check("720p-clutter", Options());
}

TEST_F(TrackVideoTest, ClutterDoesNotBecomeMarkers1080p) {
  Check("1080p-clutter", Options());
}

TEST_F(TrackVideoTest, FullFrameSearchGivesTheSameQuality) {
  TrackVideoOptions o = Options();
  o.search_windows = false;
  Check("720p-clutter", o);
}

// With partly covered markers measured (DetectOptions::fit_partial), the
// clutter clips' distractors are still never taken and no row is off by
// 2 px.
TEST_F(TrackVideoTest, PartlyCoveredMarkersTakeNoClutter) {
  TrackVideoOptions o;
  o.progress = false;
  o.detect.fit_partial = true;
  for (const std::string name : {"720p-clutter", "1080p-clutter"}) {
    const Clip& clip = clips_.at(name);
    const TrackVideoResult r = TrackVideo(clip.dir + "/clip.mp4", o);
    const testing::TrackScore s = testing::ScoreTracks(clip.truth, r.tracks);
    std::printf("[ %s, partial ] %s\n", name.c_str(), s.ToString().c_str());
    if (std::getenv("COVERAGE_DEBUG")) testing::DumpRows(clip.truth, r.tracks);
    EXPECT_GE(s.recall(), kMinRecall) << name;
    EXPECT_EQ(s.identity_switches, 0) << name;
    EXPECT_EQ(s.far_rows, 0) << name;
    EXPECT_LE(s.max_error_px, kMaxDetectedErrorPx) << name;
    EXPECT_EQ(s.gone_detected, 0) << name;
    EXPECT_GT(s.partial_detected[1] + s.partial_detected[2], 0) << name;
  }
}

// Frames converted to BGR only where the detector reads them (the
// chroma-table scan, the blobs' surroundings; what TrackVideo uses) give
// exactly the detections of the whole converted frame, full frame and in
// windows, with and without partial-marker fits, clutter included.
TEST_F(TrackVideoTest, DetectionsOnDemandEqualThoseOfTheWholeFrame) {
  for (const auto& [name, clip] : clips_) {
    for (const bool fit_partial : {false, true}) {
      DetectOptions detect;
      detect.fit_partial = fit_partial;
      const MarkerDetector detector(MarkerSet::Default(), detect);
      VideoReaderOptions lazy;
      lazy.bgr_on_demand = true;
      VideoReader whole(clip.dir + "/clip.mp4"),
          regions(clip.dir + "/clip.mp4", lazy);
      VideoFrame a, b;
      double converted = 0;
      int frames = 0, detections = 0;
      while (whole.Read(&a)) {
        ASSERT_TRUE(regions.Read(&b));
        // Windows around the blobs of the whole frame, and one empty one.
        const std::vector<Detection> expected = detector.Detect(a.bgr);
        std::vector<SearchWindow> windows;
        for (const Detection& d : expected) {
          SearchWindow w;
          w.leg = d.leg;
          w.rect = cv::Rect(static_cast<int>(d.pixel.x()) - 40,
                            static_cast<int>(d.pixel.y()) - 30, 80, 60);
          w.radius_px = d.radius_px;
          windows.push_back(w);
        }
        windows.push_back({0, cv::Rect(0, 0, 64, 64)});
        const std::vector<Detection> in_windows =
            detector.Detect(a.bgr, &windows);
        const std::vector<SearchWindow>* none = nullptr;
        const std::vector<SearchWindow>* some = &windows;
        for (const std::vector<SearchWindow>* w : {none, some}) {
          const std::vector<Detection> got = detector.Detect(&b.pixels, w);
          const std::vector<Detection>& want = w ? in_windows : expected;
          ASSERT_EQ(got.size(), want.size()) << name << " frame " << a.index;
          for (size_t i = 0; i < got.size(); ++i) {
            EXPECT_EQ(got[i].leg, want[i].leg);
            EXPECT_EQ(got[i].pixel, want[i].pixel) << name << " " << a.index;
            EXPECT_EQ(got[i].radius_px, want[i].radius_px);
            EXPECT_EQ(got[i].sd_px, want[i].sd_px);
            EXPECT_EQ(got[i].edge_deficit_px, want[i].edge_deficit_px);
            EXPECT_EQ(got[i].partial, want[i].partial);
          }
        }
        converted += b.pixels.converted_fraction();
        detections += static_cast<int>(expected.size());
        ++frames;
      }
      EXPECT_GT(detections, frames) << name;
      // Only a part of each frame is converted.
      EXPECT_LT(converted / frames, 0.5) << name;
    }
  }
}

TEST_F(TrackVideoTest, ReportCountsDetectionsAndGaps) {
  const Clip& clip = clips_.at("720p");
  int calls = 0;
  const TrackVideoResult r =
      TrackVideo(clip.dir + "/clip.mp4", Options(),
                 [&](const VideoFrame& frame, const Tracks2D& tracks) {
                   EXPECT_EQ(tracks.num_frames(), frame.index + 1);
                   ++calls;
                 });
  EXPECT_EQ(calls, clip.options.frames);
  const TrackReport& report = r.report;
  EXPECT_EQ(report.frames, clip.options.frames);
  ASSERT_EQ(report.markers.size(), 6u);
  for (const MarkerReport& m : report.markers) {
    const MarkerTrack* t = r.tracks.Find(m.leg, m.joint);
    ASSERT_NE(t, nullptr);
    EXPECT_EQ(m.detected + m.predicted + m.lost, report.frames);
    int detected = 0;
    for (MarkerStatus s : t->status) detected += s == MarkerStatus::kDetected;
    EXPECT_EQ(m.detected, detected);
    EXPECT_LE(m.longest_gap, report.frames);
    if (m.gaps == 0) {
      EXPECT_EQ(m.longest_gap, 0);
    }
  }
  // The far leg's knee disappears behind the near leg: gaps are counted.
  const MarkerReport* far_knee = nullptr;
  for (const MarkerReport& m : report.markers) {
    if (m.leg == "left" && m.joint == "knee") far_knee = &m;
  }
  ASSERT_NE(far_knee, nullptr);
  EXPECT_GT(far_knee->gaps, 0);
  EXPECT_GT(far_knee->longest_gap, 0);
  const std::string text = report.ToString();
  EXPECT_NE(text.find("longest gap"), std::string::npos);
  EXPECT_NE(text.find("left.knee"), std::string::npos);
  EXPECT_GT(r.seconds_decode, 0);
  EXPECT_GT(r.seconds_detect, 0);
}

TEST_F(TrackVideoTest, MissingLegColourWarnsAndTracksTheOther) {
  const Clip& clip = clips_.at("720p");
  TrackVideoOptions o = Options();
  o.markers.legs[1].colour = {100, 120, 100, 255, 60, 255};  // blue: absent
  const TrackVideoResult r = TrackVideo(clip.dir + "/clip.mp4", o);
  ASSERT_EQ(r.report.legs_found.size(), 1u);
  EXPECT_EQ(r.report.legs_found[0], "right");
  ASSERT_EQ(r.report.legs_missing.size(), 1u);
  EXPECT_EQ(r.report.legs_missing[0], "left");
  const testing::TrackScore s = testing::ScoreTracks(clip.truth, r.tracks);
  EXPECT_EQ(s.far_rows, 0);
  const MarkerTrack* knee = r.tracks.Find("right", "knee");
  int detected = 0;
  for (MarkerStatus st : knee->status)
    detected += st == MarkerStatus::kDetected;
  EXPECT_GT(detected, clip.options.frames * 9 / 10);
}

TEST_F(TrackVideoTest, NoMarkersOfEitherColourIsAnInputError) {
  const Clip& clip = clips_.at("720p");
  TrackVideoOptions o = Options();
  o.markers.legs[0].colour = {100, 110, 100, 255, 60, 255};
  o.markers.legs[1].colour = {111, 120, 100, 255, 60, 255};
  try {
    TrackVideo(clip.dir + "/clip.mp4", o);
    FAIL() << "no error";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("clip.mp4"), std::string::npos) << m;
    EXPECT_NE(m.find("no markers found of leg 'right' (hue 100-110) nor leg "
                     "'left' (hue 111-120)"),
              std::string::npos)
        << m;
  }
}

TEST_F(TrackVideoTest, CommandWritesTracksReportAndMarkerSet) {
  const Clip& clip = clips_.at("720p");
  testing::TempDir out("track-cli");
  const auto r = testing::RunCoplanar("track " + clip.dir +
                                      "/clip.mp4 --quiet --out " + out.str());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output.find("frames/s"), std::string::npos) << r.output;
  const Tracks2D tracks = ReadTracksCsv(out / "tracks2d.csv");
  EXPECT_EQ(tracks.num_frames(), clip.options.frames);
  EXPECT_EQ(tracks.markers.size(), 6u);
  const std::string csv = testing::ReadText(out / "tracks2d.csv");
  EXPECT_EQ(csv.rfind("frame,time_s,leg,joint,u,v,status,sd_px\n", 0), 0u);
  const testing::TrackScore s = testing::ScoreTracks(clip.truth, tracks);
  EXPECT_GE(s.recall(), kMinRecall);
  EXPECT_EQ(s.without_sd, 0);  // sd_px read back for every detected row
  const MarkerSet used = MarkerSet::Load(out / "markers.yml");
  ASSERT_EQ(used.legs.size(), 2u);
  EXPECT_EQ(used.legs[1].colour.hue_min,
            MarkerSet::Default().legs[1].colour.hue_min);
  const std::string report = testing::ReadText(out / "track_report.txt");
  EXPECT_NE(report.find("longest gap"), std::string::npos);
  EXPECT_NE(report.find("right.waist"), std::string::npos);
  // The marker set written can be given back (a repeated run).
  testing::TempDir again("track-cli2");
  const auto r2 = testing::RunCoplanar(
      "track " + clip.dir + "/clip.mp4 --markers " + (out / "markers.yml") +
      " --quiet --out " + again.str());
  ASSERT_EQ(r2.exit_code, 0) << r2.output;
  EXPECT_EQ(testing::ReadText(again / "tracks2d.csv"), csv);
}

TEST(TrackCommand, RealVideoWithoutMarkersFailsWithAClearMessage) {
  testing::TempDir out("track-real");
  const std::string video =
      std::string(COPLANAR_TEST_DATA_DIR) + "/video/sports2d_demo.mp4";
  const auto r =
      testing::RunCoplanar("track " + video + " --quiet --out " + out.str());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("sports2d_demo.mp4"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("no markers found of leg 'right' (hue 45-75) nor "
                          "leg 'left' (hue 140-170)"),
            std::string::npos)
      << r.output;
  EXPECT_FALSE(std::filesystem::exists(out / "tracks2d.csv"));
}

TEST(TrackCommand, BadInputIsExitTwo) {
  testing::TempDir out("track-bad");
  auto r = testing::RunCoplanar("track " + (out / "missing.mp4") + " --out " +
                                out.str());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  r = testing::RunCoplanar("track " + (out / "missing.mp4"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--out"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace coplanar
