// Options <-> flags (issue 16, docs/cli.md "Flags and options"): every
// flag of `track` and `solve` is accepted by `run`, every field of the
// stages' options structs has a flag, option files repeat a run bit for
// bit, bad option files are exit 2, and -q / -v.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include "pipeline/pipeline_test_util.h"

namespace coplanar {
namespace {

namespace fs = std::filesystem;

const std::string kPaperFrames = COPLANAR_SAMPLES_DIR "/paper_frames.csv";
const std::string kPaperCamera = COPLANAR_SAMPLES_DIR "/paper_camera.yml";

// Every spelling a command's --help lists: `--name`, `--no-name` of a
// `--[no-]name`, and the `also --old` aliases.
std::set<std::string> HelpFlags(const std::string& command) {
  const auto help = testing::RunCoplanar(command + " --help");
  EXPECT_EQ(help.exit_code, 0) << help.output;
  std::set<std::string> flags;
  std::istringstream in(help.output);
  std::string line;
  const std::regex option(R"(^  --(\[no-\])?([a-z0-9-]+))");
  const std::regex alias(R"(also ((--[a-z0-9-]+(, )?)+)$)");
  std::smatch m;
  while (std::getline(in, line)) {
    if (std::regex_search(line, m, option)) {
      flags.insert(m[2]);
      if (m[1].matched) flags.insert("no-" + m[2].str());
    }
    if (std::regex_search(line, m, alias)) {
      std::string list = m[1];
      const std::regex name(R"(--([a-z0-9-]+))");
      for (std::sregex_iterator it(list.begin(), list.end(), name), end;
           it != end; ++it) {
        flags.insert((*it)[1]);
      }
    }
  }
  return flags;
}

// Flags run takes from its inputs instead (named in run --help): the
// joints from --markers, the frame rate from the video.
bool RunTakesFromItsInputs(const std::string& flag) {
  return flag == "links" || flag == "fps";
}

TEST(OptionsCli, RunAcceptsEveryFlagOfTrackAndSolve) {
  const std::set<std::string> run = HelpFlags("run");
  for (const std::string command : {"track", "solve"}) {
    const std::set<std::string> flags = HelpFlags(command);
    EXPECT_GT(flags.size(), 30u) << command;
    for (const std::string& flag : flags) {
      if (RunTakesFromItsInputs(flag)) continue;
      EXPECT_TRUE(run.count(flag))
          << "run lacks --" << flag << " of " << command;
    }
  }
}

// Parses: every option of track and solve, as their option files write
// them, read by run (an unknown one would be exit 2 naming it).
TEST(OptionsCli, RunReadsTheOptionFilesOfTrackAndSolve) {
  testing::TempDir dir("options-accept");
  const auto track = testing::RunCoplanar(
      "track " + (dir / "none.mp4") + " --out " + (dir / "t") +
      " --dump-options " + (dir / "track.txt"));
  EXPECT_EQ(track.exit_code, 2) << track.output;  // no video
  const auto solve = testing::RunCoplanar(
      "solve " + (dir / "none.csv") + " --camera " + kPaperCamera + " --out " +
      (dir / "s") + " --dump-options " + (dir / "solve.txt"));
  EXPECT_EQ(solve.exit_code, 2) << solve.output;
  std::string both;
  int lines = 0;
  for (const std::string file : {"track.txt", "solve.txt"}) {
    std::istringstream in(testing::ReadText(dir / file));
    std::string line;
    while (std::getline(in, line)) {
      const std::string key = line.substr(0, line.find(':'));
      if (line.empty() || line[0] == '#' || RunTakesFromItsInputs(key)) {
        continue;
      }
      if (key == "camera") continue;  // solve's camera: "" would unset it
      both += line + "\n";
      ++lines;
    }
  }
  EXPECT_GT(lines, 100);
  testing::WriteText(dir / "both.txt", both);
  const auto run = testing::RunCoplanar(
      "run " + (dir / "none.mp4") + " --out " + (dir / "r") + " --options " +
      (dir / "both.txt") + " --hfov 60 --dump-options " + (dir / "run.txt"));
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("none.mp4"), std::string::npos) << run.output;
  // Each line of both read back as written.
  const std::string dumped = testing::ReadText(dir / "run.txt");
  std::istringstream in(both);
  std::string line;
  while (std::getline(in, line)) {
    // solve's known thigh length is run's --thigh-length
    if (line.compare(0, 19, "known-thigh-length:") == 0) continue;
    EXPECT_NE(dumped.find("\n" + line + "\n"), std::string::npos) << line;
  }
}

// The rule of docs/cli.md: prefix + field, '_' -> '-', a unit dropped.
std::string FlagOfField(const std::string& prefix, std::string field) {
  for (const std::string unit : {"_px", "_m", "_deg", "_frames", "_thigh", "_s",
                                 "_hz", "_dir", "_path"}) {
    if (field.size() > unit.size() &&
        field.compare(field.size() - unit.size(), unit.size(), unit) == 0) {
      field.resize(field.size() - unit.size());
      break;
    }
  }
  std::replace(field.begin(), field.end(), '_', '-');
  return prefix + field;
}

// The data members of `struct NAME { ... };` in a header (not nested
// types, functions or comments).
std::vector<std::string> FieldsOf(const std::string& header,
                                  const std::string& name) {
  const std::string text = testing::ReadText(
      std::string(COPLANAR_SAMPLES_DIR "/../include/") + header);
  const size_t start = text.find("struct " + name + " {");
  EXPECT_NE(start, std::string::npos) << name << " in " << header;
  const size_t end = text.find("\n};", start);
  std::istringstream in(text.substr(start, end - start));
  std::vector<std::string> fields;
  std::string line;
  const std::regex member(
      R"(^  [A-Za-z_:<>, ]+[ *]([a-z_0-9]+)( = [^;]*|\{[^;]*\})?;)");
  std::getline(in, line);  // the struct line
  std::string statement;
  while (std::getline(in, line)) {
    const size_t comment = line.find("//");
    if (comment != std::string::npos) line.resize(comment);
    if (line.find_first_not_of(' ') == std::string::npos) continue;
    statement += statement.empty()
                     ? line
                     : " " + line.substr(line.find_first_not_of(' '));
    if (statement.find(';') == std::string::npos) continue;
    std::smatch m;
    if (statement.find('(') == std::string::npos &&
        std::regex_search(statement, m, member)) {
      fields.push_back(m[1]);
    }
    statement.clear();
  }
  return fields;
}

TEST(OptionsCli, EveryOptionFieldHasAFlag) {
  struct Struct {
    std::string header, name, prefix;
  };
  const std::vector<Struct> structs = {
      {"coplanar/detect/detector.h", "DetectOptions", ""},
      {"coplanar/track/tracker.h", "TrackerOptions", ""},
      {"coplanar/label/labeller.h", "LabelOptions", ""},
      {"coplanar/pipeline/track_video.h", "TrackVideoOptions", ""},
      {"coplanar/solve/solver.h", "SolveOptions", ""},
      {"coplanar/solve/windows.h", "WindowOptions", "window-"},
      {"coplanar/solve/genetic.h", "GeneticOptions", "ga-"},
      {"coplanar/solve/refine.h", "RefineOptions", "refine-"},
      {"coplanar/solve/clip_model.h", "ClipModelOptions", "clip-"},
      {"coplanar/pipeline/run.h", "AnchorOptions", "anchor-"},
      {"coplanar/pipeline/run.h", "RunOptions", ""},
      {"coplanar/render/animation.h", "AnimationOptions", "view-"},
      {"coplanar/report/report.h", "ReportOptions", "report-"},
      {"coplanar/analysis/filter.h", "ButterworthOptions", "filter-"},
      {"coplanar/render/overlay.h", "OverlayOptions", "overlay-"},
      {"coplanar/video/video_writer.h", "VideoWriterOptions", "video-"},
      {"coplanar/analysis/world_frame.h", "WorldFrameOptions", "world-"},
      {"coplanar/analysis/gait.h", "GaitAnalysisOptions", "gait-"},
  };
  // Fields that are not flags, and why.
  const std::set<std::string> not_flags = {
      "TrackVideoOptions.detect",
      "TrackVideoOptions.track",
      "TrackVideoOptions.label",     // structs: their fields are flags
      "TrackVideoOptions.markers",   // --markers FILE
      "TrackVideoOptions.progress",  // -q
      "SolveOptions.window",
      "SolveOptions.genetic",
      "SolveOptions.refine",
      "SolveOptions.clip",           // structs
      "GeneticOptions.gene_ranges",  // per gene: library callers only
      "RunOptions.video_path",       // the positional VIDEO
      "RunOptions.progress",         // -q
      "RunOptions.track",
      "RunOptions.solve",
      "RunOptions.anchor",
      "RunOptions.overlay",
      "RunOptions.animation",
      "RunOptions.video",
      "RunOptions.exports",
      "RunOptions.report",                // structs (see docs/cli.md)
      "RunOptions.command_line",          // recorded, not set
      "OverlayOptions.reprojection_bgr",  // a colour: library callers
      "VideoWriterOptions.container",     // from the file name (.mp4)
      "WorldFrameOptions.waist",          // joint names: from the
      "WorldFrameOptions.ankle",          // marker set's order
      "GaitAnalysisOptions.waist",        //
      "GaitAnalysisOptions.knee",         //
      "GaitAnalysisOptions.ankle",        //
      "WorldFrameOptions.ankle_height",   // from --subject-height
  };
  std::set<std::string> flags = HelpFlags("run");
  for (const std::string& f : HelpFlags("solve")) flags.insert(f);
  int checked = 0;
  for (const Struct& s : structs) {
    const std::vector<std::string> fields = FieldsOf(s.header, s.name);
    EXPECT_GE(fields.size(), 2u) << s.name;
    for (const std::string& field : fields) {
      if (not_flags.count(s.name + "." + field)) continue;
      const std::string flag = FlagOfField(s.prefix, field);
      EXPECT_TRUE(flags.count(flag))
          << s.name << "::" << field << " has no flag --" << flag
          << " (register it in apps/track_flags.cc, solve_flags.cc or "
             "output_flags.cc)";
      ++checked;
    }
  }
  EXPECT_GT(checked, 100);
}

const testing::Clip& SmallClip() {
  SynthOptions o = testing::DefaultScenario(20, 45);
  o.width = 640;
  o.height = 360;
  return testing::MakeClip("small-20", o);
}

TEST(OptionsCli, DumpThenOptionsRepeatsARunBitForBit) {
  const testing::Clip& clip = SmallClip();
  testing::TempDir dir("options-repeat");
  const std::string base = "run " + clip.video() + " --camera " +
                           clip.camera() + " --markers " + clip.markers() +
                           " -q --no-overlay --no-report";
  // Non-default values, doubles with more digits than %g keeps.
  const auto first = testing::RunCoplanar(
      base + " -o " + (dir / "a") +
      " --seed 7 --window-threshold 1.7000000000000002"
      " --gate 0.19 --thigh-length 0.4412345678901234 --ga-range 2.5"
      " --dump-options " +
      (dir / "a.txt"));
  ASSERT_EQ(first.exit_code, 0) << first.output;
  const std::string dump = testing::ReadText(dir / "a.txt");
  EXPECT_NE(dump.find("\nseed: 7\n"), std::string::npos) << dump;
  EXPECT_NE(dump.find("\nwindow-threshold: 1.7000000000000002\n"),
            std::string::npos);
  EXPECT_NE(dump.find("\nthigh-length: 0.4412345678901234\n"),
            std::string::npos);
  EXPECT_NE(dump.find("\nga-gene-min: -2.5\n"), std::string::npos);
  EXPECT_NE(dump.find("\nwrite-overlay: false\n"), std::string::npos);
  EXPECT_EQ(dump.find("\nout:"), std::string::npos);  // a run's place
  const auto second = testing::RunCoplanar(
      "run " + clip.video() + " --options " + (dir / "a.txt") + " -q -o " +
      (dir / "b") + " --dump-options " + (dir / "b.txt"));
  ASSERT_EQ(second.exit_code, 0) << second.output;
  EXPECT_EQ(testing::ReadText(dir / "b.txt"), dump);
  const std::string a = testing::ReadText(dir / "a/trajectories.csv");
  ASSERT_GT(a.size(), 1000u);
  EXPECT_EQ(testing::ReadText(dir / "b/trajectories.csv"), a);
  EXPECT_EQ(testing::ReadText(dir / "b/planes.csv"),
            testing::ReadText(dir / "a/planes.csv"));
  // A flag after --options overrides the file.
  const auto third = testing::RunCoplanar(
      "run " + clip.video() + " --options " + (dir / "a.txt") +
      " --seed 8 -q -o " + (dir / "c") + " --dump-options " + (dir / "c.txt"));
  ASSERT_EQ(third.exit_code, 0) << third.output;
  EXPECT_NE(testing::ReadText(dir / "c.txt").find("\nseed: 8\n"),
            std::string::npos);
}

// The outputs' options (world frame, gait, overlay, encoder) are flags too,
// and reach the outputs: 51 cycle samples give 51 rows per leg.
TEST(OptionsCli, OutputFlagsReachTheOutputs) {
  testing::TempDir dir("options-outputs");
  const auto run = testing::RunCoplanar(
      "run " COPLANAR_SAMPLES_DIR
      "/walk/clip.mp4 --camera " COPLANAR_SAMPLES_DIR
      "/walk/camera.yml --markers " COPLANAR_SAMPLES_DIR
      "/walk/markers.yml -q --no-overlay --no-report --gait-cycle-samples 51 "
      "--world-stance-fraction 0.25 --video-crf 30 --no-overlay-draw-plot "
      "-o " +
      (dir / "out") + " --dump-options " + (dir / "opts.txt"));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const std::string dump = testing::ReadText(dir / "opts.txt");
  for (const char* line :
       {"\ngait-cycle-samples: 51\n", "\nworld-stance-fraction: 0.25\n",
        "\nvideo-crf: 30\n", "\noverlay-draw-plot: false\n"}) {
    EXPECT_NE(dump.find(line), std::string::npos) << line << dump;
  }
  const std::string cycles = testing::ReadText(dir / "out/cycles.csv");
  int right_rows = 0;
  for (size_t at = cycles.find("\nright,"); at != std::string::npos;
       at = cycles.find("\nright,", at + 1)) {
    ++right_rows;
  }
  EXPECT_EQ(right_rows, 51) << cycles.substr(0, 200);
}

TEST(OptionsCli, BadOptionFilesAreExitTwoNamingFileAndKey) {
  testing::TempDir dir("options-bad");
  struct Case {
    std::string text, expect;
  };
  const std::vector<Case> cases = {
      {"seed: 2\nwindow-thresold: 2\n",
       "line 2: unknown option 'window-thresold'"},
      {"seed two\n", "line 1: not `flag: value`"},
      {"seed: -1\n", "line 1: --seed: '-1' is not a non-negative integer"},
      {"gate: 500\n", "line 1: --gate: '500' is out of range"},
      {"model: three-link\n", "line 1: --model"},
      {"no-overlay: maybe\n", "line 1: --no-overlay: 'maybe' is not true"},
      {"markers: \"a\n", "line 1: unterminated quote"},
      {"options: other.txt\n", "line 1: unknown option 'options'"},
  };
  for (const Case& c : cases) {
    const std::string file = dir / "bad.txt";
    testing::WriteText(file, c.text);
    const auto r = testing::RunCoplanar("run " + (dir / "none.mp4") + " -o " +
                                        (dir / "out") + " --options " + file);
    EXPECT_EQ(r.exit_code, 2) << c.text << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1)
        << r.output;
    EXPECT_NE(r.output.find(file + ": " + c.expect), std::string::npos)
        << c.text << r.output;
    EXPECT_FALSE(fs::exists(dir / "out"));
  }
  const auto missing = testing::RunCoplanar(
      "run " + (dir / "none.mp4") + " --options " + (dir / "absent.txt"));
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.output.find(dir / "absent.txt"), std::string::npos);
}

