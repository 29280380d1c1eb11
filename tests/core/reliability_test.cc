// Issue 15: the tool under faults and hostile input, through the CLI as a
// user meets it. Each TEST is named after the numbered case of
// docs/reliability.md it shows.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <map>
#include <random>
#include <thread>
#include <vector>

#include "coplanar/core/camera.h"
#include "coplanar/core/error.h"
#include "coplanar/core/markers.h"
#include "coplanar/core/tracks.h"
#include "coplanar/core/trajectories.h"
#include "coplanar/io/angles.h"
#include "coplanar/io/json.h"
#include "coplanar/io/trc.h"
#include "coplanar/solve/solver.h"
#include "coplanar/synth/mocap.h"
#include "test_util.h"

namespace coplanar {
namespace {
namespace fs = std::filesystem;

// One small synthetic clip for the whole binary (coplanar synth).
struct SmallClip {
  testing::TempDir root{"reliability"};
  std::string dir = root / "clip";
  std::string video() const { return dir + "/clip.mp4"; }
  std::string camera() const { return dir + "/camera.yml"; }
  std::string markers() const { return dir + "/markers.yml"; }
  std::string tracks() const { return dir + "/truth2d.csv"; }
  SmallClip() {
    const auto r = testing::RunCoplanar(
        "synth --out " + dir +
        " --width 640 --height 360 --frames 30 --preset ultrafast --quiet");
    if (r.exit_code != 0) std::fprintf(stderr, "synth: %s\n", r.output.c_str());
  }
};

const SmallClip& Clip() {
  static SmallClip* clip = new SmallClip();
  static bool registered = [] {
    std::atexit([] { delete clip; });
    return true;
  }();
  (void)registered;
  return *clip;
}

int Lines(const std::string& text) {
  return static_cast<int>(std::count(text.begin(), text.end(), '\n'));
}

// Every file of a folder (names relative to it) with its bytes.
std::map<std::string, std::string> Snapshot(const std::string& dir) {
  std::map<std::string, std::string> files;
  if (!fs::exists(dir)) return files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string name = fs::relative(e.path(), dir).string();
    files[name] = e.is_regular_file() ? testing::ReadText(e.path()) : "<dir>";
  }
  return files;
}

std::vector<std::string> Names(const std::map<std::string, std::string>& m) {
  std::vector<std::string> names;
  for (const auto& [name, bytes] : m) names.push_back(name);
  return names;
}

// --- Case 1 and 8: bounds on every option, flags named -----------------

TEST(Reliability, Case01_OutOfBoundsOptionsAreExitTwoNamingTheFlag) {
  const SmallClip& clip = Clip();
  testing::TempDir dir("bounds");
  const std::string solve = "solve " + clip.tracks() + " --camera " +
                            clip.camera() + " --out " + (dir / "out") + " ";
  const std::string run =
      "run " + clip.video() + " --out " + (dir / "out") + " --no-overlay ";
  const std::string track =
      "track " + clip.video() + " --out " + (dir / "out") + " ";
  struct Case {
    std::string args, flag;
  };
  const std::vector<Case> cases = {
      {solve + "--ga-population 2000000000", "--ga-population"},
      {solve + "--ga-generations 2000000000", "--ga-generations"},
      {solve + "--ga-bits 64", "--ga-bits"},
      {solve + "--ga-range 1e308", "--ga-range"},
      {solve + "--window-min 1", "--window-min"},
      {solve + "--window-max 2000000000", "--window-max"},
      {solve + "--window-threshold 1e300", "--window-threshold"},
      {solve + "--window-overlap -1", "--window-overlap"},
      {solve + "--fill-frames 2000000000", "--fill-frames"},
      {solve + "--thigh-length 1e308", "--thigh-length"},
      {solve + "--thigh-length 1e-300", "--thigh-length"},
      {solve + "--thigh-length inf", "--thigh-length"},
      {solve + "--pelvis-sd nan", "--pelvis-sd"},
      {solve + "--ga-population 4294967300", "--ga-population"},
      {run + "--focal-px 1e308", "--focal-px"},
      {run + "--hfov 1e-300", "--hfov"},
      {run + "--hfov 0", "--hfov"},
      {run + "--thigh-length 1e308", "--thigh-length"},
      {run + "--view-elevation 1000", "--view-elevation"},
      {run + "--gait-cycle-samples 2000000000", "--gait-cycle-samples"},
      {run + "--video-threads 100000", "--video-threads"},
      {run + "--overlay-marker-radius 1e308", "--overlay-marker-radius"},
      {run + "--overlay-text-scale 1e9", "--overlay-text-scale"},
      {track + "--max-predicted 2000000000", "--max-predicted"},
      {track + "--threads 100000", "--threads"},
      {track + "--gate 1e300", "--gate"},
      {"synth --out " + (dir / "out") + " --width 100000", "--width"},
      {"synth --out " + (dir / "out") + " --frames 4294967297", "--frames"},
  };
  for (const Case& c : cases) {
    const auto r = testing::RunCoplanar(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.args << ": " << r.output;
    EXPECT_EQ(Lines(r.output), 1) << c.args << ": " << r.output;
    EXPECT_NE(r.output.find(c.flag + ":"), std::string::npos)
        << c.args << ": " << r.output;
    EXPECT_EQ(r.output.find("Options."), std::string::npos) << r.output;
    EXPECT_LT(r.output.size(), 200u) << r.output;  // no 309-digit echo
    EXPECT_FALSE(fs::exists(dir / "out")) << c.args;
  }
}

TEST(Reliability, Case11_CheckMessagesNameTheFlagNotTheField) {
  const SmallClip& clip = Clip();
  testing::TempDir dir("fields");
  // Within the flag's bounds, refused by the solver's own Check().
  for (const auto& [args, flag] :
       std::vector<std::pair<std::string, std::string>>{
           {"--window-min 3 --window-overlap 5", "--window-overlap"},
           {"--links waist-waist", "--links"}}) {
    const auto r = testing::RunCoplanar("solve " + clip.tracks() +
                                        " --camera " + clip.camera() +
                                        " --out " + (dir / "out") + " " + args);
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find(flag), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("Options."), std::string::npos) << r.output;
  }
  // The encoder's options, refused before pass 1 (not by the encoder, in
  // the staging folder).
  for (const auto& [args, flag] :
       std::vector<std::pair<std::string, std::string>>{
           {"--video-rotation 45", "--video-rotation"},
           {"--video-preset bogus", "--video-preset"}}) {
    const auto r = testing::RunCoplanar("run " + clip.video() + " --camera " +
                                        clip.camera() + " --out " +
                                        (dir / "out") + " " + args);
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find(flag), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("staging"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir / "out"));
  }
}

