// The clip model's outputs: points, their sd and the knee's flexion sd from
// the posterior covariance (every residual is in units of its sd, so the
// covariance is the inverse of J^T J at the optimum).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <climits>
#include <cmath>
#include <functional>
#include <set>
#include <utility>

#include "clip_covariance.h"
#include "clip_state.h"

namespace coplanar::clip {

namespace {

constexpr int kLocal = kFrameSize + kClipSize;  // a row's parameters
using LocalVector = Eigen::Matrix<double, kLocal, 1>;
using LocalMatrix = Eigen::Matrix<double, kLocal, kLocal>;

// A function of a row's parameters [frame block, clip block].
using RowFunction = std::function<Eigen::VectorXd(const LocalVector&)>;

// Central-difference Jacobian of f at x.
Eigen::MatrixXd NumericJacobian(const RowFunction& f, const LocalVector& x) {
  const Eigen::VectorXd f0 = f(x);
  Eigen::MatrixXd J(f0.size(), kLocal);
  for (int k = 0; k < kLocal; ++k) {
    const double h = 1e-6 * std::max(1.0, std::abs(x[k]));
    LocalVector xp = x, xm = x;
    xp[k] += h;
    xm[k] -= h;
    J.col(k) = (f(xp) - f(xm)) / (2.0 * h);
  }
  return J;
}

// The marker `joint` of a row: on the ray of `normalised` (when given)
// where it meets the marker's plane (the leg's plane shifted by its
// offset), else the model's point.
Eigen::Vector3d MarkerPoint(const LocalVector& x, int joint,
                            const Eigen::Vector2d* normalised) {
  double markers[3 * kJoints];
  Markers(x.data(), x.data() + kFrameSize, markers);
  if (!normalised)
    return Eigen::Map<const Eigen::Vector3d>(markers + 3 * joint);
  const PlaneFrameT<double> p(x.data());
  const Eigen::Map<const Eigen::Vector3d> n(p.n);
  const Eigen::Vector3d ray(normalised->x(), normalised->y(), 1.0);
  const double level = p.distance + x[kFrameSize + 2 + joint];
  return ray * (level / n.dot(ray));
}

double FlexionDeg(const Eigen::Vector3d& w, const Eigen::Vector3d& k,
                  const Eigen::Vector3d& a) {
  const Eigen::Vector3d thigh = k - w, shank = a - k;
  return std::atan2(thigh.cross(shank).norm(), thigh.dot(shank)) * 180.0 / M_PI;
}

}  // namespace

namespace {

using ClipCovariance =
    Eigen::Matrix<double, kClipSize, kClipSize, Eigen::RowMajor>;

// The covariance of each row's frame block with itself and with its clip
// block, and of each clip block: frame blocks in time order (the band),
// the rest shared.
bool ComputeCovariance(ceres::Problem* problem,
                       const std::vector<LegState*>& legs,
                       BandedCovariance* covariance) {
  std::vector<double*> banded, shared;
  int first = INT_MAX, last = -1;
  for (LegState* leg : legs) {
    first = std::min(first, leg->first);
    last = std::max(last, leg->last);
  }
  for (int r = first; r <= last; ++r) {
    for (LegState* leg : legs) {
      if (leg->Covers(r)) banded.push_back(leg->frame(r));
    }
  }
  std::vector<double*> all;
  problem->GetParameterBlocks(&all);
  const std::set<double*> in_band(banded.begin(), banded.end());
  for (double* block : all) {
    if (!in_band.count(block)) shared.push_back(block);
  }
  return covariance->Compute(banded, shared, problem);
}

// Row r's local unknowns (its frame block, then the leg's clip block) and
// their joint covariance (NaN without a covariance).
void RowState(const BandedCovariance* covariance, const ClipCovariance& cc,
              LegState* leg, int r, LocalVector* x, LocalMatrix* cov) {
  for (int k = 0; k < kFrameSize; ++k) (*x)[k] = leg->frame(r)[k];
  for (int k = 0; k < kClipSize; ++k) (*x)[kFrameSize + k] = leg->clip[k];
  *cov = LocalMatrix::Constant(NAN);
  if (!covariance) return;
  Eigen::Matrix<double, kFrameSize, kFrameSize, Eigen::RowMajor> ff;
  Eigen::Matrix<double, kFrameSize, kClipSize, Eigen::RowMajor> fc;
  covariance->GetBlock(leg->frame(r), leg->frame(r), ff.data());
  covariance->GetBlock(leg->frame(r), leg->clip.data(), fc.data());
  cov->topLeftCorner<kFrameSize, kFrameSize>() = ff;
  cov->topRightCorner<kFrameSize, kClipSize>() = fc;
  cov->bottomLeftCorner<kClipSize, kFrameSize>() = fc.transpose();
  cov->bottomRightCorner<kClipSize, kClipSize>() = cc;
}

// What every row's output needs, and the reprojection sums over the rows.
struct RowWriter {
  const Camera& camera;
  const ClipModelOptions& options;
  double thigh;
  const BandedCovariance* covariance;  // nullptr when it failed
  ClipModelSummary* summary;
  double squared_px = 0.0;
  int observations = 0;

