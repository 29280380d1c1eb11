#include "coplanar/synth/synth.h"

#include <chrono>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>

#include "coplanar/core/csv.h"
#include "coplanar/core/error.h"
#include "coplanar/core/output_dir.h"
#include "coplanar/core/progress.h"
#include "coplanar/video/video_writer.h"
#include "synth_internal.h"

namespace coplanar {
using namespace synth_internal;

namespace {

[[noreturn]] void Bad(const std::string& field, double value,
                      const std::string& rule) {
  ThrowBadOption(field, value, rule);
}

void CheckFinite(const std::string& field, double value) {
  if (!std::isfinite(value)) Bad(field, value, "must be finite");
}

}  // namespace

void GaitOptions::Check() const {
  CheckFinite("gait.cadence_steps_per_min", cadence_steps_per_min);
  if (!(cadence_steps_per_min > 0 && cadence_steps_per_min <= 300)) {
    Bad("cadence", cadence_steps_per_min, "must be in (0, 300] steps/min");
  }
  if (!(speed_m_s >= 0 && speed_m_s <= 10))
    Bad("speed", speed_m_s, "must be in [0, 10] m/s");
  if (!(stride_m >= 0 && stride_m <= 5))
    Bad("stride", stride_m, "must be in [0, 5] m");
  if (!(hip_flexion_range_deg >= 0 && hip_flexion_range_deg <= 90)) {
    Bad("hip-flexion-range", hip_flexion_range_deg, "must be in [0, 90] deg");
  }
  if (!(knee_flexion_peak_deg >= 0 && knee_flexion_peak_deg <= 120)) {
    Bad("knee-flexion-peak", knee_flexion_peak_deg, "must be in [0, 120] deg");
  }
  for (auto [name, v] :
       {std::pair<const char*, double>{"pelvis-rotation", pelvis_rotation_deg},
        {"pelvis-obliquity", pelvis_obliquity_deg},
        {"hip-adduction", hip_adduction_deg}}) {
    if (!(std::abs(v) <= 30)) Bad(name, v, "must be within +/-30 deg");
  }
  CheckFinite("gait.phase", phase);
}

int SynthOptions::NumFrames() const {
  return duration_s > 0 ? static_cast<int>(std::lround(duration_s * fps))
                        : frames;
}

double SynthOptions::FocalPx() const {
  return focal_px > 0 ? focal_px : 0.78 * width;
}

Camera SynthOptions::MakeCamera() const {
  Camera c;
  c.width = width;
  c.height = height;
  c.fx = c.fy = FocalPx();
  c.cx = principal_x_px >= 0 ? principal_x_px : width / 2.0;
  c.cy = principal_y_px >= 0 ? principal_y_px : height / 2.0;
  c.distortion = distortion;
  return c;
}

void SynthOptions::Check() const {
  if (width < 16 || width > 8192 || width % 2)
    Bad("width", width, "must be even, 16..8192 px");
  if (height < 16 || height > 8192 || height % 2)
    Bad("height", height, "must be even, 16..8192 px");
  if (!(focal_px >= 0) || !std::isfinite(focal_px))
    Bad("focal", focal_px, "must be > 0 px (0 = 0.78 x width)");
  CheckFinite("principal-x", principal_x_px);
  CheckFinite("principal-y", principal_y_px);
  for (int i = 0; i < 5; ++i) {
    CheckFinite("distortion", distortion[i]);
    if (std::abs(distortion[i]) > 2)
      Bad("distortion", distortion[i], "coefficient out of range [-2, 2]");
  }
  if (!(camera_height_m > 0.05 && camera_height_m < 5))
    Bad("camera-height", camera_height_m, "must be in (0.05, 5) m");
  if (!(std::abs(camera_pitch_deg) < 60))
    Bad("camera-pitch", camera_pitch_deg, "must be within +/-60 deg");
  CheckFinite("walk-direction", walk_direction_deg);
  if (!(distance_m >= 1.0 && distance_m <= 50))
    Bad("distance", distance_m, "must be in [1, 50] m");
  CheckFinite("lateral-offset", lateral_offset_m);
  if (!(thigh_length_m >= 0.1 && thigh_length_m <= 1.0))
    Bad("thigh-length", thigh_length_m, "must be in [0.1, 1] m");
  if (!(shank_length_m >= 0.1 && shank_length_m <= 1.0))
    Bad("shank-length", shank_length_m, "must be in [0.1, 1] m");
  if (!(hip_width_m >= 0 && hip_width_m <= 0.6))
    Bad("hip-width", hip_width_m, "must be in [0, 0.6] m");
  gait.Check();
  if (motion == MotionSource::kMocap && mocap.path.empty()) {
    throw InputError("motion: a TRC or C3D file is needed (--motion FILE)");
  }
  if (!(mocap.start_s >= 0) || !std::isfinite(mocap.start_s))
    Bad("motion-start", mocap.start_s, "must be >= 0 s");
  if (!(fps > 0 && fps <= 1000)) Bad("fps", fps, "must be in (0, 1000]");
  if (!(duration_s >= 0 && duration_s <= 3600))
    Bad("duration", duration_s, "must be in [0, 3600] s");
  if (NumFrames() < (motion == MotionSource::kMocap ? 0 : 1) ||
      NumFrames() > 200000) {
    Bad("frames", NumFrames(), "must be in 1..200000 (0 = all of a recording)");
  }
  markers.Check("markers");
  for (const char* name : {"right", "left"}) {
    const LegMarkers* leg = markers.FindLeg(name);
    if (!leg)
      throw InputError(std::string("markers: synth needs a leg named '") +
                       name + "'");
    if (leg->joints != std::vector<std::string>{"waist", "knee", "ankle"}) {
      throw InputError(std::string("markers: leg '") + name +
                       "' must have joints waist, knee, ankle for synth");
    }
  }
  if (!(arm_swing_deg >= 0 && arm_swing_deg <= 60)) {
    ThrowBadOption("SynthOptions.arm_swing_deg", arm_swing_deg,
                   "need 0 .. 60 deg (0 = no arms)");
  }
  if (!(marker_radius_m > 0.002 && marker_radius_m < 0.2))
    Bad("marker-radius", marker_radius_m, "must be in (0.002, 0.2) m");
  if (!(noise_sigma >= 0 && noise_sigma <= 40))
    Bad("noise", noise_sigma, "must be in [0, 40] grey levels");
  if (!(blur_sigma_px >= 0 && blur_sigma_px <= 10))
    Bad("blur", blur_sigma_px, "must be in [0, 10] px");
  if (!(brightness > 0.05 && brightness <= 3))
    Bad("brightness", brightness, "must be in (0.05, 3]");
  if (!(light_gradient >= 0 && light_gradient <= 0.9))
    Bad("light-gradient", light_gradient, "must be in [0, 0.9]");
  if (!(flicker >= 0 && flicker <= 0.5))
    Bad("flicker", flicker, "must be in [0, 0.5]");
  if (!(texture >= 0 && texture <= 3))
    Bad("texture", texture, "must be in [0, 3]");
  ParseClutter(clutter);
  if (crf < 0 || crf > 51) Bad("crf", crf, "must be in 0..51");
}

std::vector<std::pair<int, int>> SynthMarkerMap(const SynthOptions& options) {
  std::vector<std::pair<int, int>> map;
  for (const LegMarkers& leg : options.markers.legs) {
    const int pose_leg = leg.name == "right" ? 0 : 1;
    for (size_t j = 0; j < leg.joints.size(); ++j) {
      map.emplace_back(pose_leg, static_cast<int>(j));
    }
  }
  return map;
}

namespace {

// How much of marker primitive `i` the picture shows: the fraction of its
// disc (sampled at `samples`, unit-disc points) not inside a nearer
// primitive as drawn (its outline grown by kDrawnGrowthPx) nor outside the
// image, and whether its centre is seen.
struct MarkerCover {
  double visible_fraction = 0.0;
  bool centre_visible = false;
};

MarkerCover CoverOf(const std::vector<Prim>& prims, size_t i,
                    const Eigen::Vector3d& x, int width, int height,
                    const std::vector<Eigen::Vector2d>& samples) {
  const Prim& p = prims[i];
  std::vector<size_t> near;
  for (size_t k = i + 1; k < prims.size(); ++k) {
    if (Overlaps(prims[k], p.a, p.ra, kDrawnGrowthPx)) near.push_back(k);
  }
  int covered = 0;
  for (const Eigen::Vector2d& s : samples) {
    const Eigen::Vector2d q = p.a + p.ra * s;
    bool hit = q.x() < -0.5 || q.y() < -0.5 || q.x() > width - 0.5 ||
               q.y() > height - 0.5;
    for (size_t k : near) {
      if (hit) break;
      hit = Overlaps(prims[k], q, 0.0, kDrawnGrowthPx);
    }
    covered += hit;
  }
  MarkerCover cover;
  cover.visible_fraction = 1.0 - covered / static_cast<double>(samples.size());
  bool centre = x.z() > 1e-3 && p.a.x() >= 0 && p.a.y() >= 0 &&
                p.a.x() <= width - 1 && p.a.y() <= height - 1;
  for (size_t k : near) {
    if (!centre) break;
    centre = !Overlaps(prims[k], p.a, 0.0, kDrawnGrowthPx);
  }
  cover.centre_visible = centre;
  return cover;
}

}  // namespace

SynthTruth GenerateTruth(const SynthOptions& options) {
  options.Check();
  SynthTruth truth;
  truth.camera = options.MakeCamera();
  truth.markers = options.markers;
  truth.fps = options.fps;
  truth.seed = options.seed;
  truth.poses = options.motion == MotionSource::kMocap
                    ? MocapPoses(options)
                    : ParametricPoses(options);
  AddArms(options, &truth.poses);
  const int n = static_cast<int>(truth.poses.size());
  const auto map = SynthMarkerMap(options);
  const Clutter clutter = ParseClutter(options.clutter);
  truth.truth.unit = "m";
  truth.truth2d.fps = options.fps;
  truth.truth2d.image_width = options.width;
  truth.truth2d.image_height = options.height;
  for (const LegMarkers& leg : options.markers.legs) {
    for (const std::string& joint : leg.joints) {
      truth.truth2d.AddMarker(leg.name, joint);
      JointTrajectory& j = truth.truth.Add(leg.name, joint);
      (void)j;
    }
  }
  for (int f = 0; f < n; ++f) {
    const double t = f / options.fps;
    truth.truth2d.AddFrame(f, t);
    truth.truth.frame.push_back(f);
    truth.truth.time_s.push_back(t);
  }
  const size_t num_markers = map.size();
  truth.visible_fraction.assign(num_markers, std::vector<double>(n, 0.0));
  truth.radius_px.assign(num_markers, std::vector<double>(n, 0.0));
  truth.centre_visible.assign(num_markers, std::vector<char>(n, 0));
  for (JointTrajectory& j : truth.truth.joints) {
    j.camera.assign(n, Eigen::Vector3d::Constant(std::nan("")));
    j.window.assign(n, -1);
    j.source.assign(n, PointSource::kMissing);
  }
  // Sample points of a unit disc for the covered fraction (about 1300:
  // 0.1 % steps, finer than the tolerance below).
  std::vector<Eigen::Vector2d> samples;
  for (int i = -20; i <= 20; ++i) {
    for (int k = -20; k <= 20; ++k) {
      Eigen::Vector2d s(i / 20.5, k / 20.5);
      if (s.norm() <= 1.0) samples.push_back(s);
    }
  }
  double thigh_sum = 0, shank_sum = 0;
  int length_count = 0;
  for (int f = 0; f < n; ++f) {
    const SynthPose& pose = truth.poses[f];
    for (const SynthPose::Leg& l : pose.legs) {
      if (l.hip.allFinite() && l.knee.allFinite() && l.ankle.allFinite()) {
        thigh_sum += (l.knee - l.hip).norm();
        shank_sum += (l.ankle - l.knee).norm();
        ++length_count;
      }
    }
    const std::vector<Prim> prims =
        BuildScene(pose, truth.camera, options, map, clutter.shirt);
    for (size_t i = 0; i < prims.size(); ++i) {
      const Prim& p = prims[i];
      if (p.kind != Prim::Kind::kMarker) continue;
      const int m = p.marker;
      const SynthPose::Leg& l = pose.legs[map[m].first];
      const int joint = map[m].second;
      const Eigen::Vector3d& x = joint == 0   ? l.hip
                                 : joint == 1 ? l.knee
                                              : l.ankle;
      MarkerTrack& track = truth.truth2d.markers[m];
      JointTrajectory& traj = truth.truth.joints[m];
      traj.camera[f] = x;
      track.pixel[f] = p.a;
      truth.radius_px[m][f] = p.ra;
      bool visible = x.z() > 1e-3 && x.allFinite() && p.a.allFinite();
      const double border = p.ra + 1.0;
      if (visible && (p.a.x() < border || p.a.y() < border ||
                      p.a.x() > options.width - 1 - border ||
                      p.a.y() > options.height - 1 - border)) {
        visible = false;
      }
      if (p.a.allFinite()) {
        const MarkerCover cover =
            CoverOf(prims, i, x, options.width, options.height, samples);
        truth.visible_fraction[m][f] = cover.visible_fraction;
        truth.centre_visible[m][f] = cover.centre_visible;
      }
      if (truth.visible_fraction[m][f] < 1.0 - kHiddenCoverFraction) {
        visible = false;
      }
      track.status[f] = visible ? MarkerStatus::kDetected : MarkerStatus::kLost;
      traj.source[f] = visible ? PointSource::kMeasured : PointSource::kModel;
    }
  }
  if (length_count > 0) {
    truth.thigh_length_m = thigh_sum / length_count;
    truth.shank_length_m = shank_sum / length_count;
  }
  return truth;
}

void WriteTruthCsv(const std::string& path, const SynthTruth& truth) {
  OutputFile out(path);
  out << "frame,time_s,leg,joint,x,y,z,visible\n";
  const Trajectories3D& t = truth.truth;
  for (int f = 0; f < t.num_frames(); ++f) {
    for (size_t m = 0; m < t.joints.size(); ++m) {
      const JointTrajectory& j = t.joints[m];
      out << t.frame[f] << ',' << CsvNumber(t.time_s[f], 9) << ',' << j.leg
          << ',' << j.joint << ',' << CsvNumber(j.camera[f].x(), 10) << ','
          << CsvNumber(j.camera[f].y(), 10) << ','
          << CsvNumber(j.camera[f].z(), 10) << ','
          << (truth.Visible(static_cast<int>(m), f) ? 1 : 0) << '\n';
    }
  }
  out.Close();
}

void WriteTruth2dCsv(const std::string& path, const SynthTruth& truth) {
  OutputFile out(path);
  out << "frame,time_s,leg,joint,u,v,visible,covered\n";
  const Tracks2D& t = truth.truth2d;
  for (int f = 0; f < t.num_frames(); ++f) {
    for (size_t i = 0; i < t.markers.size(); ++i) {
      const MarkerTrack& m = t.markers[i];
      out << t.frame[f] << ',' << CsvNumber(t.time_s[f], 9) << ',' << m.leg
          << ',' << m.joint << ',' << CsvNumber(m.pixel[f].x(), 10) << ','
          << CsvNumber(m.pixel[f].y(), 10) << ','
          << (m.status[f] == MarkerStatus::kDetected ? 1 : 0) << ','
          << CsvNumber(1.0 - truth.visible_fraction[i][f], 4) << '\n';
    }
  }
  out.Close();
}

Tracks2D ReadTruth2dCsv(const std::string& path) {
  CsvReader csv(path, {"frame", "time_s", "leg", "joint", "u", "v", "visible"});
  Tracks2D tracks;
  while (csv.Next()) {
    const int frame = csv.Integer("frame");
    if (tracks.frame.empty() || tracks.frame.back() != frame) {
      if (!tracks.frame.empty() && frame < tracks.frame.back()) {
        csv.Fail("frames must be in increasing order");
      }
      tracks.AddFrame(frame, csv.Number("time_s"));
    }
    MarkerTrack* m = tracks.Find(csv.Text("leg"), csv.Text("joint"));
    if (!m) {
      m = &tracks.AddMarker(csv.Text("leg"), csv.Text("joint"));
    }
    const size_t row = tracks.frame.size() - 1;
    m->pixel[row] = Eigen::Vector2d(csv.Number("u"), csv.Number("v"));
    m->status[row] =
        csv.Integer("visible") ? MarkerStatus::kDetected : MarkerStatus::kLost;
  }
  if (tracks.frame.size() >= 2) {
    const double dt = tracks.time_s[1] - tracks.time_s[0];
    if (dt > 0) tracks.fps = 1.0 / dt;
  }
  return tracks;
}

SynthClipSummary WriteSynthClip(const SynthOptions& options,
                                const std::string& out_dir) {
  options.Check();
  OutputDir out(out_dir);
  SynthClipSummary summary;
  const SynthTruth truth = GenerateTruth(options);
  SynthRenderer renderer(truth, options);
  VideoWriterOptions vw;
  vw.crf = options.crf;
  vw.preset = options.preset;
  vw.threads = 4;  // fixed: x264 output is then the same on any machine
  VideoWriter writer(out.Stage("clip.mp4"), options.width, options.height,
                     options.fps, vw);
  summary.encoder = writer.encoder_name();
  const int n = truth.truth2d.num_frames();
  Progress progress("synth", n);
  using Clock = std::chrono::steady_clock;
  for (int f = 0; f < n; ++f) {
    const auto t0 = Clock::now();
    cv::Mat frame = renderer.Render(f);
    const auto t1 = Clock::now();
    writer.Write(frame);
    const auto t2 = Clock::now();
    summary.render_s += std::chrono::duration<double>(t1 - t0).count();
    summary.encode_s += std::chrono::duration<double>(t2 - t1).count();
    progress.Update(f + 1);
  }
  const auto t0 = Clock::now();
  writer.Close();
  summary.encode_s += std::chrono::duration<double>(Clock::now() - t0).count();
  progress.Finish();
  truth.camera.Save(out.Stage("camera.yml"));
  truth.markers.Save(out.Stage("markers.yml"));
  WriteTruthCsv(out.Stage("truth.csv"), truth);
  WriteTruth2dCsv(out.Stage("truth2d.csv"), truth);
  out.Commit();
  summary.frames = n;
  return summary;
}

}  // namespace coplanar
