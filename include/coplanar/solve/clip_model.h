#pragma once
// The whole-clip model (docs/reference.md "Whole-clip model"): the windows'
// planes (the paper's GA, solver.h) are the global search -- they give the
// initial planes and the mirror choice -- and then one maximum-a-posteriori fit
// over every frame of the clip and both legs at once (Ceres Solver).
//
// Unknowns, per leg: per frame a plane n_u . X = c with n_u = (nx, ny, 1)
// (it may turn slowly: a random walk) through the hip's position, and the
// in-plane angles of thigh and shank, and the frame's deviation of the two
// link lengths from the clip's (skin motion); per clip the link lengths and
// each marker's offset along the plane's normal. One pelvis width ties the
// hips: the far hip lies along the mean normal of the legs' planes from
// the near one.
// Residuals: every *detected* marker's reprojection in pixels, in units of
// its sd, under a Huber loss; priors (each an sd with a unit) on the
// angles' and hip's accelerations, the plane's rate of turn and shift, the
// offsets, the pelvis and the equality of the thighs. Predicted and lost
// markers have no residual: the priors carry them, as a smoother does.
// Every output point gets an sd from the fit's covariance; a point whose
// sd across its ray exceeds max_point_sd_thigh is reported missing.
#include <string>
#include <vector>

#include "coplanar/core/camera.h"
#include "coplanar/core/tracks.h"
#include "coplanar/core/trajectories.h"

