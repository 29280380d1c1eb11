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
#include "solver_impl.h"

namespace coplanar {

// The pieces share solver_impl.h's types (ChainSolver, SolveLeg, ...).
using namespace solver_internal;  // NOLINT(build/namespaces)

namespace {

template <typename T>
[[noreturn]] void Bad(const std::string& field, const T& value,
                      const std::string& rule) {
  ThrowBadOption("SolveOptions." + field, value, rule);
}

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
  // From the top (the hip) down where the roles say which end that is.
  const JointRoles roles = JointRolesFromLinks(links);
  std::string start = roles.complete() ? roles.top : links[0].first;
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

// The link from the top joint to the middle one (the thigh), else the
// first.
int ThighLink(const SolveOptions& options, const JointRoles& roles) {
  for (size_t i = 0; i < options.links.size(); ++i) {
    const auto& l = options.links[i];
    if ((l.first == roles.top && l.second == roles.middle) ||
        (l.first == roles.middle && l.second == roles.top)) {
      return static_cast<int>(i);
    }
  }
  return 0;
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

JointRoles JointRolesFromLinks(
    const std::vector<std::pair<std::string, std::string>>& links) {
  JointRoles roles;
  if (links.size() < 2) return roles;
  const auto& [a, b] = links[0];
  const auto& [c, d] = links[1];
  std::string shared;
  if (a == c || a == d) shared = a;
  if (b == c || b == d) shared = shared.empty() ? b : std::string();
  if (shared.empty()) return roles;  // not a chain (or the same link twice)
  roles.top = shared == a ? b : a;
  roles.middle = shared;
  roles.bottom = shared == c ? d : c;
  return roles;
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

// The joints of every chain, in output order.
std::vector<std::string> OutputJoints(const std::vector<Chain>& chains) {
  std::vector<std::string> joints;
  for (const Chain& c : chains) {
    for (const std::string& j : c.joints) {
      if (std::find(joints.begin(), joints.end(), j) == joints.end()) {
        joints.push_back(j);
      }
    }
  }
  return joints;
}

// Legs having every joint (a warning for each other leg); throws, naming
// the joints the tracks have, when none has.
std::vector<std::string> SolvableLegs(const Tracks2D& tracks,
                                      const std::vector<std::string>& joints,
                                      const SolveOptions& options) {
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
  return legs;
}

// The order the legs are solved in: the leg whose waist is detected most
// often first (with a waist joint; else as given).
std::vector<int> LegOrder(const Tracks2D& tracks,
                          const std::vector<std::string>& legs,
                          const std::string& top, bool has_waist) {
  const int R = tracks.num_frames();
  std::vector<int> order(legs.size());
  for (size_t i = 0; i < legs.size(); ++i) order[i] = int(i);
  if (has_waist) {
    std::vector<int> seen(legs.size(), 0);
    for (size_t i = 0; i < legs.size(); ++i) {
      const MarkerTrack* m = tracks.Find(legs[i], top);
      for (int r = 0; r < R; ++r) {
        seen[i] +=
            m->status[r] == MarkerStatus::kDetected && m->pixel[r].allFinite();
      }
    }
    std::stable_sort(order.begin(), order.end(),
                     [&](int a, int b) { return seen[a] > seen[b]; });
  }
  return order;
}

// What the first solved leg gives the others (per row; NaN = none): its
// measured waist as their waist's target, its planes as seeds, the
// pelvis's lateral axis, and its thigh (frame-weighted mean).
struct FirstLegPriors {
  std::vector<Eigen::Vector3d> waist_targets, seed_normals, waist_axes;
  double reference_thigh = 0.0;
};

void PriorsFromFirstLeg(const LegSolution& first, const SolveOptions& options,
                        const JointRoles& roles, int R, FirstLegPriors* out) {
  double sum = 0.0, weight = 0.0;
  const std::string thigh = roles.top + "-" + roles.middle;
  for (const WindowSolution& w : first.windows) {
    if (w.chain.rfind(thigh, 0) != 0) continue;
    sum += w.num_frames * w.link_lengths[0];
    weight += w.num_frames;
  }
  out->reference_thigh = weight > 0.0 ? sum / weight : 0.0;
  const JointTrajectory& waist = first.joints.at(roles.top);
  out->waist_targets.assign(R, Eigen::Vector3d::Constant(NAN));
  out->seed_normals.assign(R, Eigen::Vector3d::Constant(NAN));
  for (int r = 0; r < R; ++r) {
    if (waist.source[r] == PointSource::kMeasured) {
      out->waist_targets[r] = waist.camera[r];
    }
    if (waist.window[r] >= 0) {
      out->seed_normals[r] = first.windows[waist.window[r]].normal;
    }
  }
  // The pelvis's lateral axis: from the first leg's plane (the plane of
  // its reconstructed points) and the other leg's own normal.
  if (options.pelvis_axis_weight > 0.0) {
    const std::vector<Eigen::Vector3d> normals = PointPlaneNormals(first);
    out->waist_axes.assign(R, Eigen::Vector3d::Constant(NAN));
    for (int r = 0; r < R; ++r) {
      if (waist.window[r] >= 0) out->waist_axes[r] = normals[waist.window[r]];
    }
  }
}

// The legs' windows and trajectories into one result: window indices made
// global, in the legs' given order.
void MergeLegs(const std::vector<std::string>& legs,
               const std::vector<std::string>& joints,
               std::vector<LegSolution>* solutions, SolveResult* result) {
  Trajectories3D& traj = result->trajectories;
  for (size_t i = 0; i < legs.size(); ++i) {
    const int offset = static_cast<int>(result->windows.size());
    for (WindowSolution& w : (*solutions)[i].windows) {
      w.window += offset;
      result->windows.push_back(std::move(w));
    }
    for (const std::string& j : joints) {
      JointTrajectory& t = (*solutions)[i].joints.at(j);
      for (int& w : t.window) {
        if (w >= 0) w += offset;
      }
      JointTrajectory& dst = traj.Add(legs[i], j);
      dst.camera = std::move(t.camera);
      dst.window = std::move(t.window);
      dst.source = std::move(t.source);
    }
  }
}

}  // namespace

SolveResult SolveTracks(const Tracks2D& tracks, const Camera& camera,
                        const SolveOptions& options) {
  const auto start_time = std::chrono::steady_clock::now();
  options.Check();
  camera.Check("camera");
  const std::vector<Chain> chains = BuildChains(options);
  const std::vector<std::string> joints = OutputJoints(chains);
  const std::vector<std::string> legs = SolvableLegs(tracks, joints, options);

  std::vector<std::string> too_few;  // chains with too few frames
  LegContext ctx{tracks, camera, options, chains,   joints,
                 {},     0,      1.0,     &too_few, {}};
  ctx.roles = JointRolesFromLinks(options.links);
  ctx.thigh_option = ThighLink(options, ctx.roles);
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
  const bool has_waist = ctx.roles.complete();
  const std::vector<int> order =
      LegOrder(tracks, legs, ctx.roles.top, has_waist);
  std::vector<LegSolution> solutions(legs.size());
  FirstLegPriors first;
  for (size_t k = 0; k < order.size(); ++k) {
    const int i = order[k];
    solutions[i] = SolveLeg(ctx, legs[i], first.waist_targets,
                            options.equal_legs ? first.reference_thigh : 0.0,
                            first.seed_normals, first.waist_axes);
    if (k == 0 && solutions[i].solved() && has_waist) {
      PriorsFromFirstLeg(solutions[i], options, ctx.roles, R, &first);
    }
  }

  SolveResult result;
  Trajectories3D& traj = result.trajectories;
  traj.frame = tracks.frame;
  traj.time_s = tracks.time_s;
  traj.unit = options.known_thigh_length_m > 0.0 ? "m" : "thigh";
  MergeLegs(legs, joints, &solutions, &result);
  if (result.windows.empty()) {
    if (!too_few.empty()) throw InputError(too_few.front());
    throw InputError("no window could be solved (every plane infeasible)");
  }
  for (const std::string& message : too_few) Warn(message + ": not solved");
  result.scale_to_unit = result.windows.front().scale;
  if (options.clip.enabled) {
    result.clip = FitClipModel(tracks, camera, options.clip, ctx.roles,
                               result.windows, &result.trajectories);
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
