#include "coplanar/analysis/hip_flexion.h"

#include <cmath>

namespace coplanar {

double HipFlexionDeg(const Eigen::Vector3d& waist, const Eigen::Vector3d& knee,
                     const Eigen::Vector3d& forward, const Eigen::Vector3d& up,
                     double min_sagittal_fraction) {
  if (!waist.allFinite() || !knee.allFinite()) return NAN;
  const Eigen::Vector3d thigh = knee - waist;
  const double ahead = thigh.dot(forward), down = -thigh.dot(up);
  const double length = thigh.norm();
  if (!(length > 0) ||
      std::hypot(ahead, down) < min_sagittal_fraction * length) {
    return NAN;
  }
  return std::atan2(ahead, down) * 180.0 / M_PI;
}

void AddHipFlexion(const Trajectories3D& t, AnglesResult* angles,
                   const HipFlexionOptions& options) {
  const Eigen::Vector3d forward = Eigen::Vector3d::UnitX();
  const Eigen::Vector3d up = Eigen::Vector3d::UnitY();
  for (LegAngles& leg : angles->legs) {
    const JointTrajectory* w = t.Find(leg.leg, options.waist);
    const JointTrajectory* k = t.Find(leg.leg, options.knee);
    const size_t n = angles->frame.size();
    leg.hip_flexion_deg.assign(n, NAN);
    if (!w || !k || w->world.size() < n || k->world.size() < n) continue;
    for (size_t i = 0; i < n; ++i) {
      leg.hip_flexion_deg[i] = HipFlexionDeg(w->world[i], k->world[i], forward,
                                             up, options.min_sagittal_fraction);
    }
  }
}

}  // namespace coplanar
