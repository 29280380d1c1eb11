// coplanar synth --out DIR [options]: a synthetic walking clip with truth.
#include <algorithm>
#include <cstdio>
#include <sstream>

#include "command.h"
#include "coplanar/core/error.h"
#include "coplanar/core/markers.h"
#include "coplanar/core/progress.h"
#include "coplanar/synth/synth.h"

namespace coplanar::cli {
namespace {

std::array<double, 5> ParseDistortion(const std::string& text) {
  std::array<double, 5> d = {0, 0, 0, 0, 0};
  std::stringstream s(text);
  std::string item;
  int i = 0;
  while (std::getline(s, item, ',')) {
    if (i >= 5)
      throw InputError("--distortion: at most 5 values k1,k2,p1,p2,k3");
    char* end = nullptr;
    d[i] = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0') {
      throw InputError("--distortion: '" + item + "' is not a number");
    }
    ++i;
  }
  return d;
}

// What synth's flags set beyond SynthOptions' own fields.
struct SynthFlags {
  std::string out, distortion, markers_file, motion_file;
  double k1 = 0;
  bool keep_size = false, waist_at_hip_centre = false;
  unsigned long long seed = 0;
};

// synth's flags: a table, one line per option (camera, walker, gait,
// recorded motion, clip, image, encoder).
void AddSynthFlags(ArgParser& p, SynthOptions& o, SynthFlags& f) {
  std::string &out = f.out, &distortion = f.distortion,
              &markers_file = f.markers_file, &motion_file = f.motion_file;
  double& k1 = f.k1;
  bool &keep_size = f.keep_size, &waist_at_hip_centre = f.waist_at_hip_centre;
  unsigned long long& seed = f.seed;
  p.AddOption("out", "DIR", &out, "output folder (required)");
  p.AddOption("width", "PIXELS", &o.width, "image width, pixels (even)");
  p.AddOption("height", "PIXELS", &o.height, "image height, pixels (even)");
  p.AddOption("focal", "PIXELS", &o.focal_px,
              "focal length, pixels; 0 = 0.78 x width");
  p.AddOption("principal-x", "PIXELS", &o.principal_x_px,
              "principal point x, pixels; < 0 = centre");
  p.AddOption("principal-y", "PIXELS", &o.principal_y_px,
              "principal point y, pixels; < 0 = centre");
  p.AddOption("k1", "K1", &k1,
              "radial distortion k1 (shortcut for --distortion)");
  p.AddOption("distortion", "K1,K2,P1,P2,K3", &distortion,
              "OpenCV distortion k1,k2,p1,p2,k3");
  p.AddOption("camera-height", "METRES", &o.camera_height_m,
              "camera above the floor, metres");
  p.AddOption("camera-pitch", "DEGREES", &o.camera_pitch_deg,
              "camera tilt down, degrees");
  p.AddOption("direction", "DEGREES", &o.walk_direction_deg,
              "walking direction vs the image plane, degrees (0 = side view "
              "left to right, + = away from the camera, 180 = right to left)");
  p.AddOption("distance", "METRES", &o.distance_m,
              "walker's depth at mid-clip, metres");
  p.AddOption("lateral-offset", "METRES", &o.lateral_offset_m,
              "walker's x at mid-clip, metres");
  p.AddOption("thigh-length", "METRES", &o.thigh_length_m,
              "hip to knee, metres (also the scale of --motion)");
  p.AddOption("shank-length", "METRES", &o.shank_length_m,
              "knee to ankle, metres");
  p.AddOption("hip-width", "METRES", &o.hip_width_m,
              "between hip joint centres, metres");
  p.AddOption("cadence", "STEPS/MIN", &o.gait.cadence_steps_per_min,
              "steps per minute");
  p.AddOption("speed", "M/S", &o.gait.speed_m_s, "walking speed, m/s");
  p.AddOption("stride", "METRES", &o.gait.stride_m,
              "stride length, metres; > 0 overrides --speed");
  p.AddOption("hip-range", "DEGREES", &o.gait.hip_flexion_range_deg,
              "hip flexion range, degrees");
  p.AddOption("knee-peak", "DEGREES", &o.gait.knee_flexion_peak_deg,
              "peak knee flexion in swing, degrees");
  p.AddOption("pelvis-rotation", "DEGREES", &o.gait.pelvis_rotation_deg,
              "pelvis rotation amplitude, degrees");
  p.AddOption("pelvis-obliquity", "DEGREES", &o.gait.pelvis_obliquity_deg,
              "pelvis obliquity amplitude, degrees");
  p.AddOption("hip-adduction", "DEGREES", &o.gait.hip_adduction_deg,
              "hip ab/adduction amplitude, degrees");
  p.AddFlag("running", &o.gait.running,
            "run instead of walk (give --cadence ~170, --speed ~3.5, "
            "--knee-peak 100-130, --hip-range ~55)");
  p.AddOption("arm-swing", "DEGREES", &o.arm_swing_deg,
              "arms swinging against the legs, amplitude in degrees (0 = no "
              "arms); the near arm passes over the near waist marker");
  p.AddOption("phase", "CYCLES", &o.gait.phase,
              "right leg's gait phase at frame 0, cycles");
  p.AddOption("motion", "FILE", &motion_file,
              "recorded motion (.trc or .c3d) instead of the parametric gait");
  p.AddOption("motion-start", "SECONDS", &o.mocap.start_s,
              "skip this much of the recording, seconds (the clip is then "
              "the longest stretch after it with every joint present)");
  p.AddOption("right-waist", "NAME", &o.mocap.right_waist,
              "marker name for the right waist (default: the lateral hip, "
              "from the pelvis and medial knee markers)");
  p.AddOption("right-knee", "NAME", &o.mocap.right_knee,
              "marker name for the right knee (default: R.Knee/RKNE ...)");
  p.AddOption("right-ankle", "NAME", &o.mocap.right_ankle,
              "marker name for the right ankle (default: R.Ankle/RANK ...)");
  p.AddOption("left-waist", "NAME", &o.mocap.left_waist,
              "marker name for the left waist");
  p.AddOption("left-knee", "NAME", &o.mocap.left_knee,
              "marker name for the left knee");
  p.AddOption("left-ankle", "NAME", &o.mocap.left_ankle,
              "marker name for the left ankle");
  p.AddFlag("waist-at-hip-centre", &waist_at_hip_centre,
            "put the automatic waist at the hip joint centre (medial) "
            "instead of the lateral hip where the protocol's marker sits");
  p.AddFlag("keep-size", &keep_size,
            "keep the recorded motion's size (do not scale to --thigh-length)");
  p.AddOption("frames", "N", &o.frames, "number of frames");
  p.AddOption("duration", "SECONDS", &o.duration_s,
              "seconds; > 0 overrides --frames");
  p.AddOption("fps", "HZ", &o.fps, "frames per second");
  p.AddOption("markers", "FILE", &markers_file,
              "marker-set YAML (colours); default: right green, left magenta");
  p.AddOption("marker-radius", "METRES", &o.marker_radius_m,
              "marker radius, metres");
  p.AddOption("seed", "N", &seed, "random seed (same seed, same clip)");
  p.AddOption("noise", "GREY", &o.noise_sigma,
              "sensor noise sigma, grey levels");
  p.AddOption("blur", "PIXELS", &o.blur_sigma_px, "lens blur sigma, pixels");
  p.AddOption("brightness", "FACTOR", &o.brightness,
              "light level (1 = nominal)");
  p.AddOption("light-gradient", "FRACTION", &o.light_gradient,
              "light fall-off across the image, 0..0.9");
  p.AddOption("flicker", "FRACTION", &o.flicker,
              "per-frame light variation, fraction");
  p.AddOption("texture", "CONTRAST", &o.texture,
              "background texture contrast, 0 = flat");
  p.AddOption(
      "clutter", "LIST", &o.clutter,
      "marker-coloured distractors: poster,shirt,floor,sticker | all | none");
  p.AddOption("crf", "CRF", &o.crf, "H.264 CRF of clip.mp4 (0 = lossless)");
  p.AddOption("preset", "NAME", &o.preset, "x264 preset");
}

int RunSynth(int argc, char** argv) {
  SynthOptions o;
  SynthFlags f;
  f.seed = o.seed;
  ArgParser p("synth",
              "Render a synthetic clip of a walker with leg markers, seen by "
              "one pinhole camera, and write clip.mp4, camera.yml, "
              "markers.yml, truth.csv (metres, camera frame) and truth2d.csv "
              "(distorted pixels) into --out.");
  AddSynthFlags(p, o, f);
  if (!p.Parse(argc, argv)) return kExitOk;
  const std::string& out = f.out;
  if (out.empty())
    throw InputError("--out DIR is required (see coplanar synth --help)");
  if (p.Given("distortion")) o.distortion = ParseDistortion(f.distortion);
  if (p.Given("k1")) o.distortion[0] = f.k1;
  if (!f.markers_file.empty()) o.markers = MarkerSet::Load(f.markers_file);
  if (!f.motion_file.empty()) {
    o.motion = MotionSource::kMocap;
    o.mocap.path = f.motion_file;
    if (!p.Given("frames") && !p.Given("duration"))
      o.frames = 0;  // all of the recording
  }
  o.mocap.scale_to_thigh = !f.keep_size;
  o.mocap.waist_at_trochanter = !f.waist_at_hip_centre;
  o.seed = f.seed;
  const SynthClipSummary s = WriteSynthClip(o, out);
  char line[256];
  std::snprintf(line, sizeof(line),
                "synth: %d frames %dx%d (%s) in %.2f s: render %.0f fps, "
                "encode %.0f fps -> %s",
                s.frames, o.width, o.height, s.encoder.c_str(),
                s.render_s + s.encode_s, s.frames / std::max(s.render_s, 1e-9),
                s.frames / std::max(s.encode_s, 1e-9), out.c_str());
  Info(line);
  return kExitOk;
}

}  // namespace

COPLANAR_COMMAND("synth", "render a synthetic walking clip with 3D/2D truth",
                 RunSynth);

}  // namespace coplanar::cli
