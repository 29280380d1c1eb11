#include "coplanar/analysis/gait.h"

#include <algorithm>
#include <cmath>
#include <fstream>

#include "coplanar/core/csv.h"
#include "coplanar/core/error.h"
#include "coplanar/core/output_dir.h"

namespace coplanar {

void GaitAnalysisOptions::Check() const {
  if (!(min_event_separation_s > 0)) {
    ThrowBadOption("GaitAnalysisOptions.min_event_separation_s",
                   min_event_separation_s, "must be > 0 s");
  }
  if (!(min_prominence > 0 && min_prominence < 1)) {
    ThrowBadOption("GaitAnalysisOptions.min_prominence", min_prominence,
                   "must be in (0, 1)");
  }
  if (cycle_samples < 2 || cycle_samples > 10001) {
    ThrowBadOption("GaitAnalysisOptions.cycle_samples", cycle_samples,
                   "must be in 2 .. 10001 (101: every 1 %)");
  }
  if (min_event_separation_s > 60) {
    ThrowBadOption("GaitAnalysisOptions.min_event_separation_s",
                   min_event_separation_s, "at most 60 s");
  }
}

namespace {

const Eigen::Vector3d kNone = Eigen::Vector3d::Constant(NAN);

const Eigen::Vector3d& WorldAt(const JointTrajectory* j, int i) {
  if (!j || j->world.size() <= static_cast<size_t>(i)) return kNone;
  return j->world[i];
}

double Percentile(std::vector<double> v, double q) {
  v.erase(std::remove_if(v.begin(), v.end(),
                         [](double x) { return !std::isfinite(x); }),
          v.end());
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const double pos = q * (v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  const size_t hi = std::min(v.size() - 1, lo + 1);
  return v[lo] + (pos - lo) * (v[hi] - v[lo]);
}

// Rows where s has a maximum (sign = +1) or minimum (-1): the extremum of
// `half` rows on each side, standing out by `prominence` on both sides
// (topographic prominence: the deepest fall before the signal passes the
// extremum's value again, within the finite run).
std::vector<int> Extrema(const std::vector<double>& s, int sign, int half,
                         double prominence) {
  const int n = static_cast<int>(s.size());
  std::vector<int> rows;
  for (int i = 1; i + 1 < n; ++i) {
    if (!std::isfinite(s[i])) continue;
    const double v = sign * s[i];
    bool is_max = true;
    for (int k = std::max(0, i - half); k <= std::min(n - 1, i + half); ++k) {
      if (k == i || !std::isfinite(s[k])) continue;
      // A plateau counts once, at its first row.
      if (sign * s[k] > v || (k > i && sign * s[k] == v)) is_max = false;
    }
    if (!is_max) continue;
    auto fall = [&](int step) {
      double low = v;
      for (int k = i + step; k >= 0 && k < n && std::isfinite(s[k]);
           k += step) {
        if (sign * s[k] > v) break;
        low = std::min(low, sign * s[k]);
      }
      return v - low;
    };
    if (fall(-1) < prominence || fall(+1) < prominence) continue;
    rows.push_back(i);
  }
  return rows;
}

// Linear resampling of y[a..b] onto `samples` points; NaN where a
// neighbour is missing.
std::vector<double> Normalise(const std::vector<double>& y, int a, int b,
                              int samples) {
  std::vector<double> out(samples, NAN);
  for (int k = 0; k < samples; ++k) {
    const double pos = a + (b - a) * static_cast<double>(k) / (samples - 1);
    const int lo = static_cast<int>(std::floor(pos));
    const int hi = std::min(b, lo + 1);
    const double f = pos - lo;
    out[k] = (1 - f) * y[lo] + f * y[hi];
  }
  return out;
}

}  // namespace

std::vector<double> ZeniSignal(const Trajectories3D& t, const std::string& leg,
                               const GaitAnalysisOptions& options) {
  std::vector<const JointTrajectory*> waists;
  for (const std::string& l : t.Legs()) {
    if (const JointTrajectory* w = t.Find(l, options.waist))
      waists.push_back(w);
  }
  const JointTrajectory* ankle = t.Find(leg, options.ankle);
  std::vector<double> s(t.num_frames(), NAN);
  for (int i = 0; i < t.num_frames(); ++i) {
    // The waists' midpoint: both waists where seen (a single one would
    // shift the signal by the pelvis' half width, which lies along z, not x,
    // but its rotation moves x too).
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int count = 0;
    for (const JointTrajectory* w : waists) {
      const Eigen::Vector3d& p = WorldAt(w, i);
      if (p.allFinite()) {
        sum += p;
        ++count;
      }
    }
    const Eigen::Vector3d& a = WorldAt(ankle, i);
    if (count == static_cast<int>(waists.size()) && count > 0 &&
        a.allFinite()) {
      s[i] = a.x() - sum.x() / count;
    }
  }
  return s;
}

GaitResult AnalyseGait(const Trajectories3D& t, const AnglesResult& angles,
                       double rate_hz, const GaitAnalysisOptions& options) {
  options.Check();
  GaitResult result;
  if (!(rate_hz > 0)) return result;
  const int half = std::max(
      1,
      static_cast<int>(std::lround(options.min_event_separation_s * rate_hz)));
  std::vector<double> stride_times, stance, stride_lengths, step_lengths;
  for (const std::string& leg : t.Legs()) {
    const std::vector<double> s = ZeniSignal(t, leg, options);
    const double range = Percentile(s, 0.95) - Percentile(s, 0.05);
    if (!(range > 0)) continue;
    const double prominence = options.min_prominence * range;
    const std::vector<int> strikes = Extrema(s, +1, half, prominence);
    const std::vector<int> offs = Extrema(s, -1, half, prominence);
    for (int r : strikes) {
      result.events.push_back({leg, "heel_strike", r, t.frame[r], t.time_s[r]});
    }
    for (int r : offs) {
      result.events.push_back({leg, "toe_off", r, t.frame[r], t.time_s[r]});
    }
    const JointTrajectory* ankle = t.Find(leg, options.ankle);
    const LegAngles* knee = angles.Find(leg);
    LegCycleCurve curve;
    curve.leg = leg;
    std::vector<std::vector<double>> curves;
    std::vector<double> intervals;
    for (size_t k = 0; k + 1 < strikes.size(); ++k) {
      intervals.push_back(t.time_s[strikes[k + 1]] - t.time_s[strikes[k]]);
    }
    const double typical = Percentile(intervals, 0.5);
    for (size_t k = 0; k + 1 < strikes.size(); ++k) {
      const int a = strikes[k], b = strikes[k + 1];
      GaitCycle c;
      c.leg = leg;
      c.first_row = a;
      c.last_row = b;
      c.stride_time_s = t.time_s[b] - t.time_s[a];
      // A cycle spans one stride: a pair of strikes much further apart
      // than the leg's typical stride has a missed one between (a gap).
      if (c.stride_time_s > 1.6 * typical) continue;
      for (int r : offs) {
        if (r > a && r < b)
          c.stance_fraction = (t.time_s[r] - t.time_s[a]) / c.stride_time_s;
      }
      const Eigen::Vector3d pa = WorldAt(ankle, a), pb = WorldAt(ankle, b);
      if (pa.allFinite() && pb.allFinite()) {
        c.stride_length = std::hypot(pb.x() - pa.x(), pb.z() - pa.z());
      }
      if (knee) {
        c.knee_flexion_deg =
            Normalise(knee->knee_flexion_deg, a, b, options.cycle_samples);
        bool complete = true;
        for (double v : c.knee_flexion_deg)
          complete = complete && std::isfinite(v);
        if (complete) curves.push_back(c.knee_flexion_deg);
      }
      stride_times.push_back(c.stride_time_s);
      if (std::isfinite(c.stance_fraction)) stance.push_back(c.stance_fraction);
      if (std::isfinite(c.stride_length))
        stride_lengths.push_back(c.stride_length);
      result.cycles.push_back(std::move(c));
    }
    // Step length: at each heel strike, how far this ankle is ahead of the
    // other leg's along x.
    for (const std::string& other : t.Legs()) {
      if (other == leg) continue;
      const JointTrajectory* other_ankle = t.Find(other, options.ankle);
      for (int r : strikes) {
        const Eigen::Vector3d p = WorldAt(ankle, r),
                              q = WorldAt(other_ankle, r);
        if (p.allFinite() && q.allFinite())
          step_lengths.push_back(p.x() - q.x());
      }
    }
    curve.cycles = static_cast<int>(curves.size());
    for (int k = 0; k < options.cycle_samples; ++k) {
      curve.percent.push_back(100.0 * k / (options.cycle_samples - 1));
      double sum = 0, ss = 0;
      for (const auto& c : curves) sum += c[k];
      const double mean = curves.empty() ? NAN : sum / curves.size();
      for (const auto& c : curves) ss += (c[k] - mean) * (c[k] - mean);
      curve.mean_deg.push_back(mean);
      curve.sd_deg.push_back(
          curves.size() > 1 ? std::sqrt(ss / (curves.size() - 1)) : NAN);
    }
    result.curves.push_back(std::move(curve));
  }
  std::sort(result.events.begin(), result.events.end(),
            [](const GaitEvent& a, const GaitEvent& b) {
              return a.row != b.row ? a.row < b.row : a.leg < b.leg;
            });
  auto mean = [](const std::vector<double>& v) -> double {
    if (v.empty()) return NAN;
    double s = 0;
    for (double x : v) s += x;
    return s / v.size();
  };
  GaitParameters& p = result.parameters;
  p.cycles = static_cast<int>(stride_times.size());
  p.stride_time_s = mean(stride_times);
  p.cadence_steps_per_min = 2 * 60.0 / p.stride_time_s;  // two steps a stride
  p.stance_pct = 100 * mean(stance);
  p.swing_pct = 100 - p.stance_pct;
  p.stride_length = mean(stride_lengths);
  p.step_length = mean(step_lengths);
  p.speed = p.stride_length / p.stride_time_s;
  return result;
}

void WriteEventsCsv(const std::string& path, const GaitResult& gait) {
  OutputFile out(path);
  out << "leg,event,frame,time_s\n";
  for (const GaitEvent& e : gait.events) {
    out << e.leg << ',' << e.event << ',' << e.frame << ','
        << CsvNumber(e.time_s) << '\n';
  }
  out.Close();
}

void WriteCyclesCsv(const std::string& path, const GaitResult& gait) {
  OutputFile out(path);
  out << "leg,percent,knee_flexion_mean_deg,knee_flexion_sd_deg,cycles\n";
  for (const LegCycleCurve& c : gait.curves) {
    for (size_t k = 0; k < c.percent.size(); ++k) {
      out << c.leg << ',' << CsvNumber(c.percent[k]) << ','
          << CsvNumber(c.mean_deg[k], 6) << ',' << CsvNumber(c.sd_deg[k], 6)
          << ',' << c.cycles << '\n';
    }
  }
  out.Close();
}

}  // namespace coplanar
