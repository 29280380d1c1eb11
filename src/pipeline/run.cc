#include "coplanar/pipeline/run.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "coplanar/core/error.h"
#include "coplanar/core/output_dir.h"
#include "coplanar/core/progress.h"
#include "coplanar/io/trc.h"
#include "coplanar/report/report.h"
#include "coplanar/version.h"
#include "coplanar/video/video_reader.h"
#include "render_pass.h"

namespace coplanar {
namespace fs = std::filesystem;

namespace {

std::string Num(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since)
      .count();
}

// Removes an output folder Run() created when it fails before committing
// and leaves it empty (the user gave a new path: leave nothing behind).
class CreatedFolderGuard {
 public:
  explicit CreatedFolderGuard(const std::string& dir) : dir_(dir) {
    std::error_code ec;
    existed_ = fs::exists(dir, ec);
  }
  ~CreatedFolderGuard() {
    if (existed_ || keep_) return;
    std::error_code ec;
    if (fs::is_directory(dir_, ec) && fs::is_empty(dir_, ec)) {
      fs::remove(dir_, ec);
    }
  }
  void Keep() { keep_ = true; }

 private:
  std::string dir_;
  bool existed_ = false;
  bool keep_ = false;
};

// Rows where every marker of `leg` is detected.
int FullyDetectedFrames(const Tracks2D& tracks, const std::string& leg) {
  int count = 0;
  for (int i = 0; i < tracks.num_frames(); ++i) {
    bool all = true, any = false;
    for (const MarkerTrack& m : tracks.markers) {
      if (m.leg != leg) continue;
      any = true;
      all = all && m.status[i] == MarkerStatus::kDetected;
    }
    count += any && all;
  }
  return count;
}

int DetectedMarkerFrames(const Tracks2D& tracks) {
  int count = 0;
  for (const MarkerTrack& m : tracks.markers) {
    for (MarkerStatus s : m.status) count += s == MarkerStatus::kDetected;
  }
  return count;
}

// Links of a leg from its joints top to bottom.
std::vector<std::pair<std::string, std::string>> LinksOf(
    const LegMarkers& leg) {
  std::vector<std::pair<std::string, std::string>> links;
  for (size_t i = 0; i + 1 < leg.joints.size(); ++i) {
    links.emplace_back(leg.joints[i], leg.joints[i + 1]);
  }
  return links;
}

Json TracksReportJson(const Tracks2D& tracks) {
  Json j = Json::Object();
  for (const std::string& leg : tracks.Legs()) {
    Json& l = j[leg];
    for (const MarkerTrack& m : tracks.markers) {
      if (m.leg != leg) continue;
      int det = 0, pred = 0, lost = 0;
      for (MarkerStatus s : m.status) {
        det += s == MarkerStatus::kDetected;
        pred += s == MarkerStatus::kPredicted;
        lost += s == MarkerStatus::kLost;
      }
      Json& mj = l[m.joint];
      mj["detected"] = det;
      mj["predicted"] = pred;
      mj["lost"] = lost;
    }
    l["frames_all_detected"] = FullyDetectedFrames(tracks, leg);
  }
  return j;
}

Json WindowsJson(const std::vector<WindowSolution>& windows) {
  Json arr = Json::Array();
  for (const WindowSolution& w : windows) {
    Json j = Json::Object();
    j["leg"] = w.leg;
    j["window"] = w.window;
    j["first_frame"] = w.first_frame_number;
    j["last_frame"] = w.last_frame_number;
    j["frames_fitted"] = w.num_frames;
    j["normal"] = Json::Numbers({w.normal.x(), w.normal.y(), w.normal.z()});
    j["rms_px"] = w.rms_px;
    j["normal_sd_deg"] = w.normal_sd_deg;
    j["ambiguity_margin"] = w.ambiguity_margin;
    j["link_lengths"] = Json::Numbers(w.link_lengths);
    arr.Push(std::move(j));
  }
  return arr;
}

}  // namespace

