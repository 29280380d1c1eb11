#pragma once
// The solver stage: labelled 2D tracks + camera -> per-window planes and 3D
// leg trajectories with one scale for the clip (docs/reference.md "The
// geometry", "Windows", "One scale for the clip").
//
// Per leg and window: rays from undistorted pixels, a genetic search of the
// plane (nx, ny) on the rigidity criterion xi2 (paper section 3), then
// Levenberg-Marquardt on the reprojection error in pixels from the GA's best
// plane, from its mirror (-nx, -ny) and from the GA's best distinct
// individual. The two best distinct minima are kept; each window's choice
// is made by cost and continuity of the normal with neighbouring windows
// (a two-state Viterbi), and the margin between them is reported.
#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

#include "coplanar/core/camera.h"
#include "coplanar/core/tracks.h"
#include "coplanar/core/trajectories.h"
#include "coplanar/solve/clip_model.h"
#include "coplanar/solve/genetic.h"
#include "coplanar/solve/geometry.h"
#include "coplanar/solve/refine.h"
#include "coplanar/solve/windows.h"

namespace coplanar {

enum class LegModel {
  kTwoLink,        // the links of a leg share one plane per window (default)
  kSingleLink,     // every link in its own plane; shared joints reconciled
  kPerFramePlane,  // the paper's per-frame plane: not implemented
};
const char* ToString(LegModel model);  // two-link|single-link|per-frame-plane
LegModel LegModelFromString(const std::string& name);  // throws InputError

enum class WindowMode {
  kAll,   // one plane per leg (per link for single-link) for all frames
  kAuto,  // virtual-plane segmentation (windows.h)
};
const char* ToString(WindowMode mode);                     // all|auto
WindowMode WindowModeFromString(const std::string& name);  // throws InputError

// "waist-knee,knee-ankle" -> {{waist, knee}, {knee, ankle}}; throws
// InputError on a malformed list.
std::vector<std::pair<std::string, std::string>> ParseLinks(
    const std::string& text);
std::string FormatLinks(
    const std::vector<std::pair<std::string, std::string>>& links);

// The joints' roles in a leg, from the links (not from their names):
// --links lists the leg from the hip down, so the joint of the first link
// that the second does not hold is the top (the hip's marker, `waist` in
// the default marker set), the joint the two share the middle (the knee)
// and the second link's other joint the bottom (the ankle). Fewer than two
// links sharing a joint: no roles (empty names).
struct JointRoles {
  std::string top, middle, bottom;
  bool complete() const { return !top.empty(); }
};
JointRoles JointRolesFromLinks(
    const std::vector<std::pair<std::string, std::string>>& links);

struct SolveOptions {
  LegModel model = LegModel::kTwoLink;  // see LegModel
  // Links of every leg (joint names in the tracks). For two-link they must
  // form a chain (each link shares a joint with the next).
  std::vector<std::pair<std::string, std::string>> links = {{"waist", "knee"},
                                                            {"knee", "ankle"}};
  WindowMode window_mode = WindowMode::kAuto;  // see WindowMode
  WindowOptions window;                        // segmentation (auto mode)
  GeneticOptions genetic;  // global search of the plane (nx, ny)
  RefineOptions refine;    // reprojection refinement
  double alpha = 1.0;      // weight of xi1 (coplanarity, eq. 13); depths lie on
                           // the plane in every model here, so xi1 = 0
  double beta = 1.0;       // weight of xi2 (rigidity, eq. 13), > 0
  PlaneConstraint constraint = PlaneConstraint::kGeneral;  // nx, ny free
  double min_ray_plane_angle_deg =
      kDefaultMinRayPlaneAngleDeg;  // degrees:
                                    // planes seen more edge-on are infeasible
  // Minima whose normals differ by more than this are distinct, degrees.
  double distinct_min_angle_deg = 10.0;
  // Continuity prior for the mirror choice: a change of this many degrees
  // between neighbouring windows costs as much as one unit of
  // log-likelihood (residual sum of squares / (2 sigma^2)), degrees.
  double continuity_sd_deg = 15.0;
  // Rigidity across windows in that choice: the log of each link's length
  // over the first link's departs from the clip's median by this sd.
  double length_ratio_sd = 0.05;      // dimensionless (about 5 %), > 0
  unsigned long long seed = 1;        // seeds every window's GA
  double known_thigh_length_m = 0.0;  // metres; 0 = unknown -> unit "thigh"
  // Hidden markers. A frame is fitted when at least two of a chain's joints
  // are anchored (detected, or a waist placed by the pelvis prior); a hidden
  // middle joint follows from the link lengths, and a link whose angle no
  // data give is interpolated from the nearest frames that see it -- across
  // at most this many frames. Beyond the last (or before the first) frame
  // that sees it, only a middle joint solved from the lengths gets a prior:
  // its angles extrapolated linearly, up to this many frames.
  int max_fill_frames = 8;         // frames, >= 0
  double fill_angle_sd_deg = 6.0;  // prior sd of an interpolated angle, deg
  // The pelvis prior: a leg's hidden waist lies near where the line from
  // the other leg's waist (solved first: the leg whose waist is detected
  // most) along the pelvis's lateral axis (pelvis_axis_weight) meets its
  // plane -- the hips sit on one line across the legs' (nearly parallel)
  // planes. Its sd is a fraction of the thigh length (pelvis rotation and
  // obliquity move it).
  // Markers beside the joint centres (a lateral knee marker, a medial hip
  // joint centre) move in parallel planes offset along the normal: each
  // chosen window is refitted with joint offsets (RefineOptions::
  // joint_offsets), kept when the Bayesian information criterion prefers
  // them (WindowSolution::joint_offsets).
  bool joint_offsets = true;
  // ... and only while every offset is within this many first-link lengths
  // (0.3: 13 cm on a 44 cm thigh, beyond the lateral markers' anatomical
  // range). Larger ones are the offsets trading with the plane's tilt --
  // offsets that grow along the leg tilt it -- not measuring the markers.
  double max_joint_offset = 0.3;  // first-link lengths, > 0
  // ... within this many where no first joint of the window is placed by
  // the pelvis prior (the first leg, a leg whose waist is always seen):
  // nothing but the leg's own markers then separates offsets from the
  // tilt, and on the recorded walk such legs' offsets (0.25-0.81 thighs)
  // always came with their plane 9-26 deg off the truth's.
  double max_untied_joint_offset = 0.15;  // first-link lengths, > 0
  // Detected markers are reported where their ray meets their joint's plane
  // (the paper's reconstruction: the measurement, with the skin's motion
  // and the leg's departures from the plane); false: the rigid model's
  // points (smoother under pixel noise, but a rigid leg where the markers
  // are not rigid). Hidden markers always come from the model.
  bool measured_on_rays = true;
  bool pelvis_prior = true;
  double pelvis_sd_thigh = 0.05;  // thigh lengths, > 0
  // The line of the pelvis prior (the pelvis's lateral axis) runs along
  // pelvis_axis_weight * (the first leg's plane normal, well determined
  // from its markers) + (1 - weight) * (the other leg's own normal, which
  // turns with that leg's poorly determined plane and carries the target
  // with it). 0.5: the bisector -- the two legs' planes turn symmetrically
  // away from the sagittal plane (toe-out, pelvis rotation). Dimensionless,
  // in [0, 1]; 0 = the old foot of the perpendicular onto the leg's plane.
  double pelvis_axis_weight = 0.5;
  // With the pelvis prior, the legs' thighs are taken equally long (the
  // scale that relates the legs), with this relative sd.
  bool equal_legs = true;
  double leg_length_sd = 0.03;  // relative, > 0
  double prior_pixel_sd = 0.5;  // pixels a prior sd weighs as, > 0
  // The whole-clip model fitted after the windows (clip_model.h).
  ClipModelOptions clip;
  // Throws InputError naming the bad field and value.
  void Check() const;
};

struct WindowSolution {
  std::string leg;
  int window = 0;       // index in SolveResult::windows (planes.csv `window`)
  std::string chain;    // joints of the chain, e.g. "waist-knee-ankle"
  int first_frame = 0;  // first row (index into Tracks2D rows) covered
  int last_frame = 0;   // last row covered
  int first_frame_number = 0;  // tracks.frame[first_frame]
  int last_frame_number = 0;   // tracks.frame[last_frame]
  int num_frames = 0;  // rows fitted (at least two chain joints anchored)
  int num_frames_all_detected = 0;  // of those, rows with every marker seen
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // unit, z > 0
  double d = 0.0;       // plane: normal . X = d, output units
  double scale = 1.0;   // output units per plane unit (D = 1 / |n_u|)
  double cost = 0.0;    // final 1/2 sum of squared pixel residuals, px^2
  double xi = 0.0;      // alpha xi1 + beta xi2 at the final plane
  double rms_px = 0.0;  // RMS marker reprojection error, pixels
  // Angle between the normal and the line of sight to the window's points,
  // degrees (0 = the plane faces the camera, 90 = seen edge-on). Depth is
  // the worse determined the larger it is (coplanar run warns beyond
  // kObliqueViewWarnDeg in pipeline/run.h).
  double view_angle_deg = NAN;
  // Standard deviation of the normal, degrees: the Gauss-Newton one
  // (normal_sd_noise_deg) combined with half the change of the normal
  // between the window's halves beyond what their noise explains (a leg
  // leaving its plane), so it also covers model error.
  double normal_sd_deg = 0.0;
  double normal_sd_noise_deg = 0.0;  // from image noise alone, degrees
  // Angle between the normals fitted to the window's two halves, degrees
  // (NaN when the window is too short to split).
  double normal_change_deg = NAN;
  // Cost of the other distinct minimum / cost of the chosen one (> 1: the
  // chosen one is better; < 1: chosen for continuity; +inf: no distinct
  // second minimum was found).
  double ambiguity_margin = 0.0;
  Eigen::Vector3d alternative_normal = Eigen::Vector3d::Constant(NAN);
  GeneticSummary genetic;
  RefineSummary refine;
  std::vector<double> link_lengths;  // output units, one per chain link
  // Offset of each joint after the first along the normal from the first
  // joint's plane, output units (0 without RefineOptions::joint_offsets).
  std::vector<double> joint_offsets;
};

struct SolveResult {
  Trajectories3D trajectories;
  std::vector<WindowSolution> windows;
  // Output units per plane unit of windows[0] (each window has its own:
  // WindowSolution::scale).
  double scale_to_unit = 1.0;
  double seconds = 0.0;   // wall time of SolveTracks
  ClipModelSummary clip;  // the whole-clip model (when enabled)
  std::string BriefReport() const;
};

// Throws InputError (no file name: the caller adds it) when no leg has the
// links' joints or no leg has as many usable frames (every marker of a chain
// detected) as the model needs; a leg short of frames beside a solvable one
// is left missing with a warning.
SolveResult SolveTracks(const Tracks2D& tracks, const Camera& camera,
                        const SolveOptions& options);

// planes.csv: leg,window,first_frame,last_frame,nx,ny,nz,d,rms_px,
// normal_sd_deg (frame numbers from tracks.frame: first_frame_number,
// last_frame_number). Throws InputError naming the file when unwritable.
void WritePlanesCsv(const std::string& path,
                    const std::vector<WindowSolution>& windows);

}  // namespace coplanar
