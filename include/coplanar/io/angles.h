#pragma once
// Joint angles from 3D trajectories. Knee flexion: 0° with the leg straight,
// positive when flexed (the Sports2D / gait-lab convention), i.e. the angle
// between the thigh vector (waist→knee) and the shank vector (knee→ankle),
// 180° minus the interior angle at the knee. Scale-free.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "coplanar/core/trajectories.h"

namespace coplanar {

struct AnglesOptions {
  std::string waist = "waist";  // joint names (top to bottom)
  std::string knee = "knee";
  std::string ankle = "ankle";
  // A link shorter than this (in the trajectories' unit) gives NaN: the
  // angle of a degenerate link is undefined.
  double min_link_length = 1e-9;
};

struct LegAngles {
  std::string leg;
  std::vector<double> knee_flexion_deg;  // per frame; NaN when undefined
  std::vector<PointSource> source;       // worst source of the three joints
  std::vector<double> sd_deg;  // per frame, the flexion's sd; NaN = unknown
  // Per frame, hip flexion in the world frame (analysis/hip_flexion.h);
  // empty when not computed (no world frame), NaN when undefined.
  std::vector<double> hip_flexion_deg;
};

struct AnglesResult {
  std::vector<int> frame;
  std::vector<double> time_s;
  std::vector<LegAngles> legs;
  const LegAngles* Find(const std::string& leg) const;
};

// Flexion in degrees from three points; NaN when any is non-finite or a
// link is shorter than `min_link_length`.
double KneeFlexionDeg(const Eigen::Vector3d& waist, const Eigen::Vector3d& knee,
                      const Eigen::Vector3d& ankle,
                      double min_link_length = 1e-9);

// Legs that have all three joints get an entry, in Legs() order.
AnglesResult ComputeAngles(const Trajectories3D& trajectories,
                           const AnglesOptions& options = {});

// angles.csv:
// frame,time_s,leg,knee_flexion_deg,source[,knee_flexion_filtered_deg],sd_deg
// (the filtered column from `filtered`, the angles of the filtered points,
// when given; sd_deg NaN when unknown). Throws InputError naming the file
// when it cannot be written.
void WriteAnglesCsv(const std::string& path, const AnglesResult& angles,
                    const AnglesResult* filtered = nullptr);

}  // namespace coplanar