void CheckReconstructedSomething(const SolveResult& result,
                                 const std::string& input) {
  const Trajectories3D& t = result.trajectories;
  for (const JointTrajectory& j : t.joints) {
    for (const Eigen::Vector3d& p : j.camera) {
      if (p.allFinite()) return;
    }
  }
  int degenerate = 0;
  for (const WindowSolution& w : result.windows) {
    degenerate += !std::isfinite(w.d) || !w.normal.allFinite();
  }
  std::string why;
  if (result.windows.empty()) {
    why = "the solver found no window with enough frames";
  } else if (degenerate == static_cast<int>(result.windows.size())) {
    why =
        "every window's plane is degenerate (markers on one pixel, or no "
        "motion)";
  } else {
    why = "every 3D point is missing or not finite (" +
          std::to_string(result.windows.size()) + " windows)";
  }
  ThrowInputError(input, "nothing reconstructed: " + why);
}

void RunOptions::Check() const {
  if (video_path.empty()) throw InputError("missing input video");
  if (out_dir.empty()) throw InputError("--out: an output folder is required");
  const int cameras = !camera_path.empty() + (focal_px != 0) + (hfov_deg != 0);
  if (cameras == 0) {
    throw InputError(
        "no camera: give --camera CAM.yml, or --focal-px F or --hfov DEG "
        "without a calibration");
  }
  if (cameras > 1) {
    throw InputError("give only one of --camera, --focal-px and --hfov");
  }
  if (focal_px != 0 && !(focal_px > 0 && std::isfinite(focal_px))) {
    throw InputError("--focal-px: must be > 0 pixels, got " + Num(focal_px));
  }
  if (hfov_deg != 0 && !(hfov_deg > 0 && hfov_deg < 180)) {
    throw InputError("--hfov: must be in (0, 180) degrees, got " +
                     Num(hfov_deg));
  }
  if (thigh_length_m != 0 &&
      !(thigh_length_m > 0 && std::isfinite(thigh_length_m))) {
    throw InputError("--thigh-length: must be > 0 metres, got " +
                     Num(thigh_length_m));
  }
  if (subject_height_m != 0 &&
      !(subject_height_m > 0.3 && subject_height_m < 3.0)) {
    throw InputError("--subject-height: must be in (0.3, 3) metres, got " +
                     Num(subject_height_m));
  }
  if (solve.model == LegModel::kPerFramePlane) {
    throw InputError(
        "--model: 'per-frame-plane' is for coplanar solve (run takes "
        "two-link|single-link)");
  }
  overlay.Check();
  if (write_animation) animation.Check();
  video.Check();
  anchor.Check();
  exports.Check(0);
  if (write_report) report.Check();
}

Camera ResolveCamera(const RunOptions& options, int width, int height,
                     std::string* source) {
  Camera camera;
  if (!options.camera_path.empty()) {
    camera = Camera::Load(options.camera_path);
    if (camera.width > 0 && camera.height > 0 &&
        (camera.width != width || camera.height != height)) {
      ThrowInputError(options.camera_path,
                      "camera is for " + std::to_string(camera.width) + "x" +
                          std::to_string(camera.height) + " images but " +
                          options.video_path + " is " + std::to_string(width) +
                          "x" + std::to_string(height));
    }
    if (camera.width <= 0 || camera.height <= 0) {
      camera.width = width;
      camera.height = height;
    }
    if (source) *source = "file";
    return camera;
  }
  if (options.focal_px > 0) {
    camera = Camera::FromFocal(width, height, options.focal_px);
    if (source) *source = "focal-px";
  } else {
    camera = Camera::FromHorizontalFov(width, height, options.hfov_deg);
    if (source) *source = "hfov";
  }
  camera.Check(options.focal_px > 0 ? "--focal-px" : "--hfov");
  return camera;
}

