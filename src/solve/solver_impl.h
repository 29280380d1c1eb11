#pragma once
// What the pieces of the solver share (solver.cc: options and the whole
// clip; solve_leg.cc: one leg's chains and windows; chain_solver.cc and
// chain_fit.cc: one chain's rows and fits).
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include "coplanar/core/csv.h"
#include "coplanar/core/error.h"
#include "coplanar/core/output_dir.h"
#include "coplanar/core/progress.h"
#include "coplanar/solve/solver.h"
#include "median.h"
#include "random.h"

namespace coplanar::solver_internal {

using solve::Median;

constexpr double kInf = std::numeric_limits<double>::infinity();

inline uint64_t HashString(const std::string& text) {
  uint64_t h = 1469598103934665603ull;  // FNV-1a
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

// A chain of joints j0 - ... - jk and, per chain link, its index in
// SolveOptions::links.
struct Chain {
  std::vector<std::string> joints;
  std::vector<int> option_link;
  std::string Name() const {
    std::string name;
    for (size_t i = 0; i < joints.size(); ++i) {
      name += (i ? "-" : "") + joints[i];
    }
    return name;
  }
  int num_links() const { return static_cast<int>(joints.size()) - 1; }
};

// How a link's in-plane angle is known in a frame.
enum class LinkSource : unsigned char {
  kData,   // both its joints anchored (detected, or a waist target)
  kSolve,  // the joint between it and its neighbour is hidden but both outer
           // joints are anchored: the two angles follow from the lengths
  kFill,   // interpolated from neighbouring frames (a prior in the fit)
  kNone,   // unknown: the frame is not fitted
};

struct Candidate {
  ChainModel model;
  ChainPriors priors;
  RefineSummary refine;
  double cost = kInf;
};

struct FitState {
  std::vector<Candidate> candidates;  // <= 2, best first, distinct planes
  GeneticSummary genetic;
};

// One window of one chain after the mirror choice.
struct ChainWindow {
  int first = 0, last = 0;  // indices into the fitted rows
  Candidate chosen;
  bool has_alternative = false;
  Candidate alternative;
  double margin = kInf;
  GeneticSummary genetic;
  double scale = 1.0;
  std::vector<int> rows;  // rows of the clip assigned to this window
};

// A middle joint solved from the lengths keeps a prior this many times
// looser than an interpolated angle's when the chain's first joint is
// detected (the lengths then give the angles up to the pixel noise) ...
constexpr double kSolvePriorFactor = 5.0;
// Windows of at least twice this many frames report how much their normal
// changes between their halves.
constexpr int kMinHalfFrames = 8;
// ... and an interpolated angle's own sd when the first joint is only
// placed by a target: the lengths' solution is then as uncertain as the
// target (its sd is the target's prior in the fit; a nearly straight
// chain magnifies it many times), and the interpolated angle is an
// independent estimate with an interpolated angle's error, so the fit
// combines the two by their expected errors. (2.5 before, with linear
// targets: far knee RMSE non-planar 2.04 / 2.10 / 3.40 deg, recorded
// 3.22 / 3.63 / 2.97 deg; now 1.73 / 1.79 / 3.41, 2.44 / 2.96 / 2.94.)
constexpr double kSolvePlacedFactor = 1.0;

inline double WrapPi(double a) {
  return a - 2.0 * M_PI * std::round(a / (2.0 * M_PI));
}

// Solves one chain of one leg: decides which rows can be fitted (at least
// two joints anchored and every link's angle known from the data, from the
// lengths, or by interpolation), fits windows, and keeps two minima each.
class ChainSolver {
 public:
  // `first_joint_targets`: per clip row, a point the chain's first joint
  // lies near when it is hidden (output units; NaN = none) -- the other
  // leg's waist. `seed_normals`: per clip row, a plane normal to start LM
  // from as well (NaN = none) -- the other leg's plane. `first_joint_axes`:
  // per clip row, the direction of the line through the target on which
  // the first joint lies (ChainPriors::first_joint_axis; empty or NaN =
  // this chain's plane normal).
  ChainSolver(const Tracks2D& tracks, const Camera& camera,
              const SolveOptions& options, const std::string& leg,
              const Chain& chain, uint64_t seed,
              const std::vector<Eigen::Vector3d>& first_joint_targets,
              double reference_thigh,
              const std::vector<Eigen::Vector3d>& seed_normals,
              const std::vector<Eigen::Vector3d>& first_joint_axes);

  // Rows of the clip that are fitted, in order.
  const std::vector<int>& rows() const { return rows_; }
  const std::vector<const MarkerTrack*>& markers() const { return markers_; }
  bool Detected(int row, int joint) const {
    return det_[static_cast<size_t>(row) * J_ + joint] != 0;
  }
  bool HasTarget(int row) const { return targets_[row].allFinite(); }
  bool Anchored(int row, int joint) const {
    return Detected(row, joint) || (joint == 0 && HasTarget(row));
  }
  // Rows fitted with every marker of the chain detected.
  int NumFullyDetected(int first, int last) const {
    int n = 0;
    for (int i = first; i <= last; ++i) {
      bool all = true;
      for (int j = 0; j < J_; ++j) all = all && Detected(rows_[i], j);
      n += all;
    }
    return n;
  }

  ChainRays Rays(int first, int last) const {
    ChainRays r;
    r.num_joints = J_;
    bool all = true;
    for (int i = first; i <= last; ++i) {
      for (int j = 0; j < J_; ++j) {
        const size_t k = static_cast<size_t>(rows_[i]) * J_ + j;
        r.rays.push_back(rays_[k]);
        r.visible.push_back(det_[k]);
        all = all && det_[k];
      }
    }
    if (all) r.visible.clear();
    return r;
  }
  ChainPixels Pixels(int first, int last) const {
    ChainPixels p;
    p.num_joints = J_;
    bool all = true;
    for (int i = first; i <= last; ++i) {
      for (int j = 0; j < J_; ++j) {
        const size_t k = static_cast<size_t>(rows_[i]) * J_ + j;
        p.pixels.push_back(det_[k] ? pixels_[k] : Eigen::Vector2d::Zero());
        p.visible.push_back(det_[k]);
        all = all && det_[k];
      }
    }
    if (all) p.visible.clear();
    return p;
  }

  double Xi(const ChainRays& rays, const Plane& plane) const {
    return CombinedCriterion(
        0.0, LengthCriterion(rays, plane, options_.min_ray_plane_angle_deg),
        options_.alpha, options_.beta);
  }

  // The WindowFit of SegmentVirtualPlanes over fitted rows [first, last].
  double Fit(int first, int last, int grow_from);

  // Refits the two halves of a window's chosen model; the angle between
  // the halves' normals (degrees) and their Gauss-Newton sds. False when the
  // window is too short to split.
  bool SplitHalves(int first, int last, const Candidate& chosen, double* angle,
                   double* sd_a, double* sd_b) const;

  // Refits a chosen window with joint offsets (RefineOptions::
  // joint_offsets) and keeps them when the Bayesian information criterion
  // prefers them: the chi-square drop (in units of the fit's residual
  // variance) beats K ln(residuals). True when kept.
  bool TryJointOffsets(int first, int last, Candidate* chosen) const;

  const FitState* Find(int first, int last) const {
    const auto it = fits_.find({first, last});
    return it == fits_.end() ? nullptr : &it->second;
  }

  // Index into rows() of clip row `row` within [first, last]; -1 if absent.
  int FittedIndex(int first, int last, int row) const {
    const auto begin = rows_.begin() + first, end = rows_.begin() + last + 1;
    const auto it = std::lower_bound(begin, end, row);
    return it != end && *it == row ? static_cast<int>(it - begin) : -1;
  }

  const Eigen::Vector3d& ray(int row, int joint) const {
    return rays_[static_cast<size_t>(row) * J_ + joint];
  }

 private:
  LinkSource& Source(int row, int link) {
    return source_[static_cast<size_t>(row) * K_ + link];
  }
  LinkSource Source(int row, int link) const {
    return source_[static_cast<size_t>(row) * K_ + link];
  }

  // Per row and link, how its angle is known; the fitted rows.
  void ClassifyRows();

  // Rows whose data give link i's angle for interpolation at row r: p <= r
  // <= n. False when the gap is too long to fill.
  bool FillRows(int r, int i, int* p, int* n) const;

  // In-plane position of an anchored joint on `plane` (frame pf, reference
  // scale s); false when not anchored or the ray misses the plane.
  bool InPlane(int row, int joint, const Plane& plane, const PlaneFrame& pf,
               double s, Eigen::Vector2d* p) const;

  bool DataAngle(int row, int link, const Plane& plane, const PlaneFrame& pf,
                 double s, double* angle) const;

  // Interpolated (or held) angle of link i at row r from the data rows.
  bool FillAngle(int r, int i, const Plane& plane, const PlaneFrame& pf,
                 double s, double* angle) const;

  // Link i's angle at row r beyond the end of its data rows (the clip's or
  // the run's), extrapolated linearly from the two nearest data rows when
  // they are at most 2 frames apart and r at most max_fill_frames beyond.
  // For angles the lengths also give (LinkSource::kSolve): next to a placed
  // waist their solution is all but undetermined in a nearly straight leg,
  // and nothing else constrains it there.
  bool ExtrapolateAngle(int r, int i, const Plane& plane, const PlaneFrame& pf,
                        double s, double* angle) const;

  // The reference scale (plane units per output unit of the targets) that
  // makes the first link's lengths most constant, starting from putting the
  // targets on the plane. 1 when the window has no targets.
  double InitialScale(const std::vector<int>& rows, const Plane& plane) const;

  // Fit's steps. The starting candidates of a new window: the search's
  // best plane, its mirror, its second minimum, the seed normals and the
  // previous window's planes, each with its model.
  std::vector<Candidate> SearchStarts(int first, int last,
                                      const ChainRays& rays,
                                      GeneticSummary* genetic) const;
  // The starting candidates of a window grown from [first, grow_from]: that
  // fit's candidates with the added rows' models appended; false when that
  // fit is not there.
  bool GrowStarts(int first, int last, int grow_from, GeneticSummary* genetic,
                  std::vector<Candidate>* starts) const;
  // The starts refined (again where interpolated angles were refreshed),
  // best first; at most two, with planes apart by distinct_min_angle_deg.
  std::vector<Candidate> RefineStarts(int first, int last,
                                      const ChainPixels& pixels,
                                      std::vector<Candidate>* starts) const;

  // The model of `rows` on `plane`: anchored joints from their rays (or
  // targets), link lengths their means (or `lengths`), hidden joints from
  // the lengths or from interpolated angles, which also become priors.
  bool BuildModel(const std::vector<int>& rows, const Plane& plane, double s,
                  const std::vector<double>* lengths, ChainModel* model,
                  ChainPriors* priors) const;

  // BuildModel's steps. Each link's mean in-plane length over the rows
  // that see it whole (else over the clip's); false when none does.
  bool MeanLengths(const std::vector<int>& rows, const Plane& plane,
                   const PlaneFrame& pf, double s,
                   std::vector<double>* lengths) const;
  // The priors' sds and references, and no targets yet, for F frames.
  void StartPriors(int F, double first_length, ChainPriors* priors) const;
  // The usual bend between consecutive links (for the two solutions of a
  // hidden middle joint), from every frame of the clip that sees it.
  std::vector<double> UsualBends(const Plane& plane, const PlaneFrame& pf,
                                 double s) const;

  // Targets of the interpolated angles of `rows` from the model's angles
  // in the frames where data or the lengths give them: cubic through two
  // frames each side where there are, else linear. Sets the model's angle
  // to its target. The targets of angles solved from the lengths likewise,
  // from the data's frames only (the model's angle is kept); BuildModel
  // gave them linear ones. False when nothing is interpolated.
  bool RefreshFillTargets(const std::vector<int>& rows, ChainModel* model,
                          ChainPriors* priors) const;

  // Distinct seed normals of the rows [first, last] (at most 3).
  std::vector<Eigen::Vector3d> SeedNormals(int first, int last) const;

  GeneticSummary Search(const ChainRays& rays, int first) const;

  double reference_thigh_ = 0.0;  // the targets' leg's thigh, output units
  const Camera& camera_;
  const SolveOptions& options_;
  Chain chain_;
  uint64_t seed_;
  std::vector<Eigen::Vector3d> seed_normals_;
  std::vector<Eigen::Vector3d> axes_;  // per clip row (NaN = none)
  int K_, J_, R_;
  std::vector<const MarkerTrack*> markers_;
  std::vector<unsigned char> det_;           // per row and joint
  std::vector<Eigen::Vector2d> pixels_;      // per row and joint (detected)
  std::vector<Eigen::Vector3d> rays_;        // per row and joint (detected)
  std::vector<Eigen::Vector3d> targets_;     // per row: first joint's target
  std::vector<LinkSource> source_;           // per row and link
  std::vector<std::vector<int>> data_rows_;  // per link
  std::vector<int> rows_;                    // fitted rows
  std::map<std::pair<int, int>, FitState> fits_;
};
// One leg's solution before the legs are merged: windows (indices local to
// the leg) and the leg's joint trajectories.
struct LegSolution {
  std::vector<WindowSolution> windows;
  std::map<std::string, JointTrajectory> joints;
  bool solved() const { return !windows.empty(); }
};

struct LegContext {
  const Tracks2D& tracks;
  const Camera& camera;
  const SolveOptions& options;
  const std::vector<Chain>& chains;
  const std::vector<std::string>& joints;
  std::vector<int> chain_order;
  int thigh_option = 0;
  double unit_factor = 1.0;
  std::vector<std::string>* too_few;
  JointRoles roles;  // from the links: the top joint carries the pelvis
};

// Per window of `leg`: the normal of the least-squares plane through the
// window's reconstructed joints (solve_leg.cc).
std::vector<Eigen::Vector3d> PointPlaneNormals(const LegSolution& leg);

// Solves every chain of one leg. `waist_targets` / `seed_normals` (per row;
// may be empty) come from an already solved leg.
LegSolution SolveLeg(const LegContext& ctx, const std::string& leg,
                     const std::vector<Eigen::Vector3d>& waist_targets,
                     double reference_thigh,
                     const std::vector<Eigen::Vector3d>& seed_normals,
                     const std::vector<Eigen::Vector3d>& waist_axes);

}  // namespace coplanar::solver_internal
