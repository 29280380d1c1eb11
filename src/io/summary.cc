#include "coplanar/io/summary.h"

#include <algorithm>
#include <cmath>

namespace coplanar {

namespace {

double Median(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(),
                         [](double x) { return !std::isfinite(x); }),
          v.end());
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double MeanLength(const JointTrajectory* a, const JointTrajectory* b) {
  if (!a || !b) return NAN;
  double sum = 0;
  int n = 0;
  for (size_t i = 0; i < a->camera.size() && i < b->camera.size(); ++i) {
    if (!a->camera[i].allFinite() || !b->camera[i].allFinite()) continue;
    sum += (a->camera[i] - b->camera[i]).norm();
    ++n;
  }
  return n ? sum / n : NAN;
}

}  // namespace

LegSummary SummariseLeg(const Trajectories3D& t, const AnglesResult& angles,
                        const std::string& leg,
                        const std::vector<double>& window_rms_px,
                        const std::string& waist, const std::string& knee,
                        const std::string& ankle) {
  LegSummary s;
  s.leg = leg;
  s.frames = t.num_frames();
  std::vector<const JointTrajectory*> joints;
  for (const auto& j : t.joints) {
    if (j.leg == leg) joints.push_back(&j);
  }
  for (int i = 0; i < t.num_frames() && !joints.empty(); ++i) {
    bool all = true, measured = true;
    for (const JointTrajectory* j : joints) {
      all = all && j->camera[i].allFinite();
      measured = measured && j->source[i] == PointSource::kMeasured;
    }
    if (!all) continue;
    ++s.frames_reconstructed;
    if (measured) {
      ++s.frames_measured;
    } else {
      ++s.frames_model;
    }
  }
  s.windows = static_cast<int>(window_rms_px.size());
  s.median_rms_px = Median(window_rms_px);
  if (const LegAngles* a = angles.Find(leg)) {
    for (double v : a->knee_flexion_deg) {
      if (!std::isfinite(v)) continue;
      s.knee_min_deg =
          std::isnan(s.knee_min_deg) ? v : std::min(s.knee_min_deg, v);
      s.knee_max_deg =
          std::isnan(s.knee_max_deg) ? v : std::max(s.knee_max_deg, v);
    }
  }
  s.thigh_length = MeanLength(t.Find(leg, waist), t.Find(leg, knee));
  s.shank_length = MeanLength(t.Find(leg, knee), t.Find(leg, ankle));
  return s;
}

Json CameraToJson(const Camera& c) {
  Json j = Json::Object();
  j["fx"] = c.fx;
  j["fy"] = c.fy;
  j["cx"] = c.cx;
  j["cy"] = c.cy;
  j["distortion_k1_k2_p1_p2_k3"] = Json::Numbers(
      std::vector<double>(c.distortion.begin(), c.distortion.end()));
  j["image_width"] = c.width;
  j["image_height"] = c.height;
  return j;
}

Json RunSummary::ToJson() const {
  Json j = Json::Object();
  j["version"] = version;
  j["command"] = command;
  Json& in = j["input"];
  in["path"] = input_path;
  in["width"] = width;
  in["height"] = height;
  in["fps"] = fps;
  in["frames"] = frames;
  Json& cam = j["camera"] = CameraToJson(camera);
  cam["source"] = camera_source;
  if (!camera_path.empty()) cam["path"] = camera_path;
  j["units"] = units;
  j["units_note"] = units_note;
  if (!scale_source.empty()) j["scale_source"] = scale_source;
  j["model"] = model;
  j["seed"] = seed;
  Json& legs_json = j["legs"] = Json::Array();
  for (const LegSummary& s : legs) {
    Json l = Json::Object();
    l["leg"] = s.leg;
    l["frames"] = s.frames;
    l["frames_reconstructed"] = s.frames_reconstructed;
    l["frames_measured"] = s.frames_measured;
    l["frames_model"] = s.frames_model;
    l["windows"] = s.windows;
    l["median_rms_px"] = s.median_rms_px;
    l["knee_flexion_min_deg"] = s.knee_min_deg;
    l["knee_flexion_max_deg"] = s.knee_max_deg;
    l["thigh_length"] = s.thigh_length;
    l["shank_length"] = s.shank_length;
    l["plane_view_angle_deg"] = s.view_angle_deg;
    l["normal_sd_deg"] = s.normal_sd_deg;
    legs_json.Push(std::move(l));
  }
  Json& timing = j["timings"] = Json::Array();
  double total = 0;
  for (const StageTiming& t : timings) {
    Json s = Json::Object();
    s["stage"] = t.stage;
    s["seconds"] = t.seconds;
    if (t.frames > 0) {
      s["frames"] = t.frames;
      s["frames_per_s"] = t.seconds > 0 ? t.frames / t.seconds : NAN;
    }
    total += t.seconds;
    timing.Push(std::move(s));
  }
  j["total_seconds"] = total;
  Json& w = j["warnings"] = Json::Array();
  for (const std::string& s : warnings) w.Push(s);
  Json& o = j["outputs"] = Json::Array();
  for (const std::string& s : outputs) o.Push(s);
  j["solver_report"] = solver_report;
  for (const auto& [key, value] : extra.members()) j[key] = value;
  return j;
}

void WriteSummaryJson(const std::string& path, const RunSummary& summary) {
  WriteJsonFile(path, summary.ToJson());
}

}  // namespace coplanar
