#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "report_data.h"
#include "svg.h"

namespace coplanar::report {
namespace {

double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double c = a.dot(b) / (a.norm() * b.norm());
  return std::acos(std::clamp(c, -1.0, 1.0)) * 180.0 / M_PI;
}

}  // namespace

std::string WarningsSection(const ReportData& data) {
  std::string html;
  const Json& summary = data.summary;
  // Warnings first: they change how everything below reads.
  if (const Json* w = summary.Get("warnings"); w && w->size() > 0) {
    html += "<section class=\"warn\" id=\"warnings\"><h2>Warnings</h2><ul>";
    for (size_t i = 0; i < w->size(); ++i) {
      html += "<li>" + HtmlEscape(w->at(i).string()) + "</li>";
    }
    html += "</ul></section>\n";
  }

  return html;
}

std::string InputSection(const ReportData& data) {
  std::string html;
  const Json& summary = data.summary;
  const std::string& unit = data.unit;
  const std::string& input = data.input;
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

  return html;
}

std::string CoverageSection(const ReportData& data, int* plots) {
  std::string html;
  const Trajectories3D& traj = data.traj;
  const int N = data.num_rows;
  const std::vector<LegData>& legs = data.legs;
  const Json& summary = data.summary;
  const Table& planes = data.planes;
  const std::map<int, int>& row_of_frame = data.row_of_frame;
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
    ++*plots;
  }

  return html;
}

std::string WindowsSection(const ReportData& data) {
  std::string html;
  const Trajectories3D& traj = data.traj;
  const int N = data.num_rows;
  const Table& planes = data.planes;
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

  return html;
}

namespace {

// Knee flexion per gait cycle when cycles.csv gives normalised curves,
// on the knee plot's vertical range.
std::string CyclesChart(const ReportData& data, const Range& yr, int* plots) {
  std::string html;
  const std::vector<LegData>& legs = data.legs;
  const Table cycles = ReadTable(data.File("cycles.csv"));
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
    SvgChart cyc("knee-cycles", "knee flexion per gait cycle", Range{0, 100},
                 yr, "% of gait cycle", "knee flexion (deg)");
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
      lg.emplace_back(d.colour,
                      d.leg + " (" + std::to_string(cycle_count) +
                          (cycle_count == 1 ? " cycle)" : " cycles)"));
    }
    cyc.Legend(lg);
    html +=
        "<h2>Knee flexion per gait cycle (mean &plusmn; sd)</h2>" + cyc.Svg();
    ++*plots;
  }
  return html;
}
}  // namespace

std::string KneeSection(const ReportData& data, int* plots) {
  std::string html;
  const int N = data.num_rows;
  const std::vector<LegData>& legs = data.legs;
  const std::vector<double>& frames = data.frames;
  const bool have_knee_sd = data.have_knee_sd;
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
      const Table events = ReadTable(data.File("events.csv"));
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
      ++*plots;
      html += CyclesChart(data, yr, plots);
      html += "</section>\n";
    }
  }

  return html;
}

std::string PathsSection(const ReportData& data, int* plots) {
  std::string html;
  const Trajectories3D& traj = data.traj;
  const int N = data.num_rows;
  const std::string& unit = data.unit;
  // In the floor frame when the run found one (x walking direction, y up,
  // z right: what a gait lab plots), else as the camera sees it.
  bool world = false;
  for (const JointTrajectory& j : traj.joints) {
    for (const Eigen::Vector3d& p : j.world) world = world || p.allFinite();
  }
  // Horizontal, height and across: world x, y, z or camera x, -y, z.
  auto axes = [&](const JointTrajectory& j, int i) {
    const Eigen::Vector3d& p = world ? j.world[i] : j.camera[i];
    return world ? p : Eigen::Vector3d(p.x(), -p.y(), p.z());
  };
  Range xr, yr, zr;
  for (const JointTrajectory& j : traj.joints) {
    for (int i = 0; i < N; ++i) {
      const Eigen::Vector3d a = axes(j, i);
      xr.Include(a.x());
      yr.Include(a.y());
      zr.Include(a.z());
    }
  }
  if (!xr.Valid()) return html;
  const std::string u = " (" + unit + ", ";
  SvgChart side(
      "paths-side", "3D paths, side view", xr, yr,
      world ? "x" + u + "walking direction)" : "x" + u + "camera right)",
      world ? "height" + u + "above the floor)" : "height" + u + "camera up)",
      520, 330);
  SvgChart top(
      "paths-top", "3D paths, top view", xr, zr,
      world ? "x" + u + "walking direction)" : "x" + u + "camera right)",
      world ? "z" + u + "right of the walking direction)"
            : "depth z (" + unit + ")",
      520, 330);
  side.EqualAspect();
  top.EqualAspect();
  top.FlipY();
  std::vector<std::pair<std::string, std::string>> legend;
  for (const LegData& d : data.legs) {
    for (size_t k = 0; k < d.chain.size(); ++k) {
      std::vector<double> x(N), y(N), z(N);
      for (int i = 0; i < N; ++i) {
        const Eigen::Vector3d a = axes(*d.chain[k], i);
        x[i] = a.x();
        y[i] = a.y();
        z[i] = a.z();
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
      side.Svg() +
      (world ? "<p class=\"note\">Side: in the floor frame found from "
               "the stance ankles (equal scales).</p>"
             : "<p class=\"note\">Side: as the camera sees it (equal "
               "scales).</p>") +
      "</div><div>" + top.Svg() +
      (world ? "<p class=\"note\">Top: from above. Across the walking "
               "direction lies mostly the camera's depth, what one "
               "camera measures least well.</p>"
             : "<p class=\"note\">Top: depth grows downwards; the "
               "spread in depth is what one camera measures least "
               "well.</p>") +
      "</div></div></section>\n";
  *plots += 2;
  return html;
}

std::string ReprojectionSection(const ReportData& data, int* plots) {
  std::string html;
  const std::vector<LegData>& legs = data.legs;
  const std::vector<double>& frames = data.frames;
  const bool have_reprojection = data.have_reprojection;
  const std::map<std::string, std::vector<double>>& window_rms =
      data.window_rms;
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
    ++*plots;
  }

  return html;
}

std::string StillsSection(const ReportData& data) {
  std::string html;
  const std::vector<Still>& stills = data.stills;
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
    }
    html += "</div></section>\n";
  }

  return html;
}

}  // namespace coplanar::report
