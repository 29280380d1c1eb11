// `coplanar run` end to end: every output of the contract, the overlay's
// frame count and rate, atomic output, and one-line errors for bad input.
#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "coplanar/core/csv.h"
#include "coplanar/core/error.h"
#include "coplanar/io/c3d.h"
#include "coplanar/io/json.h"
#include "coplanar/io/trc.h"
#include "coplanar/video/video_reader.h"
#include "coplanar/video/video_writer.h"
#include "pipeline/pipeline_test_util.h"

namespace coplanar {
namespace {

namespace fs = std::filesystem;

// The plane error the issue "one model" asks of every window on its new
// scenarios; this planar clip's windows are well inside it.
constexpr double kMaxPlaneErrorDeg = 5.0;

// A small clip for the plumbing tests (quick to make and to run).
const testing::Clip& SmallClip() {
  SynthOptions o = testing::DefaultScenario(20, 45);
  o.width = 640;
  o.height = 360;
  return testing::MakeClip("small-20", o);
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::string line;
  for (char c : text) {
    if (c == '\n') {
      if (!line.empty()) lines.push_back(line);
      line.clear();
    } else {
      line += c;
    }
  }
  if (!line.empty()) lines.push_back(line);
  return lines;
}

// Frame count by decoding (container counts can be estimates).
long CountFrames(const std::string& path, double* fps, int* w, int* h) {
  VideoReader reader(path);
  *fps = reader.fps();
  *w = reader.width();
  *h = reader.height();
  VideoFrame frame;
  long n = 0;
  while (reader.Read(&frame)) ++n;
  return n;
}

TEST(RunCommand, WritesEveryOutputOfTheContract) {
  const testing::Clip& clip = SmallClip();
  testing::TempDir out("run");
  const auto r = testing::RunCoplanar(
      "run " + clip.video() + " --camera " + clip.camera() + " --markers " +
      clip.markers() + " --out " + out.str() + " --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::vector<std::string> files = {
      "tracks2d.csv",    "trajectories.csv", "planes.csv",
      "angles.csv",      "trajectories.trc", "summary.json",
      "overlay.mp4",     "animation.mp4",    "markers.yml",
      "camera.yml",      "angles.mot",       "events.csv",
      "cycles.csv",      "legs.bvh",         "report.html",
      "trajectories.c3d"};
  for (const std::string& f : files) {
    EXPECT_TRUE(fs::exists(out / f)) << f;
  }
  // Nothing else (no staging folder or temporary file left) but the list of
  // them that lets the next run replace the folder (docs/reliability.md).
  EXPECT_EQ(testing::CountEntries(out.str()),
            static_cast<int>(files.size()) + 1);
  EXPECT_TRUE(fs::exists(out / ".coplanar-output"));

  // The overlay has the input's frame count, rate and size.
  double fps_in, fps_out;
  int w_in, h_in, w_out, h_out;
  const long n_in = CountFrames(clip.video(), &fps_in, &w_in, &h_in);
  const long n_out = CountFrames(out / "overlay.mp4", &fps_out, &w_out, &h_out);
  EXPECT_EQ(n_out, n_in);
  EXPECT_EQ(n_in, 45);
  EXPECT_DOUBLE_EQ(fps_out, fps_in);
  EXPECT_EQ(w_out, w_in);
  EXPECT_EQ(h_out, h_in);
  EXPECT_EQ(CountFrames(out / "animation.mp4", &fps_out, &w_out, &h_out), n_in);
  EXPECT_DOUBLE_EQ(fps_out, fps_in);
  EXPECT_EQ(w_out, AnimationOptions().width);
  EXPECT_EQ(h_out, AnimationOptions().height);

  // CSV headers of the contract.
  CsvReader(out / "tracks2d.csv",
            {"frame", "time_s", "leg", "joint", "u", "v", "status"});
  CsvReader(out / "planes.csv",
            {"leg", "window", "first_frame", "last_frame", "nx", "ny", "nz",
             "d", "rms_px", "normal_sd_deg"});
  CsvReader(out / "angles.csv", {"frame", "time_s", "leg", "knee_flexion_deg",
                                 "knee_flexion_filtered_deg"});
  CsvReader(out / "events.csv", {"leg", "event", "frame", "time_s"});
  CsvReader(out / "cycles.csv", {"leg", "percent", "knee_flexion_mean_deg",
                                 "knee_flexion_sd_deg", "cycles"});
  CsvReader(out / "trajectories.csv", {"x", "y", "z", "wx", "wy", "wz"});
  const Trajectories3D t = ReadTrajectoriesCsv(out / "trajectories.csv");
  EXPECT_EQ(t.num_frames(), 45);
  EXPECT_EQ(t.joints.size(), 6u);

  // summary.json: units stated, per leg counts, timings.
  const Json s = Json::Parse(testing::ReadText(out / "summary.json"));
  // Metres by default (issue 12): a 1.70 m subject without --thigh-length
  // or --subject-height, and the summary says so.
  EXPECT_EQ(s.Get("units")->string(), "m");
  EXPECT_EQ(s.Get("scale_source")->string(), "default-height");
  bool height_warned = false;
  for (size_t i = 0; i < s.Get("warnings")->size(); ++i) {
    height_warned = height_warned ||
                    s.Get("warnings")->at(i).string().find("1.7 m subject") !=
                        std::string::npos;
  }
  EXPECT_TRUE(height_warned);
  ASSERT_NE(s.Get("world_frame"), nullptr);
  EXPECT_TRUE(s.Get("world_frame")->Get("valid")->boolean());
  EXPECT_GT(s.Get("world_frame")->Get("camera_height")->number(), 0.0);
  ASSERT_NE(s.Get("gait"), nullptr);
  EXPECT_NE(s.Get("gait")->Get("cycles"), nullptr);
  ASSERT_EQ(s.Get("legs")->size(), 2u);
  EXPECT_GT(s.Get("legs")->at(0).Get("frames_reconstructed")->number(), 30);
  EXPECT_GE(s.Get("timings")->size(), 5u);
  EXPECT_EQ(s.Get("input")->Get("frames")->number(), 45);

  // TRC: units and markers.
  const TrcFile trc = ReadTrcFile(out / "trajectories.trc");
  EXPECT_EQ(trc.units, "m");
  EXPECT_EQ(trc.num_frames, 45);
  ASSERT_EQ(trc.markers.size(), 6u);
  EXPECT_EQ(trc.markers[0], "R.Waist");
  EXPECT_NEAR(trc.data_rate, 30.0, 1e-9);
  // C3D: the TRC's markers, unit, rate and frames (tests/analysis has the
  // point-by-point comparison).
  const C3dFile c3d = ReadC3dFile(out / "trajectories.c3d");
  EXPECT_EQ(c3d.labels, trc.markers);
  EXPECT_EQ(c3d.units, "m");
  EXPECT_EQ(c3d.num_frames(), 45);
  EXPECT_NEAR(c3d.rate_hz, 30.0, 1e-5);
  // angles.mot: knee and hip columns (a world frame was found).
  const std::string mot = testing::ReadText(out / "angles.mot");
  EXPECT_NE(mot.find("nColumns=5\n"), std::string::npos);
  EXPECT_NE(mot.find("time\tknee_angle_r\tknee_angle_l\thip_flexion_r\t"
                     "hip_flexion_l\n"),
            std::string::npos);

  // The copies repeat the run.
  EXPECT_NO_THROW(Camera::Load(out / "camera.yml"));
  EXPECT_NO_THROW(MarkerSet::Load(out / "markers.yml"));

  // eval reads the run's output and states its unit.
  const auto e = testing::RunCoplanar(
      "eval --truth " + clip.truth() + " --estimate " +
      (out / "trajectories.csv") + " --json " + (out / "eval.json"));
  ASSERT_EQ(e.exit_code, 0) << e.output;
  EXPECT_NE(e.output.find("P-MPJPE"), std::string::npos);
  const Json ej = Json::Parse(testing::ReadText(out / "eval.json"));
  EXPECT_EQ(ej.Get("estimate_unit")->string(), "m");
  ASSERT_EQ(ej.Get("legs")->size(), 2u);
  // It finds the clip's camera.yml and the run's planes.csv by itself.
  EXPECT_EQ(ej.Get("coverage_over")->string(), "frames in the image");
  for (size_t l = 0; l < 2; ++l) {
    const Json& leg = ej.Get("legs")->at(l);
    EXPECT_GE(leg.Get("planes")->size(), 1u);
    EXPECT_LT(leg.Get("plane_error_max_deg")->number(), kMaxPlaneErrorDeg);
  }
}

TEST(RunCommand, ModelFilledFramesAreNeverReportedAsMeasured) {
  const testing::Clip& clip = SmallClip();
  testing::TempDir out("run");
  RunOptions o = testing::RunOptionsFor(clip, out.str());
  const RunResult r = coplanar::Run(o);
  const Trajectories3D& t = r.solve.trajectories;
  int model = 0;
  for (const JointTrajectory& j : t.joints) {
    const MarkerTrack* m = r.tracks.Find(j.leg, j.joint);
    ASSERT_NE(m, nullptr);
    for (int i = 0; i < t.num_frames(); ++i) {
      if (j.source[i] == PointSource::kMeasured) {
        EXPECT_EQ(m->status[i], MarkerStatus::kDetected)
            << j.leg << " " << j.joint << " frame " << i;
      }
      if (j.source[i] == PointSource::kMissing) {
        EXPECT_FALSE(j.camera[i].allFinite());
      }
      model += j.source[i] == PointSource::kModel;
    }
  }
  std::printf("[info] model-filled joint-frames: %d\n", model);
}

TEST(RunCommand, FocalOrFieldOfViewWithoutCalibrationWarns) {
  const testing::Clip& clip = SmallClip();
  testing::TempDir out("run");
  const auto r = testing::RunCoplanar("run " + clip.video() +
                                      " --hfov 60 --no-overlay --quiet --out " +
                                      out.str());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("warning: no calibration"), std::string::npos)
      << r.output;
  const Json s = Json::Parse(testing::ReadText(out / "summary.json"));
  EXPECT_EQ(s.Get("camera")->Get("source")->string(), "hfov");
  EXPECT_NEAR(s.Get("camera")->Get("fx")->number(),
              320.0 / std::tan(30 * M_PI / 180), 1e-6);
}

// A walk seen steeply (60 deg to the image plane): the legs' planes are
// seen about 60 deg from face-on, which summary.json reports and a warning
// names; the side-view clip (20 deg) gets no such warning.
TEST(RunCommand, SteepViewOfTheLegsWarns) {
  SynthOptions o = testing::DefaultScenario(60, 30);
  const testing::Clip& steep = testing::MakeClip("steep-60", o);
  for (const testing::Clip* clip : {&steep, &SmallClip()}) {
    testing::TempDir out("run");
    const auto r = testing::RunCoplanar(
        "run " + clip->video() + " --camera " + clip->camera() + " --markers " +
        clip->markers() + " --no-overlay --out " + out.str());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const bool warned =
        r.output.find("from face-on (more than 55)") != std::string::npos;
    const Json s = Json::Parse(testing::ReadText(out / "summary.json"));
    const Json* legs = s.Get("legs");
    ASSERT_TRUE(legs && legs->size() == 2u);
    for (size_t i = 0; i < legs->size(); ++i) {
      const double view = legs->at(i).Get("plane_view_angle_deg")->number();
      if (clip == &steep) {
        EXPECT_GT(view, 55.0);
        EXPECT_LT(view, 70.0);
      } else {
        EXPECT_LT(view, 30.0);
      }
    }
    EXPECT_EQ(warned, clip == &steep) << r.output;
  }
}

// --- bad input: one line, exit 2, nothing written ---

void ExpectCleanFailure(const testing::CommandResult& r,
                        const std::string& out_dir,
                        const std::string& message_part) {
  EXPECT_EQ(r.exit_code, 2) << r.output;
  std::vector<std::string> errors;
  for (const std::string& line : Lines(r.output)) {
    if (line.find("error") != std::string::npos) errors.push_back(line);
  }
  ASSERT_EQ(errors.size(), 1u) << r.output;
  EXPECT_EQ(errors[0].rfind("coplanar run: error: ", 0), 0u) << r.output;
  EXPECT_NE(errors[0].find(message_part), std::string::npos) << r.output;
  // Nothing under a final name: the folder is absent or empty.
  EXPECT_EQ(testing::CountEntries(out_dir), 0) << out_dir;
}

TEST(EvalBadInput, MissingPlanesOrBadCameraIsExitTwoNamingTheFile) {
  const testing::Clip& clip = SmallClip();
  testing::TempDir dir("eval-bad");
  const std::string both =
      "eval --truth " + clip.truth() + " --estimate " + clip.truth();
  auto r = testing::RunCoplanar(both + " --planes " + (dir / "none.csv"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(dir / "none.csv"), std::string::npos) << r.output;
  testing::WriteText(dir / "camera.yml", "%YAML:1.0\nimage_width: 640\n");
  r = testing::RunCoplanar(both + " --camera " + (dir / "camera.yml"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(dir / "camera.yml"), std::string::npos) << r.output;
  // The clip's own camera.yml beside the truth is found by itself.
  r = testing::RunCoplanar(both + " --json-only");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("\"coverage_over\": \"frames in the image\""),
            std::string::npos)
      << r.output;
}

TEST(RunBadInput, VideoWithoutMarkers) {
  testing::TempDir dir("bad");
  {
    VideoWriter writer(dir / "plain.mp4", 320, 240, 25);
    for (int i = 0; i < 20; ++i) {
      cv::Mat frame(240, 320, CV_8UC3, cv::Scalar(90, 100, 110));
      cv::circle(frame, {40 + 10 * i, 120}, 12, cv::Scalar(200, 200, 200), -1);
      writer.Write(frame);
    }
    writer.Close();
  }
  const auto r =
      testing::RunCoplanar("run " + (dir / "plain.mp4") +
                           " --hfov 60 --quiet --out " + (dir / "out"));
  ExpectCleanFailure(r, dir / "out", "plain.mp4");
  EXPECT_FALSE(fs::exists(dir / "out"));  // the run created it: removed
}

TEST(RunBadInput, CameraOfAnotherSize) {
  const testing::Clip& clip = SmallClip();
  testing::TempDir dir("bad");
  Camera other = Camera::FromFocal(1920, 1080, 1500);
  other.Save(dir / "cam1080.yml");
  const auto r =
      testing::RunCoplanar("run " + clip.video() + " --camera " +
                           (dir / "cam1080.yml") + " --out " + (dir / "out"));
  ExpectCleanFailure(r, dir / "out", "1920x1080");
  EXPECT_NE(r.output.find("640x360"), std::string::npos) << r.output;
}

TEST(RunBadInput, NegativeThighLength) {
  const testing::Clip& clip = SmallClip();
  testing::TempDir dir("bad");
  const auto r = testing::RunCoplanar(
      "run " + clip.video() + " --camera " + clip.camera() +
      " --thigh-length -1 --out " + (dir / "out"));
  ExpectCleanFailure(r, dir / "out", "--thigh-length");
}

TEST(RunBadInput, UnwritableOutputFolder) {
  const testing::Clip& clip = SmallClip();
  testing::TempDir dir("bad");
  testing::WriteText(dir / "a-file", "x");
  const auto r =
      testing::RunCoplanar("run " + clip.video() + " --camera " +
                           clip.camera() + " --out " + (dir / "a-file/out"));
  ExpectCleanFailure(r, dir / "a-file/out", "a-file");
  EXPECT_EQ(testing::ReadText(dir / "a-file"), "x");
}

TEST(RunBadInput, FailureLeavesAnExistingFolderAsItWas) {
  const testing::Clip& clip = SmallClip();
  testing::TempDir dir("bad");
  testing::WriteText(dir / "keep.txt", "mine");
  Camera other = Camera::FromFocal(1280, 720, 900);
  other.Save(dir / "cam720.yml");
  const auto r =
      testing::RunCoplanar("run " + clip.video() + " --camera " +
                           (dir / "cam720.yml") + " --out " + dir.str());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_EQ(testing::CountEntries(dir.str()), 2);  // keep.txt, cam720.yml
  EXPECT_EQ(testing::ReadText(dir / "keep.txt"), "mine");
}

TEST(RunOptions, CheckNamesTheBadFlag) {
  RunOptions o;
  o.video_path = "v.mp4";
  o.out_dir = "out";
  EXPECT_THROW(o.Check(), InputError);  // no camera
  o.hfov_deg = 60;
  EXPECT_NO_THROW(o.Check());
  o.focal_px = 1000;
  EXPECT_THROW(o.Check(), InputError);  // two cameras
  o.focal_px = 0;
  o.solve.model = LegModel::kPerFramePlane;
  EXPECT_THROW(o.Check(), InputError);
  o.solve.model = LegModel::kSingleLink;
  o.thigh_length_m = -0.4;
  try {
    o.Check();
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--thigh-length"), std::string::npos);
  }
}

}  // namespace
}  // namespace coplanar

