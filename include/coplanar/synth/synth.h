#pragma once
// Synthetic data (COLMAP scene/synthetic.h style): a person with coloured
// markers on waist, knee and ankle of each leg walking past one pinhole
// camera. GenerateTruth() gives the exact 3D and 2D truth without
// rendering (solver tests use it); RenderFrame() draws one frame of it;
// WriteSynthClip() writes what `coplanar synth` writes.
//
// World = camera frame (x right, y down, z forward, metres). The floor is
// the plane y = camera_height_m (for pitch 0). Walking direction 0 deg is a
// side view walking left to right (the walker's right leg is nearer the
// camera); positive angles turn the path away from the camera.
//
// Markers are drawn as anti-aliased image-space discs of radius
// focal * marker_radius_m / depth centred exactly on the distorted
// projection of the 3D marker point (Camera::PixelFromCamera), so the blob
// centroid is the truth pixel. (A projected sphere is an ellipse whose
// centroid lies (r/z)^2 * tan(angle) off the projected centre: < 0.05 px at
// the defaults; the disc model avoids that bias.)
//
// Hidden markers (truth visible = 0): a marker is hidden when its disc is
// not wholly inside the image (1 px margin), or when nearer primitives
// (body parts, the other leg's markers, a shirt print) cover at least
// kHiddenCoverFraction of its disc's area, "cover" meaning as drawn: the
// primitives' outlines grown by kDrawnGrowthPx. A marker nearly touched
// by a body part but not covered is visible.
//  - kDrawnGrowthPx = 0.6: OpenCV's anti-aliased fills (cv::circle,
//    cv::fillConvexPoly with LINE_AA, which draw the body) put their 50 %
//    edge 0.55-0.72 px outside the nominal outline (measured, radii 5-40
//    px and straight edges), so a body part covers that much more than its
//    geometry says. Markers are drawn with exact coverage (no growth).
//  - kHiddenCoverFraction = 0.05: slivers below it are what pixels cannot
//    show. A whole marker's blob in an H.264 clip (4:2:0: colour at half
//    resolution, a 6 px marker is 6 chroma samples across) varies by
//    itself by about as much: over 3756 uncovered marker-frames of 12
//    clips (720p/1080p, noise 2-3, blur 0.6-1) its area was down to 4.3 %
//    under the disc's (1st percentile) and its outline deficit up to
//    0.44 px, while a 5 % cover is a chord about 0.9 px deep on a 6 px
//    marker (1.1 px on 9 px). Such a sliver still moves the centroid, by
//    up to ~0.06 x radius.
// SynthTruth::visible_fraction is 1 - the covered fraction so defined.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "coplanar/core/camera.h"
#include "coplanar/core/markers.h"
#include "coplanar/core/tracks.h"
#include "coplanar/core/trajectories.h"

