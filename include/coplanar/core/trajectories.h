#pragma once
// 3D leg trajectories in the camera frame (x right, y down, z forward):
// the solver's output, the writers' and renderers' input, and the form
// `truth.csv` from synth is read into for evaluation.
#include <Eigen/Core>
#include <string>
#include <vector>

namespace coplanar {

// Where a 3D point comes from. Only kMeasured points rest on a detected
// marker in that frame; kModel points are filled from the window's model
// (e.g. a predicted marker); kMissing points are NaN.
enum class PointSource { kMeasured, kModel, kMissing };
const char* ToString(PointSource source);

struct JointTrajectory {
  std::string leg;                      // "right", "left"
  std::string joint;                    // "waist", "knee", "ankle"
  std::vector<Eigen::Vector3d> camera;  // per frame; NaN when missing
  std::vector<int> window;              // per frame; -1 when none
  std::vector<PointSource> source;      // per frame
  // Per frame in the world (floor) frame of analysis/world_frame.h: x the
  // walking direction, y up, z right; empty until a frame is estimated.
  std::vector<Eigen::Vector3d> world;
  // Per frame: the point's standard deviation (square root of its
  // covariance's trace), same unit as camera; empty or NaN = unknown.
  std::vector<double> sd;
  // Per frame, knee joints: the sd of the leg's knee flexion, degrees;
  // empty or NaN = unknown.
  std::vector<double> angle_sd_deg;
};

struct Trajectories3D {
  std::vector<int> frame;      // frame index per row
  std::vector<double> time_s;  // seconds per row
  std::vector<JointTrajectory> joints;
  // "m" when scaled by a known length, else "thigh" (1 = the clip's mean
  // thigh length) or "plane" (solver's D = 1 units, one window only).
  std::string unit = "thigh";

  int num_frames() const { return static_cast<int>(frame.size()); }
  const JointTrajectory* Find(const std::string& leg,
                              const std::string& joint) const;
  JointTrajectory* Find(const std::string& leg, const std::string& joint);
  JointTrajectory& Add(const std::string& leg, const std::string& joint);
  std::vector<std::string> Legs() const;
};

// trajectories.csv: frame,time_s,leg,joint,x,y,z,window,source,wx,wy,wz,sd
// (wx,wy,wz: the world frame, NaN when none was estimated; sd NaN when
// unknown)
void WriteTrajectoriesCsv(const std::string& path, const Trajectories3D& t);
// Reads trajectories.csv (estimate) or truth.csv
// (frame,time_s,leg,joint,x,y,z,visible): `visible` = 0 maps to kModel.
// Throws InputError naming the file.
Trajectories3D ReadTrajectoriesCsv(const std::string& path);

}  // namespace coplanar