namespace {

using internal::StageFn;

// --- Run()'s steps, in order. ---

// The marker set, the video's size and rate, the camera and the solver's
// options with the scale (metres always: from the thigh, else the
// subject's height, Winter's thigh 0.245 x height, else a default height).
// Nothing is created before the inputs are known good.
void ResolveInputs(const RunOptions& options, RunResult* result,
                   SolveOptions* solve_options, double* height_m) {
  RunSummary& summary = result->summary;
  result->markers = options.markers_path.empty()
                        ? MarkerSet::Default()
                        : MarkerSet::Load(options.markers_path);
  {
    VideoReader probe(options.video_path);
    summary.width = probe.width();
    summary.height = probe.height();
    summary.fps = probe.fps();
    summary.frames = probe.frame_count();
  }
  options.exports.Check(summary.fps);  // the filter's cutoff vs the rate
  result->camera = ResolveCamera(options, summary.width, summary.height,
                                 &summary.camera_source);
  summary.camera = result->camera;
  summary.camera_path = options.camera_path;
  if (summary.camera_source != "file") {
    const std::string w =
        "no calibration: camera from " +
        std::string(summary.camera_source == "hfov" ? "--hfov" : "--focal-px") +
        " (focal " + Num(result->camera.fx) +
        " px, principal point at the centre, no distortion); the 3D accuracy "
        "depends on how close this is to the real lens";
    Warn(w);
    summary.warnings.push_back(w);
  }

  *solve_options = options.solve;
  double& height = *height_m;
  height = options.subject_height_m;
  if (options.thigh_length_m > 0) {
    solve_options->known_thigh_length_m = options.thigh_length_m;
    summary.scale_source = "thigh-length";
    if (!(height > 0)) height = options.thigh_length_m / kThighPerBodyHeight;
  } else {
    summary.scale_source = height > 0 ? "subject-height" : "default-height";
    if (!(height > 0)) {
      height = kDefaultSubjectHeightM;
      const std::string w =
          "no --thigh-length or --subject-height: metres assume a " +
          Num(height) + " m subject (thigh " +
          Num(kThighPerBodyHeight * height) +
          " m); lengths, speeds and the floor scale with the true height";
      Warn(w);
      summary.warnings.push_back(w);
    }
    solve_options->known_thigh_length_m = kThighPerBodyHeight * height;
  }
  if (!result->markers.legs.empty()) {
    solve_options->links = LinksOf(result->markers.legs.front());
  }
  solve_options->Check();
}

// Pass 1: decode, detect, track, label; refuses a video without markers.
TrackReport TrackPass(const RunOptions& options,
                      const SolveOptions& solve_options, RunResult* result) {
  RunSummary& summary = result->summary;
  TrackVideoOptions track_options = options.track;
  track_options.markers = result->markers;
  track_options.progress = options.progress && !IsQuiet();
  track_options.Check();
  if (!IsQuiet()) Info("pass 1: decode, detect, track " + options.video_path);
  TrackVideoResult tracked = TrackVideo(options.video_path, track_options);
  result->tracks = std::move(tracked.tracks);
  RoundAsWritten(&result->tracks);  // run and solve on tracks2d.csv agree
  const Tracks2D& tracks = result->tracks;
  summary.timings.push_back(
      {"decode", tracked.seconds_decode, tracks.num_frames()});
  summary.timings.push_back(
      {"detect", tracked.seconds_detect, tracks.num_frames()});
  summary.timings.push_back(
      {"track", tracked.seconds_track, tracks.num_frames()});
  if (summary.fps <= 0 && tracks.fps > 0) summary.fps = tracks.fps;
  // Frames read against the container's count (a cut file, --allow-truncated).
  {
    Json& video = summary.extra["video"] = Json::Object();
    video["frames_read"] = tracks.num_frames();
    video["frames_in_container"] = static_cast<double>(summary.frames);
    video["truncated"] = summary.frames > tracks.num_frames();
  }
  summary.frames = tracks.num_frames();
  if (tracks.num_frames() == 0) {
    ThrowInputError(options.video_path, "no frame could be decoded");
  }

  // The solver needs a leg with every marker seen in a few frames (paper
  // Table 1: two links in one plane need 3 frames, one link 4); without one
  // the video has no usable markers. Other legs are the solver's to judge
  // (hidden markers are filled from the model and the other leg).
  const int min_frames = solve_options.model == LegModel::kSingleLink ? 4 : 3;
  int best_leg_frames = 0;
  for (const std::string& leg : tracks.Legs()) {
    best_leg_frames =
        std::max(best_leg_frames, FullyDetectedFrames(tracks, leg));
  }
  if (best_leg_frames < min_frames) {
    ThrowInputError(
        options.video_path,
        "no markers found (" + std::to_string(DetectedMarkerFrames(tracks)) +
            " marker detections in " + std::to_string(tracks.num_frames()) +
            " frames; no leg had all its markers in " +
            std::to_string(min_frames) +
            " frames); check the colours with --markers");
  }

  return std::move(tracked.report);
}

// The solve on the tracks alone, every joint of the tracks in the output,
// the guard on unanchored model points, and the units.
void SolveStep(const RunOptions& options, const SolveOptions& solve_options,
               double height_m, RunResult* result) {
  using Clock = std::chrono::steady_clock;
  RunSummary& summary = result->summary;
  const Tracks2D& tracks = result->tracks;
  if (!IsQuiet()) Info("solving planes and 3D per window");
  auto t_solve = Clock::now();
  try {
    result->solve = SolveTracks(tracks, result->camera, solve_options);
  } catch (const InputError& e) {
    ThrowInputError(options.video_path, e.what());
  }
  summary.timings.push_back({"solve", Seconds(t_solve), tracks.num_frames()});
  ThrowIfInterrupted();  // a signal during the solve: stop before writing
  Trajectories3D& trajectories = result->solve.trajectories;
  // Every leg and joint of the tracks appears in the outputs (NaN when the
  // solver left it out).
  for (const MarkerTrack& m : tracks.markers) {
    if (!trajectories.Find(m.leg, m.joint)) trajectories.Add(m.leg, m.joint);
  }
  // Guard: model points resting on extrapolations alone become NaN (the
  // clip model's own sd decides instead).
  AnchorReport anchor;
  if (!result->markers.legs.empty() && !options.solve.clip.enabled) {
    anchor =
        DropUnanchoredModelPoints(tracks, result->markers.legs.front().joints,
                                  options.anchor, &trajectories);
  }
  CheckReconstructedSomething(result->solve, options.video_path);
  summary.extra["unanchored_model_points_dropped"] = anchor.dropped;
  if (options.solve.clip.enabled) {
    summary.extra["clip_model_points_missing"] =
        result->solve.clip.points_missing;
  }
  summary.units = trajectories.unit;
  if (trajectories.unit == "m") {
    summary.units_note =
        "metres: the mean thigh (waist-knee) length is " +
        Num(solve_options.known_thigh_length_m) + " m (" +
        (summary.scale_source == "thigh-length" ? std::string("--thigh-length")
         : summary.scale_source == "subject-height"
             ? "0.245 x --subject-height " + Num(height_m) + " m"
             : "0.245 x a default height of " + Num(height_m) + " m") +
        ")";
  } else {
    summary.units_note =
        "relative: 1 = the clip's mean thigh (waist-knee) length; give "
        "--thigh-length METRES for metres";
  }
}

// Knee angles, the world frame, filter and gait events, and each leg's
// summary with its warnings.
ExportResult Analyse(const RunOptions& options, double height_m,
                     RunResult* result, AnglesOptions* angle_options,
                     ExportOptions* export_options) {
  RunSummary& summary = result->summary;
  const Tracks2D& tracks = result->tracks;
  Trajectories3D& trajectories = result->solve.trajectories;
  if (!result->markers.legs.empty() &&
      result->markers.legs.front().joints.size() >= 3) {
    const auto& j = result->markers.legs.front().joints;
    angle_options->waist = j[0];
    angle_options->knee = j[1];
    angle_options->ankle = j[2];
  }
  result->angles = ComputeAngles(trajectories, *angle_options);
  // World frame, filter, gait events (trajectories get their world points).
  const double rate_hz = summary.fps > 0 ? summary.fps : 30.0;
  *export_options = options.exports;
  export_options->angles = *angle_options;
  export_options->world.ankle_height = kAnkleHeightPerBodyHeight * height_m;
  const ExportResult exported =
      AnalyseForExport(&trajectories, rate_hz, *export_options);
  for (const std::string& w : exported.warnings) {
    Warn(w);
    summary.warnings.push_back(w);
  }
  summary.extra["world_frame"] = exported.world_json;
  summary.extra["gait"] = exported.gait_json;
  for (const std::string& leg : tracks.Legs()) {
    std::vector<double> rms;
    double view = NAN, sd = NAN;
    for (const WindowSolution& w : result->solve.windows) {
      if (w.leg != leg) continue;
      rms.push_back(w.rms_px);
      if (!(view >= w.view_angle_deg)) view = w.view_angle_deg;
      if (!(sd >= w.normal_sd_deg)) sd = w.normal_sd_deg;
    }
    LegSummary ls = SummariseLeg(trajectories, result->angles, leg, rms,
                                 angle_options->waist, angle_options->knee,
                                 angle_options->ankle);
    ls.view_angle_deg = view;
    ls.normal_sd_deg = sd;
    if (view > kObliqueViewWarnDeg) {
      const std::string w =
          leg + " leg: its plane is seen " + Num(std::round(view)) +
          " deg from face-on (more than " + Num(kObliqueViewWarnDeg) +
          "): its depth is poorly determined and the leg's departures from "
          "its plane weigh more (recorded gait seen at 60 deg: 8.5 % of the "
          "thigh, knee 4.9 deg RMS); film closer to a side view";
      Warn(w);
      summary.warnings.push_back(w);
    }
    summary.legs.push_back(std::move(ls));
  }
  return exported;
}

// summary.json (the tracking and windows reports added) and report.html
// from the staged files, as `coplanar report DIR` reads a finished folder.
void WriteSummaryAndReport(const RunOptions& options, const TrackReport& report,
                           const StageFn& stage, RunResult* result) {
  RunSummary& summary = result->summary;
  const Tracks2D& tracks = result->tracks;
  summary.solver_report = result->solve.BriefReport();
  Json& tracking = summary.extra["tracking"] = TracksReportJson(tracks);
  {
    const TrackReport& rep = report;
    Json& found = tracking["legs_found"] = Json::Array();
    for (const std::string& l : rep.legs_found) found.Push(l);
    Json& missing = tracking["legs_missing"] = Json::Array();
    for (const std::string& l : rep.legs_missing) missing.Push(l);
    Json& implausible = tracking["implausible_frames"] = Json::Object();
    for (const auto& [leg, rows] : rep.implausible) {
      implausible[leg] = static_cast<int>(rows.size());
    }
    tracking["full_frame_searches"] = rep.full_frame_searches;
    tracking["window_searches"] = rep.window_searches;
  }
  summary.extra["windows"] = WindowsJson(result->solve.windows);
  const std::string report_path =
      options.write_report ? stage("report.html") : std::string();
  WriteSummaryJson(stage("summary.json"), summary);
  if (options.write_report) {
    // From the staged files, as `coplanar report DIR` reads a finished one.
    WriteReport(fs::path(report_path).parent_path().string(), report_path,
                options.report);
  }
}

}  // namespace