namespace coplanar {

// Parametric gait: joint-angle curves of normal walking (sagittal hip and
// knee flexion, ankle), driven by cadence; optional out-of-plane motion.
struct GaitOptions {
  double cadence_steps_per_min = 105.0;  // steps (not strides) per minute
  double speed_m_s = 1.2;                // walking speed, metres per second
  // Stride length (two steps), metres; > 0 overrides speed_m_s
  // (speed = stride_m * cadence / 120).
  double stride_m = 0.0;
  double hip_flexion_range_deg = 40.0;  // peak flexion minus peak extension
  double knee_flexion_peak_deg = 60.0;  // swing-phase peak knee flexion
  double pelvis_rotation_deg = 0.0;     // amplitude (+/-), about the vertical
  double pelvis_obliquity_deg = 0.0;    // amplitude (+/-), about forward axis
  double hip_adduction_deg = 0.0;  // amplitude (+/-) of the hip's ab/adduction
  double phase = 0.0;  // right leg's gait phase at frame 0, cycles [0, 1)
  // Running instead of walking: stance about 35 % of the cycle, the knee
  // flexed ~40 deg in stance and knee_flexion_peak_deg in swing (100-130
  // when running fast: the ankle then rises above the knee), a wider hip
  // range. Give a running cadence and speed too (e.g. 170 steps/min,
  // 3.5 m/s).
  bool running = false;
  void Check() const;  // throws InputError naming the bad field
};

// Real recorded motion from a TRC or C3D file.
struct MocapOptions {
  std::string path;  // .trc or .c3d
  // Marker names per joint; empty = automatic (e.g. R.Knee / RKNE). The
  // waist defaults to the hip joint centre estimated from the pelvis
  // markers (Bell et al. from ASIS and sacrum/PSIS) when they exist, else to
  // a trochanter or ASIS marker. Give a name to use that marker instead.
  std::string right_waist, right_knee, right_ankle;
  std::string left_waist, left_knee, left_ankle;
  // Where the automatic waist (hip joint centre from the pelvis markers)
  // puts the marker: true = on the lateral hip over the greater trochanter,
  // as the marker protocol asks (the hip joint centre moved along the
  // femur's medio-lateral axis -- medial to lateral knee marker -- by the
  // lateral knee marker's offset from the knee centre, so that waist, knee
  // and ankle markers are all lateral skin markers); false = the hip joint
  // centre itself (medial, inside the pelvis). Needs medial knee markers
  // (e.g. R.Knee.Medial); without them the hip joint centre is used.
  bool waist_at_trochanter = true;
  double start_s = 0.0;  // skip this much of the recording
  // Scale the motion so that the mean thigh length is SynthOptions::
  // thigh_length_m (true) or keep the recorded size (false).
  bool scale_to_thigh = true;
};

enum class MotionSource { kParametric, kMocap };

struct SynthOptions {
  // --- camera ---
  int width = 1280;              // image width, pixels (even)
  int height = 720;              // image height, pixels (even)
  double focal_px = 0.0;         // focal length, pixels; 0 = 0.78 * width
  double principal_x_px = -1.0;  // principal point, pixels; < 0 = centre
  double principal_y_px = -1.0;
  std::array<double, 5> distortion = {0, 0, 0, 0, 0};  // OpenCV k1 k2 p1 p2 k3
  double camera_height_m = 0.55;  // camera centre above the floor, metres
  double camera_pitch_deg = 0.0;  // > 0 tilts the camera down, degrees

  // --- walker and path ---
  // Direction of walking relative to the image plane, degrees: 0 = side
  // view left to right, 20 = turned 20 deg away from the camera, 180 = right
  // to left (left leg nearer).
  double walk_direction_deg = 0.0;
  double distance_m = 3.5;        // depth of the walker at mid-clip, metres
  double lateral_offset_m = 0.0;  // x of the walker at mid-clip, metres
  double thigh_length_m = 0.44;   // hip to knee, metres
  double shank_length_m = 0.43;   // knee to ankle, metres
  double hip_width_m = 0.18;      // between the hip joint centres, metres
  MotionSource motion = MotionSource::kParametric;
  GaitOptions gait;
  MocapOptions mocap;

  // --- timing ---
  int frames = 105;         // number of frames (ignored when duration_s > 0)
  double duration_s = 0.0;  // > 0: frames = round(duration_s * fps)
  double fps = 30.0;        // frames per second

  // --- markers ---
  MarkerSet markers = MarkerSet::Default();  // colours: paint_b/g/r per leg
  double marker_radius_m = 0.022;  // drawn radius = focal * this / depth
  // Arms swinging opposite to the legs (upper arm, forearm and hand); the
  // near arm passes over the near waist marker, covering part or all of
  // it. Swing amplitude of the upper arm, degrees (0 = no arms drawn).
  double arm_swing_deg = 0.0;

  // --- image realism (all seeded) ---
  std::uint64_t seed = 1;
  double noise_sigma = 2.0;      // sensor noise, grey levels (0..255)
  double blur_sigma_px = 0.6;    // Gaussian lens blur, pixels; 0 = none
  double brightness = 1.0;       // global light level (1 = nominal)
  double light_gradient = 0.25;  // left-right/vignette light fall-off, 0..0.9
  double flicker = 0.0;          // per-frame light variation (fraction)
  double texture = 1.0;          // background texture contrast, 0 = flat
  // Marker-coloured distractors, comma-separated subset of
  // "poster,shirt,floor,sticker", or "all" / "" (none).
  std::string clutter;
  int crf = 18;                     // H.264 CRF of clip.mp4
  std::string preset = "veryfast";  // x264 preset

