#pragma once
// Gait events, cycles and spatiotemporal parameters from the world-frame
// points (JointTrajectory::world). Events follow Zeni et al. 2008 ("Two
// simple methods for determining gait events during treadmill and
// overground walking using kinematic data"), adapted to waist/knee/ankle
// markers: along the walking direction x, the ankle's displacement from
// the waists' midpoint is largest at heel strike and smallest at toe off.
#include <string>
#include <vector>

#include "coplanar/core/trajectories.h"
#include "coplanar/io/angles.h"

namespace coplanar {

struct GaitAnalysisOptions {
  std::string waist = "waist", knee = "knee", ankle = "ankle";
  // Two events of one kind on one leg are at least this far apart: half
  // the shortest stride expected (a run's stride is about 0.7 s).
  double min_event_separation_s = 0.3;
  // An extremum counts when the signal falls by this fraction of its
  // range (5th to 95th percentile) on both sides within the separation.
  double min_prominence = 0.3;
  int cycle_samples = 101;  // 0..100 % of the cycle
  void Check() const;       // throws InputError naming the field
};

struct GaitEvent {
  std::string leg;
  std::string event;  // "heel_strike" | "toe_off"
  int row = 0;        // row of the trajectories
  int frame = 0;      // video frame
  double time_s = 0;
};

struct GaitCycle {
  std::string leg;
  int first_row = 0, last_row = 0;  // heel strike to the next one
  double stride_time_s = NAN;
  double stance_fraction = NAN;  // toe off's share of the cycle; NaN if none
  double stride_length = NAN;    // ankle's horizontal travel, trajectory unit
  std::vector<double> knee_flexion_deg;  // cycle_samples values; NaN gaps
};

struct LegCycleCurve {
  std::string leg;
  int cycles = 0;  // cycles with a complete knee curve
  std::vector<double> percent, mean_deg, sd_deg;
};

struct GaitParameters {
  int cycles = 0;  // strides the numbers rest on (both legs)
  double cadence_steps_per_min = NAN;
  double stride_time_s = NAN;
  double stance_pct = NAN, swing_pct = NAN;
  double stride_length = NAN;  // unit of the trajectories (m)
  double step_length = NAN;    // heel-striking ankle ahead of the other one
  double speed = NAN;          // stride length / stride time, unit per s
};

struct GaitResult {
  std::vector<GaitEvent> events;  // by time
  std::vector<GaitCycle> cycles;
  std::vector<LegCycleCurve> curves;
  GaitParameters parameters;
};

// The Zeni signal of one leg: (ankle - waists' midpoint) . x per row.
std::vector<double> ZeniSignal(const Trajectories3D& t, const std::string& leg,
                               const GaitAnalysisOptions& options = {});

// Events, cycles and parameters; `angles` gives the knee flexion curves
// (the filtered angles, same rows as `t`).
GaitResult AnalyseGait(const Trajectories3D& t, const AnglesResult& angles,
                       double rate_hz, const GaitAnalysisOptions& options = {});

// events.csv: leg,event,frame,time_s. cycles.csv:
// leg,percent,knee_flexion_mean_deg,knee_flexion_sd_deg,cycles.
void WriteEventsCsv(const std::string& path, const GaitResult& gait);
void WriteCyclesCsv(const std::string& path, const GaitResult& gait);

}  // namespace coplanar
