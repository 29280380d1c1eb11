// `coplanar synth` and `coplanar probe` from the command line: outputs,
// exit codes, one-line errors, nothing half-written under final names.
#include <gtest/gtest.h>

#include <filesystem>

#include "coplanar/core/trajectories.h"
#include "test_util.h"

namespace coplanar {
namespace {

namespace fs = std::filesystem;

int Lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

TEST(SynthCli, WritesClipCameraMarkersAndTruth) {
  testing::TempDir dir("cli");
  const auto r =
      testing::RunCoplanar("synth --out " + dir.str() +
                           " --frames 12 --width 640 --height 360 --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const char* f :
       {"clip.mp4", "camera.yml", "markers.yml", "truth.csv", "truth2d.csv"}) {
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  }
  // The five files and their list (.coplanar-output, docs/reliability.md).
  EXPECT_EQ(testing::CountEntries(dir.str()), 6);
  const auto probe =
      testing::RunCoplanar("probe --count " + (dir / "clip.mp4"));
  ASSERT_EQ(probe.exit_code, 0) << probe.output;
  EXPECT_NE(probe.output.find("width: 640"), std::string::npos) << probe.output;
  EXPECT_NE(probe.output.find("frames: 12"), std::string::npos) << probe.output;
}

TEST(SynthCli, MotionFileClipWarnsAboutTheMalformedHeader) {
  testing::TempDir dir("cli");
  const auto r = testing::RunCoplanar(
      "synth --out " + dir.str() + " --motion " + COPLANAR_TEST_DATA_DIR +
      "/mocap/btk_Gait.trc --direction 20 --frames 6 --width 320 --height 180 "
      "--quiet");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("warning: "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("NumMarkers"), std::string::npos) << r.output;
}

// The recorded walk's automatic waist is on the lateral hip; the flag puts
// it back at the (medial) hip joint centre and, at the recorded size,
// changes nothing of the shank.
TEST(SynthCli, WaistAtHipCentreMovesOnlyTheWaistMedially) {
  testing::TempDir dir("cli");
  const std::string common =
      std::string(" --motion ") + COPLANAR_TEST_DATA_DIR +
      "/mocap/btk_Gait.trc --keep-size --frames 6 --width 320 --height 180 "
      "--quiet";
  const auto lateral =
      testing::RunCoplanar("synth --out " + (dir / "lateral") + common);
  const auto medial = testing::RunCoplanar("synth --out " + (dir / "medial") +
                                           common + " --waist-at-hip-centre");
  ASSERT_EQ(lateral.exit_code, 0) << lateral.output;
  ASSERT_EQ(medial.exit_code, 0) << medial.output;
  const Trajectories3D a = ReadTrajectoriesCsv(dir / "lateral/truth.csv");
  const Trajectories3D b = ReadTrajectoriesCsv(dir / "medial/truth.csv");
  for (const char* leg : {"right", "left"}) {
    const JointTrajectory* wa = a.Find(leg, "waist");
    const JointTrajectory* wb = b.Find(leg, "waist");
    const JointTrajectory* ka = a.Find(leg, "knee");
    const JointTrajectory* kb = b.Find(leg, "knee");
    const JointTrajectory* aa = a.Find(leg, "ankle");
    const JointTrajectory* ab = b.Find(leg, "ankle");
    ASSERT_TRUE(wa && wb && ka && kb && aa && ab) << leg;
    for (size_t f = 0; f < wa->camera.size(); ++f) {
      // The waist moves half a knee width (centimetres) relative to the
      // knee; the shank is untouched (the walker may be re-centred).
      const double moved =
          ((wa->camera[f] - ka->camera[f]) - (wb->camera[f] - kb->camera[f]))
              .norm();
      EXPECT_GT(moved, 0.02) << leg << " frame " << f;
      EXPECT_LT(moved, 0.10) << leg << " frame " << f;
      EXPECT_LT(
          ((aa->camera[f] - ka->camera[f]) - (ab->camera[f] - kb->camera[f]))
              .norm(),
          1e-4)  // 0.1 mm: the heading is taken from the waists
          << leg;
    }
  }
  // The lateral waists are further apart than the hip joint centres.
  const double lateral_width =
      (a.Find("right", "waist")->camera[0] - a.Find("left", "waist")->camera[0])
          .norm();
  const double medial_width =
      (b.Find("right", "waist")->camera[0] - b.Find("left", "waist")->camera[0])
          .norm();
  EXPECT_GT(lateral_width, medial_width + 0.04);
}

TEST(SynthCli, UnwritableOutputIsExit2OneLineAndLeavesNothing) {
  testing::TempDir dir("cli");
  testing::WriteText(dir / "file", "x");
  for (const std::string& out :
       {dir / "file", std::string("/proc/coplanar-nope")}) {
    const auto r = testing::RunCoplanar("synth --out " + out + " --frames 3");
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_EQ(Lines(r.output), 1) << r.output;
  }
  EXPECT_EQ(testing::CountEntries(dir.str()), 1);
}

TEST(SynthCli, BadOptionValuesAreExit2) {
  testing::TempDir dir("cli");
  for (const std::string& args :
       {std::string("--width 641"), std::string("--fps 0"),
        std::string("--clutter unicorns"), std::string("--distortion 1,x"),
        std::string("--motion /nonexistent.trc"),
        std::string("--frames many")}) {
    const auto r =
        testing::RunCoplanar("synth --out " + (dir / "o") + " " + args);
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.output;
    EXPECT_EQ(Lines(r.output), 1) << args << ": " << r.output;
  }
  const auto r = testing::RunCoplanar("synth --frames 3");  // no --out
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_FALSE(fs::exists(dir / "o/clip.mp4"));
}

TEST(ProbeCli, BadVideosAreExit2WithOneLineNamingTheFile) {
  testing::TempDir dir("cli");
  testing::WriteText(dir / "text.mp4", "not a video\n");
  testing::WriteText(dir / "zero.mp4", "");
  ASSERT_EQ(
      testing::RunCoplanar("synth --out " + (dir / "s") +
                           " --frames 20 --width 320 --height 180 --quiet")
          .exit_code,
      0);
  const std::string clip = testing::ReadText(dir / "s/clip.mp4");
  testing::WriteText(dir / "trunc.mp4", clip.substr(0, clip.size() / 2));
  for (const char* name :
       {"missing.mp4", "text.mp4", "zero.mp4", "trunc.mp4"}) {
    const auto r = testing::RunCoplanar("probe --count " + (dir / name));
    EXPECT_EQ(r.exit_code, 2) << name << ": " << r.output;
    EXPECT_EQ(Lines(r.output), 1) << name << ": " << r.output;
    EXPECT_NE(r.output.find(dir / name), std::string::npos) << r.output;
  }
}

}  // namespace
}  // namespace coplanar