  int NumFrames() const;
  double FocalPx() const;
  Camera MakeCamera() const;
  void Check() const;  // throws InputError naming the bad option and value
};

// Body geometry of one frame, camera frame, metres (what the renderer draws).
struct SynthPose {
  // Per leg (index as in SynthTruth::markers.legs): hip, knee, ankle, heel,
  // toe.
  struct Leg {
    Eigen::Vector3d hip, knee, ankle, heel, toe;
  };
  std::vector<Leg> legs;
  Eigen::Vector3d pelvis;          // midpoint of the hips
  Eigen::Vector3d torso_top;       // base of the neck
  Eigen::Vector3d head;            // head centre
  Eigen::Vector3d walker_right;    // unit: the walker's right (across the hips)
  Eigen::Vector3d walker_forward;  // unit: direction of walking
  // Shoulder, elbow and hand of the right and left arm (empty: no arms).
  struct Arm {
    Eigen::Vector3d shoulder, elbow, hand;
  };
  std::vector<Arm> arms;
};

// See "Hidden markers" above.
constexpr double kDrawnGrowthPx = 0.6;
constexpr double kHiddenCoverFraction = 0.05;

struct SynthTruth {
  Camera camera;
  MarkerSet markers;
  // Metres, camera frame. Visible markers: PointSource::kMeasured, hidden:
  // kModel (the point stays finite). `unit` = "m".
  Trajectories3D truth;
  // Distorted pixels. Visible: kDetected; hidden (occluded or outside the
  // image): kLost, but `pixel` keeps the true projection (finite).
  Tracks2D truth2d;
  // Per truth2d.markers[i], per frame: fraction of the disc not covered by
  // nearer primitives as drawn nor outside the image (1 = whole; visible
  // <=> > 1 - kHiddenCoverFraction and inside the image) and radius.
  std::vector<std::vector<double>> visible_fraction;
  std::vector<std::vector<double>> radius_px;
  // Per marker, per frame: the disc's centre is inside the image and not
  // covered by a nearer primitive as drawn.
  std::vector<std::vector<char>> centre_visible;
  std::vector<SynthPose> poses;  // per frame
  double thigh_length_m = 0.0;   // mean over legs and frames
  double shank_length_m = 0.0;
  double fps = 0.0;
  std::uint64_t seed = 0;

  bool Visible(int marker, int frame) const {
    return truth2d.markers[marker].status[frame] == MarkerStatus::kDetected;
  }
};

// Fast (no rendering). Throws InputError for bad options or motion files.
SynthTruth GenerateTruth(const SynthOptions& options);

// Draws frames of a truth. Deterministic per (options, seed, frame), in any
// order. Holds the clip's static background, so one renderer per clip.
class SynthRenderer {
 public:
  SynthRenderer(const SynthTruth& truth, const SynthOptions& options);
  ~SynthRenderer();
  SynthRenderer(const SynthRenderer&) = delete;
  SynthRenderer& operator=(const SynthRenderer&) = delete;
  // BGR CV_8UC3, width x height (before compression).
  cv::Mat Render(int frame) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// One frame; builds a renderer each call (use SynthRenderer for a clip).
cv::Mat RenderFrame(const SynthTruth& truth, int frame,
                    const SynthOptions& options);

// truth.csv: frame,time_s,leg,joint,x,y,z,visible (metres, camera frame).
void WriteTruthCsv(const std::string& path, const SynthTruth& truth);
// truth2d.csv: frame,time_s,leg,joint,u,v,visible,covered (distorted
// pixels; covered = 1 - visible_fraction: the part of the disc covered by
// nearer primitives as drawn or outside the image, 0..1).
void WriteTruth2dCsv(const std::string& path, const SynthTruth& truth);
// Reads truth2d.csv into tracks: visible -> kDetected, else kLost (pixel
// kept). Throws InputError naming the file.
Tracks2D ReadTruth2dCsv(const std::string& path);

struct SynthClipSummary {
  int frames = 0;
  double render_s = 0.0;  // seconds spent rendering
  double encode_s = 0.0;  // seconds spent encoding
  std::string encoder;
};

// Writes clip.mp4, camera.yml, markers.yml, truth.csv, truth2d.csv into
// `out_dir` via OutputDir: all or nothing. Throws InputError on bad options
// or an unwritable folder.
SynthClipSummary WriteSynthClip(const SynthOptions& options,
                                const std::string& out_dir);

}  // namespace coplanar
