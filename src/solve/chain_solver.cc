// One chain's rows: which joints are detected or anchored, how each link's
// angle is known per row, and the in-plane geometry the fits start from.
#include "solver_impl.h"

namespace coplanar::solver_internal {

ChainSolver::ChainSolver(
    const Tracks2D& tracks, const Camera& camera, const SolveOptions& options,
    const std::string& leg, const Chain& chain, uint64_t seed,
    const std::vector<Eigen::Vector3d>& first_joint_targets,
    double reference_thigh, const std::vector<Eigen::Vector3d>& seed_normals,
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
  pixels_.assign(static_cast<size_t>(R_) * J_, Eigen::Vector2d::Constant(NAN));
  rays_.assign(static_cast<size_t>(R_) * J_, Eigen::Vector3d::Constant(NAN));
  std::vector<Eigen::Vector2d> detected;
  std::vector<size_t> index;
  for (int r = 0; r < R_; ++r) {
    for (int j = 0; j < J_; ++j) {
      const MarkerTrack* m = markers_[j];
      if (m->status[r] == MarkerStatus::kDetected && m->pixel[r].allFinite()) {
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

void ChainSolver::ClassifyRows() {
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

bool ChainSolver::FillRows(int r, int i, int* p, int* n) const {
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

bool ChainSolver::InPlane(int row, int joint, const Plane& plane,
                          const PlaneFrame& pf, double s,
                          Eigen::Vector2d* p) const {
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

bool ChainSolver::DataAngle(int row, int link, const Plane& plane,
                            const PlaneFrame& pf, double s,
                            double* angle) const {
  Eigen::Vector2d a, b;
  if (!InPlane(row, link, plane, pf, s, &a) ||
      !InPlane(row, link + 1, plane, pf, s, &b)) {
    return false;
  }
  const Eigen::Vector2d d = b - a;
  *angle = std::atan2(d.y(), d.x());
  return true;
}

bool ChainSolver::FillAngle(int r, int i, const Plane& plane,
                            const PlaneFrame& pf, double s,
                            double* angle) const {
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

bool ChainSolver::ExtrapolateAngle(int r, int i, const Plane& plane,
                                   const PlaneFrame& pf, double s,
                                   double* angle) const {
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

double ChainSolver::InitialScale(const std::vector<int>& rows,
                                 const Plane& plane) const {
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

}  // namespace coplanar::solver_internal