namespace coplanar {
namespace {

TEST(ResolveCamera, SizeZeroFileIsAcceptedAndTakesTheVideosSize) {
  testing::TempDir dir("cam");
  Camera any = Camera::FromFocal(640, 360, 500);
  any.width = 0;
  any.height = 0;
  any.distortion[0] = -0.1;
  any.Save(dir / "any.yml");
  RunOptions o;
  o.video_path = "v.mp4";
  o.camera_path = dir / "any.yml";
  std::string source;
  const Camera c = ResolveCamera(o, 1280, 720, &source);
  EXPECT_EQ(source, "file");
  EXPECT_EQ(c.width, 1280);
  EXPECT_EQ(c.height, 720);
  EXPECT_DOUBLE_EQ(c.fx, 500);
  EXPECT_DOUBLE_EQ(c.distortion[0], -0.1);  // distortion kept
}

TEST(ResolveCamera, FocalAndFieldOfViewPutThePrincipalPointAtTheCentre) {
  RunOptions o;
  o.video_path = "v.mp4";
  o.focal_px = 900;
  std::string source;
  Camera c = ResolveCamera(o, 1920, 1080, &source);
  EXPECT_EQ(source, "focal-px");
  EXPECT_DOUBLE_EQ(c.cx, 960);
  EXPECT_DOUBLE_EQ(c.cy, 540);
  EXPECT_FALSE(c.HasDistortion());
  o.focal_px = 0;
  o.hfov_deg = 90;
  c = ResolveCamera(o, 1920, 1080, &source);
  EXPECT_EQ(source, "hfov");
  EXPECT_NEAR(c.fx, 960, 1e-9);
}

}  // namespace
}  // namespace coplanar
