#include "report_data.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>
#include <sstream>

#include "coplanar/core/csv.h"
#include "coplanar/core/error.h"
#include "coplanar/video/video_reader.h"
#include "svg.h"

namespace coplanar::report {
namespace fs = std::filesystem;

int Table::Col(const std::string& name) const {
  for (size_t i = 0; i < header.size(); ++i) {
    if (header[i] == name) return static_cast<int>(i);
  }
  return -1;
}

double Table::Num(size_t row, int col) const {
  if (col < 0 || col >= static_cast<int>(rows[row].size())) return NAN;
  const std::string& t = rows[row][col];
  char* end = nullptr;
  const double v = std::strtod(t.c_str(), &end);
  return end != t.c_str() ? v : NAN;
}

const std::string& Table::Text(size_t row, int col) const {
  static const std::string empty;
  if (col < 0 || col >= static_cast<int>(rows[row].size())) return empty;
  return rows[row][col];
}

Table ReadTable(const std::string& path) {
  Table t;
  std::ifstream in(path);
  if (!in) return t;
  std::string line;
  if (!std::getline(in, line)) return t;
  t.header = SplitCsvLine(line);
  while (std::getline(in, line)) {
    if (line.empty() || line == "\r") continue;
    t.rows.push_back(SplitCsvLine(line));
  }
  return t;
}

const Json* Path(const Json& j, std::initializer_list<const char*> keys) {
  const Json* node = &j;
  for (const char* k : keys) {
    node = node->Get(k);
    if (!node) return nullptr;
  }
  return node;
}

double JNum(const Json& j, std::initializer_list<const char*> keys) {
  const Json* n = Path(j, keys);
  return n && n->type() == Json::Type::kNumber ? n->number() : NAN;
}

std::string JStr(const Json& j, std::initializer_list<const char*> keys) {
  const Json* n = Path(j, keys);
  if (!n) return "";
  if (n->type() == Json::Type::kString) return n->string();
  if (n->type() == Json::Type::kNumber) return Fmt(n->number(), 6);
  return "";
}

std::string ReportData::File(const char* name) const {
  return (fs::path(dir) / name).string();
}

namespace {

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string Base64(const std::vector<unsigned char>& bytes) {
  static const char* kTable =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (size_t i = 0; i < bytes.size(); i += 3) {
    const unsigned v = bytes[i] << 16 |
                       (i + 1 < bytes.size() ? bytes[i + 1] << 8 : 0) |
                       (i + 2 < bytes.size() ? bytes[i + 2] : 0);
    out += kTable[v >> 18 & 63];
    out += kTable[v >> 12 & 63];
    out += i + 1 < bytes.size() ? kTable[v >> 6 & 63] : '=';
    out += i + 2 < bytes.size() ? kTable[v & 63] : '=';
  }
  return out;
}

std::string HexColour(int r, int g, int b) {
  char buf[8];
  std::snprintf(buf, sizeof(buf), "#%02x%02x%02x", r, g, b);
  return buf;
}

// The largest finite value of a per-row series over the legs.
struct Peak {
  double value = NAN;
  int row = -1;
  std::string leg;
};
Peak Largest(const std::vector<LegData>& legs,
             std::vector<double> LegData::*series) {
  Peak peak;
  for (const LegData& d : legs) {
    const std::vector<double>& v = d.*series;
    for (int i = 0; i < static_cast<int>(v.size()); ++i) {
      if (std::isfinite(v[i]) && !(v[i] <= peak.value)) {
        peak = {v[i], i, d.leg};
      }
    }
  }
  return peak;
}

}  // namespace

std::vector<std::array<int, 3>> Runs(const std::vector<int>& v) {
  std::vector<std::array<int, 3>> runs;
  for (int i = 0; i < static_cast<int>(v.size()); ++i) {
    if (runs.empty() || runs.back()[2] != v[i]) {
      runs.push_back({i, i, v[i]});
    } else {
      runs.back()[1] = i;
    }
  }
  return runs;
}

namespace {

// Each leg of trajectories.csv: its colour, joints and per-row coverage.
void ReadLegs(ReportData* data) {
  const MarkerSet& markers = data->markers;
  const Trajectories3D& traj = data->traj;
  const int N = data->num_rows;
  std::vector<LegData>& legs = data->legs;
  for (const std::string& leg : traj.Legs()) {
    LegData d;
    d.leg = leg;
    const LegMarkers* lm = markers.FindLeg(leg);
    d.colour = lm ? HexColour(lm->paint_r, lm->paint_g, lm->paint_b)
                  : std::string("#1f77b4");
    // Saturated paint colours (pure green) read poorly on white: darken.
    if (lm && lm->paint_g > 200 && lm->paint_r < 60 && lm->paint_b < 60) {
      d.colour = "#1a9a2a";
    }
    if (lm) {
      for (const std::string& j : lm->joints) {
        if (const JointTrajectory* t = traj.Find(leg, j)) d.chain.push_back(t);
      }
    }
    if (d.chain.empty()) {
      for (const JointTrajectory& t : traj.joints) {
        if (t.leg == leg) d.chain.push_back(&t);
      }
    }
    d.coverage.assign(N, kMissing);
    for (int i = 0; i < N; ++i) {
      bool all = true, measured = true;
      for (const JointTrajectory* j : d.chain) {
        all = all && j->camera[i].allFinite();
        measured = measured && j->source[i] == PointSource::kMeasured;
      }
      d.coverage[i] = !all ? kMissing : measured ? kMeasured : kModel;
    }
    d.knee.assign(N, NAN);
    d.knee_sd.assign(N, NAN);
    d.reprojection_px.assign(N, NAN);
    legs.push_back(std::move(d));
  }
}

// angles.csv: the knee, its sd and any further knee_flexion_* column.
void ReadAngles(ReportData* data, std::vector<std::string>* notes) {
  const int N = data->num_rows;
  const std::map<int, int>& row_of_frame = data->row_of_frame;
  auto file = [&](const char* name) { return data->File(name); };
  std::vector<LegData>& legs = data->legs;
  auto find_leg = [&](const std::string& name) -> LegData* {
    for (LegData& d : legs) {
      if (d.leg == name) return &d;
    }
    return nullptr;
  };
  bool& have_knee_sd = data->have_knee_sd;
  {
    const Table a = ReadTable(file("angles.csv"));
    const int c_frame = a.Col("frame"), c_leg = a.Col("leg"),
              c_knee = a.Col("knee_flexion_deg"), c_sd = a.Col("sd_deg");
    std::vector<std::pair<std::string, int>> other;
    for (size_t c = 0; c < a.header.size(); ++c) {
      const std::string& h = a.header[c];
      if (h != "knee_flexion_deg" && h.rfind("knee_flexion", 0) == 0 &&
          h.find("sd") == std::string::npos) {
        other.emplace_back(h, static_cast<int>(c));
      }
    }
    if (c_frame >= 0 && c_leg >= 0 && c_knee >= 0) {
      for (size_t r = 0; r < a.rows.size(); ++r) {
        LegData* d = find_leg(a.Text(r, c_leg));
        auto it = row_of_frame.find(static_cast<int>(a.Num(r, c_frame)));
        if (!d || it == row_of_frame.end()) continue;
        d->knee[it->second] = a.Num(r, c_knee);
        if (c_sd >= 0) {
          d->knee_sd[it->second] = a.Num(r, c_sd);
          have_knee_sd = have_knee_sd || std::isfinite(d->knee_sd[it->second]);
        }
        for (const auto& [name, c] : other) {
          auto& v = d->knee_other[name];
          if (v.empty()) v.assign(N, NAN);
          v[it->second] = a.Num(r, c);
        }
      }
    } else {
      notes->push_back("no angles.csv: no knee plot");
    }
  }
  if (!have_knee_sd) {
    notes->push_back("angles.csv has no sd_deg: knee plot without band");
  }
}

// planes.csv: the windows, and each frame's window fit RMS px per leg.
void ReadWindows(ReportData* data) {
  const int N = data->num_rows;
  const std::map<int, int>& row_of_frame = data->row_of_frame;
  auto file = [&](const char* name) { return data->File(name); };
  data->planes = ReadTable(file("planes.csv"));
  const Table& planes = data->planes;
  std::map<std::string, std::vector<double>>& window_rms = data->window_rms;
  {
    const int c_leg = planes.Col("leg"), c_a = planes.Col("first_frame"),
              c_b = planes.Col("last_frame"), c_rms = planes.Col("rms_px");
    for (size_t r = 0; r < planes.rows.size(); ++r) {
      auto& v = window_rms[planes.Text(r, c_leg)];
      if (v.empty()) v.assign(N, NAN);
      for (auto it =
               row_of_frame.lower_bound(static_cast<int>(planes.Num(r, c_a)));
           it != row_of_frame.end() && it->first <= planes.Num(r, c_b); ++it) {
        v[it->second] = planes.Num(r, c_rms);
      }
    }
  }
}

void ComputeReprojection(ReportData* data, const Camera* camera,
                         const Tracks2D* tracks,
                         std::vector<std::string>* notes) {
  std::vector<LegData>& legs = data->legs;
  const Trajectories3D& traj = data->traj;
  const int N = data->num_rows;
  // Reprojection error: each detected marker against its 3D point (0 for
  // points the solver placed on their rays; the model's where it did not).
  const bool have_reprojection = data->have_reprojection =
      camera != nullptr && tracks != nullptr;
  if (have_reprojection) {
    std::map<int, int> track_row;
    for (int i = 0; i < tracks->num_frames(); ++i)
      track_row[tracks->frame[i]] = i;
    for (LegData& d : legs) {
      for (int i = 0; i < N; ++i) {
        auto it = track_row.find(traj.frame[i]);
        if (it == track_row.end()) continue;
        double sum = 0;
        int n = 0;
        for (const JointTrajectory* j : d.chain) {
          const MarkerTrack* m = tracks->Find(d.leg, j->joint);
          const Eigen::Vector3d& p = j->camera[i];
          if (!m || m->status[it->second] != MarkerStatus::kDetected ||
              !p.allFinite() || !(p.z() > 0)) {
            continue;
          }
          sum +=
              (camera->PixelFromCamera(p) - m->pixel[it->second]).squaredNorm();
          ++n;
        }
        if (n > 0) d.reprojection_px[i] = std::sqrt(sum / n);
      }
    }
  } else {
    notes->push_back(
        "no tracks2d.csv or camera.yml: no reprojection error plot");
  }
}

// The stills: largest error, the middle of the longest hidden (model)
// stretch, the deepest knee flexion, the middle of the clip.
void PickStills(ReportData* data, const ReportOptions& options) {
  const std::vector<LegData>& legs = data->legs;
  const Trajectories3D& traj = data->traj;
  const int N = data->num_rows;
  std::vector<std::pair<int, std::string>> picks;
  {
    const Peak worst = Largest(legs, &LegData::reprojection_px);
    if (worst.row >= 0 && worst.value > 0.05) {  // not the rays' rounding
      picks.emplace_back(worst.row,
                         "largest reprojection error: " + Fmt(worst.value, 3) +
                             " px (" + worst.leg + " leg)");
    }
    int best_len = 0, best_mid = -1;
    std::string hidden_leg;
    for (const LegData& d : legs) {
      for (const auto& run : Runs(d.coverage)) {
        const int len = run[1] - run[0] + 1;
        if (run[2] == kModel && len > best_len) {
          best_len = len;
          best_mid = (run[0] + run[1]) / 2;
          hidden_leg = d.leg;
        }
      }
    }
    if (best_mid >= 0) {
      picks.emplace_back(best_mid, "hidden stretch: " + hidden_leg +
                                       " leg from the model for " +
                                       std::to_string(best_len) + " frames");
    }
    const Peak deepest = Largest(legs, &LegData::knee);
    if (deepest.row >= 0) {
      picks.emplace_back(deepest.row,
                         "deepest knee flexion: " + Fmt(deepest.value, 3) +
                             " deg (" + deepest.leg + " leg)");
    }
    if (N > 0) picks.emplace_back(N / 2, "middle of the clip");
  }
  std::vector<Still>& stills = data->stills;
  {
    std::set<int> taken;
    for (const auto& [row, caption] : picks) {
      if (static_cast<int>(stills.size()) >= options.thumbnails) break;
      if (!taken.insert(traj.frame[row]).second) continue;
      stills.push_back({traj.frame[row], caption, ""});
    }
  }
}

// One streaming pass over overlay.mp4 for the stills' JPEGs.
void DecodeStills(ReportData* data, const ReportOptions& options,
                  std::vector<std::string>* notes) {
  std::vector<Still>& stills = data->stills;
  auto file = [&](const char* name) { return data->File(name); };
  if (!stills.empty()) {
    const std::string overlay = file("overlay.mp4");
    if (!fs::exists(overlay)) {
      notes->push_back("no overlay.mp4: no stills");
      stills.clear();
    } else {
      // One streaming pass; the overlay's frame k is the input's frame k.
      std::map<int, Still*> wanted;
      int last = -1;
      for (Still& s : stills) {
        wanted[s.frame] = &s;
        last = std::max(last, s.frame);
      }
      try {
        VideoReader reader(overlay);
        VideoFrame frame;
        while (reader.Read(&frame) && frame.index <= last) {
          auto it = wanted.find(frame.index);
          if (it == wanted.end()) continue;
          cv::Mat small;
          const double scale =
              static_cast<double>(options.thumbnail_width) / frame.bgr.cols;
          cv::resize(frame.bgr, small, cv::Size(), scale, scale,
                     cv::INTER_AREA);
          std::vector<unsigned char> jpeg;
          cv::imencode(".jpg", small, jpeg,
                       {cv::IMWRITE_JPEG_QUALITY, options.jpeg_quality});
          it->second->jpeg_base64 = Base64(jpeg);
        }
      } catch (const InputError& e) {
        notes->push_back(std::string("overlay.mp4: ") + e.what());
      }
      stills.erase(
          std::remove_if(stills.begin(), stills.end(),
                         [](const Still& s) { return s.jpeg_base64.empty(); }),
          stills.end());
    }
  }
}

}  // namespace

ReportData ReadReportData(const std::string& dir, const ReportOptions& options,
                          std::vector<std::string>* notes) {
  ReportData data;
  data.dir = dir;
  auto file = [&](const char* name) { return data.File(name); };
  const std::string summary_path = file("summary.json");
  if (!fs::exists(summary_path)) {
    ThrowInputError(dir, "no summary.json: not a coplanar result folder");
  }
  Json& summary = data.summary;
  try {
    summary = Json::Parse(ReadText(summary_path));
  } catch (const std::exception& e) {
    ThrowInputError(summary_path, std::string("not valid JSON: ") + e.what());
  }
  data.input = JStr(summary, {"input", "path"});
  data.unit = JStr(summary, {"units"});
  data.traj = ReadTrajectoriesCsv(file("trajectories.csv"));
  const Trajectories3D& traj = data.traj;
  const int N = data.num_rows = traj.num_frames();
  std::map<int, int>& row_of_frame = data.row_of_frame;
  for (int i = 0; i < N; ++i) row_of_frame[traj.frame[i]] = i;
  data.frames.assign(traj.frame.begin(), traj.frame.end());

  MarkerSet& markers = data.markers = MarkerSet::Default();
  if (fs::exists(file("markers.yml"))) {
    try {
      markers = MarkerSet::Load(file("markers.yml"));
    } catch (const InputError&) {
      notes->push_back("markers.yml unreadable: default colours");
    }
  }
  bool have_camera = false;
  Camera camera;
  if (fs::exists(file("camera.yml"))) {
    try {
      camera = Camera::Load(file("camera.yml"));
      have_camera = true;
    } catch (const InputError& e) {
      notes->push_back(std::string("camera.yml: ") + e.what());
    }
  }
  Tracks2D tracks;
  bool have_tracks = false;
  if (fs::exists(file("tracks2d.csv"))) {
    tracks = ReadTracksCsv(file("tracks2d.csv"));
    have_tracks = true;
  }

  ReadLegs(&data);
  ReadAngles(&data, notes);
  ReadWindows(&data);
  ComputeReprojection(&data, have_camera ? &camera : nullptr,
                      have_tracks ? &tracks : nullptr, notes);
  PickStills(&data, options);
  if (!data.stills.empty()) DecodeStills(&data, options, notes);
  return data;
}

}  // namespace coplanar::report
