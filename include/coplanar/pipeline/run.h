#pragma once
// `coplanar run`: the whole job in two streaming passes (docs/reference.md
// "Pipeline"). Pass 1 decodes, detects, tracks and labels the markers;
// the solver then works on the 2D tracks alone; pass 2 decodes again and
// draws the overlay. Memory does not grow with the clip's length (only the
// per-frame tracks and trajectories are kept).
//
// Outputs, all in RunOptions::out_dir (docs/reference.md "Files"):
// tracks2d.csv, trajectories.csv, planes.csv, angles.csv, trajectories.trc,
// angles.mot, events.csv, cycles.csv, legs.bvh, summary.json, overlay.mp4,
// animation.mp4 (RunOptions::layout separate; the other layouts draw the
// animation into overlay.mp4), report.html, markers.yml and camera.yml. They
// are staged and appear under their final names together only when every stage
// succeeded.
#include <string>
#include <vector>

#include "coplanar/analysis/exports.h"
#include "coplanar/core/camera.h"
#include "coplanar/core/markers.h"
#include "coplanar/core/tracks.h"
#include "coplanar/io/angles.h"
#include "coplanar/io/summary.h"
#include "coplanar/io/trc.h"
#include "coplanar/pipeline/layout.h"
#include "coplanar/pipeline/track_video.h"
#include "coplanar/render/animation.h"
#include "coplanar/render/overlay.h"
#include "coplanar/report/report.h"
#include "coplanar/solve/solver.h"
#include "coplanar/video/video_writer.h"

namespace coplanar {

// A guard after solving (the "assemble" step of docs/reference.md "Pipeline"):
// the solver fills hidden markers from the window's model where the frame
// is anchored (at least two joints of the leg detected, or a hidden top
// joint placed by the pelvis prior from the other leg's detected one), and
// places the tracker's predictions on the plane elsewhere. Such a point in
// a frame with fewer than two anchors rests on an extrapolation alone (e.g.
// constant-velocity predictions of markers that left the image): it is
// made NaN (kMissing), so that model points appear only "where the rest is
// observed". Measured points are never touched.
struct AnchorOptions {
  bool enabled = true;
  int min_anchors = 2;  // anchored joints a model point's frame needs, >= 1
  void Check() const;   // throws InputError naming the bad field
};

struct AnchorReport {
  int dropped = 0;  // model joint-frames made NaN
};

// `joints`: each leg's joints top to bottom (the first is the top joint
// the pelvis prior may place).
AnchorReport DropUnanchoredModelPoints(const Tracks2D& tracks,
                                       const std::vector<std::string>& joints,
                                       const AnchorOptions& options,
                                       Trajectories3D* trajectories);

// Throws InputError naming `input` when the solve reconstructed nothing (no
// finite 3D point of any leg), with the reason: exit 2, not an empty result
// with exit 0 (docs/reliability.md, issue 15 case 8).
void CheckReconstructedSomething(const SolveResult& result,
                                 const std::string& input);

// A leg whose plane is seen more obliquely than this (degrees between its
// normal and the line of sight) gets a warning: depth along the line of
// sight is then poorly determined. Measured on the recorded walk (near leg,
// P-MPJPE / knee RMSE): 45 deg 5.7 % / 2.7 deg, 60 deg 8.5 % / 4.9 deg,
// 75 deg 15 % / 20 deg.
constexpr double kObliqueViewWarnDeg = 55.0;

struct RunOptions {
  std::string video_path;  // input video (any container FFmpeg decodes)
  std::string out_dir;     // output folder (created when absent)

  // Camera: exactly one of a calibration file, a focal length, or a
  // horizontal field of view (principal point at the centre, no
  // distortion; a warning says accuracy depends on it).
  std::string camera_path;  // OpenCV FileStorage YAML/XML
  double focal_px = 0.0;    // > 0: focal length, pixels
  double hfov_deg = 0.0;    // > 0: horizontal field of view, degrees (< 180)

  std::string markers_path;  // marker-set YAML; empty = MarkerSet::Default()
  // Scale of the output, always metres: the thigh (waist-knee) length when
  // > 0, else 0.245 x the subject's height (Winter) when > 0, else that of
  // a 1.70 m subject with a warning. summary.json states which.
  double thigh_length_m = 0.0;    // metres
  double subject_height_m = 0.0;  // metres
  bool progress = true;           // progress lines on stderr (not --quiet)
  bool write_overlay = true;      // pass 2: overlay.mp4
  bool write_animation = true;    // pass 2: the animation (new viewpoint)
  // Where pass 2 puts the animation (layout.h): animation.mp4 beside
  // overlay.mp4 (separate), or inside overlay.mp4 (side-by-side, overlay).
  VideoLayout layout = VideoLayout::kSeparate;
  bool write_report = true;  // report.html (from the files written)

  // Stage options. Run() sets what the inputs decide: track.markers (the
  // marker set), solve.links (from it), solve.known_thigh_length_m (from
  // the scale above), track.progress (from progress and -q).
  TrackVideoOptions track;
  SolveOptions solve;
  OverlayOptions overlay;
  AnimationOptions animation;
  VideoWriterOptions video;
  AnchorOptions anchor;
  ExportOptions exports;  // world frame, filter, gait, TRC / .mot / events
  ReportOptions report;

  std::string command_line;  // recorded in summary.json

  // Throws InputError naming the bad option (as its flag) and value.
  void Check() const;
};

struct RunResult {
  Camera camera;
  MarkerSet markers;
  Tracks2D tracks;
  SolveResult solve;
  AnglesResult angles;
  RunSummary summary;
  std::vector<std::string> files;  // final paths of the files written
};

// The camera RunOptions describe for a video of width x height: loaded
// (and checked against the video size unless the file gives size 0) or made
// from the focal length / field of view. Throws InputError naming both
// sizes on a mismatch. `source` receives "file", "focal-px" or "hfov".
Camera ResolveCamera(const RunOptions& options, int width, int height,
                     std::string* source);

// Runs everything. Throws InputError (one line, naming the file or flag)
// for bad input: missing/undecodable video, a video without markers, a
// camera of another size, an unwritable output folder. Nothing is left
// under a final name when it throws.
RunResult Run(const RunOptions& options);

}  // namespace coplanar
