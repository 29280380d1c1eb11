#include "coplanar/io/mot.h"

#include <cmath>
#include <cstdio>
#include <fstream>

#include "coplanar/core/error.h"
#include "coplanar/core/output_dir.h"

namespace coplanar {

std::string MotKneeColumn(const std::string& leg) {
  if (leg == "right") return "knee_angle_r";
  if (leg == "left") return "knee_angle_l";
  return "knee_angle_" + leg;
}

void WriteMot(const std::string& path, const AnglesResult& angles,
              const std::string& name) {
  OutputFile out(path);
  out << name << "\nversion=1\nnRows=" << angles.frame.size()
      << "\nnColumns=" << 1 + angles.legs.size()
      << "\ninDegrees=yes\nendheader\ntime";
  for (const LegAngles& l : angles.legs) out << '\t' << MotKneeColumn(l.leg);
  out << '\n';
  char buffer[64];
  for (size_t i = 0; i < angles.frame.size(); ++i) {
    std::snprintf(buffer, sizeof(buffer), "%.6f", angles.time_s[i]);
    out << buffer;
    for (const LegAngles& l : angles.legs) {
      const double v = l.knee_flexion_deg[i];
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