RunResult Run(const RunOptions& options) {
  options.Check();
  using Clock = std::chrono::steady_clock;
  RunResult result;
  RunSummary& summary = result.summary;
  summary.version = COPLANAR_VERSION;
  summary.command = options.command_line;
  summary.input_path = options.video_path;
  summary.model = ToString(options.solve.model);
  summary.seed = options.solve.seed;
  SolveOptions solve_options;
  double height_m = 0;  // the subject's, from the flags or the default
  ResolveInputs(options, &result, &solve_options, &height_m);

  CreatedFolderGuard folder_guard(options.out_dir);
  // Throws when not writable, locked by another run, or holding an input.
  OutputDir out(options.out_dir, {options.video_path, options.camera_path,
                                  options.markers_path});
  const StageFn stage = [&](const std::string& name) {
    summary.outputs.push_back(name);
    return out.Stage(name);
  };

  const TrackReport report = TrackPass(options, solve_options, &result);
  SolveStep(options, solve_options, height_m, &result);

  auto t_write = Clock::now();
  AnglesOptions angle_options;
  ExportOptions export_options;
  const ExportResult exported =
      Analyse(options, height_m, &result, &angle_options, &export_options);
  const Trajectories3D& trajectories = result.solve.trajectories;
  const double rate_hz = summary.fps > 0 ? summary.fps : 30.0;
  WriteTracksCsv(stage("tracks2d.csv"), result.tracks);
  WriteTrajectoriesCsv(stage("trajectories.csv"), trajectories);
  WritePlanesCsv(stage("planes.csv"), result.solve.windows);
  WriteAnglesCsv(stage("angles.csv"), result.angles, &exported.angles);
  WriteExports(exported, rate_hz, export_options, stage);
  result.markers.Save(stage("markers.yml"));
  result.camera.Save(stage("camera.yml"));
  summary.timings.push_back({"write", Seconds(t_write), 0});

  if (options.write_overlay) {
    internal::RenderPass(options, exported, stage, &result);
  }
  WriteSummaryAndReport(options, report, stage, &result);
  ThrowIfInterrupted();
  out.Commit();
  folder_guard.Keep();
  for (const std::string& name : summary.outputs) {
    result.files.push_back(out.Final(name));
  }
  return result;
}

}  // namespace coplanar
