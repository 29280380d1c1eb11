#pragma once
// Synthetic clips for the end-to-end tests: written once per process into
// a temporary folder and shared by the tests that use the same scenario.
#include <cstdio>
#include <map>
#include <memory>
#include <string>

#include "coplanar/core/progress.h"
#include "coplanar/core/trajectories.h"
#include "coplanar/io/eval.h"
#include "coplanar/pipeline/run.h"
#include "coplanar/synth/synth.h"
#include "test_util.h"

namespace coplanar::testing {

struct Clip {
  std::string dir;  // clip.mp4, camera.yml, markers.yml, truth.csv
  std::string video() const { return dir + "/clip.mp4"; }
  std::string camera() const { return dir + "/camera.yml"; }
  std::string markers() const { return dir + "/markers.yml"; }
  std::string truth() const { return dir + "/truth.csv"; }
};

// Acceptance thresholds of the scenario tests (issue 4; issue "one model"
// for coverage): planar motion, and real (recorded or non-planar) motion.
constexpr double kPlanarPmpjpePct = 1.5;  // % of thigh length
constexpr double kPlanarKneeRmseDeg = 1.0;
constexpr double kMinCoveragePct = 95.0;  // of the frames showing the leg
constexpr double kRealPmpjpePct = 5.0;
constexpr double kRealKneeRmseDeg = 2.5;

// Synth options of the must-show scenarios (issue 4).
inline SynthOptions DefaultScenario(double direction_deg, int frames) {
  SynthOptions o;  // planar gait, 1280x720
  o.walk_direction_deg = direction_deg;
  o.frames = frames;
  o.preset = "ultrafast";  // tests: encode fast; quality set by crf
  return o;
}

inline SynthOptions NonPlanarScenario(double direction_deg, int frames) {
  SynthOptions o = DefaultScenario(direction_deg, frames);
  o.width = 1920;
  o.height = 1080;
  o.gait.pelvis_rotation_deg = 5;
  o.gait.pelvis_obliquity_deg = 3;
  o.gait.hip_adduction_deg = 3;
  o.distortion = {-0.12, 0, 0, 0, 0};
  return o;
}

inline SynthOptions MocapScenario(double direction_deg, int frames) {
  SynthOptions o = DefaultScenario(direction_deg, frames);
  o.motion = MotionSource::kMocap;
  o.mocap.path = std::string(COPLANAR_TEST_DATA_DIR) + "/mocap/btk_Gait.trc";
  return o;
}

// One temporary folder for every clip of the process.
inline TempDir& ClipRoot() {
  static TempDir* root = new TempDir("clips");  // removed at exit below
  static bool registered = [] {
    std::atexit([] { delete root; });
    return true;
  }();
  (void)registered;
  return *root;
}

// Writes the clip of `options` once per `name`.
inline const Clip& MakeClip(const std::string& name,
                            const SynthOptions& options) {
  static std::map<std::string, Clip> clips;
  auto it = clips.find(name);
  if (it != clips.end()) return it->second;
  Clip clip{ClipRoot() / name};
  SetQuiet(true);
  WriteSynthClip(options, clip.dir);
  return clips.emplace(name, clip).first->second;
}

inline RunOptions RunOptionsFor(const Clip& clip, const std::string& out) {
  RunOptions o;
  o.video_path = clip.video();
  o.camera_path = clip.camera();
  o.markers_path = clip.markers();
  o.out_dir = out;
  o.progress = false;
  o.write_overlay = false;  // accuracy tests: pass 2 is tested on its own
  return o;
}

inline void PrintMetrics(const std::string& scenario, const EvalResult& r) {
  std::printf("[metrics] %s\n%s", scenario.c_str(), r.Table().c_str());
}

}  // namespace coplanar::testing
