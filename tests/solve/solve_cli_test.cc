// `coplanar solve` end to end: the paper's own data and bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>

#include "coplanar/core/camera.h"
#include "coplanar/core/csv.h"
#include "coplanar/core/tracks.h"
#include "coplanar/core/trajectories.h"
#include "solve/synthetic_leg.h"
#include "test_util.h"

namespace coplanar {
namespace {

constexpr double kPlaneAndLengthRelTol = 1e-3;

const std::string kPaperFrames = COPLANAR_SAMPLES_DIR "/paper_frames.csv";
const std::string kPaperCamera = COPLANAR_SAMPLES_DIR "/paper_camera.yml";

TEST(SolveCli, PaperDataGivesThePapersPlane) {
  testing::TempDir dir("solve-paper");
  const auto run = testing::RunCoplanar(
      "solve " + kPaperFrames + " --camera " + kPaperCamera + " --out " +
      dir.str() + " --links a1-a2 --model single-link --window all");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  std::printf("%s", run.output.c_str());

  CsvReader planes(dir / "planes.csv", {"nx", "ny", "nz", "d"});
  ASSERT_TRUE(planes.Next());
  const Eigen::Vector3d n(planes.Number("nx"), planes.Number("ny"),
                          planes.Number("nz"));
  const double d = planes.Number("d");
  EXPECT_FALSE(planes.Next());  // one plane
  const Eigen::Vector3d paper = Eigen::Vector3d(0.5, 0.5, 1.0).normalized();
  const double angle =
      std::atan2(n.cross(paper).norm(), n.dot(paper)) * 180.0 / M_PI;
  std::printf(
      "paper plane: normal (%.5f, %.5f, %.5f), %.4f deg from "
      "(0.5, 0.5, 1)/|.|\n",
      n.x(), n.y(), n.z(), angle);
  EXPECT_LE(angle, testing::kPaperNormalTolDeg);

  const Trajectories3D t = ReadTrajectoriesCsv(dir / "trajectories.csv");
  const JointTrajectory* a1 = t.Find("sim", "a1");
  const JointTrajectory* a2 = t.Find("sim", "a2");
  ASSERT_TRUE(a1 && a2);
  ASSERT_EQ(t.num_frames(), 4);
  const double length0 = (a1->camera[0] - a2->camera[0]).norm();
  for (int f = 0; f < 4; ++f) {
    for (const JointTrajectory* j : {a1, a2}) {
      EXPECT_NEAR(n.dot(j->camera[f]) / d, 1.0, kPlaneAndLengthRelTol);
      EXPECT_EQ(j->source[f], PointSource::kMeasured);
    }
    EXPECT_NEAR((a1->camera[f] - a2->camera[f]).norm() / length0, 1.0,
                kPlaneAndLengthRelTol);
  }
}

TEST(SolveCli, SolvesSyntheticTracksInAutoWindows) {
  testing::TempDir dir("solve-synth");
  testing::SyntheticLegOptions o;
  o.frames = 60;
  o.noise_px = 0.5;
  const testing::SyntheticLeg leg = testing::MakeSyntheticLeg(o);
  WriteTracksCsv(dir / "tracks.csv", leg.tracks);
  o.camera.Save(dir / "camera.yml");
  const auto run = testing::RunCoplanar(
      "solve " + (dir / "tracks.csv") + " --camera " + (dir / "camera.yml") +
      " --out " + (dir / "out") + " --thigh-length 0.45 --seed 3");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("unit: m"), std::string::npos) << run.output;
  const Trajectories3D t = ReadTrajectoriesCsv(dir / "out/trajectories.csv");
  EXPECT_EQ(t.num_frames(), 60);
  const JointTrajectory* knee = t.Find("right", "knee");
  ASSERT_TRUE(knee);
  for (int f = 0; f < 60; ++f) {
    EXPECT_LT((knee->camera[f] - leg.knee[f]).norm(), 0.05) << f;  // metres
  }
}

// Frames where only the ankle is detected (waist and knee `predicted`, the
// tracker's extrapolation): their model points are left NaN, as by
// `coplanar run`, unless --keep-unanchored.
TEST(SolveCli, ModelPointsOnExtrapolationsAloneAreLeftMissing) {
  testing::TempDir dir("solve-anchor");
  testing::SyntheticLegOptions o;
  const testing::SyntheticLeg leg = testing::MakeSyntheticLeg(o);
  Tracks2D tracks = leg.tracks;
  for (const char* joint : {"waist", "knee"}) {
    tracks.Find("right", joint)->status[10] = MarkerStatus::kPredicted;
  }
  WriteTracksCsv(dir / "tracks.csv", tracks);
  o.camera.Save(dir / "camera.yml");
  for (bool keep : {false, true}) {
    const std::string out = dir / (keep ? "kept" : "guarded");
    const auto run = testing::RunCoplanar(
        "solve " + (dir / "tracks.csv") + " --camera " + (dir / "camera.yml") +
        " --out " + out + " --window all" + (keep ? " --keep-unanchored" : ""));
    ASSERT_EQ(run.exit_code, 0) << run.output;
    const Trajectories3D t = ReadTrajectoriesCsv(out + "/trajectories.csv");
    const JointTrajectory* waist = t.Find("right", "waist");
    ASSERT_TRUE(waist);
    EXPECT_EQ(waist->camera[10].allFinite(), keep);
    EXPECT_EQ(waist->source[10],
              keep ? PointSource::kModel : PointSource::kMissing);
    EXPECT_EQ(waist->source[11], PointSource::kMeasured);
    EXPECT_EQ(run.output.find("left NaN") != std::string::npos, !keep)
        << run.output;
  }
}

struct BadCase {
  std::string name;
  std::string tracks;  // CSV text ("" = the file is absent)
  std::string camera;  // YAML text ("" = the paper's camera)
  std::string expect;  // in the message, besides the file's name
  bool camera_is_bad = false;
};

TEST(SolveCli, BadInputIsOneLineErrorExitTwoAndNoOutput) {
  const std::string good = testing::ReadText(kPaperFrames);
  std::vector<BadCase> cases = {
      {"missing-file", "", "", "cannot open"},
      {"missing-column", "frame,leg,joint,u\n0,sim,a1,2.0\n", "", "'v'"},
      {"nan-detected",
       "frame,leg,joint,u,v,status\n0,sim,a1,NaN,2.0,detected\n"
       "0,sim,a2,0.4,0.6,detected\n",
       "", "NaN"},
      {"nan-frame", "frame,leg,joint,u,v\nnan,sim,a1,2.0,2.0\n", "",
       "not an integer"},
      {"too-few-frames", good.substr(0, good.find("\n3,")) + "\n", "",
       "needs at least 4"},
      {"no-camera-matrix", good, "%YAML:1.0\n---\nimage_width: 640\n",
       "camera_matrix", true},
      {"zero-focal", good,
       "%YAML:1.0\n---\ncamera_matrix: !!opencv-matrix\n   rows: 3\n"
       "   cols: 3\n   dt: d\n   data: [ 0., 0., 0., 0., 0., 0., 0., 0., 1. "
       "]\n",
       "focal", true},
  };
  for (const BadCase& c : cases) {
    testing::TempDir dir("solve-bad");
    const std::string tracks = dir / (c.name + ".csv");
    if (!c.tracks.empty()) testing::WriteText(tracks, c.tracks);
    std::string camera = kPaperCamera;
    if (!c.camera.empty()) {
      camera = dir / (c.name + ".yml");
      testing::WriteText(camera, c.camera);
    }
    const std::string out = dir / "out";
    const auto run = testing::RunCoplanar(
        "solve " + tracks + " --camera " + camera + " --out " + out +
        " --links a1-a2 --model single-link --window all");
    EXPECT_EQ(run.exit_code, 2) << c.name << ": " << run.output;
    EXPECT_EQ(std::count(run.output.begin(), run.output.end(), '\n'), 1)
        << c.name << ": " << run.output;
    const std::string named = c.camera_is_bad ? camera : tracks;
    EXPECT_NE(run.output.find(named), std::string::npos)
        << c.name << ": " << run.output;
    EXPECT_NE(run.output.find(c.expect), std::string::npos)
        << c.name << ": " << run.output;
    EXPECT_FALSE(std::filesystem::exists(out)) << c.name;
  }
}

TEST(SolveCli, BadFlagValuesAreExitTwo) {
  testing::TempDir dir("solve-flags");
  for (const std::string flags :
       {"--model three-link", "--window some", "--links waist",
        "--constraint tilted", "--ga-population 2"}) {
    const auto run = testing::RunCoplanar(
        "solve " + kPaperFrames + " --camera " + kPaperCamera + " --out " +
        (dir / "out") + " " + flags);
    EXPECT_EQ(run.exit_code, 2) << flags << ": " << run.output;
    EXPECT_FALSE(std::filesystem::exists(dir / "out")) << flags;
  }
}

}  // namespace
}  // namespace coplanar
