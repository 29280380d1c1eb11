#include "coplanar/solve/solver.h"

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
#include "median.h"
#include "random.h"

namespace coplanar {

namespace {

using solve::Median;

constexpr double kInf = std::numeric_limits<double>::infinity();

template <typename T>
[[noreturn]] void Bad(const std::string& field, const T& value,
                      const std::string& rule) {
  ThrowBadOption("SolveOptions." + field, value, rule);
}

uint64_t HashString(const std::string& text) {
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

std::vector<Chain> BuildChains(const SolveOptions& options) {
  const auto& links = options.links;
  std::vector<Chain> chains;
  if (options.model == LegModel::kSingleLink) {
    for (size_t i = 0; i < links.size(); ++i) {
      chains.push_back({{links[i].first, links[i].second}, {int(i)}});
    }
    return chains;
  }
  // Two-link: the links must form one path; walk it from the end that is
  // the first joint of the first link when that is an end.
  std::map<std::string, std::vector<int>> uses;
  for (size_t i = 0; i < links.size(); ++i) {
    uses[links[i].first].push_back(int(i));
    uses[links[i].second].push_back(int(i));
  }
  const std::string list = FormatLinks(links);
  std::vector<std::string> ends;
  for (const auto& [joint, used] : uses) {
    if (used.size() > 2) {
      Bad("links", list,
          "joint '" + joint + "' is in more than two links: two-link needs " +
              "a chain (e.g. waist-knee,knee-ankle)");
    }
    if (used.size() == 1) ends.push_back(joint);
  }
  if (ends.size() != 2 || uses.size() != links.size() + 1) {
    Bad("links", list,
        "the links do not form one chain (e.g. waist-knee,knee-ankle)");
  }
  std::string start = links[0].first;
  if (uses[start].size() != 1) start = ends[0];
  Chain chain;
  chain.joints.push_back(start);
  std::vector<bool> used(links.size(), false);
  std::string at = start;
  for (size_t step = 0; step < links.size(); ++step) {
    int next = -1;
    for (int i : uses[at]) {
      if (!used[i]) next = i;
    }
    if (next < 0) {
      Bad("links", list, "the links do not form one chain");
    }
    used[next] = true;
    at = links[next].first == at ? links[next].second : links[next].first;
    chain.joints.push_back(at);
    chain.option_link.push_back(next);
  }
  chains.push_back(chain);
  return chains;
}

int ThighLink(const SolveOptions& options) {
  for (size_t i = 0; i < options.links.size(); ++i) {
    const auto& l = options.links[i];
    if ((l.first == "waist" && l.second == "knee") ||
        (l.first == "knee" && l.second == "waist")) {
      return static_cast<int>(i);
    }
  }
  return 0;
}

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

double WrapPi(double a) {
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
              const std::vector<Eigen::Vector3d>& first_joint_axes)
      : reference_thigh_(reference_thigh),
        camera_(camera),
        options_(options),
        chain_(chain),
        seed_(seed),
        seed_normals_(seed_normals),
        K_(chain.num_links()),
        J_(chain.num_links() + 1),
        R_(tracks.num_frames()) {
    for (const std::string& joint : chain.joints) {
      markers_.push_back(tracks.Find(leg, joint));
    }
    det_.assign(static_cast<size_t>(R_) * J_, 0);
    pixels_.assign(static_cast<size_t>(R_) * J_,
                   Eigen::Vector2d::Constant(NAN));
    rays_.assign(static_cast<size_t>(R_) * J_, Eigen::Vector3d::Constant(NAN));
    std::vector<Eigen::Vector2d> detected;
    std::vector<size_t> index;
    for (int r = 0; r < R_; ++r) {
      for (int j = 0; j < J_; ++j) {
        const MarkerTrack* m = markers_[j];
        if (m->status[r] == MarkerStatus::kDetected &&
            m->pixel[r].allFinite()) {
          const size_t i = static_cast<size_t>(r) * J_ + j;
          det_[i] = 1;
          pixels_[i] = m->pixel[r];
          detected.push_back(m->pixel[r]);
          index.push_back(i);
        }
      }
    }
    const std::vector<Eigen::Vector2d> normalised =
        camera.NormalisedFromPixel(detected);
    for (size_t k = 0; k < index.size(); ++k) {
      rays_[index[k]] = RayFromNormalised(normalised[k]);
    }
    targets_.assign(R_, Eigen::Vector3d::Constant(NAN));
    axes_.assign(R_, Eigen::Vector3d::Constant(NAN));
    if (static_cast<int>(first_joint_targets.size()) == R_) {
      for (int r = 0; r < R_; ++r) {
        if (!Detected(r, 0)) targets_[r] = first_joint_targets[r];
      }
    }
    if (static_cast<int>(first_joint_axes.size()) == R_) {
      for (int r = 0; r < R_; ++r) {
        if (HasTarget(r)) axes_[r] = first_joint_axes[r];
      }
    }
    ClassifyRows();
  }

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
  double Fit(int first, int last, int grow_from) {
    const ChainRays rays = Rays(first, last);
    const ChainPixels pixels = Pixels(first, last);
    FitState state;
    std::vector<Candidate> starts;
    if (grow_from < 0) {
      state.genetic = Search(rays, first);
      const int genes = NumPlaneUnknowns(options_.constraint);
      auto plane_of = [&](const std::vector<double>& g) {
        Plane p;
        if (genes >= 1 && g.size() >= 1) p.nx = g[0];
        if (genes >= 2 && g.size() >= 2) p.ny = g[1];
        return p;
      };
      std::vector<Plane> seeds;
      auto add_seed = [&](const Plane& p) {
        for (const Plane& q : seeds) {
          if (AngleBetweenDeg(p, q) < 1.0) return;
        }
        seeds.push_back(p);
      };
      const bool searched = std::isfinite(state.genetic.best_cost);
      if (searched) {
        const Plane best = plane_of(state.genetic.best);
        add_seed(best);
        if (genes > 0) add_seed(best.Mirror());
        if (!state.genetic.second.empty()) {
          add_seed(plane_of(state.genetic.second));
        }
      }
      if (genes == 2) {
        for (const Eigen::Vector3d& n : SeedNormals(first, last)) {
          const Plane p = Plane::FromNormal(n);
          add_seed(p);
          add_seed(p.Mirror());
        }
      }
      // Continuity: the planes of the window before this one.
      const FitState* previous = nullptr;
      int previous_last = -1;
      for (const auto& [span, fit] : fits_) {
        if (span.first < first && span.second > previous_last) {
          previous = &fit;
          previous_last = span.second;
        }
      }
      if (previous && genes > 0) {
        for (const Candidate& c : previous->candidates) add_seed(c.model.plane);
      }
      if (seeds.empty()) seeds.push_back(Plane{});
      std::vector<int> rows(rows_.begin() + first, rows_.begin() + last + 1);
      for (const Plane& p : seeds) {
        Candidate c;
        const double scale = InitialScale(rows, p);
        if (BuildModel(rows, p, scale, nullptr, &c.model, &c.priors)) {
          starts.push_back(std::move(c));
        }
      }
    } else {
      const auto it = fits_.find({first, grow_from});
      if (it == fits_.end()) return kInf;
      state.genetic = it->second.genetic;
      std::vector<int> added(rows_.begin() + grow_from + 1,
                             rows_.begin() + last + 1);
      for (const Candidate& old : it->second.candidates) {
        Candidate c;
        ChainPriors extra_priors;
        ChainModel extra;
        if (!BuildModel(added, old.model.plane, old.model.reference_scale,
                        &old.model.lengths, &extra, &extra_priors)) {
          continue;
        }
        c.model = old.model;
        c.model.origin.insert(c.model.origin.end(), extra.origin.begin(),
                              extra.origin.end());
        c.model.angles.insert(c.model.angles.end(), extra.angles.begin(),
                              extra.angles.end());
        c.priors = old.priors;
        c.priors.first_joint_target.insert(
            c.priors.first_joint_target.end(),
            extra_priors.first_joint_target.begin(),
            extra_priors.first_joint_target.end());
        c.priors.first_joint_axis.insert(c.priors.first_joint_axis.end(),
                                         extra_priors.first_joint_axis.begin(),
                                         extra_priors.first_joint_axis.end());
        c.priors.angle_target.insert(c.priors.angle_target.end(),
                                     extra_priors.angle_target.begin(),
                                     extra_priors.angle_target.end());
        c.priors.angle_target_sd.insert(c.priors.angle_target_sd.end(),
                                        extra_priors.angle_target_sd.begin(),
                                        extra_priors.angle_target_sd.end());
        starts.push_back(std::move(c));
      }
    }
    std::vector<Candidate> refined;
    std::vector<int> window_rows(rows_.begin() + first,
                                 rows_.begin() + last + 1);
    for (Candidate& c : starts) {
      c.refine = RefineChain(pixels, camera_, options_.constraint,
                             options_.refine, &c.model, &c.priors);
      // Angles filled by interpolation: again from the refined angles of
      // the neighbouring frames (those solved from the lengths included).
      if (std::isfinite(c.refine.final_cost) &&
          RefreshFillTargets(window_rows, &c.model, &c.priors)) {
        c.refine = RefineChain(pixels, camera_, options_.constraint,
                               options_.refine, &c.model, &c.priors);
      }
      c.cost = c.refine.final_cost;
      if (std::isfinite(c.cost)) refined.push_back(std::move(c));
    }
    std::stable_sort(
        refined.begin(), refined.end(),
        [](const Candidate& a, const Candidate& b) { return a.cost < b.cost; });
    for (Candidate& c : refined) {
      if (state.candidates.empty() ||
          (state.candidates.size() == 1 &&
           AngleBetweenDeg(c.model.plane, state.candidates[0].model.plane) >
               options_.distinct_min_angle_deg)) {
        state.candidates.push_back(std::move(c));
      }
    }
    const double error = state.candidates.empty()
                             ? kInf
                             : state.candidates[0].refine.final_rms_px;
    // Fits of this window shorter than the one grown from are not needed.
    for (auto it = fits_.begin(); it != fits_.end();) {
      if (it->first.first == first && it->first.second < grow_from) {
        it = fits_.erase(it);
      } else {
        ++it;
      }
    }
    fits_[{first, last}] = std::move(state);
    return error;
  }

  // Refits the two halves of a window's chosen model; the angle between
  // the halves' normals (degrees) and their Gauss-Newton sds. False when the
  // window is too short to split.
  bool SplitHalves(int first, int last, const Candidate& chosen, double* angle,
                   double* sd_a, double* sd_b) const {
    const int F = last - first + 1;
    if (F < 2 * kMinHalfFrames) return false;
    const int mid = first + F / 2 - 1;
    double sd[2];
    Eigen::Vector3d normal[2];
    for (int h = 0; h < 2; ++h) {
      const int a = h == 0 ? first : mid + 1, b = h == 0 ? mid : last;
      const int o = a - first, n = b - a + 1;
      ChainModel m = chosen.model;
      m.origin.assign(chosen.model.origin.begin() + o,
                      chosen.model.origin.begin() + o + n);
      m.angles.assign(chosen.model.angles.begin() + o * K_,
                      chosen.model.angles.begin() + (o + n) * K_);
      ChainPriors p = chosen.priors;
      auto slice = [&](auto* v, int per) {
        if (v->empty()) return;
        v->assign(v->begin() + o * per, v->begin() + (o + n) * per);
      };
      slice(&p.first_joint_target, 1);
      slice(&p.first_joint_axis, 1);
      slice(&p.angle_target, K_);
      slice(&p.angle_target_sd, K_);
      const RefineSummary r = RefineChain(
          Pixels(a, b), camera_, options_.constraint, options_.refine, &m, &p);
      if (!std::isfinite(r.final_cost) || !std::isfinite(r.normal_sd_deg)) {
        return false;
      }
      sd[h] = r.normal_sd_deg;
      normal[h] = m.plane.UnitNormal();
    }
    *angle = AngleBetweenDeg(normal[0], normal[1]);
    *sd_a = sd[0];
    *sd_b = sd[1];
    return true;
  }

  // Refits a chosen window with joint offsets (RefineOptions::
  // joint_offsets) and keeps them when the Bayesian information criterion
  // prefers them: the chi-square drop (in units of the fit's residual
  // variance) beats K ln(residuals). True when kept.
  bool TryJointOffsets(int first, int last, Candidate* chosen) const {
    if (K_ < 1) return false;
    RefineOptions ro = options_.refine;
    ro.joint_offsets = true;
    Candidate c = *chosen;
    c.refine = RefineChain(Pixels(first, last), camera_, options_.constraint,
                           ro, &c.model, &c.priors);
    c.cost = c.refine.final_cost;
    const RefineSummary& r0 = chosen->refine;
    const int redundancy = r0.num_residuals - r0.num_parameters;
    if (!std::isfinite(c.cost) || redundancy <= 0 || !(r0.final_cost > 0.0)) {
      return false;
    }
    const double sigma2 = 2.0 * r0.final_cost / redundancy;
    const double chi2_drop = 2.0 * (r0.final_cost - c.cost) / sigma2;
    if (!(chi2_drop > K_ * std::log(std::max(r0.num_residuals, 2)))) {
      return false;
    }
    // Beyond the markers' anatomical range the offsets are trading with the
    // plane's tilt (offsets growing along the leg tilt it), not measuring.
    // A window with no first-joint targets has nothing but its own markers
    // to tell the two apart: a tighter bound (SolveOptions::
    // max_untied_joint_offset).
    bool tied = false;
    for (int r = first; r <= last && !tied; ++r) tied = HasTarget(rows_[r]);
    const double max_offset =
        (tied ? options_.max_joint_offset : options_.max_untied_joint_offset) *
        std::abs(c.model.lengths[0]);
    for (double o : c.model.offsets) {
      if (!(std::abs(o) <= max_offset)) return false;
    }
    *chosen = std::move(c);
    return true;
  }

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
  void ClassifyRows() {
    source_.assign(static_cast<size_t>(R_) * K_, LinkSource::kNone);
    data_rows_.assign(K_, {});
    for (int r = 0; r < R_; ++r) {
      for (int i = 0; i < K_; ++i) {
        if (Anchored(r, i) && Anchored(r, i + 1)) {
          Source(r, i) = LinkSource::kData;
          data_rows_[i].push_back(r);
        }
      }
    }
    rows_.clear();
    for (int r = 0; r < R_; ++r) {
      int anchored = 0;
      for (int j = 0; j < J_; ++j) anchored += Anchored(r, j);
      if (anchored < 2) continue;
      for (int h = 1; h < K_; ++h) {
        if (!Anchored(r, h) && Anchored(r, h - 1) && Anchored(r, h + 1)) {
          Source(r, h - 1) = Source(r, h) = LinkSource::kSolve;
        }
      }
      bool ok = true;
      for (int i = 0; i < K_; ++i) {
        if (Source(r, i) == LinkSource::kNone) {
          int p, n;
          if (FillRows(r, i, &p, &n)) {
            Source(r, i) = LinkSource::kFill;
          } else {
            ok = false;
          }
        }
      }
      if (ok) rows_.push_back(r);
    }
  }

  // Rows whose data give link i's angle for interpolation at row r: p <= r
  // <= n. False when the gap is too long to fill.
  bool FillRows(int r, int i, int* p, int* n) const {
    const std::vector<int>& d = data_rows_[i];
    const auto it = std::lower_bound(d.begin(), d.end(), r);
    *n = it != d.end() ? *it : -1;
    *p = it != d.begin() ? *(it - 1) : -1;
    if (*n == r) {
      *p = r;
      return true;
    }
    // Interpolation only: extrapolating a swinging link even by one frame
    // costs degrees.
    return *p >= 0 && *n >= 0 && *n - *p - 1 <= options_.max_fill_frames;
  }

  // In-plane position of an anchored joint on `plane` (frame pf, reference
  // scale s); false when not anchored or the ray misses the plane.
  bool InPlane(int row, int joint, const Plane& plane, const PlaneFrame& pf,
               double s, Eigen::Vector2d* p) const {
    if (Detected(row, joint)) {
      Eigen::Vector3d x;
      if (!IntersectRayPlane(plane, ray(row, joint), &x, 0.0)) return false;
      *p = pf.InPlaneFromCamera(x);
      return true;
    }
    if (joint == 0 && HasTarget(row)) {
      *p = pf.InPlaneFromCamera(s * targets_[row]);
      return true;
    }
    return false;
  }

  bool DataAngle(int row, int link, const Plane& plane, const PlaneFrame& pf,
                 double s, double* angle) const {
    Eigen::Vector2d a, b;
    if (!InPlane(row, link, plane, pf, s, &a) ||
        !InPlane(row, link + 1, plane, pf, s, &b)) {
      return false;
    }
    const Eigen::Vector2d d = b - a;
    *angle = std::atan2(d.y(), d.x());
    return true;
  }

  // Interpolated (or held) angle of link i at row r from the data rows.
  bool FillAngle(int r, int i, const Plane& plane, const PlaneFrame& pf,
                 double s, double* angle) const {
    int p, n;
    if (!FillRows(r, i, &p, &n)) return false;
    double ap = 0.0, an = 0.0;
    if (!DataAngle(p, i, plane, pf, s, &ap)) return false;
    if (!DataAngle(n, i, plane, pf, s, &an)) return false;
    if (n == p) {
      *angle = ap;
    } else {
      const double t = static_cast<double>(r - p) / (n - p);
      *angle = ap + t * WrapPi(an - ap);
    }
    return true;
  }

  // Link i's angle at row r beyond the end of its data rows (the clip's or
  // the run's), extrapolated linearly from the two nearest data rows when
  // they are at most 2 frames apart and r at most max_fill_frames beyond.
  // For angles the lengths also give (LinkSource::kSolve): next to a placed
  // waist their solution is all but undetermined in a nearly straight leg,
  // and nothing else constrains it there.
  bool ExtrapolateAngle(int r, int i, const Plane& plane, const PlaneFrame& pf,
                        double s, double* angle) const {
    const std::vector<int>& d = data_rows_[i];
    if (d.size() < 2) return false;
    int nearer, next;
    if (r > d.back()) {
      nearer = d[d.size() - 1], next = d[d.size() - 2];
    } else if (r < d.front()) {
      nearer = d[0], next = d[1];
    } else {
      return false;
    }
    if (std::abs(nearer - next) > 2 ||
        std::abs(r - nearer) > options_.max_fill_frames) {
      return false;
    }
    double a_near = 0.0, a_next = 0.0;
    if (!DataAngle(nearer, i, plane, pf, s, &a_near) ||
        !DataAngle(next, i, plane, pf, s, &a_next)) {
      return false;
    }
    *angle = a_near + static_cast<double>(r - nearer) / (nearer - next) *
                          WrapPi(a_near - a_next);
    return true;
  }

  // The reference scale (plane units per output unit of the targets) that
  // makes the first link's lengths most constant, starting from putting the
  // targets on the plane. 1 when the window has no targets.
  double InitialScale(const std::vector<int>& rows, const Plane& plane) const {
    std::vector<Eigen::Vector3d> targets;
    std::vector<Eigen::Vector2d> knees;
    std::vector<double> fixed;  // first-link lengths seen directly
    std::vector<double> on_plane;
    const PlaneFrame pf = PlaneFrame::Of(plane);
    const Eigen::Vector3d nu = plane.ScaledNormal();
    for (int r : rows) {
      Eigen::Vector2d k;
      const bool knee = InPlane(r, 1, plane, pf, 1.0, &k);
      if (HasTarget(r) && !Detected(r, 0)) {
        const double dot = nu.dot(targets_[r]);
        if (dot > 0.0) on_plane.push_back(1.0 / dot);
        if (knee) {
          targets.push_back(targets_[r]);
          knees.push_back(k);
        }
      } else if (knee && Detected(r, 0)) {
        Eigen::Vector2d w;
        if (InPlane(r, 0, plane, pf, 1.0, &w)) fixed.push_back((k - w).norm());
      }
    }
    if (on_plane.empty()) return 1.0;
    const double s0 = Median(on_plane);
    if (targets.size() < 3) return s0;
    std::vector<Eigen::Vector2d> in_plane(targets.size());
    for (size_t i = 0; i < targets.size(); ++i) {
      in_plane[i] = {pf.e1.dot(targets[i]), pf.e2.dot(targets[i])};
    }
    // In-plane position of s * target is s * (e1 . t, e2 . t) (the plane's
    // origin is along the normal).
    auto criterion = [&](double s) {
      double sum = 0.0, sum2 = 0.0;
      int n = 0;
      for (size_t i = 0; i < targets.size(); ++i) {
        const double d = (s * in_plane[i] - knees[i]).norm();
        sum += d, sum2 += d * d, ++n;
      }
      for (double d : fixed) sum += d, sum2 += d * d, ++n;
      const double mean = sum / n;
      return std::max(0.0, sum2 / n - mean * mean) / (mean * mean);
    };
    double best_s = s0, best = criterion(s0);
    constexpr int kSteps = 60;
    for (int i = 0; i <= kSteps; ++i) {
      const double s = s0 * std::exp(std::log(1.5) * (2.0 * i / kSteps - 1.0));
      const double c = criterion(s);
      if (c < best) best = c, best_s = s;
    }
    // Golden-section refinement around the best grid point.
    double a = best_s * std::exp(-2.0 * std::log(1.5) / kSteps);
    double b = best_s * std::exp(2.0 * std::log(1.5) / kSteps);
    const double g = 0.5 * (std::sqrt(5.0) - 1.0);
    double x1 = b - g * (b - a), x2 = a + g * (b - a);
    double f1 = criterion(x1), f2 = criterion(x2);
    for (int it = 0; it < 30; ++it) {
      if (f1 < f2) {
        b = x2, x2 = x1, f2 = f1, x1 = b - g * (b - a), f1 = criterion(x1);
      } else {
        a = x1, x1 = x2, f1 = f2, x2 = a + g * (b - a), f2 = criterion(x2);
      }
    }
    const double s = 0.5 * (a + b);
    return criterion(s) < best ? s : best_s;
  }

  // The model of `rows` on `plane`: anchored joints from their rays (or
  // targets), link lengths their means (or `lengths`), hidden joints from
  // the lengths or from interpolated angles, which also become priors.
  bool BuildModel(const std::vector<int>& rows, const Plane& plane, double s,
                  const std::vector<double>* lengths, ChainModel* model,
                  ChainPriors* priors) const {
    const PlaneFrame pf = PlaneFrame::Of(plane);
    const int F = static_cast<int>(rows.size());
    model->plane = plane;
    model->reference_scale = s;
    model->origin.assign(F, Eigen::Vector2d::Zero());
    model->angles.assign(static_cast<size_t>(F) * K_, 0.0);
    if (lengths) {
      model->lengths = *lengths;
    } else {
      model->lengths.assign(K_, 0.0);
      for (int i = 0; i < K_; ++i) {
        double sum = 0.0;
        int n = 0;
        auto add = [&](int r) {
          Eigen::Vector2d a, b;
          if (InPlane(r, i, plane, pf, s, &a) &&
              InPlane(r, i + 1, plane, pf, s, &b)) {
            sum += (b - a).norm();
            ++n;
          }
        };
        for (int r : rows) {
          if (Source(r, i) == LinkSource::kData) add(r);
        }
        if (n == 0) {
          for (int r : data_rows_[i]) add(r);
        }
        if (n == 0) return false;
        model->lengths[i] = sum / n;
      }
    }
    const std::vector<double>& L = model->lengths;
    priors->pixel_sd = options_.prior_pixel_sd;
    priors->angle_sd_rad = options_.fill_angle_sd_deg * M_PI / 180.0;
    priors->first_joint_sd = std::max(options_.pelvis_sd_thigh * L[0], 1e-6);
    priors->first_length_reference = reference_thigh_;
    priors->first_length_sd = options_.leg_length_sd;
    priors->first_joint_target.assign(F, Eigen::Vector3d::Constant(NAN));
    priors->first_joint_axis.assign(F, Eigen::Vector3d::Constant(NAN));
    priors->first_joint_axis_weight = options_.pelvis_axis_weight;
    priors->angle_target.assign(static_cast<size_t>(F) * K_, NAN);
    priors->angle_target_sd.assign(static_cast<size_t>(F) * K_, NAN);
    // The usual bend between consecutive links (for the two solutions
    // of a hidden middle joint), from every frame of the clip that sees it.
    std::vector<double> bend(std::max(K_ - 1, 0), 0.0);
    for (int r : data_rows_[0]) {
      for (int h = 1; h < K_; ++h) {
        double a0, a1;
        if (Source(r, h - 1) == LinkSource::kData &&
            Source(r, h) == LinkSource::kData &&
            DataAngle(r, h - 1, plane, pf, s, &a0) &&
            DataAngle(r, h, plane, pf, s, &a1)) {
          bend[h - 1] += WrapPi(a1 - a0);
        }
      }
    }
    std::vector<Eigen::Vector2d> pos(J_);
    std::vector<bool> has(J_);
    for (int f = 0; f < F; ++f) {
      const int r = rows[f];
      for (int j = 0; j < J_; ++j) {
        has[j] = InPlane(r, j, plane, pf, s, &pos[j]);
        if (Anchored(r, j) && !has[j]) return false;
      }
      if (!Detected(r, 0) && HasTarget(r)) {
        priors->first_joint_target[f] = targets_[r];
        priors->first_joint_axis[f] = axes_[r];
      }
      double* angle = &model->angles[static_cast<size_t>(f) * K_];
      double* target = &priors->angle_target[static_cast<size_t>(f) * K_];
      for (int i = 0; i < K_; ++i) {
        const LinkSource src = Source(r, i);
        if (src == LinkSource::kData) {
          const Eigen::Vector2d d = pos[i + 1] - pos[i];
          angle[i] = std::atan2(d.y(), d.x());
        } else if (src == LinkSource::kFill || src == LinkSource::kSolve) {
          double t;
          if (FillAngle(r, i, plane, pf, s, &t)) {
            target[i] = t;
            angle[i] = t;
            // The lengths give these angles: the prior only picks the
            // solution and steadies a nearly straight chain -- unless an
            // outer joint is only placed by the pelvis prior, whose error
            // a nearly straight chain magnifies many times.
            if (src == LinkSource::kSolve) {
              priors->angle_target_sd[static_cast<size_t>(f) * K_ + i] =
                  (Detected(r, 0) ? kSolvePriorFactor : kSolvePlacedFactor) *
                  priors->angle_sd_rad;
            }
          } else if (src == LinkSource::kFill) {
            return false;
          } else if (ExtrapolateAngle(r, i, plane, pf, s, &t)) {
            // Beyond the clip's (or the run's) end: the extrapolated angle,
            // weighted as an interpolated one. (Its sd growing by half an
            // sd per frame beyond measured worse: far knee non-planar 0 deg
            // 2.50 against 2.36 deg.)
            target[i] = t;
            priors->angle_target_sd[static_cast<size_t>(f) * K_ + i] =
                (Detected(r, 0) ? kSolvePriorFactor : kSolvePlacedFactor) *
                priors->angle_sd_rad;
          }
        } else {
          return false;
        }
      }
      for (int h = 1; h < K_; ++h) {
        if (Source(r, h) != LinkSource::kSolve || Anchored(r, h)) continue;
        // Two circles: the hidden joint h from joints h-1 and h+1.
        const Eigen::Vector2d a = pos[h - 1], b = pos[h + 1];
        const double d = (b - a).norm();
        const Eigen::Vector2d u =
            d > 0 ? Eigen::Vector2d((b - a) / d) : Eigen::Vector2d(1.0, 0.0);
        const double l1 = L[h - 1], l2 = L[h];
        const double along = d > 0 ? (l1 * l1 - l2 * l2 + d * d) / (2 * d) : 0;
        const double h2 = l1 * l1 - along * along;
        const Eigen::Vector2d perp(-u.y(), u.x());
        Eigen::Vector2d joint[2];
        const double off = h2 > 0 ? std::sqrt(h2) : 0.0;
        const double base = h2 > 0 ? along : l1;
        joint[0] = a + base * u + off * perp;
        joint[1] = a + base * u - off * perp;
        int pick = 0;
        if (std::isfinite(target[h - 1])) {
          double e[2];
          for (int k = 0; k < 2; ++k) {
            const Eigen::Vector2d v = joint[k] - a;
            e[k] = std::abs(WrapPi(std::atan2(v.y(), v.x()) - target[h - 1]));
          }
          pick = e[1] < e[0] ? 1 : 0;
        } else {
          double bk[2];
          for (int k = 0; k < 2; ++k) {
            const Eigen::Vector2d v0 = joint[k] - a, v1 = b - joint[k];
            bk[k] =
                WrapPi(std::atan2(v1.y(), v1.x()) - std::atan2(v0.y(), v0.x()));
          }
          pick = (bk[1] * bend[h - 1] > bk[0] * bend[h - 1]) ? 1 : 0;
        }
        const Eigen::Vector2d v0 = joint[pick] - a, v1 = b - joint[pick];
        angle[h - 1] = std::atan2(v0.y(), v0.x());
        angle[h] = std::atan2(v1.y(), v1.x());
      }
      int first = 0;
      while (first < J_ && !has[first]) ++first;
      if (first == J_) return false;
      Eigen::Vector2d origin = pos[first];
      for (int i = first - 1; i >= 0; --i) {
        origin -=
            L[i] * Eigen::Vector2d(std::cos(angle[i]), std::sin(angle[i]));
      }
      model->origin[f] = origin;
    }
    return true;
  }

  // Targets of the interpolated angles of `rows` from the model's angles
  // in the frames where data or the lengths give them: cubic through two
  // frames each side where there are, else linear. Sets the model's angle
  // to its target. The targets of angles solved from the lengths likewise,
  // from the data's frames only (the model's angle is kept); BuildModel
  // gave them linear ones. False when nothing is interpolated.
  bool RefreshFillTargets(const std::vector<int>& rows, ChainModel* model,
                          ChainPriors* priors) const {
    const int F = static_cast<int>(rows.size());
    bool any = false;
    std::vector<double> t, a;  // sample rows and unwrapped angles
    for (int pass = 0; pass < 2; ++pass)
      for (int i = 0; i < K_; ++i) {
        // Pass 0: interpolated angles, from the data and the lengths'
        // solutions. Pass 1: the targets of angles solved from the lengths,
        // from the data only.
        const LinkSource fill =
            pass == 0 ? LinkSource::kFill : LinkSource::kSolve;
        t.clear();
        a.clear();
        for (int f = 0; f < F; ++f) {
          const LinkSource src = Source(rows[f], i);
          if (src != LinkSource::kData &&
              (pass == 1 || src != LinkSource::kSolve))
            continue;
          double angle = model->angles[static_cast<size_t>(f) * K_ + i];
          if (!a.empty()) angle = a.back() + WrapPi(angle - a.back());
          t.push_back(rows[f]);
          a.push_back(angle);
        }
        for (int f = 0; f < F; ++f) {
          if (Source(rows[f], i) != fill) continue;
          const double r = rows[f];
          const int n = static_cast<int>(
              std::upper_bound(t.begin(), t.end(), r) - t.begin());
          const int p = n - 1;
          const int size = static_cast<int>(t.size());
          if (p < 0 || n >= size) {
            // Beyond the samples: a solved angle's extrapolated target (set
            // by BuildModel) from the two nearest samples.
            const size_t idx = static_cast<size_t>(f) * K_ + i;
            if (pass == 0 || size < 2 ||
                !std::isfinite(priors->angle_target[idx])) {
              continue;
            }
            const int a0 = p < 0 ? 0 : size - 1, a1 = p < 0 ? 1 : size - 2;
            if (std::abs(t[a0] - t[a1]) > 2 ||
                std::abs(r - t[a0]) > options_.max_fill_frames) {
              continue;
            }
            priors->angle_target[idx] =
                a[a0] + (r - t[a0]) / (t[a0] - t[a1]) * (a[a0] - a[a1]);
            any = true;
            continue;
          }
          if (t[n] - t[p] - 1 > options_.max_fill_frames) continue;
          // Samples: up to two each side.
          int lo = p, hi = n;
          if (lo > 0 && t[p] - t[p - 1] <= 2) --lo;
          if (hi + 1 < static_cast<int>(t.size()) && t[n + 1] - t[n] <= 2) ++hi;
          double value = 0.0;
          if (hi - lo + 1 == 4) {
            for (int k = lo; k <= hi; ++k) {
              double w = 1.0;
              for (int m = lo; m <= hi; ++m) {
                if (m != k) w *= (r - t[m]) / (t[k] - t[m]);
              }
              value += w * a[k];
            }
          } else {
            const double u = (r - t[p]) / (t[n] - t[p]);
            value = a[p] + u * (a[n] - a[p]);
          }
          priors->angle_target[static_cast<size_t>(f) * K_ + i] = value;
          if (pass == 0) model->angles[static_cast<size_t>(f) * K_ + i] = value;
          any = true;
        }
      }
    return any;
  }

  // Distinct seed normals of the rows [first, last] (at most 3).
  std::vector<Eigen::Vector3d> SeedNormals(int first, int last) const {
    std::vector<Eigen::Vector3d> out;
    if (static_cast<int>(seed_normals_.size()) != R_) return out;
    const int mid = (first + last) / 2;
    for (int i : {mid, first, last}) {
      const Eigen::Vector3d& n = seed_normals_[rows_[i]];
      if (!n.allFinite() || n.z() <= 0.0) continue;
      bool seen = false;
      for (const Eigen::Vector3d& m : out)
        seen = seen || AngleBetweenDeg(n, m) < 1.0;
      if (!seen) out.push_back(n);
    }
    return out;
  }

  GeneticSummary Search(const ChainRays& rays, int first) const {
    const LengthCriterionEvaluator xi2(rays, options_.min_ray_plane_angle_deg);
    const int genes = NumPlaneUnknowns(options_.constraint);
    const double beta = options_.beta;
    auto cost = [&](const double* g) {
      Plane p;
      if (genes >= 1) p.nx = g[0];
      if (genes >= 2) p.ny = g[1];
      return beta * xi2(p);  // + alpha * xi1, which is 0 on the plane
    };
    const double min_angle = options_.distinct_min_angle_deg;
    auto distinct = [&](const double* a, const double* b) {
      Plane pa, pb;
      if (genes >= 1) pa.nx = a[0], pb.nx = b[0];
      if (genes >= 2) pa.ny = a[1], pb.ny = b[1];
      return AngleBetweenDeg(pa, pb) > min_angle;
    };
    return RunGenetic(cost, genes, options_.genetic,
                      MixSeed(seed_, static_cast<uint64_t>(first)), distinct);
  }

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

// Chooses one of each window's (<= 2) candidates: the negative
// log-likelihood of its cost relative to the window's best plus a Gaussian
// continuity prior on the change of the normal between neighbours.
std::vector<int> ChooseCandidates(const std::vector<const FitState*>& fits,
                                  const SolveOptions& options) {
  const int W = static_cast<int>(fits.size());
  std::vector<std::array<double, 2>> unary(W), total(W);
  std::vector<std::array<int, 2>> from(W);
  // Rigid links: the ratio of each link to the first is the same in every
  // window. Its reference: the frame-weighted median over the windows' best
  // candidates.
  const int K = [&] {
    for (const FitState* f : fits) {
      if (f && !f->candidates.empty())
        return f->candidates[0].model.num_links();
    }
    return 0;
  }();
  std::vector<double> reference(K, NAN);
  for (int i = 1; i < K; ++i) {
    std::vector<std::pair<double, int>> ratios;
    int total_frames = 0;
    for (const FitState* f : fits) {
      if (!f || f->candidates.empty()) continue;
      const ChainModel& m = f->candidates[0].model;
      ratios.push_back(
          {std::log(m.LinkLength(i) / m.LinkLength(0)), m.num_frames()});
      total_frames += m.num_frames();
    }
    std::sort(ratios.begin(), ratios.end());
    int seen = 0;
    for (const auto& [r, n] : ratios) {
      seen += n;
      if (2 * seen >= total_frames) {
        reference[i] = r;
        break;
      }
    }
  }
  auto ratio_cost = [&](const ChainModel& m) {
    double c = 0.0;
    for (int i = 1; i < K && W > 1; ++i) {
      const double e =
          (std::log(m.LinkLength(i) / m.LinkLength(0)) - reference[i]) /
          options.length_ratio_sd;
      if (std::isfinite(e)) c += 0.5 * e * e;
    }
    return c;
  };
  for (int w = 0; w < W; ++w) {
    unary[w] = {kInf, kInf};
    if (!fits[w] || fits[w]->candidates.empty()) {
      unary[w][0] = 0.0;
      continue;
    }
    const auto& c = fits[w]->candidates;
    const double best = c[0].cost;
    const int redundancy =
        c[0].refine.num_residuals - c[0].refine.num_parameters;
    const double sigma2 = std::max(2.0 * best / std::max(redundancy, 1), 1e-24);
    for (size_t i = 0; i < c.size(); ++i) {
      unary[w][i] = (c[i].cost - best) / sigma2 + ratio_cost(c[i].model);
    }
  }
  auto has = [&](int w) { return fits[w] && !fits[w]->candidates.empty(); };
  auto normal = [&](int w, int i) {
    return fits[w]->candidates[i].model.plane.UnitNormal();
  };
  auto pair_cost = [&](int w, int i, int j) {
    if (!has(w - 1) || !has(w)) return 0.0;
    const double a = AngleBetweenDeg(normal(w - 1, i), normal(w, j)) /
                     options.continuity_sd_deg;
    return 0.5 * a * a;
  };
  for (int w = 0; w < W; ++w) {
    for (int j = 0; j < 2; ++j) {
      if (w == 0) {
        total[w][j] = unary[w][j];
        from[w][j] = 0;
        continue;
      }
      total[w][j] = kInf;
      from[w][j] = 0;
      if (!std::isfinite(unary[w][j])) continue;
      for (int i = 0; i < 2; ++i) {
        if (!std::isfinite(total[w - 1][i])) continue;
        const double t = total[w - 1][i] + pair_cost(w, i, j) + unary[w][j];
        if (t < total[w][j]) {
          total[w][j] = t;
          from[w][j] = i;
        }
      }
    }
  }
  std::vector<int> choice(W, 0);
  if (W == 0) return choice;
  choice[W - 1] = total[W - 1][1] < total[W - 1][0] ? 1 : 0;
  for (int w = W - 1; w > 0; --w) choice[w - 1] = from[w][choice[w]];
  return choice;
}

// Row -> window index (into `windows`) for one chain: the first window
// covering the row, else the nearest within max_gap rows, else -1.
std::vector<int> AssignRows(const std::vector<ChainWindow>& windows,
                            const std::vector<int>& fitted, int num_rows,
                            int max_gap, bool all_mode) {
  std::vector<int> owner(num_rows, -1);
  for (int r = 0; r < num_rows; ++r) {
    int best = -1, best_distance = std::numeric_limits<int>::max();
    for (size_t w = 0; w < windows.size(); ++w) {
      const int a = fitted[windows[w].first], b = fitted[windows[w].last];
      if (r >= a && r <= b) {
        best = static_cast<int>(w);
        best_distance = 0;
        break;
      }
      const int distance = r < a ? a - r : r - b;
      if (distance < best_distance) {
        best_distance = distance;
        best = static_cast<int>(w);
      }
    }
    if (best >= 0 && (all_mode || best_distance <= max_gap)) owner[r] = best;
  }
  return owner;
}

// Least-squares scales s_w so that s_w L_w,i agree across windows, then the
// thigh link's frame-weighted mean is 1.
void ChainScales(std::vector<ChainWindow>* windows, int thigh) {
  const int W = static_cast<int>(windows->size());
  if (W == 0) return;
  const int K = windows->front().chosen.model.num_links();
  std::vector<double> mean(K, 1.0);
  for (ChainWindow& w : *windows) {
    w.scale = 1.0 / w.chosen.model.LinkLength(thigh);
  }
  for (int iteration = 0; iteration < 10; ++iteration) {
    double weight = 0.0;
    std::fill(mean.begin(), mean.end(), 0.0);
    for (const ChainWindow& w : *windows) {
      const double n = w.last - w.first + 1;
      weight += n;
      for (int i = 0; i < K; ++i) {
        mean[i] += n * w.scale * w.chosen.model.LinkLength(i);
      }
    }
    for (int i = 0; i < K; ++i) mean[i] /= weight;
    const double t = mean[thigh];
    for (int i = 0; i < K; ++i) mean[i] /= t;
    for (ChainWindow& w : *windows) {
      double num = 0.0, den = 0.0;
      for (int i = 0; i < K; ++i) {
        const double q = w.chosen.model.LinkLength(i) / mean[i];
        num += q;
        den += q * q;
      }
      w.scale = num / den;
    }
  }
  // Exact normalisation: the thigh's frame-weighted mean is 1.
  double weight = 0.0, thigh_mean = 0.0;
  for (const ChainWindow& w : *windows) {
    const double n = w.last - w.first + 1;
    weight += n;
    thigh_mean += n * w.scale * w.chosen.model.LinkLength(thigh);
  }
  thigh_mean /= weight;
  for (ChainWindow& w : *windows) w.scale /= thigh_mean;
}

// 3D point (plane units, unscaled) of `joint` of the chain in `row` from
// window `w`; source set accordingly; false when there is none. A detected
// marker (or, outside the fitted rows, a predicted one) is where its ray
// meets its joint's (offset) plane -- the paper's reconstruction, which
// keeps what the marker measured, skin motion included; with
// `measured_on_rays` false a fitted row's detected marker is the rigid
// model's point instead. Hidden markers of fitted rows are the model's.
bool ChainPoint(const ChainSolver& solver, const Camera& camera,
                const ChainWindow& w, int row, int joint, bool measured_on_rays,
                Eigen::Vector3d* point, PointSource* source) {
  const int f = solver.FittedIndex(w.first, w.last, row);
  const bool detected = solver.Detected(row, joint);
  const auto model_point = [&] {
    *point = w.chosen.model.Points(f)[joint];
    *source = detected ? PointSource::kMeasured : PointSource::kModel;
    return true;
  };
  if (f >= 0 && (!detected || !measured_on_rays)) return model_point();
  const MarkerTrack* m = solver.markers()[joint];
  const MarkerStatus status = m->status[row];
  if (status == MarkerStatus::kLost || !m->pixel[row].allFinite()) {
    return false;
  }
  const Eigen::Vector3d ray =
      RayFromNormalised(camera.NormalisedFromPixel(m->pixel[row]));
  const Plane& plane = w.chosen.model.plane;
  if (!IntersectRayPlane(plane, ray, point, 0.0)) {
    return f >= 0 ? model_point() : false;
  }
  // On the joint's own (offset) plane.
  *point *= 1.0 + w.chosen.model.Offset(joint) / plane.Distance();
  *source = status == MarkerStatus::kDetected ? PointSource::kMeasured
                                              : PointSource::kModel;
  return true;
}

}  // namespace

const char* ToString(LegModel model) {
  switch (model) {
    case LegModel::kTwoLink:
      return "two-link";
    case LegModel::kSingleLink:
      return "single-link";
    case LegModel::kPerFramePlane:
      return "per-frame-plane";
  }
  return "?";
}

LegModel LegModelFromString(const std::string& name) {
  if (name == "two-link") return LegModel::kTwoLink;
  if (name == "single-link") return LegModel::kSingleLink;
  if (name == "per-frame-plane") return LegModel::kPerFramePlane;
  throw InputError("unknown model '" + name +
                   "' (two-link|single-link|per-frame-plane)");
}

const char* ToString(WindowMode mode) {
  return mode == WindowMode::kAll ? "all" : "auto";
}

WindowMode WindowModeFromString(const std::string& name) {
  if (name == "all") return WindowMode::kAll;
  if (name == "auto") return WindowMode::kAuto;
  throw InputError("unknown window mode '" + name + "' (all|auto)");
}

std::vector<std::pair<std::string, std::string>> ParseLinks(
    const std::string& text) {
  std::vector<std::pair<std::string, std::string>> links;
  std::stringstream s(text);
  std::string item;
  while (std::getline(s, item, ',')) {
    const size_t dash = item.find('-');
    const std::string a = item.substr(0, dash);
    const std::string b =
        dash == std::string::npos ? std::string() : item.substr(dash + 1);
    if (a.empty() || b.empty() || b.find('-') != std::string::npos || a == b) {
      throw InputError("links '" + text + "': '" + item +
                       "' is not JOINT-JOINT (e.g. waist-knee,knee-ankle)");
    }
    links.emplace_back(a, b);
  }
  if (links.empty()) {
    throw InputError("links '" + text + "': no link (e.g. waist-knee)");
  }
  return links;
}

std::string FormatLinks(
    const std::vector<std::pair<std::string, std::string>>& links) {
  std::string text;
  for (size_t i = 0; i < links.size(); ++i) {
    text += (i ? "," : "") + links[i].first + "-" + links[i].second;
  }
  return text;
}

void SolveOptions::Check() const {
  if (model == LegModel::kPerFramePlane) {
    Bad("model", ToString(model),
        "not implemented (use two-link or single-link)");
  }
  clip.Check();
  if (links.empty()) Bad("links", "(none)", "needs at least one link");
  std::set<std::pair<std::string, std::string>> seen;
  for (const auto& l : links) {
    if (l.first.empty() || l.second.empty() || l.first == l.second) {
      Bad("links", FormatLinks(links), "each link needs two different joints");
    }
    auto key = std::minmax(l.first, l.second);
    if (!seen.insert(key).second) {
      Bad("links", FormatLinks(links),
          "link " + l.first + "-" + l.second + " is given twice");
    }
  }
  if (model == LegModel::kTwoLink && links.size() > 3) {
    Bad("links", FormatLinks(links), "two-link supports chains of 1-3 links");
  }
  if (model == LegModel::kTwoLink) BuildChains(*this);  // throws if no chain
  if (!(alpha >= 0.0) || !std::isfinite(alpha))
    Bad("alpha", alpha, "must be >= 0");
  if (!(beta > 0.0) || !std::isfinite(beta)) Bad("beta", beta, "must be > 0");
  if (!(min_ray_plane_angle_deg >= 0.0 && min_ray_plane_angle_deg < 45.0)) {
    Bad("min_ray_plane_angle_deg", min_ray_plane_angle_deg,
        "must be in [0, 45) degrees");
  }
  if (!(distinct_min_angle_deg > 0.0 && distinct_min_angle_deg <= 90.0)) {
    Bad("distinct_min_angle_deg", distinct_min_angle_deg,
        "must be in (0, 90] degrees");
  }
  if (!(continuity_sd_deg > 0.0) || !std::isfinite(continuity_sd_deg)) {
    Bad("continuity_sd_deg", continuity_sd_deg, "must be > 0 degrees");
  }
  if (!(known_thigh_length_m >= 0.0) || !std::isfinite(known_thigh_length_m)) {
    Bad("known_thigh_length_m", known_thigh_length_m,
        "must be >= 0 metres (0 = unknown)");
  }
  if (max_fill_frames < 0) {
    Bad("max_fill_frames", max_fill_frames, "must be >= 0 frames");
  }
  if (!(fill_angle_sd_deg > 0.0) || !std::isfinite(fill_angle_sd_deg)) {
    Bad("fill_angle_sd_deg", fill_angle_sd_deg, "must be > 0 degrees");
  }
  if (!(pelvis_axis_weight >= 0.0 && pelvis_axis_weight <= 1.0)) {
    Bad("pelvis_axis_weight", pelvis_axis_weight, "must be in [0, 1]");
  }
  if (!(max_joint_offset > 0.0) || !std::isfinite(max_joint_offset)) {
    Bad("max_joint_offset", max_joint_offset,
        "must be > 0 (first-link lengths)");
  }
  if (!(max_untied_joint_offset > 0.0) ||
      !std::isfinite(max_untied_joint_offset)) {
    Bad("max_untied_joint_offset", max_untied_joint_offset,
        "must be > 0 (first-link lengths)");
  }
  if (!(pelvis_sd_thigh > 0.0) || !std::isfinite(pelvis_sd_thigh)) {
    Bad("pelvis_sd_thigh", pelvis_sd_thigh, "must be > 0 thigh lengths");
  }
  if (!(length_ratio_sd > 0.0) || !std::isfinite(length_ratio_sd)) {
    Bad("length_ratio_sd", length_ratio_sd, "must be > 0");
  }
  if (!(leg_length_sd > 0.0) || !std::isfinite(leg_length_sd)) {
    Bad("leg_length_sd", leg_length_sd, "must be > 0 (relative)");
  }
  if (!(prior_pixel_sd > 0.0) || !std::isfinite(prior_pixel_sd)) {
    Bad("prior_pixel_sd", prior_pixel_sd, "must be > 0 pixels");
  }
  genetic.Check();
  refine.Check();
  window.Check();
}

namespace {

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
};

// Per window of `leg`: the normal of the least-squares plane through the
// window's reconstructed joints (all of the leg's joints in the rows the
// window covers), signed like the window's normal; the window's own normal
// where fewer than 3 rows. With joint offsets this is the plane the points
// lie in: offsets that grow along the leg are a tilt of the fitted plane,
// which the normal of the window's model alone does not show.
std::vector<Eigen::Vector3d> PointPlaneNormals(const LegSolution& leg) {
  std::vector<Eigen::Vector3d> out;
  for (size_t w = 0; w < leg.windows.size(); ++w) {
    std::vector<Eigen::Vector3d> points;
    std::set<int> rows;
    for (const auto& [name, t] : leg.joints) {
      for (size_t r = 0; r < t.window.size(); ++r) {
        if (t.window[r] == static_cast<int>(w) && t.camera[r].allFinite()) {
          points.push_back(t.camera[r]);
          rows.insert(static_cast<int>(r));
        }
      }
    }
    const Eigen::Vector3d own = leg.windows[w].normal;
    if (rows.size() < 3) {
      out.push_back(own);
      continue;
    }
    Eigen::Vector3d n = FitPlane(points).normal;
    if (n.dot(own) < 0.0) n = -n;
    out.push_back(n);
  }
  return out;
}

// Solves every chain of one leg. `waist_targets` / `seed_normals` (per row;
// may be empty) come from an already solved leg.
LegSolution SolveLeg(const LegContext& ctx, const std::string& leg,
                     const std::vector<Eigen::Vector3d>& waist_targets,
                     double reference_thigh,
                     const std::vector<Eigen::Vector3d>& seed_normals,
                     const std::vector<Eigen::Vector3d>& waist_axes) {
  const Tracks2D& tracks = ctx.tracks;
  const SolveOptions& options = ctx.options;
  const int R = tracks.num_frames();
  LegSolution out_leg;
  for (const std::string& j : ctx.joints) {
    JointTrajectory t;
    t.leg = leg;
    t.joint = j;
    t.camera.assign(R, Eigen::Vector3d::Constant(NAN));
    t.window.assign(R, -1);
    t.source.assign(R, PointSource::kMissing);
    out_leg.joints[j] = std::move(t);
  }
  std::set<std::string> placed;  // joints written by earlier chains
  for (int ci : ctx.chain_order) {
    const Chain& chain = ctx.chains[ci];
    const int K = chain.num_links();
    const uint64_t seed = MixSeed(
        options.seed, HashString(leg) ^ (static_cast<uint64_t>(ci) << 40));
    const bool targets = options.pelvis_prior && chain.joints[0] == "waist";
    static const std::vector<Eigen::Vector3d> kNone;
    ChainSolver solver(tracks, ctx.camera, options, leg, chain, seed,
                       targets ? waist_targets : kNone,
                       targets ? reference_thigh : 0.0, seed_normals,
                       targets ? waist_axes : kNone);
    const int M = static_cast<int>(solver.rows().size());
    const int need = MinFramesForUniqueSolution(K, options.constraint);
    // Frames fitted need two anchored joints; the search needs a link seen
    // whole in some of them.
    int seen_links = 0;
    for (int r : solver.rows()) {
      for (int j = 0; j < K; ++j) {
        seen_links += solver.Detected(r, j) && solver.Detected(r, j + 1);
      }
    }
    if (M < need || seen_links < 2) {
      std::ostringstream s;
      s << "leg '" << leg << "', " << chain.Name() << ": " << M << " frame"
        << (M == 1 ? "" : "s") << " with enough markers detected; the "
        << ToString(options.model) << " model needs at least " << need
        << " (paper Table 1)";
      ctx.too_few->push_back(s.str());
      continue;
    }
    // Spans (indices into fitted rows).
    std::vector<WindowSpan> spans;
    if (options.window_mode == WindowMode::kAll) {
      const double e = solver.Fit(0, M - 1, -1);
      spans.push_back({0, M - 1, e});
    } else {
      const int min_frames = std::max(options.window.min_frames, need);
      int run_start = 0;
      for (int i = 1; i <= M; ++i) {
        const bool end = i == M || solver.rows()[i] - solver.rows()[i - 1] - 1 >
                                       options.window.max_gap_frames;
        if (!end) continue;
        const int n = i - run_start;
        if (n < need) {
          Warn("leg '" + leg + "', " + chain.Name() + ": " + std::to_string(n) +
               " frames from frame " +
               std::to_string(tracks.frame[solver.rows()[run_start]]) +
               " between gaps are too few to solve: left missing");
        } else {
          const int offset = run_start;
          auto fit = [&](int first, int last, int grow_from) {
            return solver.Fit(offset + first, offset + last,
                              grow_from < 0 ? -1 : offset + grow_from);
          };
          for (WindowSpan s : SegmentVirtualPlanes(n, std::min(min_frames, n),
                                                   options.window, fit)) {
            s.first += offset;
            s.last += offset;
            spans.push_back(s);
          }
        }
        run_start = i;
      }
    }
    // Mirror choice.
    std::vector<const FitState*> fits;
    for (const WindowSpan& s : spans)
      fits.push_back(solver.Find(s.first, s.last));
    const std::vector<int> choice = ChooseCandidates(fits, options);
    std::vector<ChainWindow> windows;
    for (size_t w = 0; w < spans.size(); ++w) {
      const FitState* f = fits[w];
      if (!f || f->candidates.empty()) {
        Warn("leg '" + leg + "', " + chain.Name() + ": no feasible plane " +
             "for frames " +
             std::to_string(tracks.frame[solver.rows()[spans[w].first]]) + "-" +
             std::to_string(tracks.frame[solver.rows()[spans[w].last]]) +
             ": left missing");
        continue;
      }
      ChainWindow cw;
      cw.first = spans[w].first;
      cw.last = spans[w].last;
      cw.genetic = f->genetic;
      const int c = std::min<int>(choice[w], int(f->candidates.size()) - 1);
      cw.chosen = f->candidates[c];
      if (f->candidates.size() > 1) {
        cw.has_alternative = true;
        cw.alternative = f->candidates[1 - c];
        cw.margin =
            cw.chosen.cost > 0.0 ? cw.alternative.cost / cw.chosen.cost : kInf;
      }
      if (options.joint_offsets) {
        solver.TryJointOffsets(cw.first, cw.last, &cw.chosen);
      }
      windows.push_back(std::move(cw));
    }
    if (windows.empty()) continue;
    // Chain link index of the thigh (or of the link the scale hangs on).
    int thigh = 0;
    for (int i = 0; i < K; ++i) {
      if (chain.option_link[i] == ctx.thigh_option) thigh = i;
    }
    const std::vector<int> owner =
        AssignRows(windows, solver.rows(), R, options.window.max_gap_frames,
                   options.window_mode == WindowMode::kAll);
    for (int r = 0; r < R; ++r) {
      if (owner[r] >= 0) windows[owner[r]].rows.push_back(r);
    }
    // Scale: the thigh chain by link-length consistency; any other chain
    // (single-link) by the depth of a joint it shares with placed chains.
    const bool has_thigh =
        std::find(chain.option_link.begin(), chain.option_link.end(),
                  ctx.thigh_option) != chain.option_link.end();
    std::string shared;
    for (const std::string& j : chain.joints) {
      if (placed.count(j)) shared = j;
    }
    if (has_thigh || shared.empty()) {
      ChainScales(&windows, thigh);
    } else {
      const int sj = static_cast<int>(
          std::find(chain.joints.begin(), chain.joints.end(), shared) -
          chain.joints.begin());
      std::vector<double> fallback;
      for (ChainWindow& w : windows) {
        std::vector<double> ratios;
        for (int r : w.rows) {
          const Eigen::Vector3d& placed_point =
              out_leg.joints[shared].camera[r];
          if (!placed_point.allFinite()) continue;
          Eigen::Vector3d p;
          PointSource src;
          if (ChainPoint(solver, ctx.camera, w, r, sj,
                         ctx.options.measured_on_rays, &p, &src) &&
              p.z() > 0) {
            ratios.push_back(placed_point.z() / (ctx.unit_factor * p.z()));
          }
        }
        w.scale = Median(ratios);
        if (std::isfinite(w.scale)) {
          fallback.push_back(w.scale * w.chosen.model.LinkLength(0));
        }
      }
      const double length = fallback.empty() ? 1.0 : Median(fallback);
      for (ChainWindow& w : windows) {
        if (!std::isfinite(w.scale)) {
          w.scale = length / w.chosen.model.LinkLength(0);
        }
      }
    }
    // Output.
    for (ChainWindow& w : windows) {
      WindowSolution s;
      s.leg = leg;
      s.window = static_cast<int>(out_leg.windows.size());
      s.chain = chain.Name();
      const int fit_first = solver.rows()[w.first];
      const int fit_last = solver.rows()[w.last];
      s.first_frame =
          w.rows.empty() ? fit_first : std::min(fit_first, w.rows.front());
      s.last_frame =
          w.rows.empty() ? fit_last : std::max(fit_last, w.rows.back());
      s.first_frame_number = tracks.frame[s.first_frame];
      s.last_frame_number = tracks.frame[s.last_frame];
      s.num_frames = w.last - w.first + 1;
      s.num_frames_all_detected = solver.NumFullyDetected(w.first, w.last);
      const Plane& plane = w.chosen.model.plane;
      s.normal = plane.UnitNormal();
      s.scale = w.scale * ctx.unit_factor;
      s.d = s.scale * plane.Distance();
      s.cost = w.chosen.cost;
      s.xi = solver.Xi(solver.Rays(w.first, w.last), plane);
      s.rms_px = w.chosen.refine.final_rms_px;
      s.normal_sd_deg = w.chosen.refine.normal_sd_deg;
      s.normal_sd_noise_deg = w.chosen.refine.normal_sd_deg;
      // Honest uncertainty: the Gauss-Newton sd covers image noise only; a
      // leg that leaves its plane turns the halves' normals apart by more
      // than their noise explains, and the excess counts too.
      double change, sd_a, sd_b;
      if (std::isfinite(s.normal_sd_deg) &&
          solver.SplitHalves(w.first, w.last, w.chosen, &change, &sd_a,
                             &sd_b)) {
        s.normal_change_deg = change;
        const double excess = change * change - sd_a * sd_a - sd_b * sd_b;
        s.normal_sd_deg = std::sqrt(s.normal_sd_deg * s.normal_sd_deg +
                                    0.25 * std::max(0.0, excess));
      }
      s.ambiguity_margin = w.margin;
      if (w.has_alternative) {
        s.alternative_normal = w.alternative.model.plane.UnitNormal();
      }
      s.genetic = w.genetic;
      s.refine = w.chosen.refine;
      for (int i = 0; i < K; ++i) {
        s.link_lengths.push_back(w.chosen.model.LinkLength(i) * s.scale);
        s.joint_offsets.push_back(w.chosen.model.Offset(i + 1) * s.scale);
      }
      Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
      int points = 0;
      for (int r : w.rows) {
        for (int j = 0; j <= K; ++j) {
          const std::string& name = chain.joints[j];
          if (placed.count(name)) continue;
          Eigen::Vector3d p;
          PointSource src;
          if (!ChainPoint(solver, ctx.camera, w, r, j,
                          ctx.options.measured_on_rays, &p, &src))
            continue;
          JointTrajectory& t = out_leg.joints[name];
          t.camera[r] = p * s.scale;
          t.source[r] = src;
          t.window[r] = s.window;
          centroid += p, ++points;
        }
      }
      if (points > 0 && centroid.norm() > 0) {
        s.view_angle_deg = AngleBetweenDeg(s.normal, centroid);
        s.view_angle_deg = std::min(s.view_angle_deg, 180.0 - s.view_angle_deg);
      }
      out_leg.windows.push_back(std::move(s));
    }
    for (const std::string& j : chain.joints) placed.insert(j);
  }
  return out_leg;
}

}  // namespace

SolveResult SolveTracks(const Tracks2D& tracks, const Camera& camera,
                        const SolveOptions& options) {
  const auto start_time = std::chrono::steady_clock::now();
  options.Check();
  camera.Check("camera");
  const std::vector<Chain> chains = BuildChains(options);
  std::vector<std::string> joints;  // output order
  for (const Chain& c : chains) {
    for (const std::string& j : c.joints) {
      if (std::find(joints.begin(), joints.end(), j) == joints.end()) {
        joints.push_back(j);
      }
    }
  }
  // Legs having every joint.
  std::vector<std::string> legs, skipped;
  std::string present;
  for (const std::string& leg : tracks.Legs()) {
    std::string missing;
    for (const std::string& j : joints) {
      if (!tracks.Find(leg, j)) missing += (missing.empty() ? "" : ",") + j;
    }
    if (missing.empty()) {
      legs.push_back(leg);
    } else {
      skipped.push_back("leg '" + leg + "' has no marker " + missing +
                        ": not solved");
    }
    std::string leg_joints;
    for (const MarkerTrack& m : tracks.markers) {
      if (m.leg == leg) leg_joints += (leg_joints.empty() ? "" : ",") + m.joint;
    }
    present += (present.empty() ? "" : "; ") + leg + ": " + leg_joints;
  }
  if (legs.empty()) {
    throw InputError("no leg has the joints of links " +
                     FormatLinks(options.links) + " (tracks have " + present +
                     "; set --links)");
  }
  for (const std::string& w : skipped) Warn(w);

  std::vector<std::string> too_few;  // chains with too few frames
  LegContext ctx{tracks, camera, options, chains, joints, {}, 0, 1.0, &too_few};
  ctx.thigh_option = ThighLink(options);
  ctx.unit_factor =
      options.known_thigh_length_m > 0.0 ? options.known_thigh_length_m : 1.0;
  // Single-link: the chain holding the thigh first (it sets the scale).
  ctx.chain_order.resize(chains.size());
  for (size_t i = 0; i < chains.size(); ++i) ctx.chain_order[i] = int(i);
  std::stable_partition(
      ctx.chain_order.begin(), ctx.chain_order.end(), [&](int c) {
        const auto& ol = chains[c].option_link;
        return std::find(ol.begin(), ol.end(), ctx.thigh_option) != ol.end();
      });
  const int R = tracks.num_frames();

  // The leg whose waist is detected most often is solved first; a hidden
  // waist of another leg is then placed by it (the pelvis prior) and its
  // planes seed the other's search.
  const bool has_waist =
      std::find(joints.begin(), joints.end(), "waist") != joints.end();
  std::vector<int> order(legs.size());
  for (size_t i = 0; i < legs.size(); ++i) order[i] = int(i);
  if (has_waist) {
    std::vector<int> seen(legs.size(), 0);
    for (size_t i = 0; i < legs.size(); ++i) {
      const MarkerTrack* m = tracks.Find(legs[i], "waist");
      for (int r = 0; r < R; ++r) {
        seen[i] +=
            m->status[r] == MarkerStatus::kDetected && m->pixel[r].allFinite();
      }
    }
    std::stable_sort(order.begin(), order.end(),
                     [&](int a, int b) { return seen[a] > seen[b]; });
  }
  std::vector<LegSolution> solutions(legs.size());
  std::vector<Eigen::Vector3d> waist_targets, seed_normals, waist_axes;
  double reference_thigh = 0.0;
  for (size_t k = 0; k < order.size(); ++k) {
    const int i = order[k];
    solutions[i] = SolveLeg(ctx, legs[i], waist_targets,
                            options.equal_legs ? reference_thigh : 0.0,
                            seed_normals, waist_axes);
    if (k == 0 && solutions[i].solved() && has_waist) {
      double sum = 0.0, weight = 0.0;
      for (const WindowSolution& w : solutions[i].windows) {
        if (w.chain.rfind("waist-knee", 0) != 0) continue;
        sum += w.num_frames * w.link_lengths[0];
        weight += w.num_frames;
      }
      reference_thigh = weight > 0.0 ? sum / weight : 0.0;
      const JointTrajectory& waist = solutions[i].joints.at("waist");
      waist_targets.assign(R, Eigen::Vector3d::Constant(NAN));
      seed_normals.assign(R, Eigen::Vector3d::Constant(NAN));
      for (int r = 0; r < R; ++r) {
        if (waist.source[r] == PointSource::kMeasured) {
          waist_targets[r] = waist.camera[r];
        }
        if (waist.window[r] >= 0) {
          seed_normals[r] = solutions[i].windows[waist.window[r]].normal;
        }
      }
      // The pelvis's lateral axis: from the first leg's plane (the plane of
      // its reconstructed points) and the other leg's own normal.
      if (options.pelvis_axis_weight > 0.0) {
        const std::vector<Eigen::Vector3d> normals =
            PointPlaneNormals(solutions[i]);
        waist_axes.assign(R, Eigen::Vector3d::Constant(NAN));
        for (int r = 0; r < R; ++r) {
          if (waist.window[r] >= 0) waist_axes[r] = normals[waist.window[r]];
        }
      }
    }
  }

  SolveResult result;
  Trajectories3D& traj = result.trajectories;
  traj.frame = tracks.frame;
  traj.time_s = tracks.time_s;
  traj.unit = options.known_thigh_length_m > 0.0 ? "m" : "thigh";
  for (size_t i = 0; i < legs.size(); ++i) {
    const int offset = static_cast<int>(result.windows.size());
    for (WindowSolution& w : solutions[i].windows) {
      w.window += offset;
      result.windows.push_back(std::move(w));
    }
    for (const std::string& j : joints) {
      JointTrajectory& t = solutions[i].joints.at(j);
      for (int& w : t.window) {
        if (w >= 0) w += offset;
      }
      JointTrajectory& dst = traj.Add(legs[i], j);
      dst.camera = std::move(t.camera);
      dst.window = std::move(t.window);
      dst.source = std::move(t.source);
    }
  }
  if (result.windows.empty()) {
    if (!too_few.empty()) throw InputError(too_few.front());
    throw InputError("no window could be solved (every plane infeasible)");
  }
  for (const std::string& message : too_few) Warn(message + ": not solved");
  result.scale_to_unit = result.windows.front().scale;
  if (options.clip.enabled) {
    result.clip = FitClipModel(tracks, camera, options.clip, result.windows,
                               &result.trajectories);
  }
  result.seconds = std::chrono::duration<double>(
                       std::chrono::steady_clock::now() - start_time)
                       .count();
  return result;
}

std::string SolveResult::BriefReport() const {
  std::ostringstream s;
  if (clip.fitted) s << clip.BriefReport() << "\n";
  std::set<std::string> legs;
  for (const WindowSolution& w : windows) legs.insert(w.leg);
  char line[512];
  std::snprintf(line, sizeof(line),
                "solved %zu leg%s, %zu window%s in %.3f s; unit: %s\n",
                legs.size(), legs.size() == 1 ? "" : "s", windows.size(),
                windows.size() == 1 ? "" : "s", seconds,
                trajectories.unit.c_str());
  s << line;
  constexpr size_t kMaxLines = 40;
  for (size_t i = 0; i < windows.size(); ++i) {
    if (i == kMaxLines) {
      s << "  ... " << windows.size() - kMaxLines
        << " more windows in planes.csv\n";
      break;
    }
    const WindowSolution& w = windows[i];
    const double tilt = AngleBetweenDeg(w.normal, Eigen::Vector3d::UnitZ());
    std::string lengths;
    for (double l : w.link_lengths) {
      char b[32];
      std::snprintf(b, sizeof(b), "%s%.4g", lengths.empty() ? "" : " ", l);
      lengths += b;
    }
    std::string offsets;
    for (double o : w.joint_offsets) {
      if (o == 0.0) continue;
      char b[64];
      offsets.clear();
      for (double p : w.joint_offsets) {
        std::snprintf(b, sizeof(b), "%s%.3g", offsets.empty() ? "" : " ", p);
        offsets += b;
      }
      offsets = "; joint offsets " + offsets;
      break;
    }
    char margin[32];
    if (std::isfinite(w.ambiguity_margin)) {
      std::snprintf(margin, sizeof(margin), "%.3g", w.ambiguity_margin);
    } else {
      std::snprintf(margin, sizeof(margin), "none");
    }
    std::snprintf(
        line, sizeof(line),
        "  %s w%d %s frames %d-%d (%d fitted): n = (%.4f, %.4f, %.4f), "
        "%.2f deg from the optical axis, sd %.3g deg; rms %.3g px; "
        "lengths %s%s; 2nd minimum cost ratio %s\n",
        w.leg.c_str(), w.window, w.chain.c_str(), w.first_frame_number,
        w.last_frame_number, w.num_frames, w.normal.x(), w.normal.y(),
        w.normal.z(), tilt, w.normal_sd_deg, w.rms_px, lengths.c_str(),
        offsets.c_str(), margin);
    s << line;
    s << "      " << w.genetic.BriefReport() << "; " << w.refine.BriefReport()
      << "\n";
  }
  return s.str();
}

void WritePlanesCsv(const std::string& path,
                    const std::vector<WindowSolution>& windows) {
  OutputFile out(path);
  out << "leg,window,first_frame,last_frame,nx,ny,nz,d,rms_px,normal_sd_deg\n";
  for (const WindowSolution& w : windows) {
    out << w.leg << ',' << w.window << ',' << w.first_frame_number << ','
        << w.last_frame_number << ',' << CsvNumber(w.normal.x(), 12) << ','
        << CsvNumber(w.normal.y(), 12) << ',' << CsvNumber(w.normal.z(), 12)
        << ',' << CsvNumber(w.d, 12) << ',' << CsvNumber(w.rms_px, 6) << ','
        << CsvNumber(w.normal_sd_deg, 6) << '\n';
  }
  out.Close();
}

}  // namespace coplanar