TEST(Reliability, Case08_TracksOnOnePixelReconstructNothingExitTwo) {
  const SmallClip& clip = Clip();
  testing::TempDir dir("onepixel");
  std::string csv = "frame,leg,joint,u,v\n";
  for (int f = 0; f < 30; ++f) {
    for (const char* leg : {"right", "left"}) {
      for (const char* joint : {"waist", "knee", "ankle"}) {
        csv += std::to_string(f) + "," + leg + "," + joint + ",320,180\n";
      }
    }
  }
  testing::WriteText(dir / "tracks.csv", csv);
  const auto r = testing::RunCoplanar("solve " + (dir / "tracks.csv") +
                                      " --camera " + clip.camera() + " --out " +
                                      (dir / "out") + " --quiet");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("nothing reconstructed"), std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

// --- Case 2: every write checked ----------------------------------------

TEST(Reliability, Case02_EveryWriterReportsAFullDiskNamingTheFile) {
  // /dev/full fails every write with ENOSPC, after a successful open.
  Tracks2D tracks;
  tracks.AddMarker("right", "waist");
  tracks.AddFrame(0, 0.0);
  Trajectories3D t;
  t.Add("right", "waist");
  t.frame = {0};
  t.time_s = {0.0};
  t.joints[0].camera = {Eigen::Vector3d(0, 0, 1)};
  t.joints[0].window = {0};
  t.joints[0].source = {PointSource::kMeasured};
  const std::vector<std::pair<std::string, std::function<void()>>> writers = {
      {"tracks2d.csv", [&] { WriteTracksCsv("/dev/full", tracks); }},
      {"trajectories.csv", [&] { WriteTrajectoriesCsv("/dev/full", t); }},
      {"planes.csv", [&] { WritePlanesCsv("/dev/full", {WindowSolution()}); }},
      {"angles.csv",
       [&] { WriteAnglesCsv("/dev/full", ComputeAngles(t, AnglesOptions())); }},
      {"trc", [&] { WriteTrc("/dev/full", t, TrcOptions()); }},
      {"json", [&] { WriteJsonFile("/dev/full", Json::Object()); }},
      {"markers.yml", [&] { MarkerSet::Default().Save("/dev/full"); }},
      {"camera.yml", [&] { Camera().Save("/dev/full"); }},
  };
  for (const auto& [name, write] : writers) {
    try {
      write();
      ADD_FAILURE() << name << ": no error on a full disk";
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()),
                "/dev/full: write failed: No space left on device")
          << name;
    }
  }
}

