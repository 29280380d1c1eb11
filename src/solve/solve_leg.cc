// One leg: its chains' windows, the mirror choice between each window's
// candidates, the windows' scales and the leg's joint trajectories.
#include "solver_impl.h"

namespace coplanar::solver_internal {

namespace {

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
namespace {

// False (and a line in ctx.too_few) when the chain has fewer fitted rows
// than its model needs, or fewer than two links seen whole: the search
// needs a link's length from the data.
bool EnoughFrames(const LegContext& ctx, const std::string& leg,
                  const Chain& chain, const ChainSolver& solver, int need) {
  const SolveOptions& options = ctx.options;
  const int K = chain.num_links();
  const int M = static_cast<int>(solver.rows().size());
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
    return false;
  }
  return true;
}

// The chain's windows (indices into its fitted rows), fitted: one over all
// rows, or virtual planes per run of rows between gaps too long to bridge.
std::vector<WindowSpan> FitSpans(const LegContext& ctx, const std::string& leg,
                                 const Chain& chain, int need,
                                 ChainSolver* solver_ptr) {
  const Tracks2D& tracks = ctx.tracks;
  const SolveOptions& options = ctx.options;
  ChainSolver& solver = *solver_ptr;
  const int M = static_cast<int>(solver.rows().size());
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
  return spans;
}

// The mirror choice: per span its chosen candidate (and the other one with
// the cost ratio between them); spans without a feasible plane are left
// out with a warning.
std::vector<ChainWindow> ChooseWindows(const LegContext& ctx,
                                       const std::string& leg,
                                       const Chain& chain,
                                       const std::vector<WindowSpan>& spans,
                                       ChainSolver* solver_ptr) {
  const Tracks2D& tracks = ctx.tracks;
  const SolveOptions& options = ctx.options;
  ChainSolver& solver = *solver_ptr;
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
  return windows;
}

// A chain without the thigh (single-link) takes its windows' scales from
// the depth of `shared`, a joint an earlier chain placed: per window the
// median depth ratio, else (no row in common) the median link length.
void ScaleBySharedJoint(const LegContext& ctx, const Chain& chain,
                        const ChainSolver& solver, const std::string& shared,
                        const LegSolution& out_leg,
                        std::vector<ChainWindow>* windows) {
  const int sj = static_cast<int>(
      std::find(chain.joints.begin(), chain.joints.end(), shared) -
      chain.joints.begin());
  std::vector<double> fallback;
  for (ChainWindow& w : *windows) {
    std::vector<double> ratios;
    for (int r : w.rows) {
      const Eigen::Vector3d& placed_point = out_leg.joints.at(shared).camera[r];
      if (!placed_point.allFinite()) continue;
      Eigen::Vector3d p;
      PointSource src;
      if (ChainPoint(solver, ctx.camera, w, r, sj, ctx.options.measured_on_rays,
                     &p, &src) &&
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
  for (ChainWindow& w : *windows) {
    if (!std::isfinite(w.scale)) {
      w.scale = length / w.chosen.model.LinkLength(0);
    }
  }
}

// One window's WindowSolution, and its rows' points of the joints no
// earlier chain placed written into out_leg's trajectories.
void OutputWindow(const LegContext& ctx, const std::string& leg,
                  const Chain& chain, const ChainSolver& solver,
                  const std::set<std::string>& placed, const ChainWindow& w,
                  LegSolution* out_leg) {
  const Tracks2D& tracks = ctx.tracks;
  const int K = chain.num_links();
  WindowSolution s;
  s.leg = leg;
  s.window = static_cast<int>(out_leg->windows.size());
  s.chain = chain.Name();
  const int fit_first = solver.rows()[w.first];
  const int fit_last = solver.rows()[w.last];
  s.first_frame =
      w.rows.empty() ? fit_first : std::min(fit_first, w.rows.front());
  s.last_frame = w.rows.empty() ? fit_last : std::max(fit_last, w.rows.back());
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
      solver.SplitHalves(w.first, w.last, w.chosen, &change, &sd_a, &sd_b)) {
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
      if (!ChainPoint(solver, ctx.camera, w, r, j, ctx.options.measured_on_rays,
                      &p, &src))
        continue;
      JointTrajectory& t = out_leg->joints[name];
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
  out_leg->windows.push_back(std::move(s));
}

}  // namespace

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
    const bool targets = options.pelvis_prior && ctx.roles.complete() &&
                         chain.joints[0] == ctx.roles.top;
    static const std::vector<Eigen::Vector3d> kNone;
    ChainSolver solver(tracks, ctx.camera, options, leg, chain, seed,
                       targets ? waist_targets : kNone,
                       targets ? reference_thigh : 0.0, seed_normals,
                       targets ? waist_axes : kNone);
    const int need = MinFramesForUniqueSolution(K, options.constraint);
    if (!EnoughFrames(ctx, leg, chain, solver, need)) continue;
    const std::vector<WindowSpan> spans =
        FitSpans(ctx, leg, chain, need, &solver);
    std::vector<ChainWindow> windows =
        ChooseWindows(ctx, leg, chain, spans, &solver);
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
      ScaleBySharedJoint(ctx, chain, solver, shared, out_leg, &windows);
    }
    for (const ChainWindow& w : windows) {
      OutputWindow(ctx, leg, chain, solver, placed, w, &out_leg);
    }
    for (const std::string& j : chain.joints) placed.insert(j);
  }
  return out_leg;
}

}  // namespace coplanar::solver_internal
