// The guard after solving (see run.h, AnchorOptions).
#include <string>
#include <vector>

#include "coplanar/core/error.h"
#include "coplanar/pipeline/run.h"

namespace coplanar {

void AnchorOptions::Check() const {
  if (min_anchors < 1) {
    throw InputError("AnchorOptions.min_anchors: must be >= 1, got " +
                     std::to_string(min_anchors));
  }
}

AnchorReport DropUnanchoredModelPoints(const Tracks2D& tracks,
                                       const std::vector<std::string>& joints,
                                       const AnchorOptions& options,
                                       Trajectories3D* t) {
  options.Check();
  AnchorReport report;
  if (!options.enabled || !t || joints.empty()) return report;
  if (t->num_frames() != tracks.num_frames()) return report;  // rows differ
  auto detected = [&](const std::string& leg, const std::string& joint,
                      int row) {
    const MarkerTrack* m = tracks.Find(leg, joint);
    return m && m->status[row] == MarkerStatus::kDetected;
  };
  const std::vector<std::string> legs = t->Legs();
  for (const std::string& leg : legs) {
    std::vector<JointTrajectory*> traj;
    for (const std::string& joint : joints) {
      if (JointTrajectory* j = t->Find(leg, joint)) traj.push_back(j);
    }
    if (traj.empty()) continue;
    for (int i = 0; i < t->num_frames(); ++i) {
      bool any_model = false;
      for (const JointTrajectory* j : traj) {
        any_model = any_model || j->source[i] == PointSource::kModel;
      }
      if (!any_model) continue;
      int anchors = 0;
      for (size_t k = 0; k < joints.size(); ++k) {
        anchors += detected(leg, joints[k], i);
      }
      // A hidden top joint is anchored through the pelvis when another
      // leg's top joint is detected.
      if (!detected(leg, joints[0], i)) {
        for (const std::string& other : legs) {
          if (other != leg && detected(other, joints[0], i)) {
            ++anchors;
            break;
          }
        }
      }
      if (anchors >= options.min_anchors) continue;
      for (JointTrajectory* j : traj) {
        if (j->source[i] != PointSource::kModel) continue;
        j->camera[i] = Eigen::Vector3d::Constant(NAN);
        j->source[i] = PointSource::kMissing;
        j->window[i] = -1;
        ++report.dropped;
      }
    }
  }
  return report;
}

}  // namespace coplanar