TEST(Reliability, Case02_PrintedResultsOnAFullDiskAreExitTwo) {
  const SmallClip& clip = Clip();
  EXPECT_EQ(testing::RunCoplanar("probe " + clip.video()).exit_code, 0);
  EXPECT_EQ(
      testing::RunCoplanar("probe " + clip.video() + " > /dev/full").exit_code,
      2);
}

// A small tmpfs (the test runs as root in CI's container; skipped where
// mounting is not allowed).
class SmallDisk {
 public:
  SmallDisk(const std::string& dir, const std::string& size) : dir_(dir) {
    fs::create_directories(dir);
    mounted_ = ::mount("tmpfs", dir.c_str(), "tmpfs", 0,
                       ("size=" + size).c_str()) == 0;
  }
  ~SmallDisk() {
    if (mounted_) ::umount(dir_.c_str());
  }
  bool mounted() const { return mounted_; }

 private:
  std::string dir_;
  bool mounted_ = false;
};

TEST(Reliability, Case02_FullDiskIsExitTwoNamingTheFileAndLeavesNothing) {
  const SmallClip& clip = Clip();
  testing::TempDir dir("fulldisk");
  SmallDisk disk(dir / "disk", "8k");
  if (!disk.mounted()) GTEST_SKIP() << "cannot mount a tmpfs here";
  for (const std::string& command :
       {"track " + clip.video(), "run " + clip.video() + " --camera " +
                                     clip.camera() + " --markers " +
                                     clip.markers()}) {
    const auto r = testing::RunCoplanar(command + " --out " +
                                        (dir / "disk/out") + " --quiet");
    EXPECT_EQ(r.exit_code, 2) << r.output;
    EXPECT_NE(r.output.find(dir / "disk/"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("No space left on device"), std::string::npos)
        << r.output;
    EXPECT_EQ(testing::CountEntries(dir / "disk"), 0) << r.output;
  }
}

// --- Case 3, 4, 5: the output folder belongs to one run -----------------

TEST(Reliability, Case03_FolderInTheOldResultDoesNotBlockTheNewOne) {
  const SmallClip& clip = Clip();
  testing::TempDir dir("commit");
  const std::string solve = "solve " + clip.tracks() + " --camera " +
                            clip.camera() + " --out " + (dir / "out") +
                            " --quiet";
  ASSERT_EQ(testing::RunCoplanar(solve).exit_code, 0);
  fs::remove(dir / "out/planes.csv");
  fs::create_directory(dir / "out/planes.csv");
  const auto r = testing::RunCoplanar(solve);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::is_regular_file(dir / "out/planes.csv"));
  EXPECT_EQ(testing::CountEntries(dir.str()), 1);
}

TEST(Reliability, Case04_SecondRunOnTheSameOutIsRefusedWhileTheFirstRuns) {
  const SmallClip& clip = Clip();
  testing::TempDir dir("lock");
  const std::string solve = "solve " + clip.tracks() + " --camera " +
                            clip.camera() + " --out " + (dir / "out") +
                            " --quiet";
  // The lock another run holds: flock on the lock file beside the folder.
  const int fd =
      ::open((dir / ".out.coplanar-lock").c_str(), O_RDWR | O_CREAT, 0644);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX), 0);
  const auto locked = testing::RunCoplanar(solve);
  EXPECT_EQ(locked.exit_code, 2) << locked.output;
  EXPECT_NE(locked.output.find("another coplanar run"), std::string::npos)
      << locked.output;
  EXPECT_FALSE(fs::exists(dir / "out"));
  ::unlink((dir / ".out.coplanar-lock").c_str());
  ::close(fd);
  const auto free = testing::RunCoplanar(solve);
  EXPECT_EQ(free.exit_code, 0) << free.output;
  EXPECT_EQ(testing::CountEntries(dir.str()), 1);  // lock file removed
}

