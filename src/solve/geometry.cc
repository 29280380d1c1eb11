#include "coplanar/solve/geometry.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "coplanar/core/error.h"

namespace coplanar {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kDegPerRad = 180.0 / M_PI;
}  // namespace

const char* ToString(PlaneConstraint constraint) {
  switch (constraint) {
    case PlaneConstraint::kGeneral:
      return "general";
    case PlaneConstraint::kFrontoParallel:
      return "fronto-parallel";
    case PlaneConstraint::kParallelToY:
      return "y-parallel";
  }
  return "general";
}

PlaneConstraint PlaneConstraintFromString(const std::string& name) {
  if (name == "general") return PlaneConstraint::kGeneral;
  if (name == "fronto-parallel") return PlaneConstraint::kFrontoParallel;
  if (name == "y-parallel" || name == "ny=0") {
    return PlaneConstraint::kParallelToY;
  }
  throw InputError("unknown plane constraint '" + name +
                   "' (general|fronto-parallel|y-parallel)");
}

int NumPlaneUnknowns(PlaneConstraint constraint) {
  switch (constraint) {
    case PlaneConstraint::kGeneral:
      return 2;
    case PlaneConstraint::kFrontoParallel:
      return 0;
    case PlaneConstraint::kParallelToY:
      return 1;
  }
  return 2;
}

Eigen::Vector3d Plane::UnitNormal() const {
  return ScaledNormal().normalized();
}

double Plane::Distance() const { return 1.0 / ScaledNormal().norm(); }

Plane Plane::FromNormal(const Eigen::Vector3d& normal) {
  return {normal.x() / normal.z(), normal.y() / normal.z()};
}

double AngleBetweenDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  // atan2 of |a x b| and a . b is accurate at small angles, unlike acos.
  const double c = a.cross(b).norm();
  const double d = a.dot(b);
  return std::atan2(c, d) * kDegPerRad;
}

double AngleBetweenDeg(const Plane& a, const Plane& b) {
  return AngleBetweenDeg(a.ScaledNormal(), b.ScaledNormal());
}

bool IntersectRayPlane(const Plane& plane, const Eigen::Vector3d& ray,
                       Eigen::Vector3d* camera, double min_angle_deg) {
  const Eigen::Vector3d n = plane.ScaledNormal();
  const double dot = n.dot(ray);
  const double limit =
      std::sin(min_angle_deg / kDegPerRad) * n.norm() * ray.norm();
  if (!(dot > limit) || !(dot > 0.0)) return false;
  *camera = ray / dot;
  return true;
}

bool DepthsOnPlane(const ChainRays& chain, const Plane& plane,
                   std::vector<double>* depths, double min_angle_deg) {
  depths->resize(chain.rays.size());
  Eigen::Vector3d x;
  for (size_t i = 0; i < chain.rays.size(); ++i) {
    if (!chain.visible.empty() && !chain.visible[i]) {
      (*depths)[i] = std::numeric_limits<double>::quiet_NaN();
      continue;
    }
    if (!IntersectRayPlane(plane, chain.rays[i], &x, min_angle_deg)) {
      return false;
    }
    (*depths)[i] = x.z();
  }
  return true;
}

bool LinkLengthsOnPlane(const ChainRays& chain, const Plane& plane,
                        std::vector<double>* lengths, double min_angle_deg) {
  std::vector<double> depths;
  if (!DepthsOnPlane(chain, plane, &depths, min_angle_deg)) return false;
  const int links = chain.num_links();
  lengths->resize(static_cast<size_t>(chain.num_frames()) * links);
  for (int f = 0; f < chain.num_frames(); ++f) {
    for (int l = 0; l < links; ++l) {
      const size_t a = static_cast<size_t>(f) * chain.num_joints + l;
      (*lengths)[static_cast<size_t>(f) * links + l] =
          (chain.rays[a] * depths[a] - chain.rays[a + 1] * depths[a + 1])
              .norm();
    }
  }
  return true;
}

