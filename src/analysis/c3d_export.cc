#include "coplanar/analysis/c3d_export.h"

#include <cctype>
#include <cmath>

#include "coplanar/core/error.h"

namespace coplanar {

std::string C3dEventLabel(const std::string& event) {
  if (event == "heel_strike") return "Foot Strike";
  if (event == "toe_off") return "Foot Off";
  return event;
}

std::string C3dEventContext(const std::string& leg) {
  if (leg == "right") return "Right";
  if (leg == "left") return "Left";
  std::string s = leg;
  if (!s.empty()) s[0] = static_cast<char>(std::toupper(s[0]));
  return s;
}

C3dFile MakeC3d(const Trajectories3D& t, const GaitResult& gait, double rate_hz,
                const TrcOptions& trc) {
  C3dFile c3d;
  c3d.rate_hz = rate_hz;
  c3d.units = TrcUnit(t.unit, trc.units);
  for (const JointTrajectory& j : t.joints)
    c3d.labels.push_back(TrcMarkerName(j.leg, j.joint));
  const Eigen::Vector3d gap = Eigen::Vector3d::Constant(NAN);
  if (!t.frame.empty()) {
    const int first = t.frame.front();
    const int last = t.frame.back();
    c3d.first_frame = first + 1;  // as the TRC's Frame#
    if (last < first) throw InputError("trajectories' frames are not in order");
    c3d.points.assign(last - first + 1,
                      std::vector<Eigen::Vector3d>(t.joints.size(), gap));
    for (size_t i = 0; i < t.frame.size(); ++i) {
      const int row = t.frame[i] - first;
      if (row < 0 || row >= c3d.num_frames()) continue;
      for (size_t m = 0; m < t.joints.size(); ++m)
        c3d.points[row][m] = TrcPoint(t.joints[m], i, t.unit, trc);
    }
  }
  for (const GaitEvent& e : gait.events) {
    C3dEvent c;
    c.label = C3dEventLabel(e.event);
    c.context = C3dEventContext(e.leg);
    c.description = e.event == "heel_strike"
                        ? "Ankle furthest ahead of the waists (Zeni 2008)"
                        : "Ankle furthest behind the waists (Zeni 2008)";
    c.time_s = e.frame / rate_hz;
    c3d.events.push_back(c);
  }
  return c3d;
}

void WriteTrajectoriesC3d(const std::string& path, const Trajectories3D& t,
                          const GaitResult& gait, double rate_hz,
                          const TrcOptions& trc) {
  WriteC3dFile(path, MakeC3d(t, gait, rate_hz, trc));
}

}  // namespace coplanar
