// `coplanar synth` and `coplanar probe` from the command line: outputs,
// exit codes, one-line errors, nothing half-written under final names.
#include <gtest/gtest.h>

#include <filesystem>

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
  EXPECT_EQ(testing::CountEntries(dir.str()), 5);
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
