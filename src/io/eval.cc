#include "coplanar/io/eval.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

#include "coplanar/core/csv.h"
#include "coplanar/core/error.h"
#include "coplanar/io/angles.h"
#include "coplanar/solve/geometry.h"

namespace coplanar {

void EvalOptions::Check() const {
  if (joints.size() < 2) {
    throw InputError("EvalOptions.joints: needs at least 2 joints, got " +
                     std::to_string(joints.size()));
  }
  if (!(truth_mm_per_unit > 0)) {
    throw InputError("EvalOptions.truth_mm_per_unit: must be > 0, got " +
                     std::to_string(truth_mm_per_unit));
  }
  if (camera) camera->Check("EvalOptions.camera");
}

std::vector<WindowPlane> ReadWindowPlanesCsv(const std::string& path) {
  CsvReader csv(
      path, {"leg", "window", "first_frame", "last_frame", "nx", "ny", "nz"});
  std::vector<WindowPlane> planes;
  while (csv.Next()) {
    WindowPlane p;
    p.leg = csv.Text("leg");
    p.window = csv.Integer("window");
    p.first_frame = csv.Integer("first_frame");
    p.last_frame = csv.Integer("last_frame");
    p.normal =
        Eigen::Vector3d(csv.Number("nx"), csv.Number("ny"), csv.Number("nz"));
    if (p.last_frame < p.first_frame) {
      csv.Fail("last_frame " + std::to_string(p.last_frame) +
               " is before first_frame " + std::to_string(p.first_frame));
    }
    planes.push_back(p);
  }
  return planes;
}

const LegMetrics* EvalResult::Find(const std::string& leg) const {
  for (const LegMetrics& l : legs) {
    if (l.leg == leg) return &l;
  }
  return nullptr;
}

namespace {

double Percent(int part, int whole) {
  return whole > 0 ? 100.0 * part / whole : NAN;
}

// The leg's joints in the truth and the estimate, in EvalOptions::joints
// order (waist, knee, ankle).
struct LegJoints {
  std::vector<const JointTrajectory*> truth, estimate;
};

// Per truth row: are all the leg's true joints inside the camera's image?
// Without a camera every row counts.
std::vector<char> RowsInImage(int truth_frames, const LegJoints& joints,
                              const std::optional<Camera>& camera) {
  std::vector<char> in_image(truth_frames, 1);
  if (!camera) return in_image;
  for (int ti = 0; ti < truth_frames; ++ti) {
    for (const JointTrajectory* t : joints.truth) {
      const Eigen::Vector3d& p = t->camera[ti];
      if (!p.allFinite() || p.z() <= 0) {
        in_image[ti] = 0;
        break;
      }
      const Eigen::Vector2d px = camera->PixelFromCamera(p);
      if (!(px.x() >= 0 && px.y() >= 0 && px.x() < camera->width &&
            px.y() < camera->height)) {
        in_image[ti] = 0;
        break;
      }
    }
  }
  return in_image;
}

// Frames reconstructed (all joints finite), measured or from the model,
// over the truth's frames whose markers are in the image.
void CountCoverage(const std::vector<char>& in_image,
                   const std::vector<std::pair<int, int>>& pairs,
                   const LegJoints& joints, LegMetrics* out) {
  LegMetrics& m = *out;
  const size_t nj = joints.truth.size();
  // A frame absent from the estimate is not reconstructed.
  std::map<int, int> estimate_row;
  for (const auto& [ti, ei] : pairs) estimate_row[ti] = ei;
  const int truth_frames = static_cast<int>(in_image.size());
  m.frames_in_image =
      static_cast<int>(std::count(in_image.begin(), in_image.end(), char{1}));
  for (int ti = 0; ti < truth_frames; ++ti) {
    if (!in_image[ti]) continue;
    auto it = estimate_row.find(ti);
    if (it == estimate_row.end()) continue;
    const int ei = it->second;
    bool all = true, measured = true;
    for (size_t j = 0; j < nj; ++j) {
      all = all && joints.estimate[j]->camera[ei].allFinite();
      measured =
          measured && joints.estimate[j]->source[ei] == PointSource::kMeasured;
    }
    if (!all) continue;
    ++m.frames_reconstructed;
    if (measured) {
      ++m.frames_measured;
    } else {
      ++m.frames_model;
    }
  }
  m.coverage_pct = Percent(m.frames_reconstructed, m.frames_in_image);
  m.measured_pct = Percent(m.frames_measured, m.frames_in_image);
  m.model_pct = Percent(m.frames_model, m.frames_in_image);
}

// P-MPJPE: the mean point error after the best similarity alignment
// (Umeyama) of the estimate to the truth.
void AlignedPointError(const std::vector<std::pair<int, int>>& pairs,
                       const LegJoints& joints, const EvalOptions& options,
                       LegMetrics* out) {
  LegMetrics& m = *out;
  const size_t nj = joints.truth.size();
  std::vector<Eigen::Vector3d> src, dst;
  for (const auto& [ti, ei] : pairs) {
    for (size_t j = 0; j < nj; ++j) {
      const Eigen::Vector3d& t = joints.truth[j]->camera[ti];
      const Eigen::Vector3d& e = joints.estimate[j]->camera[ei];
      if (!t.allFinite() || !e.allFinite()) continue;
      if (options.measured_only &&
          joints.estimate[j]->source[ei] != PointSource::kMeasured) {
        continue;
      }
      src.push_back(e);
      dst.push_back(t);
    }
  }
  m.points_compared = static_cast<int>(src.size());
  if (src.size() >= 3) {
    Eigen::Matrix3Xd s(3, src.size()), d(3, dst.size());
    for (size_t i = 0; i < src.size(); ++i) {
      s.col(i) = src[i];
      d.col(i) = dst[i];
    }
    const Eigen::Matrix4d dst_from_src = Eigen::umeyama(s, d, true);
    if (dst_from_src.allFinite()) {
      const Eigen::Matrix3d sr = dst_from_src.topLeftCorner<3, 3>();
      const Eigen::Vector3d tr = dst_from_src.topRightCorner<3, 1>();
      m.alignment_scale = std::cbrt(sr.determinant());
      double sum = 0, worst = 0;
      for (size_t i = 0; i < src.size(); ++i) {
        const double e = (sr * s.col(i) + tr - d.col(i)).norm();
        sum += e;
        worst = std::max(worst, e);
      }
      const double mean = sum / src.size();
      m.pmpjpe_mm = mean * options.truth_mm_per_unit;
      m.pmpjpe_max_mm = worst * options.truth_mm_per_unit;
      m.pmpjpe_pct_thigh = 100.0 * mean / m.true_thigh_length;
    }
  }
}

// Knee flexion error, no alignment (needs waist, knee, ankle); split by
// whether the true knee is hidden, over the frames in the image (a knee
// outside the image is not what the split is about).
void KneeAngleError(const std::vector<std::pair<int, int>>& pairs,
                    const LegJoints& joints, const std::vector<char>& in_image,
                    const EvalOptions& options, LegMetrics* out) {
  LegMetrics& m = *out;
  const size_t nj = joints.truth.size();
  if (nj >= 3) {
    double sq = 0, bias = 0, worst = 0, sq_hidden = 0, sq_visible = 0;
    int n = 0, n_hidden = 0, n_visible = 0;
    for (const auto& [ti, ei] : pairs) {
      if (options.measured_only) {
        bool measured = true;
        for (size_t j = 0; j < nj; ++j) {
          measured = measured &&
                     joints.estimate[j]->source[ei] == PointSource::kMeasured;
        }
        if (!measured) continue;
      }
      const double t = KneeFlexionDeg(joints.truth[0]->camera[ti],
                                      joints.truth[1]->camera[ti],
                                      joints.truth[2]->camera[ti]);
      const double e = KneeFlexionDeg(joints.estimate[0]->camera[ei],
                                      joints.estimate[1]->camera[ei],
                                      joints.estimate[2]->camera[ei]);
      if (!std::isfinite(t) || !std::isfinite(e)) continue;
      const double err = e - t;
      sq += err * err;
      bias += err;
      worst = std::max(worst, std::fabs(err));
      ++n;
      if (!in_image[ti]) continue;
      // truth.csv's visible = 0 reads as a model point (trajectories.h).
      if (joints.truth[1]->source[ti] != PointSource::kMeasured) {
        sq_hidden += err * err;
        ++n_hidden;
      } else {
        sq_visible += err * err;
        ++n_visible;
      }
    }
    m.knee_frames = n;
    m.knee_frames_hidden = n_hidden;
    if (n > 0) {
      m.knee_rmse_deg = std::sqrt(sq / n);
      m.knee_bias_deg = bias / n;
      m.knee_max_error_deg = worst;
    }
    if (n_hidden > 0) m.knee_rmse_hidden_deg = std::sqrt(sq_hidden / n_hidden);
    if (n_visible > 0)
      m.knee_rmse_visible_deg = std::sqrt(sq_visible / n_visible);
  }
}

// Per window of the leg: the angle between its normal and the best plane
// through the truth's markers over the window's frames; then the worst and
// the median.
void PlaneErrors(const Trajectories3D& truth, const LegJoints& joints,
                 const std::vector<WindowPlane>& planes, LegMetrics* out) {
  LegMetrics& m = *out;
  for (const WindowPlane& p : planes) {
    if (p.leg != m.leg) continue;
    std::vector<Eigen::Vector3d> points;
    for (int ti = 0; ti < truth.num_frames(); ++ti) {
      if (truth.frame[ti] < p.first_frame || truth.frame[ti] > p.last_frame) {
        continue;
      }
      for (const JointTrajectory* t : joints.truth) {
        if (t->camera[ti].allFinite()) points.push_back(t->camera[ti]);
      }
    }
    WindowPlaneError e;
    e.window = p.window;
    e.first_frame = p.first_frame;
    e.last_frame = p.last_frame;
    const FittedPlane best = FitPlane(points);
    const double norm = p.normal.norm();
    if (best.normal.allFinite() && norm > 0) {
      const double c = std::abs(best.normal.dot(p.normal)) / norm;
      e.error_deg = std::acos(std::min(1.0, c)) * 180.0 / M_PI;
      e.truth_planarity = best.rms_distance;
    }
    m.planes.push_back(e);
  }
  std::vector<double> errors;
  for (const WindowPlaneError& e : m.planes) {
    if (std::isfinite(e.error_deg)) errors.push_back(e.error_deg);
  }
  if (errors.empty()) return;
  std::sort(errors.begin(), errors.end());
  m.plane_error_max_deg = errors.back();
  const size_t h = errors.size() / 2;
  m.plane_error_median_deg =
      errors.size() % 2 ? errors[h] : 0.5 * (errors[h - 1] + errors[h]);
}

LegMetrics EvaluateLeg(const Trajectories3D& truth,
                       const Trajectories3D& estimate,
                       const std::vector<std::pair<int, int>>& pairs,
                       const std::string& leg, const EvalOptions& options,
                       const std::vector<WindowPlane>& planes) {
  LegMetrics m;
  m.leg = leg;
  std::vector<const JointTrajectory*> t_joints, e_joints;
  for (const std::string& joint : options.joints) {
    const JointTrajectory* t = truth.Find(leg, joint);
    const JointTrajectory* e = estimate.Find(leg, joint);
    if (!t) throw InputError("truth has no " + leg + " " + joint);
    if (!e) throw InputError("estimate has no " + leg + " " + joint);
    t_joints.push_back(t);
    e_joints.push_back(e);
  }
  m.frames_truth = truth.num_frames();

  const LegJoints joints{t_joints, e_joints};
  const std::vector<char> in_image =
      RowsInImage(truth.num_frames(), joints, options.camera);
  CountCoverage(in_image, pairs, joints, &m);
  // Thigh lengths: mean over frames where both ends are finite.
  auto mean_length = [&](const std::vector<const JointTrajectory*>& js, int n) {
    double sum = 0;
    int count = 0;
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d& a = js[0]->camera[i];
      const Eigen::Vector3d& b = js[1]->camera[i];
      if (!a.allFinite() || !b.allFinite()) continue;
      sum += (a - b).norm();
      ++count;
    }
    return count ? sum / count : NAN;
  };
  m.true_thigh_length = mean_length(t_joints, truth.num_frames());
  m.estimated_thigh_length = mean_length(e_joints, estimate.num_frames());