TEST(Reliability, Case05_InputInsideOutIsRefusedAndKept) {
  const SmallClip& clip = Clip();
  const auto before = Snapshot(clip.dir);
  const auto r =
      testing::RunCoplanar("run " + clip.video() + " --camera " +
                           clip.camera() + " --out " + clip.dir + " --quiet");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("inside the output folder"), std::string::npos)
      << r.output;
  EXPECT_EQ(Snapshot(clip.dir), before);
}

TEST(Reliability, Case05_FolderOfUserFilesIsRefusedUntouched) {
  const SmallClip& clip = Clip();
  testing::TempDir dir("userfiles");
  testing::WriteText(dir / "notes.txt", "mine");
  const auto r =
      testing::RunCoplanar("solve " + clip.tracks() + " --camera " +
                           clip.camera() + " --out " + dir.str() + " --quiet");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("'notes.txt'"), std::string::npos) << r.output;
  EXPECT_EQ(testing::ReadText(dir / "notes.txt"), "mine");
  EXPECT_EQ(testing::CountEntries(dir.str()), 1);
}

// --- Case 6 and 5: signals and stale files, on a full run ---------------

pid_t Spawn(const std::vector<std::string>& args) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, 1);
    ::dup2(null, 2);
    std::vector<char*> argv;
    for (const std::string& a : args)
      argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  return pid;
}

// Exit code, or 128 + signal when the process died of one.
int Wait(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(Reliability, Case06_InterruptAtRandomMomentsKeepsThePreviousResult) {
  const SmallClip& clip = Clip();
  testing::TempDir dir("signals");
  const std::string out = dir / "result";
  const std::vector<std::string> args = {
      COPLANAR_BINARY, "run",          clip.video(), "--camera", clip.camera(),
      "--markers",     clip.markers(), "--out",      out,        "--quiet"};
  // The previous result, and how long a whole run takes.
  const auto start = std::chrono::steady_clock::now();
  ASSERT_EQ(Wait(Spawn(args)), 0);
  const double run_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count();
  auto previous = Snapshot(out);
  ASSERT_TRUE(previous.count("overlay.mp4"));
  std::mt19937 random(15);  // seeded: the same moments every time
  std::uniform_real_distribution<double> moment(0.0, 0.9 * run_s);
  int interrupted = 0, completed = 0;
  for (int attempt = 0; attempt < 20; ++attempt) {
    const int signal = attempt % 2 ? SIGTERM : SIGINT;
    const pid_t pid = Spawn(args);
    std::this_thread::sleep_for(std::chrono::duration<double>(moment(random)));
    ::kill(pid, signal);
    const int code = Wait(pid);
    const auto now = Snapshot(out);
    if (code == 0) {
      // The signal came after the swap: the new, complete result.
      ++completed;
      EXPECT_EQ(Names(now), Names(previous)) << "attempt " << attempt;
      previous = now;
    } else {
      ++interrupted;
      EXPECT_EQ(code, 128 + signal) << "attempt " << attempt;
      EXPECT_TRUE(now == previous)
          << "attempt " << attempt << ": the previous result changed";
    }
    // Nothing beside the result: no staging folder, lock or temporary.
    EXPECT_EQ(testing::CountEntries(dir.str()), 1) << "attempt " << attempt;
  }
  std::printf("[signals] %d interrupted, %d completed; run %.1f s\n",
              interrupted, completed, run_s);
  EXPECT_GE(interrupted, 5);  // the test really interrupts
}

TEST(Reliability, Case06_InterruptedFirstRunLeavesNoFolderNorParents) {
  const SmallClip& clip = Clip();
  testing::TempDir dir("signal-new");
  const std::vector<std::string> args = {
      COPLANAR_BINARY, "run",   clip.video(),    "--camera",
      clip.camera(),   "--out", dir / "a/b/out", "--quiet"};
  const pid_t pid = Spawn(args);
  // Until the run has made its staging folder: then it is mid-run.
  while (!fs::exists(dir / "a/b")) std::this_thread::yield();
  ::kill(pid, SIGTERM);
  EXPECT_EQ(Wait(pid), 143);
  EXPECT_EQ(testing::CountEntries(dir.str()), 0);
}

TEST(Reliability, Case06_SignalEndsARunStuckInALibrary) {
  // A call that never returns (reading a marker set from a FIFO nobody
  // writes; before, OpenCV 4.6's YAML parser on some fuzzed files, see
  // Case10_YamlOpenCvWouldHangOnIsRefused): SIGTERM must still end the run,
  // and leave nothing.
  const SmallClip& clip = Clip();
  testing::TempDir dir("signal-hang");
  testing::TempDir fifo_dir("signal-hang-fifo");
  const std::string fifo = fifo_dir / "markers.yml";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const pid_t pid = Spawn({COPLANAR_BINARY, "track", clip.video(), "--markers",
                           fifo, "--out", dir / "out"});
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  ::kill(pid, SIGTERM);
  EXPECT_EQ(Wait(pid), 143);
  EXPECT_EQ(testing::CountEntries(dir.str()), 0);
}

// OpenCV 4.6's YAML parser never returns on these files (found by
// fuzz/fuzz_markers_yaml and fuzz/fuzz_camera; an upstream bug). coplanar
// reads YAML with libyaml instead: each is refused with a message naming the
// file and the line. Were OpenCV's parser back, this test would hang.
TEST(Reliability, Case10_YamlOpenCvWouldHangOnIsRefused) {
  const std::string data = std::string(COPLANAR_TEST_DATA_DIR) + "/fuzz/";
  const std::vector<std::pair<std::string, bool>> files = {
      {"markers_yaml/opencv-4.6-hang-second-document.yml", false},
      {"markers_yaml/opencv-4.6-hang-directive-after-dashes.yml", false},
      {"markers_yaml/opencv-4.6-hang-stray-bytes-after-dashes.yml", false},
      {"markers_yaml/opencv-4.6-hang-junk-after-directive.yml", false},
      {"camera/opencv-4.6-hang-text-after-dashes.yml", true},
      {"camera/opencv-4.6-hang-directive-after-dashes.yml", true},
      {"camera/opencv-4.6-hang-indented-directive.yml", true},
  };
  for (const auto& [name, is_camera] : files) {
    const std::string path = data + name;
    ASSERT_TRUE(fs::exists(path)) << path;
    try {
      if (is_camera) {
        Camera::Load(path);
      } else {
        MarkerSet::Load(path);
      }
      ADD_FAILURE() << path << ": accepted";
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.rfind(path + ": ", 0), 0u) << what;
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    }
  }
  // What OpenCV writes, and the bundled files, still read.
  EXPECT_NO_THROW(Camera::Load(COPLANAR_SAMPLES_DIR "/walk/camera.yml"));
  EXPECT_NO_THROW(MarkerSet::Load(COPLANAR_SAMPLES_DIR "/walk/markers.yml"));
}