  void WriteMissing(LegState* leg, int r) const {
    for (JointTrajectory* out : leg->out) {
      out->camera[r] = Eigen::Vector3d::Constant(NAN);
      out->source[r] = PointSource::kMissing;
      out->window[r] = -1;
    }
  }

  // Row r of `leg`: its points (detected markers on their rays when the
  // fit agrees with the image), sources, windows and sds.
  void Write(LegState* leg, const ClipCovariance& cc, int r, int* last_window) {
    LocalVector x;
    LocalMatrix cov;
    RowState(covariance, cc, leg, r, &x, &cov);
    // Which markers are reported on their rays.
    Eigen::Vector2d normalised[kJoints];
    bool on_ray[kJoints];
    double markers[3 * kJoints];
    Markers(x.data(), x.data() + kFrameSize, markers);
    for (int j = 0; j < kJoints; ++j) {
      on_ray[j] = false;
      const MarkerTrack& m = *leg->markers[j];
      if (!Detected(m, r)) continue;
      const Eigen::Vector2d model =
          camera.PixelFromCamera(Eigen::Map<Eigen::Vector3d>(markers + 3 * j));
      const double error = (model - m.pixel[r]).norm();
      squared_px += error * error;
      ++observations;
      on_ray[j] =
          options.measured_on_rays &&
          error <= options.robust_threshold_sd * RowSd(m, r, options.pixel_sd);
      normalised[j] = camera.NormalisedFromPixel(m.pixel[r]);
    }
    const RowFunction points = [&](const LocalVector& p) {
      Eigen::VectorXd v(3 * kJoints);
      for (int j = 0; j < kJoints; ++j) {
        v.segment<3>(3 * j) =
            MarkerPoint(p, j, on_ray[j] ? &normalised[j] : nullptr);
      }
      return v;
    };
    const Eigen::VectorXd value = points(x);
    Eigen::MatrixXd point_cov;
    if (covariance) {
      const Eigen::MatrixXd J = NumericJacobian(points, x);
      point_cov = J * cov * J.transpose();
    }
    int window = -1;
    for (JointTrajectory* out : leg->out)
      window = std::max(window, out->window[r]);
    if (window < 0) window = *last_window;
    *last_window = window;
    for (int j = 0; j < kJoints; ++j) {
      JointTrajectory& out = *leg->out[j];
      out.camera[r] = value.segment<3>(3 * j);
      out.window[r] = window;
      out.source[r] = Detected(*leg->markers[j], r) ? PointSource::kMeasured
                                                    : PointSource::kModel;
      if (covariance)
        WritePointSd(point_cov.block<3, 3>(3 * j, 3 * j), r, &out);
    }
    if (covariance) {
      const RowFunction flexion = [&](const LocalVector& p) {
        const Eigen::VectorXd v = points(p);
        Eigen::VectorXd f(1);
        f[0] = FlexionDeg(v.segment<3>(0), v.segment<3>(3), v.segment<3>(6));
        return f;
      };
      const Eigen::MatrixXd g = NumericJacobian(flexion, x);
      leg->out[1]->angle_sd_deg[r] = std::sqrt((g * cov * g.transpose())(0, 0));
    }
  }

  // The point's sd, and `missing` when it is unknown across its ray (what
  // the image would have fixed): the depth along the ray is mostly the
  // leg's own, shared by its frames, and the similarity of the leg's shape
  // does not depend on it.
  void WritePointSd(const Eigen::Matrix3d& c, int r, JointTrajectory* out) {
    out->sd[r] = std::sqrt(c.trace());
    const Eigen::Vector3d u = out->camera[r].normalized();
    const Eigen::Matrix3d across =
        Eigen::Matrix3d::Identity() - u * u.transpose();
    const double sd_across =
        std::sqrt(std::max(0.0, (across * c * across).trace()));
    if (!(sd_across <= options.max_point_sd_thigh * thigh)) {
      out->camera[r] = Eigen::Vector3d::Constant(NAN);
      out->source[r] = PointSource::kMissing;
      ++summary->points_missing;
    }
  }
};

}  // namespace

void WriteOutputs(const Camera& camera, const ClipModelOptions& options,
                  double thigh, ceres::Problem* problem,
                  const std::vector<LegState*>& legs,
                  ClipModelSummary* summary) {
  BandedCovariance covariance;
  summary->covariance_ok = ComputeCovariance(problem, legs, &covariance);
  RowWriter writer{camera, options, thigh,
                   summary->covariance_ok ? &covariance : nullptr, summary};
  for (LegState* leg : legs) {
    for (JointTrajectory* out : leg->out) {
      out->sd.assign(out->camera.size(), NAN);
      if (out == leg->out[1]) out->angle_sd_deg.assign(out->camera.size(), NAN);
    }
    ClipCovariance cc;
    if (summary->covariance_ok) {
      covariance.GetBlock(leg->clip.data(), leg->clip.data(), cc.data());
    }
    int last_window = -1;
    for (int r = 0; r < int(leg->out[0]->camera.size()); ++r) {
      if (leg->Covers(r)) {
        writer.Write(leg, cc, r, &last_window);
      } else {
        writer.WriteMissing(leg, r);
      }
    }
  }
  summary->rms_px = writer.observations
                        ? std::sqrt(writer.squared_px / writer.observations)
                        : NAN;
}

}  // namespace coplanar::clip
