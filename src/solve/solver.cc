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
#include "coplanar/core/progress.h"
#include "random.h"

namespace coplanar {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

template <typename T>
[[noreturn]] void Bad(const std::string& field, const T& value,
                      const std::string& rule) {
  std::ostringstream s;
  s << "SolveOptions." << field << " = " << value << ": " << rule;
  throw InputError(s.str());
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

struct Candidate {
  ChainModel model;
  RefineSummary refine;
  double cost = kInf;
};

struct FitState {
  std::vector<Candidate> candidates;  // <= 2, best first, distinct planes
  GeneticSummary genetic;
};

// One window of one chain after the mirror choice.
struct ChainWindow {
  int first = 0, last = 0;  // indices into the usable rows
  Candidate chosen;
  bool has_alternative = false;
  Candidate alternative;
  double margin = kInf;
  GeneticSummary genetic;
  double scale = 1.0;
  std::vector<int> rows;  // rows of the clip assigned to this window
};

// Solves one chain of one leg: collects the rows where all its markers are
// detected, fits windows, and chooses among the two minima.
class ChainSolver {
 public:
  ChainSolver(const Tracks2D& tracks, const Camera& camera,
              const SolveOptions& options, const std::string& leg,
              const Chain& chain, uint64_t seed)
      : tracks_(tracks),
        camera_(camera),
        options_(options),
        leg_(leg),
        chain_(chain),
        seed_(seed) {
    for (const std::string& joint : chain.joints) {
      markers_.push_back(tracks.Find(leg, joint));
    }
    for (int row = 0; row < tracks.num_frames(); ++row) {
      bool all = true;
      for (const MarkerTrack* m : markers_) {
        all = all && m->status[row] == MarkerStatus::kDetected &&
              m->pixel[row].allFinite();
      }
      if (all) usable_.push_back(row);
    }
    std::vector<Eigen::Vector2d> pixels;
    for (int row : usable_) {
      for (const MarkerTrack* m : markers_) pixels.push_back(m->pixel[row]);
    }
    const std::vector<Eigen::Vector2d> normalised =
        camera.NormalisedFromPixel(pixels);
    rays_.reserve(normalised.size());
    for (const Eigen::Vector2d& n : normalised) {
      rays_.push_back(RayFromNormalised(n));
    }
    pixels_ = std::move(pixels);
  }

  const std::vector<int>& usable() const { return usable_; }
  const std::vector<const MarkerTrack*>& markers() const { return markers_; }

  ChainRays Rays(int first, int last) const {
    ChainRays r;
    r.num_joints = chain_.num_links() + 1;
    r.rays.assign(rays_.begin() + first * r.num_joints,
                  rays_.begin() + (last + 1) * r.num_joints);
    return r;
  }
  ChainPixels Pixels(int first, int last) const {
    ChainPixels p;
    p.num_joints = chain_.num_links() + 1;
    p.pixels.assign(pixels_.begin() + first * p.num_joints,
                    pixels_.begin() + (last + 1) * p.num_joints);
    return p;
  }

  double Xi(const ChainRays& rays, const Plane& plane) const {
    return CombinedCriterion(
        0.0, LengthCriterion(rays, plane, options_.min_ray_plane_angle_deg),
        options_.alpha, options_.beta);
  }

  // The WindowFit of SegmentVirtualPlanes.
  double Fit(int first, int last, int grow_from) {
    const ChainRays rays = Rays(first, last);
    const ChainPixels pixels = Pixels(first, last);
    FitState state;
    std::vector<ChainModel> starts;
    if (grow_from < 0) {
      state.genetic = Search(rays, first);
      std::vector<Plane> seeds;
      const int genes = NumPlaneUnknowns(options_.constraint);
      auto plane_of = [&](const std::vector<double>& g) {
        Plane p;
        if (genes >= 1) p.nx = g[0];
        if (genes >= 2) p.ny = g[1];
        return p;
      };
      const Plane best = plane_of(state.genetic.best);
      seeds.push_back(best);
      if (genes > 0) seeds.push_back(best.Mirror());
      if (!state.genetic.second.empty()) {
        const Plane second = plane_of(state.genetic.second);
        if (AngleBetweenDeg(second, best.Mirror()) >
            options_.distinct_min_angle_deg) {
          seeds.push_back(second);
        }
      }
      for (const Plane& p : seeds) {
        ChainModel m;
        if (InitialChainModel(rays, p, &m)) starts.push_back(std::move(m));
      }
    } else {
      const auto it = fits_.find({first, grow_from});
      if (it == fits_.end()) return kInf;
      state.genetic = it->second.genetic;
      const int old_frames = grow_from - first + 1;
      const ChainRays added = Rays(grow_from + 1, last);
      for (const Candidate& c : it->second.candidates) {
        ChainModel extra;
        if (!InitialChainModel(added, c.model.plane, &extra)) continue;
        ChainModel m = c.model;
        m.origin.resize(old_frames);
        m.angles.resize(static_cast<size_t>(old_frames) * chain_.num_links());
        m.origin.insert(m.origin.end(), extra.origin.begin(),
                        extra.origin.end());
        m.angles.insert(m.angles.end(), extra.angles.begin(),
                        extra.angles.end());
        starts.push_back(std::move(m));
      }
    }
    std::vector<Candidate> refined;
    for (ChainModel& m : starts) {
      Candidate c;
      c.model = std::move(m);
      c.refine = RefineChain(pixels, camera_, options_.constraint,
                             options_.refine, &c.model);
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

  const FitState* Find(int first, int last) const {
    const auto it = fits_.find({first, last});
    return it == fits_.end() ? nullptr : &it->second;
  }

 private:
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

  const Tracks2D& tracks_;
  const Camera& camera_;
  const SolveOptions& options_;
  std::string leg_;
  Chain chain_;
  uint64_t seed_;
  std::vector<const MarkerTrack*> markers_;
  std::vector<int> usable_;
  std::vector<Eigen::Vector3d> rays_;
  std::vector<Eigen::Vector2d> pixels_;
  std::map<std::pair<int, int>, FitState> fits_;
};

// Chooses one of each window's (<= 2) candidates: the negative
// log-likelihood of its cost relative to the window's best plus a Gaussian
// continuity prior on the change of the normal between neighbours.
std::vector<int> ChooseCandidates(const std::vector<const FitState*>& fits,
                                  const SolveOptions& options,
                                  const std::vector<int>& redundancy) {
  const int W = static_cast<int>(fits.size());
  std::vector<std::array<double, 2>> unary(W), total(W);
  std::vector<std::array<int, 2>> from(W);
  for (int w = 0; w < W; ++w) {
    unary[w] = {kInf, kInf};
    const auto& c = fits[w]->candidates;
    if (c.empty()) {
      unary[w][0] = 0.0;
      continue;
    }
    const double best = c[0].cost;
    const double sigma2 =
        std::max(2.0 * best / std::max(redundancy[w], 1), 1e-24);
    for (size_t i = 0; i < c.size(); ++i) {
      unary[w][i] = (c[i].cost - best) / sigma2;
    }
  }
  auto normal = [&](int w, int i) {
    return fits[w]->candidates[i].model.plane.UnitNormal();
  };
  auto pair_cost = [&](int w, int i, int j) {
    if (fits[w - 1]->candidates.empty() || fits[w]->candidates.empty()) {
      return 0.0;
    }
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
                            const std::vector<int>& usable, int num_rows,
                            int max_gap, bool all_mode) {
  std::vector<int> owner(num_rows, -1);
  for (int r = 0; r < num_rows; ++r) {
    int best = -1, best_distance = std::numeric_limits<int>::max();
    for (size_t w = 0; w < windows.size(); ++w) {
      const int a = usable[windows[w].first], b = usable[windows[w].last];
      if (r >= a && r <= b) {
        best = static_cast<int>(w);
        break;
      }
      const int distance = r < a ? a - r : r - b;
      if (distance < best_distance) {
        best_distance = distance;
        best = static_cast<int>(w);
      }
    }
    if (best >= 0) {
      const int a = usable[windows[best].first], b = usable[windows[best].last];
      const bool inside = r >= a && r <= b;
      if (inside || all_mode || best_distance <= max_gap) owner[r] = best;
    }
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
    w.scale = 1.0 / w.chosen.model.lengths[thigh];
  }
  for (int iteration = 0; iteration < 10; ++iteration) {
    double weight = 0.0;
    std::fill(mean.begin(), mean.end(), 0.0);
    for (const ChainWindow& w : *windows) {
      const double n = w.last - w.first + 1;
      weight += n;
      for (int i = 0; i < K; ++i) {
        mean[i] += n * w.scale * w.chosen.model.lengths[i];
      }
    }
    for (int i = 0; i < K; ++i) mean[i] /= weight;
    const double t = mean[thigh];
    for (int i = 0; i < K; ++i) mean[i] /= t;
    for (ChainWindow& w : *windows) {
      double num = 0.0, den = 0.0;
      for (int i = 0; i < K; ++i) {
        const double q = w.chosen.model.lengths[i] / mean[i];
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
    thigh_mean += n * w.scale * w.chosen.model.lengths[thigh];
  }
  thigh_mean /= weight;
  for (ChainWindow& w : *windows) w.scale /= thigh_mean;
}

// 3D point (plane units, unscaled) of `joint` of the chain in `row` from
// window `w`; source set accordingly; false when there is none.
bool ChainPoint(const ChainSolver& solver, const Camera& camera,
                const ChainWindow& w, int row, int joint,
                Eigen::Vector3d* point, PointSource* source) {
  const std::vector<int>& usable = solver.usable();
  const auto it = std::lower_bound(usable.begin() + w.first,
                                   usable.begin() + w.last + 1, row);
  if (it != usable.begin() + w.last + 1 && *it == row) {
    const int f = static_cast<int>(it - (usable.begin() + w.first));
    *point = w.chosen.model.Points(f)[joint];
    *source = PointSource::kMeasured;
    return true;
  }
  const MarkerTrack* m = solver.markers()[joint];
  const MarkerStatus status = m->status[row];
  if (status == MarkerStatus::kLost || !m->pixel[row].allFinite()) {
    return false;
  }
  const Eigen::Vector3d ray =
      RayFromNormalised(camera.NormalisedFromPixel(m->pixel[row]));
  if (!IntersectRayPlane(w.chosen.model.plane, ray, point, 0.0)) return false;
  *source = status == MarkerStatus::kDetected ? PointSource::kMeasured
                                              : PointSource::kModel;
  return true;
}

double Median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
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
  genetic.Check();
  refine.Check();
  window.Check();
}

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
  const int thigh_option = ThighLink(options);

  SolveResult result;
  Trajectories3D& traj = result.trajectories;
  traj.frame = tracks.frame;
  traj.time_s = tracks.time_s;
  traj.unit = options.known_thigh_length_m > 0.0 ? "m" : "thigh";
  const double unit_factor =
      options.known_thigh_length_m > 0.0 ? options.known_thigh_length_m : 1.0;
  const int R = tracks.num_frames();

  // Single-link: the chain holding the thigh first (it sets the scale).
  std::vector<int> chain_order(chains.size());
  for (size_t i = 0; i < chains.size(); ++i) chain_order[i] = int(i);
  std::stable_partition(chain_order.begin(), chain_order.end(), [&](int c) {
    const auto& ol = chains[c].option_link;
    return std::find(ol.begin(), ol.end(), thigh_option) != ol.end();
  });

  std::vector<std::string> too_few;  // chains with too few frames
  for (const std::string& leg : legs) {
    std::map<std::string, JointTrajectory*> out;
    for (const std::string& j : joints) traj.Add(leg, j);
    // (Add may move earlier joints: take the pointers afterwards.)
    for (const std::string& j : joints) out[j] = traj.Find(leg, j);
    std::set<std::string> placed;  // joints written by earlier chains
    for (int ci : chain_order) {
      const Chain& chain = chains[ci];
      const int K = chain.num_links();
      const uint64_t seed = MixSeed(
          options.seed, HashString(leg) ^ (static_cast<uint64_t>(ci) << 40));
      ChainSolver solver(tracks, camera, options, leg, chain, seed);
      const int M = static_cast<int>(solver.usable().size());
      const int need = MinFramesForUniqueSolution(K, options.constraint);
      if (M < need) {
        std::ostringstream s;
        s << "leg '" << leg << "', " << chain.Name() << ": " << M << " frame"
          << (M == 1 ? "" : "s") << " with every marker detected; the "
          << ToString(options.model) << " model needs at least " << need
          << " (paper Table 1)";
        // Fatal only when no leg can be solved (checked at the end).
        too_few.push_back(s.str());
        continue;
      }
      // Spans (indices into usable rows).
      std::vector<WindowSpan> spans;
      if (options.window_mode == WindowMode::kAll) {
        const double e = solver.Fit(0, M - 1, -1);
        spans.push_back({0, M - 1, e});
      } else {
        const int min_frames = std::max(options.window.min_frames, need);
        int run_start = 0;
        for (int i = 1; i <= M; ++i) {
          const bool end =
              i == M || solver.usable()[i] - solver.usable()[i - 1] - 1 >
                            options.window.max_gap_frames;
          if (!end) continue;
          const int n = i - run_start;
          if (n < need) {
            Warn("leg '" + leg + "', " + chain.Name() + ": " +
                 std::to_string(n) + " frames from frame " +
                 std::to_string(tracks.frame[solver.usable()[run_start]]) +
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
      std::vector<int> redundancy;
      for (const WindowSpan& s : spans) {
        fits.push_back(solver.Find(s.first, s.last));
        const int frames = s.last - s.first + 1;
        redundancy.push_back(2 * (K + 1) * frames - (2 + K) * frames - K -
                             NumPlaneUnknowns(options.constraint));
      }
      const std::vector<int> choice =
          ChooseCandidates(fits, options, redundancy);
      std::vector<ChainWindow> windows;
      for (size_t w = 0; w < spans.size(); ++w) {
        const FitState* f = fits[w];
        if (!f || f->candidates.empty()) {
          Warn("leg '" + leg + "', " + chain.Name() + ": no feasible plane " +
               "for frames " +
               std::to_string(tracks.frame[solver.usable()[spans[w].first]]) +
               "-" +
               std::to_string(tracks.frame[solver.usable()[spans[w].last]]) +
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
          cw.margin = cw.chosen.cost > 0.0
                          ? cw.alternative.cost / cw.chosen.cost
                          : kInf;
        }
        windows.push_back(std::move(cw));
      }
      if (windows.empty()) continue;
      // Chain link index of the thigh (or of the link the scale hangs on).
      int thigh = 0;
      for (int i = 0; i < K; ++i) {
        if (chain.option_link[i] == thigh_option) thigh = i;
      }
      const std::vector<int> owner =
          AssignRows(windows, solver.usable(), R, options.window.max_gap_frames,
                     options.window_mode == WindowMode::kAll);
      for (int r = 0; r < R; ++r) {
        if (owner[r] >= 0) windows[owner[r]].rows.push_back(r);
      }
      // Scale: the thigh chain by link-length consistency; any other chain
      // (single-link) by the depth of a joint it shares with placed chains.
      const bool has_thigh =
          std::find(chain.option_link.begin(), chain.option_link.end(),
                    thigh_option) != chain.option_link.end();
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
            const Eigen::Vector3d& placed_point = out[shared]->camera[r];
            if (!placed_point.allFinite()) continue;
            Eigen::Vector3d p;
            PointSource src;
            if (ChainPoint(solver, camera, w, r, sj, &p, &src) && p.z() > 0) {
              ratios.push_back(placed_point.z() / (unit_factor * p.z()));
            }
          }
          w.scale = Median(ratios);
          if (std::isfinite(w.scale)) {
            fallback.push_back(w.scale * w.chosen.model.lengths[0]);
          }
        }
        const double length = fallback.empty() ? 1.0 : Median(fallback);
        for (ChainWindow& w : windows) {
          if (!std::isfinite(w.scale)) {
            w.scale = length / w.chosen.model.lengths[0];
          }
        }
      }
      // Output.
      for (ChainWindow& w : windows) {
        WindowSolution s;
        s.leg = leg;
        s.window = static_cast<int>(result.windows.size());
        s.chain = chain.Name();
        const int fit_first = solver.usable()[w.first];
        const int fit_last = solver.usable()[w.last];
        s.first_frame =
            w.rows.empty() ? fit_first : std::min(fit_first, w.rows.front());
        s.last_frame =
            w.rows.empty() ? fit_last : std::max(fit_last, w.rows.back());
        s.first_frame_number = tracks.frame[s.first_frame];
        s.last_frame_number = tracks.frame[s.last_frame];
        s.num_frames = w.last - w.first + 1;
        const Plane& plane = w.chosen.model.plane;
        s.normal = plane.UnitNormal();
        s.scale = w.scale * unit_factor;
        s.d = s.scale * plane.Distance();
        s.cost = w.chosen.cost;
        s.xi = solver.Xi(solver.Rays(w.first, w.last), plane);
        s.rms_px = w.chosen.refine.final_rms_px;
        s.normal_sd_deg = w.chosen.refine.normal_sd_deg;
        s.ambiguity_margin = w.margin;
        if (w.has_alternative) {
          s.alternative_normal = w.alternative.model.plane.UnitNormal();
        }
        s.genetic = w.genetic;
        s.refine = w.chosen.refine;
        for (double l : w.chosen.model.lengths) {
          s.link_lengths.push_back(l * s.scale);
        }
        for (int r : w.rows) {
          for (int j = 0; j <= K; ++j) {
            const std::string& name = chain.joints[j];
            if (placed.count(name)) continue;
            Eigen::Vector3d p;
            PointSource src;
            if (!ChainPoint(solver, camera, w, r, j, &p, &src)) continue;
            JointTrajectory* t = out[name];
            t->camera[r] = p * s.scale;
            t->source[r] = src;
            t->window[r] = s.window;
          }
        }
        result.windows.push_back(std::move(s));
      }
      for (const std::string& j : chain.joints) placed.insert(j);
    }
  }
  if (result.windows.empty()) {
    if (!too_few.empty()) throw InputError(too_few.front());
    throw InputError("no window could be solved (every plane infeasible)");
  }
  for (const std::string& message : too_few) Warn(message + ": not solved");
  result.scale_to_unit = result.windows.front().scale;
  result.seconds = std::chrono::duration<double>(
                       std::chrono::steady_clock::now() - start_time)
                       .count();
  return result;
}

std::string SolveResult::BriefReport() const {
  std::ostringstream s;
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
        "lengths %s; 2nd minimum cost ratio %s\n",
        w.leg.c_str(), w.window, w.chain.c_str(), w.first_frame_number,
        w.last_frame_number, w.num_frames, w.normal.x(), w.normal.y(),
        w.normal.z(), tilt, w.normal_sd_deg, w.rms_px, lengths.c_str(), margin);
    s << line;
    s << "      " << w.genetic.BriefReport() << "; " << w.refine.BriefReport()
      << "\n";
  }
  return s.str();
}

void WritePlanesCsv(const std::string& path,
                    const std::vector<WindowSolution>& windows) {
  std::ofstream out(path);
  if (!out) ThrowInputError(path, "cannot write file");
  out << "leg,window,first_frame,last_frame,nx,ny,nz,d,rms_px,normal_sd_deg\n";
  for (const WindowSolution& w : windows) {
    out << w.leg << ',' << w.window << ',' << w.first_frame_number << ','
        << w.last_frame_number << ',' << CsvNumber(w.normal.x(), 12) << ','
        << CsvNumber(w.normal.y(), 12) << ',' << CsvNumber(w.normal.z(), 12)
        << ',' << CsvNumber(w.d, 12) << ',' << CsvNumber(w.rms_px, 6) << ','
        << CsvNumber(w.normal_sd_deg, 6) << '\n';
  }
  if (!out) ThrowInputError(path, "write failed (disk full?)");
}

}  // namespace coplanar