TEST(Reliability, Case05_RunWithoutOverlayLeavesNoStaleVideo) {
  const SmallClip& clip = Clip();
  testing::TempDir dir("stale");
  const std::string run = "run " + clip.video() + " --camera " + clip.camera() +
                          " --out " + (dir / "out") + " --quiet";
  ASSERT_EQ(testing::RunCoplanar(run).exit_code, 0);
  ASSERT_TRUE(fs::exists(dir / "out/overlay.mp4"));
  const auto r = testing::RunCoplanar(run + " --no-overlay");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_FALSE(fs::exists(dir / "out/overlay.mp4"));
  EXPECT_FALSE(fs::exists(dir / "out/animation.mp4"));
  EXPECT_TRUE(fs::exists(dir / "out/summary.json"));
}

// --- Case 9: truncated video --------------------------------------------

TEST(Reliability, Case09_CutVideoIsAnErrorUnlessAllowed) {
  const SmallClip& clip = Clip();
  testing::TempDir dir("cut");
  // Index at the front (faststart), then the file cut at 50 %.
  const std::string fast = dir / "fast.mp4";
  ASSERT_EQ(std::system(("ffmpeg -v error -y -i " + clip.video() +
                         " -c copy -movflags +faststart " + fast)
                            .c_str()),
            0);
  fs::resize_file(fast, fs::file_size(fast) / 2);
  const std::string common = " --camera " + clip.camera() + " --markers " +
                             clip.markers() + " --no-overlay --out ";
  const auto refused =
      testing::RunCoplanar("run " + fast + common + (dir / "a") + " --quiet");
  EXPECT_EQ(refused.exit_code, 2) << refused.output;
  EXPECT_NE(refused.output.find("truncated or damaged video"),
            std::string::npos)
      << refused.output;
  EXPECT_NE(refused.output.find("--allow-truncated"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "a"));
  // probe gives the same words as a warning.
  const auto probe = testing::RunCoplanar("probe --count " + fast);
  EXPECT_EQ(probe.exit_code, 0) << probe.output;
  EXPECT_NE(
      probe.output.find("warning: " + fast + ": truncated or damaged video"),
      std::string::npos)
      << probe.output;
  const auto allowed = testing::RunCoplanar("run " + fast + common +
                                            (dir / "b") + " --allow-truncated");
  EXPECT_NE(
      allowed.output.find("warning: " + fast + ": truncated or damaged video"),
      std::string::npos)
      << allowed.output;
  if (allowed.exit_code == 0) {
    const Json summary = Json::Parse(testing::ReadText(dir / "b/summary.json"));
    const Json* video = summary.Get("video");
    ASSERT_TRUE(video);
    EXPECT_TRUE(video->Get("truncated")->boolean());
    EXPECT_EQ(video->Get("frames_in_container")->number(), 30);
    EXPECT_LT(video->Get("frames_read")->number(), 30);
  } else {
    // Too few frames left to solve: still a one-line reason, exit 2.
    EXPECT_EQ(allowed.exit_code, 2) << allowed.output;
  }
}