  AlignedPointError(pairs, joints, options, &m);
  KneeAngleError(pairs, joints, in_image, options, &m);
  PlaneErrors(truth, joints, planes, &m);
  return m;
}

}  // namespace

EvalResult Evaluate(const Trajectories3D& truth, const Trajectories3D& estimate,
                    const EvalOptions& options,
                    const std::vector<WindowPlane>& planes) {
  options.Check();
  EvalResult result;
  result.coverage_in_image = options.camera.has_value();
  result.truth_unit = truth.unit;
  result.estimate_unit = estimate.unit;
  std::map<int, int> estimate_row_of_frame;
  for (int i = 0; i < estimate.num_frames(); ++i) {
    estimate_row_of_frame[estimate.frame[i]] = i;
  }
  std::vector<std::pair<int, int>> pairs;  // (truth row, estimate row)
  for (int i = 0; i < truth.num_frames(); ++i) {
    auto it = estimate_row_of_frame.find(truth.frame[i]);
    if (it != estimate_row_of_frame.end()) pairs.emplace_back(i, it->second);
  }
  if (pairs.empty()) {
    throw InputError("truth and estimate share no frame number");
  }
  result.frames_compared = static_cast<int>(pairs.size());
  std::vector<std::string> legs = options.legs;
  if (legs.empty()) legs = truth.Legs();
  for (const std::string& leg : legs) {
    result.legs.push_back(
        EvaluateLeg(truth, estimate, pairs, leg, options, planes));
  }
  return result;
}

