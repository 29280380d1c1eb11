// Flags of the solver's options and the anchor guard: stage_flags.h.
#include "coplanar/pipeline/run.h"
#include "coplanar/solve/clip_model.h"
#include "coplanar/solve/genetic.h"
#include "coplanar/solve/refine.h"
#include "coplanar/solve/solver.h"
#include "coplanar/solve/windows.h"
#include "stage_flags.h"

namespace coplanar::cli {

void AddWindowFlags(ArgParser* parser, WindowOptions* o) {
  StructFlags f(parser, "WindowOptions", "window-");
  COPLANAR_FIELD(f, o, min_frames, "FRAMES",
                 "frames a new window starts with (auto)");
  COPLANAR_FIELD(f, o, max_frames, "FRAMES",
                 "longest window, 0 = unlimited (auto)");
  COPLANAR_FIELD(f, o, step_frames, "FRAMES",
                 "frames a window grows by per step (auto)");
  COPLANAR_FIELD(f, o, threshold_px, "PIXELS",
                 "a window grows while its RMS error stays <= this");
  COPLANAR_FIELD(f, o, overlap_frames, "FRAMES",
                 "frames shared by consecutive windows (auto)");
  COPLANAR_FIELD(f, o, max_gap_frames, "FRAMES",
                 "more consecutive unusable frames end a window (auto)");
  COPLANAR_FIELD(f, o, merge_windows,
                 "merge neighbouring windows where their union fits under "
                 "the threshold (auto)");
  f.Alias("no-window-merge", "merge_windows", true);
}

void AddGeneticFlags(ArgParser* parser, GeneticOptions* o) {
  StructFlags f(parser, "GeneticOptions", "ga-");
  COPLANAR_FIELD(f, o, gene_min, "NUMBER",
                 "genetic search: smallest nx, ny (dimensionless)");
  COPLANAR_FIELD(f, o, gene_max, "NUMBER",
                 "genetic search: largest nx, ny (dimensionless)");
  // A shortcut, not a field: both ends at once (gene_ranges, per gene, is
  // for library callers only).
  double* range = parser->OwnedDouble(o->gene_max);
  parser->AddOption("ga-range", "R", range,
                    "genetic search: nx, ny in [-R, R] (sets --ga-gene-min "
                    "and --ga-gene-max)");
  parser->OnSet("ga-range", [o, range] {
    o->gene_min = -*range;
    o->gene_max = *range;
  });
  parser->NotDumped("ga-range");
  COPLANAR_FIELD(f, o, bits_per_gene, "BITS",
                 "genetic search: bits per gene (1..30)");
  f.Alias("ga-bits", "bits_per_gene");
  COPLANAR_FIELD(f, o, gray_code, "genetic search: Gray-coded genes");
  COPLANAR_FIELD(f, o, population_size, "N", "genetic search: individuals");
  f.Alias("ga-population", "population_size");
  COPLANAR_FIELD(f, o, elite_count, "N",
                 "genetic search: best individuals copied unchanged");
  COPLANAR_FIELD(f, o, mating_pool_size, "N",
                 "genetic search: parents per generation; 0 = population");
  COPLANAR_FIELD(f, o, tournament_size, "N",
                 "genetic search: individuals per selection tournament");
  COPLANAR_FIELD(f, o, crossover_probability, "PROBABILITY",
                 "genetic search: crossover per pair, 0..1");
  COPLANAR_FIELD(f, o, mutation_probability, "PROBABILITY",
                 "genetic search: mutation per bit, 0..1");
  COPLANAR_FIELD(f, o, max_generations, "N",
                 "genetic search: generation limit");
  f.Alias("ga-generations", "max_generations");
  COPLANAR_FIELD(f, o, cost_threshold, "COST",
                 "genetic search: stop when the best cost is <= this");
  COPLANAR_FIELD(f, o, stall_generations, "N",
                 "genetic search: stop after this many generations without "
                 "improvement; 0 = never");
  COPLANAR_FIELD(f, o, stall_relative_improvement, "FRACTION",
                 "genetic search: smaller relative gains count as none");
}

void AddRefineFlags(ArgParser* parser, RefineOptions* o) {
  StructFlags f(parser, "RefineOptions", "refine-");
  COPLANAR_FIELD(f, o, enabled,
                 "refine each window's plane on the reprojection error (off: "
                 "keep the genetic search's)");
  COPLANAR_FIELD(f, o, max_iterations, "N",
                 "refinement: Levenberg-Marquardt iterations");
  COPLANAR_FIELD(f, o, function_tolerance, "FRACTION",
                 "refinement: stop when the cost falls by less in a step");
  COPLANAR_FIELD(f, o, parameter_tolerance, "FRACTION",
                 "refinement: stop when the step is smaller, relative");
  COPLANAR_FIELD(f, o, gradient_tolerance, "PX2",
                 "refinement: stop when max |J^T r| is smaller, px^2");
  COPLANAR_FIELD(f, o, initial_lambda, "NUMBER",
                 "refinement: initial damping, times diag(J^T J)");
  COPLANAR_FIELD(f, o, joint_offsets,
                 "refinement: joints in parallel planes offset along the "
                 "normal (the solver sets it per window: --joint-offsets)");
  COPLANAR_FIELD(f, o, offset_sd, "LINKS",
                 "refinement: prior sd of a joint offset, first-link lengths");
  COPLANAR_FIELD(f, o, kink_sd, "LINKS",
                 "refinement: prior sd of a middle joint off the line of the "
                 "others, first-link lengths");
}

void AddClipModelFlags(ArgParser* parser, ClipModelOptions* o) {
  StructFlags f(parser, "ClipModelOptions", "clip-");
  COPLANAR_FIELD(f, o, enabled,
                 "after the windows, one fit of both legs over the whole "
                 "clip (a slowly turning plane per leg; points get an sd)");
  f.Alias("clip-model", "enabled");
  COPLANAR_FIELD(f, o, pixel_sd, "PIXELS",
                 "clip model: a marker's reprojection sd, its row's "
                 "detector sd (sd_px) added in quadrature");
  COPLANAR_FIELD(f, o, robust_threshold_sd, "SD",
                 "clip model: Huber loss threshold, pixel sds");
  COPLANAR_FIELD(f, o, thigh_angle_acceleration_sd, "RAD/S2",
                 "clip model: sd of the thigh's angular acceleration");
  COPLANAR_FIELD(f, o, shank_angle_acceleration_sd, "RAD/S2",
                 "clip model: sd of the shank's angular acceleration");
  COPLANAR_FIELD(f, o, hip_acceleration_sd, "THIGHS/S2",
                 "clip model: sd of the hip's acceleration");
  COPLANAR_FIELD(f, o, plane_turn_rate_sd_deg, "DEG/S",
                 "clip model: sd of a leg plane's rate of turn");
  COPLANAR_FIELD(f, o, plane_shift_rate_sd, "THIGHS/S",
                 "clip model: sd of a leg plane's shift along its normal");
  COPLANAR_FIELD(f, o, offset_sd, "THIGHS",
                 "clip model: sd of a marker's offset from its plane");
  COPLANAR_FIELD(f, o, knee_marker_offset_sd, "THIGHS",
                 "clip model: sd of the knee marker's in-plane offset from "
                 "the flexion axis");
  COPLANAR_FIELD(f, o, pelvis_sd, "THIGHS",
                 "clip model: sd of the far hip from the pelvis line");
  COPLANAR_FIELD(f, o, pelvis_width, "THIGHS",
                 "clip model: the hips' distance along the planes' normals");
  COPLANAR_FIELD(f, o, pelvis_width_sd, "THIGHS",
                 "clip model: sd of the hips' distance");
  COPLANAR_FIELD(f, o, shank_to_thigh, "RATIO",
                 "clip model: the shank's length over the thigh's");
  COPLANAR_FIELD(f, o, shank_to_thigh_sd, "RATIO",
                 "clip model: sd of the shank's length over the thigh's");
  COPLANAR_FIELD(f, o, link_length_sd, "THIGHS",
                 "clip model: sd of a frame's link length (skin motion)");
  COPLANAR_FIELD(f, o, leg_length_sd, "FRACTION",
                 "clip model: relative sd of the two legs' thighs' (and "
                 "shanks') difference");
  COPLANAR_FIELD(f, o, max_point_sd_thigh, "THIGHS",
                 "clip model: a point with a larger sd across its ray is "
                 "missing");
  COPLANAR_FIELD(f, o, measured_on_rays,
                 "clip model: detected markers where their ray meets the "
                 "plane (off: the model's points)");
  COPLANAR_FIELD(f, o, max_iterations, "N",
                 "clip model: Levenberg-Marquardt iterations");
}

void AddSolveFlags(ArgParser* parser, SolveOptions* o) {
  StructFlags f(parser, "SolveOptions", "");
  f.Text(
      "model", "two-link|single-link", "leg model",
      [o] { return std::string(ToString(o->model)); },
      [o](const std::string& text) { o->model = LegModelFromString(text); });
  f.Text(
      "links", "JOINT-JOINT,...",
      "links of every leg from the hip down (the first link's own joint "
      "is the hip's marker, whatever its name; two-link: a chain); "
      "coplanar run takes them from --markers",
      [o] { return FormatLinks(o->links); },
      [o](const std::string& text) { o->links = ParseLinks(text); });
  f.Text(
      "window_mode", "auto|all",
      "windows: auto (virtual planes) | all (one plane per leg)",
      [o] { return std::string(ToString(o->window_mode)); },
      [o](const std::string& text) {
        o->window_mode = WindowModeFromString(text);
      });
  f.Alias("window", "window_mode");
  COPLANAR_FIELD(f, o, seed, "N", "seed of the genetic search");
  COPLANAR_FIELD(f, o, known_thigh_length_m, "METRES",
                 "known thigh (waist-knee) length (0 = unknown: unit thigh)");
  // (coplanar solve keeps --thigh-length for it; in run that is
  // RunOptions::thigh_length_m.)
  f.Text(
      "constraint", "general|fronto-parallel|y-parallel",
      "planes considered: general | fronto-parallel (nx=ny=0) | "
      "y-parallel (ny=0)",
      [o] { return std::string(ToString(o->constraint)); },
      [o](const std::string& text) {
        o->constraint = PlaneConstraintFromString(text);
      });
  COPLANAR_FIELD(f, o, alpha, "WEIGHT",
                 "weight of xi1 (coplanarity, paper eq. 13)");
  COPLANAR_FIELD(f, o, beta, "WEIGHT", "weight of xi2 (rigidity, eq. 13)");
  COPLANAR_FIELD(f, o, min_ray_plane_angle_deg, "DEGREES",
                 "planes seen more edge-on by a ray are infeasible");
  COPLANAR_FIELD(f, o, distinct_min_angle_deg, "DEGREES",
                 "minima whose normals differ by more are distinct");
  COPLANAR_FIELD(f, o, continuity_sd_deg, "DEGREES",
                 "mirror choice: sd of the normal's change between windows");
  COPLANAR_FIELD(f, o, length_ratio_sd, "FRACTION",
                 "mirror choice: sd of the log link-length ratios");
  COPLANAR_FIELD(f, o, max_fill_frames, "FRAMES",
                 "longest run of frames a hidden marker is interpolated "
                 "across (from the model)");
  f.Alias("fill-frames", "max_fill_frames");
  COPLANAR_FIELD(f, o, fill_angle_sd_deg, "DEGREES",
                 "prior sd of an interpolated link angle");
  COPLANAR_FIELD(f, o, joint_offsets,
                 "joint offsets along the normal where the BIC prefers them "
                 "(off: every marker of a leg in one plane)");
  COPLANAR_FIELD(f, o, max_joint_offset, "LINKS",
                 "largest joint offset kept, first-link lengths (larger "
                 "ones trade with the plane's tilt)");
  COPLANAR_FIELD(f, o, max_untied_joint_offset, "LINKS",
                 "the same for a window whose waist is never placed by the "
                 "pelvis prior (the first leg)");
  COPLANAR_FIELD(f, o, measured_on_rays,
                 "detected markers where their rays meet the plane (off: at "
                 "the rigid model's points)");
  f.Alias("model-points", "measured_on_rays", true);
  COPLANAR_FIELD(f, o, pelvis_prior,
                 "place a hidden waist by the other leg's waist");
  COPLANAR_FIELD(f, o, pelvis_sd_thigh, "THIGHS", "sd of the pelvis prior");
  COPLANAR_FIELD(f, o, pelvis_axis_weight, "WEIGHT",
                 "line of the pelvis prior: weight of the first leg's "
                 "normal against the other leg's own, 0..1 (0.5 = "
                 "bisector)");
  COPLANAR_FIELD(f, o, equal_legs,
                 "with the pelvis prior: the thighs equally long");
  COPLANAR_FIELD(f, o, leg_length_sd, "FRACTION",
                 "relative sd of the thighs' equality");
  COPLANAR_FIELD(f, o, prior_pixel_sd, "PIXELS",
                 "pixels a prior's sd weighs as");
  AddWindowFlags(parser, &o->window);
  AddGeneticFlags(parser, &o->genetic);
  AddRefineFlags(parser, &o->refine);
  AddClipModelFlags(parser, &o->clip);
}

void AddAnchorFlags(ArgParser* parser, AnchorOptions* o) {
  StructFlags f(parser, "AnchorOptions", "anchor-");
  COPLANAR_FIELD(f, o, enabled,
                 "model points only in frames with enough anchored joints "
                 "(off: keep the extrapolated predictions)");
  f.Alias("keep-unanchored", "enabled", true);
  COPLANAR_FIELD(f, o, min_anchors, "N",
                 "anchored joints a model point's frame needs");
}

}  // namespace coplanar::cli
