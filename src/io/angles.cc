#include "coplanar/io/angles.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <fstream>

#include "coplanar/core/csv.h"
#include "coplanar/core/error.h"
#include "coplanar/core/output_dir.h"

namespace coplanar {

const LegAngles* AnglesResult::Find(const std::string& leg) const {
  for (const LegAngles& l : legs) {
    if (l.leg == leg) return &l;
  }
  return nullptr;
}

double KneeFlexionDeg(const Eigen::Vector3d& waist, const Eigen::Vector3d& knee,
                      const Eigen::Vector3d& ankle, double min_link_length) {
  if (!waist.allFinite() || !knee.allFinite() || !ankle.allFinite()) {
    return NAN;
  }
  const Eigen::Vector3d thigh = knee - waist;
  const Eigen::Vector3d shank = ankle - knee;
  const double a = thigh.norm(), b = shank.norm();
  if (a < min_link_length || b < min_link_length) return NAN;
  // atan2 of |cross| and dot: accurate near 0° where acos is not.
  const double angle = std::atan2(thigh.cross(shank).norm(), thigh.dot(shank));
  return angle * 180.0 / M_PI;
}

namespace {
// kMissing is worse than kModel, which is worse than kMeasured.
int Rank(PointSource s) {
  switch (s) {
    case PointSource::kMeasured:
      return 0;
    case PointSource::kModel:
      return 1;
    case PointSource::kMissing:
      return 2;
  }
  return 2;
}
}  // namespace

AnglesResult ComputeAngles(const Trajectories3D& t,
                           const AnglesOptions& options) {
  AnglesResult result;
  result.frame = t.frame;
  result.time_s = t.time_s;
  for (const std::string& leg : t.Legs()) {
    const JointTrajectory* w = t.Find(leg, options.waist);
    const JointTrajectory* k = t.Find(leg, options.knee);
    const JointTrajectory* a = t.Find(leg, options.ankle);
    if (!w || !k || !a) continue;
    LegAngles angles;
    angles.leg = leg;
    const int n = t.num_frames();
    angles.knee_flexion_deg.resize(n);
    angles.source.resize(n);
    angles.sd_deg.assign(n, NAN);
    for (int i = 0; i < n; ++i) {
      angles.knee_flexion_deg[i] = KneeFlexionDeg(
          w->camera[i], k->camera[i], a->camera[i], options.min_link_length);
      PointSource worst = w->source[i];
      for (PointSource s : {k->source[i], a->source[i]}) {
        if (Rank(s) > Rank(worst)) worst = s;
      }
      if (std::isnan(angles.knee_flexion_deg[i])) worst = PointSource::kMissing;
      angles.source[i] = worst;
      if (i < int(k->angle_sd_deg.size()) && worst != PointSource::kMissing) {
        angles.sd_deg[i] = k->angle_sd_deg[i];
      }
    }
    result.legs.push_back(std::move(angles));
  }
  return result;
}

void WriteAnglesCsv(const std::string& path, const AnglesResult& angles,
                    const AnglesResult* filtered) {
  OutputFile out(path);
  out << "frame,time_s,leg,knee_flexion_deg,source";
  if (filtered) out << ",knee_flexion_filtered_deg";
  out << ",sd_deg\n";
  for (size_t i = 0; i < angles.frame.size(); ++i) {
    for (const LegAngles& l : angles.legs) {
      out << angles.frame[i] << ',' << CsvNumber(angles.time_s[i]) << ','
          << l.leg << ',' << CsvNumber(l.knee_flexion_deg[i], 6) << ','
          << ToString(l.source[i]);
      if (filtered) {
        const LegAngles* f = filtered->Find(l.leg);
        out << ','
            << CsvNumber(f && i < f->knee_flexion_deg.size()
                             ? f->knee_flexion_deg[i]
                             : NAN,
                         6);
      }
      out << ',' << CsvNumber(i < l.sd_deg.size() ? l.sd_deg[i] : NAN, 6)
          << '\n';
    }
  }
  out.Close();
}

}  // namespace coplanar