// --- Case 10: validation ------------------------------------------------

TEST(Reliability, Case10_BadMarkerSetsAndCamerasAreExitTwoNamingTheProblem) {
  const SmallClip& clip = Clip();
  testing::TempDir dir("validate");
  const std::string leg_r =
      "  - { name: right, joints: [waist, knee, ankle], hsv: [45, 75, 100, "
      "255, 60, 255] }\n";
  struct Case {
    std::string name, markers, expect;
  };
  const std::vector<Case> markers = {
      {"duplicate-leg", "%YAML:1.0\nlegs:\n" + leg_r + leg_r,
       "two legs are named 'right'"},
      {"hue-200",
       "%YAML:1.0\nlegs:\n  - { name: right, joints: [waist, knee, ankle], "
       "hsv: [200, 75, 100, 255, 60, 255] }\n",
       "hue_min"},
      {"radius-inf", "%YAML:1.0\nmax_radius_px: .Inf\nlegs:\n" + leg_r,
       "max_radius_px"},
      {"hue-1e300",
       "%YAML:1.0\nlegs:\n  - { name: right, joints: [waist, knee, ankle], "
       "hsv: [1e300, 75, 100, 255, 60, 255] }\n",
       "hue_min"},
  };
  for (const Case& c : markers) {
    const std::string path = dir / (c.name + ".yml");
    testing::WriteText(path, c.markers);
    const auto r =
        testing::RunCoplanar("track " + clip.video() + " --markers " + path +
                             " --out " + (dir / "out"));
    EXPECT_EQ(r.exit_code, 2) << c.name << ": " << r.output;
    EXPECT_EQ(Lines(r.output), 1) << c.name << ": " << r.output;
    EXPECT_NE(r.output.find(path), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(c.expect), std::string::npos)
        << c.name << ": " << r.output;
  }
  // k1 = 50, k2 = -900: the radial map folds back inside a 640x360 frame.
  const std::string camera = dir / "folded.yml";
  testing::WriteText(
      camera,
      "%YAML:1.0\nimage_width: 640\nimage_height: 360\ncamera_matrix: "
      "!!opencv-matrix\n  rows: 3\n  cols: 3\n  dt: d\n  data: [500, 0, 320, "
      "0, 500, 180, 0, 0, 1]\ndistortion_coefficients: !!opencv-matrix\n  "
      "rows: 1\n  cols: 5\n  dt: d\n  data: [50, -900, 0, 0, 0]\n");
  const auto r = testing::RunCoplanar("solve " + clip.tracks() + " --camera " +
                                      camera + " --out " + (dir / "out"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(camera + ": distortion folds back"),
            std::string::npos)
      << r.output;
}

// --- Case 11: messages ----------------------------------------------------

TEST(Reliability, Case11_TrackFileMessagesSayWhatIsThere) {
  const SmallClip& clip = Clip();
  testing::TempDir dir("messages");
  struct Case {
    std::string name, csv, expect;
  };
  const std::string header = "frame,leg,joint,u,v,status\n";
  const std::vector<Case> cases = {
      {"frame-2^31", header + "2147483648,right,knee,1,2,detected\n",
       "'2147483648' is out of range"},
      {"frame-2^32+5", header + "4294967301,right,knee,1,2,detected\n",
       "'4294967301' is out of range"},
      {"inf", header + "0,right,knee,inf,2,detected\n", "('inf', '2')"},
      {"long-number",
       header + "0,right,knee," + std::string(309, '9') + "x,2,detected\n",
       "..."},
  };
  for (const Case& c : cases) {
    const std::string path = dir / (c.name + ".csv");
    testing::WriteText(path, c.csv);
    const auto r =
        testing::RunCoplanar("solve " + path + " --camera " + clip.camera() +
                             " --out " + (dir / "out"));
    EXPECT_EQ(r.exit_code, 2) << c.name << ": " << r.output;
    EXPECT_NE(r.output.find(c.expect), std::string::npos)
        << c.name << ": " << r.output;
    EXPECT_LT(r.output.size(), 300u) << r.output;
  }
  // A byte-order mark before the header is not part of the column name.
  testing::WriteText(dir / "bom.csv",
                     "\xEF\xBB\xBF" + testing::ReadText(clip.tracks()));
  const auto bom = testing::RunCoplanar("solve " + (dir / "bom.csv") +
                                        " --camera " + clip.camera() +
                                        " --out " + (dir / "bom") + " --quiet");
  EXPECT_EQ(bom.exit_code, 0) << bom.output;
  // A folder is a folder, not an empty file.
  const auto folder =
      testing::RunCoplanar("solve " + dir.str() + " --camera " + clip.camera() +
                           " --out " + (dir / "out"));
  EXPECT_EQ(folder.exit_code, 2);
  EXPECT_NE(folder.output.find("is a folder"), std::string::npos)
      << folder.output;
}

TEST(Reliability, Case11_NonUtf8PathGivesValidJson) {
  const SmallClip& clip = Clip();
  testing::TempDir dir("utf8");
  const std::string video = dir / "clip-\xff\xfe.mp4";
  fs::copy_file(clip.video(), video);
  const auto r =
      testing::RunCoplanar("run '" + video + "' --camera " + clip.camera() +
                           " --out " + (dir / "out") + " --no-overlay --quiet");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Json summary = Json::Parse(testing::ReadText(dir / "out/summary.json"));
  const Json* input = summary.Get("input");
  ASSERT_TRUE(input && input->Get("path"));
  EXPECT_NE(input->Get("path")->string().find("clip-\xEF\xBF\xBD"),
            std::string::npos);
}

// --- Fuzz findings -------------------------------------------------------

// Every input a fuzz target of fuzz/ crashed on is kept in
// tests/data/fuzz/TARGET/: its parser must now end in success or an
// InputError (exit 2), never another exception or a crash.
TEST(FuzzRegression, EveryKeptFindingIsAnInputErrorOrParses) {
  const std::map<std::string, std::function<void(const std::string&)>> parse = {
      {"tracks_csv",
       [](const std::string& p) {
         try {
           ReadTracksCsv(p);
         } catch (const InputError&) {
         }
         ReadTrajectoriesCsv(p);
       }},
      {"trc",
       [](const std::string& p) {
         try {
           ReadTrcFile(p);
         } catch (const InputError&) {
         }
         ReadTrc(p);
       }},
      {"c3d", [](const std::string& p) { ReadC3d(p); }},
      {"markers_yaml", [](const std::string& p) { MarkerSet::Load(p); }},
      {"camera", [](const std::string& p) { Camera::Load(p); }},
  };
  int inputs = 0;
  for (const auto& [target, run] : parse) {
    const std::string dir =
        std::string(COPLANAR_TEST_DATA_DIR) + "/fuzz/" + target;
    if (!fs::exists(dir)) continue;
    for (const auto& e : fs::directory_iterator(dir)) {
      ++inputs;
      try {
        run(e.path().string());
      } catch (const InputError&) {
      } catch (const std::exception& x) {
        ADD_FAILURE() << e.path() << ": " << x.what();
      }
    }
  }
  EXPECT_GE(inputs, 1);
}

}  // namespace
}  // namespace coplanar
