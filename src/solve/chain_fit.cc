// One chain's window fits: the genetic plane search, the starting models,
// their refinement and the candidates kept per window.
#include "solver_impl.h"

namespace coplanar::solver_internal {

namespace {

// Appends `extra` to the end of `to`.
template <typename T>
void Append(const std::vector<T>& extra, std::vector<T>* to) {
  to->insert(to->end(), extra.begin(), extra.end());
}

// A middle joint h hidden between two anchored ones: where the circles of
// its links' lengths about joints h-1 and h+1 meet, the one nearer the
// angle target of link h-1 (or, without one, the one bent like the clip's
// usual bend); sets the angles of links h-1 and h.
void HiddenJointAngles(const std::vector<Eigen::Vector2d>& pos,
                       const std::vector<double>& L, int h,
                       const double* target, const std::vector<double>& bend,
                       double* angle) {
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
      bk[k] = WrapPi(std::atan2(v1.y(), v1.x()) - std::atan2(v0.y(), v0.x()));
    }
    pick = (bk[1] * bend[h - 1] > bk[0] * bend[h - 1]) ? 1 : 0;
  }
  const Eigen::Vector2d v0 = joint[pick] - a, v1 = b - joint[pick];
  angle[h - 1] = std::atan2(v0.y(), v0.x());
  angle[h] = std::atan2(v1.y(), v1.x());
}

}  // namespace

std::vector<Candidate> ChainSolver::SearchStarts(
    int first, int last, const ChainRays& rays, GeneticSummary* genetic) const {
  std::vector<Candidate> starts;
  *genetic = Search(rays, first);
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
  const bool searched = std::isfinite(genetic->best_cost);
  if (searched) {
    const Plane best = plane_of(genetic->best);
    add_seed(best);
    if (genes > 0) add_seed(best.Mirror());
    if (!genetic->second.empty()) {
      add_seed(plane_of(genetic->second));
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
  return starts;
}

bool ChainSolver::GrowStarts(int first, int last, int grow_from,
                             GeneticSummary* genetic,
                             std::vector<Candidate>* starts) const {
  const auto it = fits_.find({first, grow_from});
  if (it == fits_.end()) return false;
  *genetic = it->second.genetic;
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
    Append(extra.origin, &c.model.origin);
    Append(extra.angles, &c.model.angles);
    c.priors = old.priors;
    Append(extra_priors.first_joint_target, &c.priors.first_joint_target);
    Append(extra_priors.first_joint_axis, &c.priors.first_joint_axis);
    Append(extra_priors.angle_target, &c.priors.angle_target);
    Append(extra_priors.angle_target_sd, &c.priors.angle_target_sd);
    starts->push_back(std::move(c));
  }
  return true;
}

std::vector<Candidate> ChainSolver::RefineStarts(
    int first, int last, const ChainPixels& pixels,
    std::vector<Candidate>* starts) const {
  std::vector<Candidate> refined;
  std::vector<int> window_rows(rows_.begin() + first, rows_.begin() + last + 1);
  for (Candidate& c : *starts) {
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
  std::vector<Candidate> kept;
  for (Candidate& c : refined) {
    if (kept.empty() || (kept.size() == 1 &&
                         AngleBetweenDeg(c.model.plane, kept[0].model.plane) >
                             options_.distinct_min_angle_deg)) {
      kept.push_back(std::move(c));
    }
  }
  return kept;
}

double ChainSolver::Fit(int first, int last, int grow_from) {
  const ChainRays rays = Rays(first, last);
  const ChainPixels pixels = Pixels(first, last);
  FitState state;
  std::vector<Candidate> starts;
  if (grow_from < 0) {
    starts = SearchStarts(first, last, rays, &state.genetic);
  } else if (!GrowStarts(first, last, grow_from, &state.genetic, &starts)) {
    return kInf;
  }
  state.candidates = RefineStarts(first, last, pixels, &starts);
  const double error =
      state.candidates.empty() ? kInf : state.candidates[0].refine.final_rms_px;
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

bool ChainSolver::SplitHalves(int first, int last, const Candidate& chosen,
                              double* angle, double* sd_a, double* sd_b) const {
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

bool ChainSolver::TryJointOffsets(int first, int last,
                                  Candidate* chosen) const {
  if (K_ < 1) return false;
  RefineOptions ro = options_.refine;
  ro.joint_offsets = true;
  Candidate c = *chosen;
  c.refine = RefineChain(Pixels(first, last), camera_, options_.constraint, ro,
                         &c.model, &c.priors);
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

bool ChainSolver::MeanLengths(const std::vector<int>& rows, const Plane& plane,
                              const PlaneFrame& pf, double s,
                              std::vector<double>* lengths) const {
  lengths->assign(K_, 0.0);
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
    (*lengths)[i] = sum / n;
  }
  return true;
}

void ChainSolver::StartPriors(int F, double first_length,
                              ChainPriors* priors) const {
  priors->pixel_sd = options_.prior_pixel_sd;
  priors->angle_sd_rad = options_.fill_angle_sd_deg * M_PI / 180.0;
  priors->first_joint_sd =
      std::max(options_.pelvis_sd_thigh * first_length, 1e-6);
  priors->first_length_reference = reference_thigh_;
  priors->first_length_sd = options_.leg_length_sd;
  priors->first_joint_target.assign(F, Eigen::Vector3d::Constant(NAN));
  priors->first_joint_axis.assign(F, Eigen::Vector3d::Constant(NAN));
  priors->first_joint_axis_weight = options_.pelvis_axis_weight;
  priors->angle_target.assign(static_cast<size_t>(F) * K_, NAN);
  priors->angle_target_sd.assign(static_cast<size_t>(F) * K_, NAN);
}

std::vector<double> ChainSolver::UsualBends(const Plane& plane,
                                            const PlaneFrame& pf,
                                            double s) const {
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
  return bend;
}

bool ChainSolver::BuildModel(const std::vector<int>& rows, const Plane& plane,
                             double s, const std::vector<double>* lengths,
                             ChainModel* model, ChainPriors* priors) const {
  const PlaneFrame pf = PlaneFrame::Of(plane);
  const int F = static_cast<int>(rows.size());
  model->plane = plane;
  model->reference_scale = s;
  model->origin.assign(F, Eigen::Vector2d::Zero());
  model->angles.assign(static_cast<size_t>(F) * K_, 0.0);
  if (lengths) {
    model->lengths = *lengths;
  } else if (!MeanLengths(rows, plane, pf, s, &model->lengths)) {
    return false;
  }
  const std::vector<double>& L = model->lengths;
  StartPriors(F, L[0], priors);
  const std::vector<double> bend = UsualBends(plane, pf, s);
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
      HiddenJointAngles(pos, L, h, target, bend, angle);
    }
    int first = 0;
    while (first < J_ && !has[first]) ++first;
    if (first == J_) return false;
    Eigen::Vector2d origin = pos[first];
    for (int i = first - 1; i >= 0; --i) {
      origin -= L[i] * Eigen::Vector2d(std::cos(angle[i]), std::sin(angle[i]));
    }
    model->origin[f] = origin;
  }
  return true;
}

bool ChainSolver::RefreshFillTargets(const std::vector<int>& rows,
                                     ChainModel* model,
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
        const int n = static_cast<int>(std::upper_bound(t.begin(), t.end(), r) -
                                       t.begin());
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

std::vector<Eigen::Vector3d> ChainSolver::SeedNormals(int first,
                                                      int last) const {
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

GeneticSummary ChainSolver::Search(const ChainRays& rays, int first) const {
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

}  // namespace coplanar::solver_internal