TEST(OptionsCli, CheckMessagesNameTheFlag) {
  testing::TempDir dir("options-check");
  // Bounds pass (>= 0), TrackerOptions::Check() refuses (< 1).
  const auto r = testing::RunCoplanar("track " + (dir / "none.mp4") + " -o " +
                                      (dir / "out") + " --link-tolerance 1.5");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--link-tolerance = 1.5"), std::string::npos)
      << r.output;
  EXPECT_EQ(r.output.find("TrackerOptions"), std::string::npos) << r.output;
  const auto s = testing::RunCoplanar("solve " + kPaperFrames + " --camera " +
                                      kPaperCamera + " -o " + (dir / "s") +
                                      " --window-overlap 20");  // >= 15
  EXPECT_EQ(s.exit_code, 2) << s.output;
  EXPECT_NE(s.output.find("--window-overlap = 20"), std::string::npos)
      << s.output;
}

TEST(OptionsCli, QuietSilencesAndVerboseAddsTheWindowReport) {
  testing::TempDir dir("options-verbosity");
  const std::string solve = "solve " + kPaperFrames + " --camera " +
                            kPaperCamera +
                            " --links a1-a2 --model single-link --window all";
  const auto plain = testing::RunCoplanar(solve + " -o " + (dir / "a"));
  const auto verbose =
      testing::RunCoplanar(solve + " -o " + (dir / "b") + " -v");
  ASSERT_EQ(plain.exit_code, 0) << plain.output;
  ASSERT_EQ(verbose.exit_code, 0) << verbose.output;
  EXPECT_NE(plain.output.find("solved 1 leg"), std::string::npos);
  EXPECT_EQ(plain.output.find("n = ("), std::string::npos) << plain.output;
  EXPECT_NE(verbose.output.find("n = ("), std::string::npos) << verbose.output;
  EXPECT_NE(verbose.output.find("generations"), std::string::npos);
  // run: progress and the solver's summary on stderr, none with -q.
  const testing::Clip& clip = SmallClip();
  const std::string run = "run " + clip.video() + " --camera " + clip.camera() +
                          " --markers " + clip.markers() +
                          " --no-overlay --no-report";
  const auto loud = testing::RunCoplanar(run + " -o " + (dir / "c"));
  const auto quiet = testing::RunCoplanar(run + " -o " + (dir / "d") + " -q");
  ASSERT_EQ(loud.exit_code, 0) << loud.output;
  ASSERT_EQ(quiet.exit_code, 0) << quiet.output;
  EXPECT_NE(loud.output.find("solved 2 legs"), std::string::npos)
      << loud.output;
  EXPECT_EQ(loud.output.find("n = ("), std::string::npos) << loud.output;
  EXPECT_EQ(quiet.output.find("solved"), std::string::npos) << quiet.output;
  EXPECT_EQ(quiet.output.find("pass 1"), std::string::npos) << quiet.output;
}

}  // namespace
}  // namespace coplanar