Json EvalResult::ToJson() const {
  Json j = Json::Object();
  j["truth_unit"] = truth_unit;
  j["estimate_unit"] = estimate_unit;
  j["frames_compared"] = frames_compared;
  j["coverage_over"] =
      coverage_in_image ? "frames in the image" : "every frame of the truth";
  Json& legs_json = j["legs"] = Json::Array();
  for (const LegMetrics& m : legs) {
    Json l = Json::Object();
    l["leg"] = m.leg;
    l["frames_truth"] = m.frames_truth;
    l["frames_in_image"] = m.frames_in_image;
    l["frames_reconstructed"] = m.frames_reconstructed;
    l["frames_measured"] = m.frames_measured;
    l["frames_model"] = m.frames_model;
    l["coverage_pct"] = m.coverage_pct;
    l["measured_pct"] = m.measured_pct;
    l["model_pct"] = m.model_pct;
    l["points_compared"] = m.points_compared;
    l["pmpjpe_pct_thigh"] = m.pmpjpe_pct_thigh;
    l["pmpjpe_mm"] = m.pmpjpe_mm;
    l["pmpjpe_max_mm"] = m.pmpjpe_max_mm;
    l["alignment_scale"] = m.alignment_scale;
    l["true_thigh_length"] = m.true_thigh_length;
    l["estimated_thigh_length"] = m.estimated_thigh_length;
    l["knee_frames"] = m.knee_frames;
    l["knee_rmse_deg"] = m.knee_rmse_deg;
    l["knee_bias_deg"] = m.knee_bias_deg;
    l["knee_max_error_deg"] = m.knee_max_error_deg;
    l["knee_frames_hidden"] = m.knee_frames_hidden;
    l["knee_rmse_hidden_deg"] = m.knee_rmse_hidden_deg;
    l["knee_rmse_visible_deg"] = m.knee_rmse_visible_deg;
    l["plane_error_max_deg"] = m.plane_error_max_deg;
    l["plane_error_median_deg"] = m.plane_error_median_deg;
    Json& windows = l["planes"] = Json::Array();
    for (const WindowPlaneError& e : m.planes) {
      Json w = Json::Object();
      w["window"] = e.window;
      w["first_frame"] = e.first_frame;
      w["last_frame"] = e.last_frame;
      w["error_deg"] = e.error_deg;
      w["truth_planarity"] = e.truth_planarity;
      windows.Push(std::move(w));
    }
    legs_json.Push(std::move(l));
  }
  return j;
}

std::string EvalResult::Table() const {
  std::ostringstream s;
  char line[256];
  const char* header = "%-7s %9s %9s %7s %10s %9s %10s %11s %11s %10s\n";
  std::snprintf(line, sizeof(line), header, "leg", "coverage", "measured",
                "model", "P-MPJPE", "P-MPJPE", "knee RMSE", "thigh",
                "hidden knee", "plane max");
  s << line;
  std::snprintf(line, sizeof(line), header, "", "%", "%", "%", "% thigh", "mm",
                "deg", ("est " + estimate_unit).c_str(), "RMSE deg", "deg");
  s << line;
  for (const LegMetrics& m : legs) {
    std::snprintf(
        line, sizeof(line),
        "%-7s %9.1f %9.1f %7.1f %10.2f %9.1f %10.2f %11.4g %11.2f %10.2f\n",
        m.leg.c_str(), m.coverage_pct, m.measured_pct, m.model_pct,
        m.pmpjpe_pct_thigh, m.pmpjpe_mm, m.knee_rmse_deg,
        m.estimated_thigh_length, m.knee_rmse_hidden_deg,
        m.plane_error_max_deg);
    s << line;
  }
  return s.str();
}

}  // namespace coplanar