namespace {

// Mean over links of var/mean^2 of frame-major lengths (shifted sums).
// NaN lengths (a hidden end) are left out; a link with fewer than 2 lengths
// is left out; +inf when no link is left.
double CriterionFromLengths(const std::vector<double>& lengths, int frames,
                            int links) {
  if (frames < 1 || links < 1) return kInf;
  double total = 0.0;
  int used = 0;
  for (int l = 0; l < links; ++l) {
    double shift = NAN, s = 0.0, s2 = 0.0;
    int n = 0;
    for (int f = 0; f < frames; ++f) {
      const double length = lengths[static_cast<size_t>(f) * links + l];
      if (!std::isfinite(length)) continue;
      if (n == 0) shift = length;
      const double d = length - shift;
      s += d;
      s2 += d * d;
      ++n;
    }
    if (n < 2) continue;
    const double mean_d = s / n;
    const double var = std::max(0.0, s2 / n - mean_d * mean_d);
    const double mean = shift + mean_d;
    if (!(mean > 0.0)) return kInf;
    total += var / (mean * mean);
    ++used;
  }
  return used > 0 ? total / used : kInf;
}

}  // namespace

double LengthCriterion(const ChainRays& chain, const Plane& plane,
                       double min_angle_deg) {
  std::vector<double> lengths;
  if (!LinkLengthsOnPlane(chain, plane, &lengths, min_angle_deg)) return kInf;
  return CriterionFromLengths(lengths, chain.num_frames(), chain.num_links());
}

double LengthCriterion(const ChainRays& chain,
                       const std::vector<double>& depths) {
  const int links = chain.num_links();
  std::vector<double> lengths(static_cast<size_t>(chain.num_frames()) * links);
  for (int f = 0; f < chain.num_frames(); ++f) {
    for (int l = 0; l < links; ++l) {
      const size_t a = static_cast<size_t>(f) * chain.num_joints + l;
      lengths[static_cast<size_t>(f) * links + l] =
          (chain.rays[a] * depths[a] - chain.rays[a + 1] * depths[a + 1])
              .norm();
    }
  }
  return CriterionFromLengths(lengths, chain.num_frames(), links);
}

double CoplanarityCriterion(const ChainRays& chain,
                            const std::vector<double>& depths,
                            const Plane& plane) {
  if (chain.rays.empty()) return 0.0;
  const Eigen::Vector3d n = plane.ScaledNormal();
  double sum = 0.0;
  for (size_t i = 0; i < chain.rays.size(); ++i) {
    const double e = n.dot(chain.rays[i] * depths[i]) - 1.0;
    sum += e * e;
  }
  return sum / chain.rays.size();
}

LengthCriterionEvaluator::LengthCriterionEvaluator(const ChainRays& chain,
                                                   double min_angle_deg)
    : joints_(chain.num_joints),
      frames_(chain.num_frames()),
      sin_min_(std::sin(min_angle_deg / kDegPerRad)) {
  x_.resize(chain.rays.size());
  y_.resize(chain.rays.size());
  norm_.resize(chain.rays.size());
  bool all_visible = true;
  for (size_t i = 0; i < chain.rays.size(); ++i) {
    const bool v = chain.visible.empty() || chain.visible[i];
    all_visible = all_visible && v;
    const Eigen::Vector3d& r = chain.rays[i];
    x_[i] = v ? r.x() / r.z() : 0.0;
    y_[i] = v ? r.y() / r.z() : 0.0;
    norm_[i] = std::sqrt(x_[i] * x_[i] + y_[i] * y_[i] + 1.0);
  }
  if (!all_visible) {
    visible_ = chain.visible;
    link_frames_.assign(std::max(joints_ - 1, 0), 0);
    for (int f = 0; f < frames_; ++f) {
      for (int l = 0; l + 1 < joints_; ++l) {
        link_frames_[l] +=
            visible_[f * joints_ + l] && visible_[f * joints_ + l + 1];
      }
    }
  }
}

