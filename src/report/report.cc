#include "coplanar/report/report.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>
#include <sstream>

#include "coplanar/core/camera.h"
#include "coplanar/core/csv.h"
#include "coplanar/core/error.h"
#include "coplanar/core/markers.h"
#include "coplanar/core/tracks.h"
#include "coplanar/core/trajectories.h"
#include "coplanar/io/json.h"
#include "coplanar/video/video_reader.h"
#include "svg.h"

namespace coplanar {
namespace fs = std::filesystem;
using report::Fmt;
using report::HtmlEscape;
using report::Range;
using report::SvgChart;

void ReportOptions::Check() const {
  if (thumbnails < 0 || thumbnails > 12) {
    ThrowBadOption("ReportOptions.thumbnails", thumbnails,
                   "must be in [0, 12]");
  }
  if (thumbnail_width < 64 || thumbnail_width > 1920) {
    ThrowBadOption("ReportOptions.thumbnail_width", thumbnail_width,
                   "must be in [64, 1920] pixels");
  }
  if (jpeg_quality < 1 || jpeg_quality > 100) {
    ThrowBadOption("ReportOptions.jpeg_quality", jpeg_quality,
                   "must be in [1, 100]");
  }
}

namespace {

// A CSV file of the contract as columns of text, so that columns other
// engineers add (sd, sd_deg, filtered angles) are found by name.
struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  int Col(const std::string& name) const {
    for (size_t i = 0; i < header.size(); ++i) {
      if (header[i] == name) return static_cast<int>(i);
    }
    return -1;
  }
  double Num(size_t row, int col) const {
    if (col < 0 || col >= static_cast<int>(rows[row].size())) return NAN;
    const std::string& t = rows[row][col];
    char* end = nullptr;
    const double v = std::strtod(t.c_str(), &end);
    return end != t.c_str() ? v : NAN;
  }
  const std::string& Text(size_t row, int col) const {
    static const std::string empty;
    if (col < 0 || col >= static_cast<int>(rows[row].size())) return empty;
    return rows[row][col];
  }
};

// Empty table (no header) when the file is absent.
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

enum Coverage { kMeasured = 0, kModel = 1, kMissing = 2 };

struct LegData {
  std::string leg;
  std::string colour;
  std::vector<const JointTrajectory*> chain;              // top to bottom
  std::vector<int> coverage;                              // per row, Coverage
  std::vector<double> knee, knee_sd;                      // per row, degrees
  std::map<std::string, std::vector<double>> knee_other;  // extra columns
  std::vector<double> reprojection_px;  // per row, RMS over markers
};

struct Still {
  int frame = -1;
  std::string caption;
  std::string jpeg_base64;
};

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

// Runs of equal values: (first row, last row, value).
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

double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double c = a.dot(b) / (a.norm() * b.norm());
  return std::acos(std::clamp(c, -1.0, 1.0)) * 180.0 / M_PI;
}

