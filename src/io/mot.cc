#include "coplanar/io/mot.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <utility>
#include <vector>

#include "coplanar/core/error.h"
#include "coplanar/core/output_dir.h"

namespace coplanar {

std::string MotKneeColumn(const std::string& leg) {
  if (leg == "right") return "knee_angle_r";
  if (leg == "left") return "knee_angle_l";
  return "knee_angle_" + leg;
}

std::string MotHipColumn(const std::string& leg) {
  if (leg == "right") return "hip_flexion_r";
  if (leg == "left") return "hip_flexion_l";
  return "hip_flexion_" + leg;
}

void WriteMot(const std::string& path, const AnglesResult& angles,
              const std::string& name) {
  // Knee columns, then hip columns when every leg has them.
  std::vector<std::pair<std::string, const std::vector<double>*>> columns;
  bool hips = !angles.legs.empty();
  for (const LegAngles& l : angles.legs) {
    columns.push_back({MotKneeColumn(l.leg), &l.knee_flexion_deg});
    hips = hips && l.hip_flexion_deg.size() == angles.frame.size();
  }
  for (const LegAngles& l : angles.legs) {
    if (hips) columns.push_back({MotHipColumn(l.leg), &l.hip_flexion_deg});
  }
  OutputFile out(path);
  out << name << "\nversion=1\nnRows=" << angles.frame.size()
      << "\nnColumns=" << 1 + columns.size()
      << "\ninDegrees=yes\nendheader\ntime";
  for (const auto& c : columns) out << '\t' << c.first;
  out << '\n';
  char buffer[64];
  for (size_t i = 0; i < angles.frame.size(); ++i) {
    std::snprintf(buffer, sizeof(buffer), "%.6f", angles.time_s[i]);
    out << buffer;
    for (const auto& c : columns) {
      const double v = (*c.second)[i];
      // OpenSim's Storage reads "NaN" (std::stod) for a missing value.
      if (std::isfinite(v)) {
        std::snprintf(buffer, sizeof(buffer), "%.6f", v);
        out << '\t' << buffer;
      } else {
        out << "\tNaN";
      }
    }
    out << '\n';
  }
  out.Close();
}

}  // namespace coplanar