double LengthCriterionEvaluator::operator()(const Plane& plane) const {
  const int links = joints_ - 1;
  if (frames_ < 1 || links < 1) return kInf;
  const double nx = plane.nx, ny = plane.ny;
  const double limit = sin_min_ * std::sqrt(nx * nx + ny * ny + 1.0);
  // Up to 8 links on the stack; the chains here have 1-3.
  constexpr int kMaxLinks = 8;
  if (links > kMaxLinks) return kInf;
  double shift[kMaxLinks], s[kMaxLinks] = {}, s2[kMaxLinks] = {};
  if (visible_.empty()) {
    for (int f = 0; f < frames_; ++f) {
      const int base = f * joints_;
      double px = 0, py = 0, pz = 0;
      for (int j = 0; j < joints_; ++j) {
        const int i = base + j;
        const double dot = nx * x_[i] + ny * y_[i] + 1.0;
        if (!(dot > limit * norm_[i])) return kInf;
        const double z = 1.0 / dot;
        const double qx = x_[i] * z, qy = y_[i] * z;
        if (j > 0) {
          const double dx = qx - px, dy = qy - py, dz = z - pz;
          const double length = std::sqrt(dx * dx + dy * dy + dz * dz);
          const int l = j - 1;
          if (f == 0) shift[l] = length;
          const double d = length - shift[l];
          s[l] += d;
          s2[l] += d * d;
        }
        px = qx;
        py = qy;
        pz = z;
      }
    }
    double total = 0.0;
    for (int l = 0; l < links; ++l) {
      const double mean_d = s[l] / frames_;
      const double var = std::max(0.0, s2[l] / frames_ - mean_d * mean_d);
      const double mean = shift[l] + mean_d;
      if (!(mean > 0.0)) return kInf;
      total += var / (mean * mean);
    }
    return total / links;
  }
  // With hidden markers: per link over the frames seeing both ends.
  int seen[kMaxLinks] = {};
  for (int f = 0; f < frames_; ++f) {
    const int base = f * joints_;
    double px = 0, py = 0, pz = 0;
    bool previous = false;
    for (int j = 0; j < joints_; ++j) {
      const int i = base + j;
      if (!visible_[i]) {
        previous = false;
        continue;
      }
      const double dot = nx * x_[i] + ny * y_[i] + 1.0;
      if (!(dot > limit * norm_[i])) return kInf;
      const double z = 1.0 / dot;
      const double qx = x_[i] * z, qy = y_[i] * z;
      if (j > 0 && previous) {
        const double dx = qx - px, dy = qy - py, dz = z - pz;
        const double length = std::sqrt(dx * dx + dy * dy + dz * dz);
        const int l = j - 1;
        if (seen[l] == 0) shift[l] = length;
        const double d = length - shift[l];
        s[l] += d;
        s2[l] += d * d;
        ++seen[l];
      }
      px = qx;
      py = qy;
      pz = z;
      previous = true;
    }
  }
  double total = 0.0;
  int used = 0;
  for (int l = 0; l < links; ++l) {
    if (seen[l] < 2) continue;
    const double mean_d = s[l] / seen[l];
    const double var = std::max(0.0, s2[l] / seen[l] - mean_d * mean_d);
    const double mean = shift[l] + mean_d;
    if (!(mean > 0.0)) return kInf;
    total += var / (mean * mean);
    ++used;
  }
  return used > 0 ? total / used : kInf;
}

EquationCount CountUnknownsAndEquations(int num_links, int num_frames,
                                        PlaneConstraint constraint,
                                        bool per_frame_plane) {
  EquationCount count;
  if (num_links < 1 || num_frames < 1) return count;
  const int k = num_links, n = num_frames;
  const int plane = NumPlaneUnknowns(constraint);
  const int depths = (k + 1) * n - 1;  // less the free scale
  const int rigidity = k * (n - 1);
  if (per_frame_plane) {
    count.unknowns = depths + plane * n;
    // Each frame's k+1 points share that frame's n_u . X: k equations.
    count.equations = k * n + rigidity;
  } else {
    count.unknowns = depths + plane;
    count.equations = ((k + 1) * n - 1) + rigidity;
  }
  return count;
}

namespace {
int MinFrames(int num_links, PlaneConstraint constraint, bool per_frame,
              bool unique) {
  for (int n = 1; n <= 1000; ++n) {
    EquationCount c =
        CountUnknownsAndEquations(num_links, n, constraint, per_frame);
    if (unique ? c.unique() : c.finite()) return n;
  }
  return -1;
}
}  // namespace

int MinFramesForFiniteSolutions(int num_links, PlaneConstraint constraint,
                                bool per_frame_plane) {
  return MinFrames(num_links, constraint, per_frame_plane, false);
}

int MinFramesForUniqueSolution(int num_links, PlaneConstraint constraint,
                               bool per_frame_plane) {
  return MinFrames(num_links, constraint, per_frame_plane, true);
}

FittedPlane FitPlane(const std::vector<Eigen::Vector3d>& points) {
  FittedPlane plane;
  if (points.size() < 3) return plane;
  for (const Eigen::Vector3d& p : points) plane.centroid += p;
  plane.centroid /= static_cast<double>(points.size());
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& p : points) {
    scatter += (p - plane.centroid) * (p - plane.centroid).transpose();
  }
  // Eigenvalues ascending: the first eigenvector spans the least spread.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
  plane.normal = eig.eigenvectors().col(0);
  plane.rms_distance = std::sqrt(std::max(0.0, eig.eigenvalues()[0]) /
                                 static_cast<double>(points.size()));
  return plane;
}

}  // namespace coplanar