namespace coplanar {

struct JointRoles;
struct WindowSolution;

struct ClipModelOptions {
  // false: the windows' reconstruction is the output (the paper's method
  // with its refinements, solver.cc).
  bool enabled = false;
  // Reprojection sd of a detected marker, pixels, per coordinate, > 0: what
  // the detector's own sd does not hold (the marker's centre against the
  // model's point). A row's detector sd (tracks2d.csv sd_px) is added in
  // quadrature, so a partly covered marker, fitted from part of its
  // outline, counts less than a whole one.
  double pixel_sd = 0.5;
  // Huber loss threshold, pixel sds: beyond it a residual counts linearly
  // (one wrong detection cannot drag a leg), > 0.
  double robust_threshold_sd = 3.0;
  // Acceleration sd of the thigh's in-plane angle, rad/s^2, > 0. The thigh
  // swings smoothly with the hip: 8-24 rad/s^2 RMS, at most 30-64, in the
  // recorded and parametric walks; running 29 RMS, at most 38. Where the
  // knee is hidden this carries the thigh's direction across the gap, and
  // with it the knee (the lengths alone cannot place a knee near full
  // extension: there 1 % of length is 10-15 deg of flexion).
  double thigh_angle_acceleration_sd = 40.0;
  // Acceleration sd of the shank's in-plane angle, rad/s^2, > 0 (walking
  // 30-50 RMS, at most 60-130; running 113 RMS, at most 180).
  double shank_angle_acceleration_sd = 150.0;
  // Acceleration sd of the hip, thigh lengths/s^2 (the pelvis of a walker
  // accelerates at 2-5 m/s^2: 5-11 thighs/s^2), > 0.
  double hip_acceleration_sd = 10.0;
  // Rate of turn of a leg's plane, deg/s (pelvis rotation of +-5 deg
  // over a stride), > 0; each frame's normal departs from the previous
  // one's by this times the frame interval.
  double plane_turn_rate_sd_deg = 20.0;
  // Rate of shift of a leg's plane along its normal, thigh lengths/s, > 0.
  double plane_shift_rate_sd = 0.3;
  // Marker offset from its leg's plane (markers on the skin beside the
  // joint centres), thigh lengths, > 0.
  double offset_sd = 0.05;
  // The knee marker's offset from the knee's flexion axis within the leg's
  // plane (along and across the thigh, rigid with the thigh), thigh
  // lengths, > 0. It makes the knee-to-ankle marker distance change with
  // flexion, as recorded skin markers do (btk_Gait: 93-96 % of that
  // distance's 7-10 mm sd is a function of the flexion: the skin over the
  // condyles follows the flexion). 0.02 (9 mm) fitted on btk_Gait's six
  // views: at 0.05 the far legs, whose waist is hidden, lose more than the
  // near legs gain (HJC-waist far knee at 0 deg 2.2 -> 3.8 deg).
  double knee_marker_offset_sd = 0.02;
  // The far hip from the near hip along the planes' mean normal, thigh
  // lengths, > 0. Pelvis rotation (+-5 deg) and obliquity (+-3-5 deg)
  // of a pelvis 0.4 thigh wide move the far hip 0.03-0.04 thigh off that
  // line in each direction, and the trochanter markers slide over it: at
  // 0.05 the recorded walk's far knee was bent to meet a hip held in the
  // wrong place (45 deg: 4.25 -> 2.35 deg knee RMSE with 0.1).
  double pelvis_sd = 0.1;
  // The distance between the legs' hips along the planes' normals
  // (between the waist markers' planes: hip joint centres 0.4, trochanters
  // 0.8 thigh lengths apart), thigh lengths, > 0, and its sd, > 0.
  // Without it (and the equal shanks) a leg whose waist is hidden has no
  // depth of its own: its shank's length and its distance from the camera
  // trade freely (on the treadmill bench the fit moved such a leg to 0.15
  // thigh lengths from the camera, its shank to 0.03).
  double pelvis_width = 0.6;
  double pelvis_width_sd = 0.3;
  // The shank's length (knee to ankle) over the thigh's (hip to knee) and
  // its sd, > 0: 0.246 and 0.245 of the body's height in Winter's
  // anthropometry, 0.98 in synth; across adults within about 10 %.
  double shank_to_thigh = 1.0;
  double shank_to_thigh_sd = 0.1;
  // A frame's marker-to-marker link length from the clip's, thigh
  // lengths, > 0: the soft-tissue artefact the knee marker's offset
  // (knee_marker_offset_sd) leaves, which follows no flexion (in btk_Gait
  // 4-7 % of the variance of a 7-10 mm sd: about 2 mm; the trochanter's
  // slide over the thigh more). 0.01 (4.5 mm) chosen on the comparison
  // harness (ClipModel.DISABLED_ComparesWithTheWindows): at 0.02 the
  // frames' lengths took up pixel noise (recorded walk at 20 deg, near
  // knee 2.29 deg, windows 2.21; now 1.97), at 0.005 the treadmill's far
  // leg lost its shank (0.70 of the truth's length).
  double link_length_sd = 0.01;
  // The two legs' thighs, and their shanks, equally long, relative sd,
  // > 0. Normal within 2 sd, then a linear (Huber) tail: the lengths are
  // between markers, and where each marker was stuck can differ between
  // the legs far more than the legs do (BTK trials: 0.7 and 1.3 %; c3d.org
  // sample09 14 %, which the normal prior pulled to a few %: far knee
  // 11.75 -> 5.05 deg at 20 deg with the tail; docs/accuracy.md). A
  // Cauchy tail gives way altogether: the treadmill's far leg, whose depth
  // only this prior holds, then drifts away (ClipModel.Treadmill...).
  double leg_length_sd = 0.03;
  // A point whose sd across its ray (the part of its covariance the image
  // would fix) is larger than this is reported missing, thigh lengths,
  // > 0. The sd reported (trajectories.csv sd) is the whole one: it adds
  // the depth along the ray, mostly the leg's own and shared by its frames
  // (3-9 % of the thigh on the planar clip's near leg), which P-MPJPE's
  // alignment and the leg's shape do not depend on. A detected marker,
  // on its ray, is never missing. At 0.05 (the number) the far
  // legs at 45 deg lose 15-30 % of their frames (hidden knees beside a
  // hidden waist); 0.1 keeps >= 85 % of every scenario leg's frames.
  double max_point_sd_thigh = 0.1;
  // Detected markers are reported where their ray meets their plane (the
  // measurement, with the skin's motion); false: the rigid model's points.
  // A marker the robust loss rejected (beyond robust_threshold_sd) is the
  // model's point either way.
  bool measured_on_rays = true;
  int max_iterations = 100;  // Levenberg-Marquardt iterations, >= 1
  // Throws InputError naming the bad field and value.
  void Check() const;
};

struct ClipModelSummary {
  bool fitted = false;
  int num_parameters = 0;
  int num_residuals = 0;
  int iterations = 0;
  double initial_cost = 0.0;  // 1/2 sum of squared (normalised) residuals
  double final_cost = 0.0;
  double rms_px = 0.0;     // RMS reprojection of detected markers, pixels
  int points_missing = 0;  // points over max_point_sd_thigh
  bool covariance_ok = false;
  double seconds = 0.0;
  std::string termination;  // Ceres' termination message
  std::string BriefReport() const;
};

// Fits the model from the windows' solution (`trajectories`, `windows`:
// SolveTracks' result before the model) and replaces `trajectories` with
// the model's points, their sd and their knee-angle sd. `roles` name the
// hip's, knee's and ankle's markers (JointRolesFromLinks); legs without
// all three, or without roles, are left as they are.
ClipModelSummary FitClipModel(const Tracks2D& tracks, const Camera& camera,
                              const ClipModelOptions& options,
                              const JointRoles& roles,
                              const std::vector<WindowSolution>& windows,
                              Trajectories3D* trajectories);

}  // namespace coplanar