const char* kCss = R"CSS(
:root{--fg:#1d232b;--muted:#5b6673;--card:#fff;--bg:#eef1f4;--line:#d5dbe1}
*{box-sizing:border-box}
body{margin:0;font:15px/1.45 system-ui,-apple-system,"Segoe UI",Roboto,sans-serif;color:var(--fg);background:var(--bg)}
header{background:#1d232b;color:#fff;padding:14px 18px}
header h1{margin:0;font-size:20px}
header p{margin:2px 0 0;color:#c9d1d9;font-size:13px;word-break:break-all}
main{max-width:1180px;margin:0 auto;padding:12px}
section{background:var(--card);border:1px solid var(--line);border-radius:8px;padding:12px 14px;margin:0 0 12px}
h2{font-size:16px;margin:0 0 8px}
.grid{display:grid;grid-template-columns:repeat(auto-fit,minmax(330px,1fr));gap:12px}
.kv{display:grid;grid-template-columns:max-content 1fr;gap:2px 12px;font-size:14px}
.kv dt{color:var(--muted)}.kv dd{margin:0;word-break:break-word}
.scroll{overflow-x:auto}
table{border-collapse:collapse;font-size:13px;width:100%}
th,td{border-bottom:1px solid var(--line);padding:3px 6px;text-align:right;white-space:nowrap}
th:first-child,td:first-child{text-align:left}
svg.plot{width:100%;height:auto;display:block}
svg .frame{fill:#fafbfc;stroke:#aab4be;stroke-width:1}
svg .grid{stroke:#e3e7eb;stroke-width:1}
svg .tk{font-size:11px;fill:#5b6673}
svg .al{font-size:12px;fill:#1d232b}
svg .lg{font-size:11px;fill:#1d232b}
.warn{background:#fff6e0;border-color:#e7c66b}
.warn li{margin:2px 0}
.stills{display:grid;grid-template-columns:repeat(auto-fit,minmax(240px,1fr));gap:10px}
figure{margin:0}figure img{width:100%;height:auto;border-radius:4px;display:block}
figcaption{font-size:13px;color:var(--muted)}
.key span{display:inline-block;width:12px;height:12px;border-radius:2px;margin:0 4px 0 10px;vertical-align:-1px}
.note{color:var(--muted);font-size:13px}
#selfcheck{display:none}
@media (max-width:600px){main{padding:6px}section{padding:10px 8px}
 svg .tk{font-size:17px}svg .al{font-size:19px}svg .lg{font-size:17px}
 .kv{grid-template-columns:1fr}.kv dt{margin-top:4px}}
)CSS";

// Records script errors and every plot's rendered size into the page, so a
// headless browser's --dump-dom shows whether everything drew.
const char* kCheckScript = R"JS(
window.__reportErrors = [];
window.addEventListener('error', function (e) {
  window.__reportErrors.push(String(e.message || e.type));
}, true);
window.addEventListener('load', function () {
  var out = {plots: [], stills: [], errors: window.__reportErrors};
  document.querySelectorAll('svg.plot').forEach(function (el) {
    var r = el.getBoundingClientRect();
    out.plots.push({id: el.id, w: Math.round(r.width), h: Math.round(r.height),
                    marks: el.querySelectorAll('path,rect,circle,line').length});
  });
  document.querySelectorAll('img.still').forEach(function (el) {
    out.stills.push({id: el.id, w: el.naturalWidth, h: el.naturalHeight});
  });
  var node = document.getElementById('selfcheck');
  node.textContent = JSON.stringify(out);
  node.setAttribute('data-done', '1');
});
)JS";

}  // namespace

ReportResult WriteReport(const std::string& dir, const std::string& out_path,
                         const ReportOptions& options) {
  options.Check();
  ReportResult result;
  const fs::path root(dir);
  auto file = [&](const char* name) { return (root / name).string(); };

  // --- Read the result. ---
  const std::string summary_path = file("summary.json");
  if (!fs::exists(summary_path)) {
    ThrowInputError(dir, "no summary.json: not a coplanar result folder");
  }
  Json summary;
  try {
    summary = Json::Parse(ReadText(summary_path));
  } catch (const std::exception& e) {
    ThrowInputError(summary_path, std::string("not valid JSON: ") + e.what());
  }
  const Trajectories3D traj = ReadTrajectoriesCsv(file("trajectories.csv"));
  const int N = traj.num_frames();
  std::map<int, int> row_of_frame;
  for (int i = 0; i < N; ++i) row_of_frame[traj.frame[i]] = i;
  std::vector<double> frames(traj.frame.begin(), traj.frame.end());

  MarkerSet markers = MarkerSet::Default();
  if (fs::exists(file("markers.yml"))) {
    try {
      markers = MarkerSet::Load(file("markers.yml"));
    } catch (const InputError&) {
      result.notes.push_back("markers.yml unreadable: default colours");
    }
  }
  bool have_camera = false;
  Camera camera;
  if (fs::exists(file("camera.yml"))) {
    try {
      camera = Camera::Load(file("camera.yml"));
      have_camera = true;
    } catch (const InputError& e) {
      result.notes.push_back(std::string("camera.yml: ") + e.what());
    }
  }
  Tracks2D tracks;
  bool have_tracks = false;
  if (fs::exists(file("tracks2d.csv"))) {
    tracks = ReadTracksCsv(file("tracks2d.csv"));
    have_tracks = true;
  }

  std::vector<LegData> legs;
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
  auto find_leg = [&](const std::string& name) -> LegData* {
    for (LegData& d : legs) {
      if (d.leg == name) return &d;
    }
    return nullptr;
  };

  // angles.csv: the knee, its sd and any further knee_flexion_* column.
  bool have_knee_sd = false;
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
      result.notes.push_back("no angles.csv: no knee plot");
    }
  }
  if (!have_knee_sd) {
    result.notes.push_back("angles.csv has no sd_deg: knee plot without band");
  }

  // planes.csv: the windows, and each frame's window fit RMS px per leg.
  const Table planes = ReadTable(file("planes.csv"));
  std::map<std::string, std::vector<double>> window_rms;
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

  // Reprojection error: each detected marker against its 3D point (0 for
  // points the solver placed on their rays; the model's where it did not).
  bool have_reprojection = have_camera && have_tracks;
  if (have_reprojection) {
    std::map<int, int> track_row;
    for (int i = 0; i < tracks.num_frames(); ++i)
      track_row[tracks.frame[i]] = i;
    for (LegData& d : legs) {
      for (int i = 0; i < N; ++i) {
        auto it = track_row.find(traj.frame[i]);
        if (it == track_row.end()) continue;
        double sum = 0;
        int n = 0;
        for (const JointTrajectory* j : d.chain) {
          const MarkerTrack* m = tracks.Find(d.leg, j->joint);
          const Eigen::Vector3d& p = j->camera[i];
          if (!m || m->status[it->second] != MarkerStatus::kDetected ||
              !p.allFinite() || !(p.z() > 0)) {
            continue;
          }
          sum +=
              (camera.PixelFromCamera(p) - m->pixel[it->second]).squaredNorm();
          ++n;
        }
        if (n > 0) d.reprojection_px[i] = std::sqrt(sum / n);
      }
    }
  } else {
    result.notes.push_back(
        "no tracks2d.csv or camera.yml: no reprojection error plot");
  }

  // --- Pick the stills: largest error, the middle of the longest hidden
  // (model) stretch, the deepest knee flexion. ---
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
  std::vector<Still> stills;
  {
    std::set<int> taken;
    for (const auto& [row, caption] : picks) {
      if (static_cast<int>(stills.size()) >= options.thumbnails) break;
      if (!taken.insert(traj.frame[row]).second) continue;
      stills.push_back({traj.frame[row], caption, ""});
    }
  }
  if (!stills.empty()) {
    const std::string overlay = file("overlay.mp4");
    if (!fs::exists(overlay)) {
      result.notes.push_back("no overlay.mp4: no stills");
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
        result.notes.push_back(std::string("overlay.mp4: ") + e.what());
      }
      stills.erase(
          std::remove_if(stills.begin(), stills.end(),
                         [](const Still& s) { return s.jpeg_base64.empty(); }),
          stills.end());
    }
  }

  // --- Page. ---
  std::string html;
  const std::string input = JStr(summary, {"input", "path"});
  const std::string unit = JStr(summary, {"units"});
  html +=
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n"
      "<meta name=\"viewport\" content=\"width=device-width, "
      "initial-scale=1\">\n<title>coplanar report: " +
      HtmlEscape(fs::path(input).filename().string()) + "</title>\n";
  html += "<script>" + std::string(kCheckScript) + "</script>\n";
  html += "<style>" + std::string(kCss) + "</style>\n</head><body>\n";
  html += "<header><h1>coplanar report</h1><p>" + HtmlEscape(input) +
          "</p></header>\n<main>\n";

  // Warnings first: they change how everything below reads.
  if (const Json* w = summary.Get("warnings"); w && w->size() > 0) {
    html += "<section class=\"warn\" id=\"warnings\"><h2>Warnings</h2><ul>";
    for (size_t i = 0; i < w->size(); ++i) {
      html += "<li>" + HtmlEscape(w->at(i).string()) + "</li>";
    }
    html += "</ul></section>\n";
  }

  // Input and camera.
  {
    html +=
        "<section id=\"input\"><h2>Input and camera</h2><div class=\"grid\">";
    html += "<dl class=\"kv\">";
    auto kv = [&](const std::string& k, const std::string& v) {
      html += "<dt>" + HtmlEscape(k) + "</dt><dd>" + v + "</dd>";
    };
    kv("video", HtmlEscape(input));
    kv("size", Fmt(JNum(summary, {"input", "width"}), 6) + " &times; " +
                   Fmt(JNum(summary, {"input", "height"}), 6) + " px");
    kv("frames", Fmt(JNum(summary, {"input", "frames"}), 8) + " at " +
                     Fmt(JNum(summary, {"input", "fps"}), 4) + " fps");
    kv("model", HtmlEscape(JStr(summary, {"model"})) + ", seed " +
                    HtmlEscape(JStr(summary, {"seed"})));
    kv("units", HtmlEscape(unit) + " &mdash; " +
                    HtmlEscape(JStr(summary, {"units_note"})));
    kv("version", HtmlEscape(JStr(summary, {"version"})));
    html += "</dl><dl class=\"kv\">";
    const std::string source = JStr(summary, {"camera", "source"});
    kv("camera",
       HtmlEscape(source == "file"
                      ? "calibration file " + JStr(summary, {"camera", "path"})
                      : "from --" + source + " (no calibration)"));
    kv("focal", Fmt(JNum(summary, {"camera", "fx"}), 6) + " / " +
                    Fmt(JNum(summary, {"camera", "fy"}), 6) + " px");
    kv("principal point", Fmt(JNum(summary, {"camera", "cx"}), 6) + ", " +
                              Fmt(JNum(summary, {"camera", "cy"}), 6) + " px");
    std::string dist;
    if (const Json* d =
            Path(summary, {"camera", "distortion_k1_k2_p1_p2_k3"})) {
      for (size_t i = 0; i < d->size(); ++i) {
        dist += (i ? ", " : "") + Fmt(d->at(i).number(), 4);
      }
    }
    kv("distortion k1 k2 p1 p2 k3", dist);
    html += "</dl></div></section>\n";
  }

  // Per leg summary and coverage strips.
  {
    html += "<section id=\"coverage\"><h2>Coverage per leg</h2>";
    html +=
        "<div class=\"scroll\"><table><tr><th>leg</th><th>frames 3D</th>"
        "<th>measured</th><th>model</th><th>windows</th><th>median RMS "
        "px</th><th>knee range deg</th><th>view angle deg</th><th>normal "
        "sd deg</th></tr>";
    if (const Json* ls = summary.Get("legs")) {
      for (size_t i = 0; i < ls->size(); ++i) {
        const Json& l = ls->at(i);
        html += "<tr><td>" + HtmlEscape(JStr(l, {"leg"})) + "</td><td>" +
                Fmt(JNum(l, {"frames_reconstructed"}), 8) + " / " +
                Fmt(JNum(l, {"frames"}), 8) + "</td><td>" +
                Fmt(JNum(l, {"frames_measured"}), 8) + "</td><td>" +
                Fmt(JNum(l, {"frames_model"}), 8) + "</td><td>" +
                Fmt(JNum(l, {"windows"}), 6) + "</td><td>" +
                Fmt(JNum(l, {"median_rms_px"}), 3) + "</td><td>" +
                Fmt(JNum(l, {"knee_flexion_min_deg"}), 3) + " &ndash; " +
                Fmt(JNum(l, {"knee_flexion_max_deg"}), 3) + "</td><td>" +
                Fmt(JNum(l, {"plane_view_angle_deg"}), 3) + "</td><td>" +
                Fmt(JNum(l, {"normal_sd_deg"}), 3) + "</td></tr>";
      }
    }
    html += "</table></div>\n";
    // The strip: one row per leg (coverage) and one under it (windows).
    const int W = 720, row_h = 16, gap = 22, left = 52;
    const int H = 14 + static_cast<int>(legs.size()) * (2 * row_h + gap) + 10;
    std::string svg =
        "<svg class=\"plot\" id=\"coverage-strip\" viewBox=\"0 0 " +
        std::to_string(W) + " " + std::to_string(H) +
        "\" role=\"img\" aria-label=\"coverage timeline\">\n";
    const double span = std::max(1, N);
    auto xpx = [&](int row) { return left + (W - left - 12) * row / span; };
    static const char* kCoverageColour[] = {"#2e7d32", "#f2a93b", "#c62828"};
    int y = 14;
    for (const LegData& d : legs) {
      svg += "<text x=\"" + std::to_string(left - 4) + "\" y=\"" +
             std::to_string(y + 12) + "\" class=\"al\" text-anchor=\"end\">" +
             HtmlEscape(d.leg) + "</text>";
      for (const auto& run : Runs(d.coverage)) {
        char rect[256];
        std::snprintf(
            rect, sizeof(rect),
            "<rect x=\"%.1f\" y=\"%d\" width=\"%.1f\" height=\"%d\" "
            "fill=\"%s\"><title>frames %d-%d: %s</title></rect>",
            xpx(run[0]), y, std::max(0.6, xpx(run[1] + 1) - xpx(run[0])), row_h,
            kCoverageColour[run[2]], traj.frame[run[0]], traj.frame[run[1]],
            run[2] == kMeasured ? "measured"
            : run[2] == kModel  ? "model"
                                : "missing");
        svg += rect;
      }
      y += row_h + 2;
      // Windows of this leg, alternating shades, labelled with their id.
      const int c_leg = planes.Col("leg"), c_w = planes.Col("window"),
                c_a = planes.Col("first_frame"), c_b = planes.Col("last_frame");
      int k = 0;
      for (size_t r = 0; r < planes.rows.size(); ++r) {
        if (planes.Text(r, c_leg) != d.leg) continue;
        auto ia =
            row_of_frame.lower_bound(static_cast<int>(planes.Num(r, c_a)));
        auto ib =
            row_of_frame.upper_bound(static_cast<int>(planes.Num(r, c_b)));
        if (ia == row_of_frame.end()) continue;
        const int a = ia->second;
        const int b = ib == row_of_frame.begin() ? a : std::prev(ib)->second;
        char rect[256];
        std::snprintf(
            rect, sizeof(rect),
            "<rect x=\"%.1f\" y=\"%d\" width=\"%.1f\" height=\"%d\" "
            "fill=\"%s\"><title>window %s: frames %d-%d</title></rect>",
            xpx(a), y, std::max(0.6, xpx(b + 1) - xpx(a)), row_h - 6,
            k++ % 2 ? "#90a4ae" : "#546e7a", planes.Text(r, c_w).c_str(),
            traj.frame[a], traj.frame[b]);
        svg += rect;
      }
      y += row_h + gap - 2;
    }
    svg += "</svg>\n";
    html += svg;
    html +=
        "<p class=\"key\"><span style=\"background:#2e7d32\"></span>"
        "measured<span style=\"background:#f2a93b\"></span>model (hidden "
        "markers filled by the fit)<span style=\"background:#c62828\">"
        "</span>missing<span style=\"background:#546e7a\"></span>windows "
        "(planes)</p>";
    if (N > 0) {
      html += "<p class=\"note\">frames " + std::to_string(traj.frame.front()) +
              " &ndash; " + std::to_string(traj.frame.back()) + "</p>";
    }
    html += "</section>\n";
    ++result.plots;
  }

  // Windows table.
  if (!planes.rows.empty()) {
    html +=
        "<section id=\"windows\"><h2>Windows (virtual planes)</h2>"
        "<div class=\"scroll\"><table><tr><th>leg</th><th>window</th>"
        "<th>frames</th><th>normal (x, y, z)</th><th>RMS px</th>"
        "<th>normal sd deg</th><th>view angle deg</th></tr>";
    const int c_leg = planes.Col("leg"), c_w = planes.Col("window");
    for (size_t r = 0; r < planes.rows.size(); ++r) {
      const std::string leg = planes.Text(r, c_leg);
      const int w = static_cast<int>(planes.Num(r, c_w));
      const Eigen::Vector3d n(planes.Num(r, planes.Col("nx")),
                              planes.Num(r, planes.Col("ny")),
                              planes.Num(r, planes.Col("nz")));
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      int count = 0;
      for (const JointTrajectory& j : traj.joints) {
        if (j.leg != leg) continue;
        for (int i = 0; i < N; ++i) {
          if (j.window[i] == w && j.camera[i].allFinite()) {
            sum += j.camera[i];
            ++count;
          }
        }
      }
      double view = NAN;
      if (count > 0 && n.allFinite() && n.norm() > 0) {
        view = AngleDeg(n, sum / count);
        view = std::min(view, 180.0 - view);
      }
      html +=
          "<tr><td>" + HtmlEscape(leg) + "</td><td>" +
          HtmlEscape(planes.Text(r, c_w)) + "</td><td>" +
          HtmlEscape(planes.Text(r, planes.Col("first_frame"))) + " &ndash; " +
          HtmlEscape(planes.Text(r, planes.Col("last_frame"))) + "</td><td>" +
          Fmt(n.x(), 3) + ", " + Fmt(n.y(), 3) + ", " + Fmt(n.z(), 3) +
          "</td><td>" + Fmt(planes.Num(r, planes.Col("rms_px")), 3) +
          "</td><td>" + Fmt(planes.Num(r, planes.Col("normal_sd_deg")), 3) +
          "</td><td>" + Fmt(view, 3) + "</td></tr>";
    }
    html += "</table></div></section>\n";
  }

  // Knee flexion.
  {
    Range yr;
    for (const LegData& d : legs) {
      for (int i = 0; i < N; ++i) {
        yr.Include(d.knee[i]);
        if (std::isfinite(d.knee_sd[i])) {
          yr.Include(d.knee[i] + d.knee_sd[i]);
          yr.Include(d.knee[i] - d.knee_sd[i]);
        }
      }
    }
    if (yr.Valid()) {
      yr.lo = std::min(yr.lo, 0.0);
      SvgChart chart("knee", "knee flexion over time", report::RangeOf(frames),
                     yr, "frame", "knee flexion (deg)");
      std::vector<std::pair<std::string, std::string>> legend;
      for (const LegData& d : legs) {
        std::vector<double> lo(N), hi(N);
        for (int i = 0; i < N; ++i) {
          lo[i] = d.knee[i] - d.knee_sd[i];
          hi[i] = d.knee[i] + d.knee_sd[i];
        }
        chart.Band(frames, lo, hi, d.colour, 0.18);
      }
      for (const LegData& d : legs) {
        chart.Line(frames, d.knee, d.colour, 1.8);
        legend.emplace_back(d.colour, d.leg);
        for (const auto& [name, v] : d.knee_other) {
          chart.Line(frames, v, d.colour, 1.2, "5,3", 0.8);
        }
      }
      // Gait events (events.csv) as dashed verticals.
      const Table events = ReadTable(file("events.csv"));
      const int c_ef = events.Col("frame");
      for (size_t r = 0; r < events.rows.size() && c_ef >= 0; ++r) {
        const LegData* d = nullptr;
        for (const LegData& l : legs) {
          if (l.leg == events.Text(r, events.Col("leg"))) d = &l;
        }
        chart.VerticalLine(events.Num(r, c_ef), d ? d->colour : "#777");
      }
      chart.Legend(legend);
      html += "<section id=\"knee-section\"><h2>Knee flexion</h2>" +
              chart.Svg() +
              "<p class=\"note\">0&deg; = straight leg, positive "
              "= flexed." +
              std::string(have_knee_sd ? " Band: &plusmn;1 sd from the fit's "
                                         "covariance."
                                       : "") +
              (legs.empty() || legs.front().knee_other.empty()
                   ? ""
                   : " Dashed: further angles.csv columns (e.g. filtered).") +
              (events.rows.empty() ? "" : " Verticals: gait events.") + "</p>";
      ++result.plots;
      // Per gait cycle, when cycles.csv gives normalised curves.
      const Table cycles = ReadTable(file("cycles.csv"));
      int c_pct = -1, c_val = -1;
      for (size_t c = 0; c < cycles.header.size(); ++c) {
        const std::string& h = cycles.header[c];
        if (c_pct < 0 && (h.find("percent") != std::string::npos ||
                          h.find("pct") != std::string::npos)) {
          c_pct = static_cast<int>(c);
        }
        if (c_val < 0 && h.rfind("knee_flexion", 0) == 0 &&
            h.find("sd") == std::string::npos) {
          c_val = static_cast<int>(c);
        }
      }
      const int c_cleg = cycles.Col("leg");
      if (c_pct >= 0 && c_val >= 0 && c_cleg >= 0) {
        SvgChart cyc("knee-cycles", "knee flexion per gait cycle",
                     Range{0, 100}, yr, "% of gait cycle",
                     "knee flexion (deg)");
        std::vector<std::pair<std::string, std::string>> lg;
        for (const LegData& d : legs) {
          std::map<double, std::vector<double>> by_pct;
          for (size_t r = 0; r < cycles.rows.size(); ++r) {
            if (cycles.Text(r, c_cleg) != d.leg) continue;
            const double v = cycles.Num(r, c_val);
            if (std::isfinite(v)) by_pct[cycles.Num(r, c_pct)].push_back(v);
          }
          std::vector<double> x, mean, lo, hi;
          size_t cycle_count = 0;
          // The gait module's form (docs/files.md): one row per percent
          // with the mean, its sd and the number of cycles averaged.
          const int c_sd = cycles.Col("knee_flexion_sd_deg"),
                    c_n = cycles.Col("cycles");
          if (c_sd >= 0) {
            for (size_t r = 0; r < cycles.rows.size(); ++r) {
              if (cycles.Text(r, c_cleg) != d.leg) continue;
              const double m = cycles.Num(r, c_val), sd = cycles.Num(r, c_sd);
              x.push_back(cycles.Num(r, c_pct));
              mean.push_back(m);
              lo.push_back(m - sd);
              hi.push_back(m + sd);
              const double n = cycles.Num(r, c_n);
              if (n > cycle_count) cycle_count = static_cast<size_t>(n);
            }
            by_pct.clear();
          }
          for (const auto& [p, v] : by_pct) {
            double m = 0, s = 0;
            for (double e : v) m += e;
            m /= v.size();
            for (double e : v) s += (e - m) * (e - m);
            s = v.size() > 1 ? std::sqrt(s / (v.size() - 1)) : 0;
            x.push_back(p);
            mean.push_back(m);
            lo.push_back(m - s);
            hi.push_back(m + s);
            cycle_count = std::max(cycle_count, v.size());
          }
          if (x.empty()) continue;
          cyc.Band(x, lo, hi, d.colour, 0.2);
          cyc.Line(x, mean, d.colour, 1.8);
          lg.emplace_back(d.colour, d.leg + " (" + std::to_string(cycle_count) +
                                        " cycles)");
        }
        cyc.Legend(lg);
        html += "<h2>Knee flexion per gait cycle (mean &plusmn; sd)</h2>" +
                cyc.Svg();
        ++result.plots;
      }
      html += "</section>\n";
    }
  }

  // 3D paths: side (as the camera sees it, y up) and top (depth down).
  {
    Range xr, yr, zr;
    for (const JointTrajectory& j : traj.joints) {
      for (const Eigen::Vector3d& p : j.camera) {
        xr.Include(p.x());
        yr.Include(-p.y());
        zr.Include(p.z());
      }
    }
    if (xr.Valid()) {
      SvgChart side("paths-side", "3D paths, side view", xr, yr,
                    "x (" + unit + ", camera right)",
                    "height (" + unit + ", camera up)", 520, 330);
      SvgChart top("paths-top", "3D paths, top view", xr, zr,
                   "x (" + unit + ", camera right)", "depth z (" + unit + ")",
                   520, 330);
      side.EqualAspect();
      top.EqualAspect();
      top.FlipY();
      std::vector<std::pair<std::string, std::string>> legend;
      for (const LegData& d : legs) {
        for (size_t k = 0; k < d.chain.size(); ++k) {
          const JointTrajectory* j = d.chain[k];
          std::vector<double> x(N), y(N), z(N);
          for (int i = 0; i < N; ++i) {
            x[i] = j->camera[i].x();
            y[i] = -j->camera[i].y();
            z[i] = j->camera[i].z();
          }
          const double opacity = 1.0 - 0.25 * k;
          side.Line(x, y, d.colour, 1.2, "", opacity);
          top.Line(x, z, d.colour, 1.2, "", opacity);
        }
        legend.emplace_back(d.colour, d.leg);
      }
      side.Legend(legend);
      top.Legend(legend);
      html +=
          "<section id=\"paths\"><h2>3D paths of the joints</h2>"
          "<div class=\"grid\"><div>" +
          side.Svg() + "<p class=\"note\">Side: as the camera sees it " +
          "(equal scales).</p></div><div>" + top.Svg() +
          "<p class=\"note\">Top: depth grows downwards; the spread in "
          "depth is what one camera measures least well.</p></div></div>"
          "</section>\n";
      result.plots += 2;
    }
  }

  // Reprojection error per frame: the window fit's RMS (dashed) and each
  // frame's detected markers against their 3D points (solid).
  if (have_reprojection || !window_rms.empty()) {
    Range yr{0, 0.5};
    for (const LegData& d : legs) {
      for (double v : d.reprojection_px) yr.Include(v);
    }
    for (const auto& [leg, v] : window_rms) {
      for (double e : v) yr.Include(e);
    }
    yr.hi *= 1.1;
    SvgChart chart("reprojection", "reprojection error per frame",
                   report::RangeOf(frames), yr, "frame",
                   "reprojection error (px)");
    std::vector<std::pair<std::string, std::string>> legend;
    for (const LegData& d : legs) {
      if (auto it = window_rms.find(d.leg); it != window_rms.end()) {
        chart.Line(frames, it->second, d.colour, 1.4, "6,3", 0.8);
      }
      if (have_reprojection)
        chart.Line(frames, d.reprojection_px, d.colour, 1.2);
      legend.emplace_back(d.colour, d.leg);
    }
    chart.Legend(legend);
    html += "<section id=\"reprojection-section\"><h2>Reprojection error</h2>" +
            chart.Svg() +
            "<p class=\"note\">Dashed: RMS of the window's fit (planes.csv)." +
            std::string(have_reprojection
                            ? " Solid: detected markers against their 3D "
                              "points projected through the camera (0 where "
                              "the solver placed a point on its marker's "
                              "ray)."
                            : "") +
            "</p></section>\n";
    ++result.plots;
  }

  // Stills.
  if (!stills.empty()) {
    html +=
        "<section id=\"stills\"><h2>Overlay at chosen frames</h2>"
        "<div class=\"stills\">";
    for (size_t i = 0; i < stills.size(); ++i) {
      const Still& s = stills[i];
      html += "<figure><img class=\"still\" id=\"still-" + std::to_string(i) +
              "\" alt=\"overlay frame " + std::to_string(s.frame) +
              "\" src=\"data:image/jpeg;base64," + s.jpeg_base64 +
              "\"><figcaption>frame " + std::to_string(s.frame) + ": " +
              HtmlEscape(s.caption) + "</figcaption></figure>";
      result.still_frames.push_back(s.frame);
    }
    html += "</div></section>\n";
  }

  if (!result.notes.empty()) {
    html += "<section id=\"notes\"><h2>Not shown</h2><ul class=\"note\">";
    for (const std::string& n : result.notes) {
      html += "<li>" + HtmlEscape(n) + "</li>";
    }
    html += "</ul></section>\n";
  }
  html += "<pre id=\"selfcheck\"></pre>\n</main></body></html>\n";

  std::ofstream out(out_path, std::ios::binary);
  out << html;
  out.close();
  if (!out) ThrowInputError(out_path, "cannot write the report");
  return result;
}

}  // namespace coplanar
