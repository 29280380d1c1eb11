#pragma once
// BVH (Biovision hierarchy) of the recovered legs, for Blender, Assimp and
// animation tools: root `Pelvis` at the waists' midpoint; per leg a hip at
// its waist marker, a knee and an ankle joint, and a short foot end
// pointing forward. Points from JointTrajectory::world (metres, x walking
// direction, y up, z right). Frame time from the video.
//
// Channels: Pelvis and each hip carry positions (the pelvis is not rigid:
// each leg's waist is solved on its own) with OFFSET 0, so readers that add
// the channels to the offset and readers that replace it agree. Knee and
// ankle carry Zrotation Xrotation Yrotation; their offsets are the leg's
// mean thigh and shank lengths along -y. A bone's twist keeps its z axis as
// close to the world's z (the walker's right) as the bone allows. A frame
// where a leg is missing repeats that leg's nearest pose (BVH has no gaps).
#include <string>
#include <vector>

#include "coplanar/core/trajectories.h"

namespace coplanar {

struct BvhOptions {
  std::string waist = "waist", knee = "knee", ankle = "ankle";
  double frame_time_s = 1.0 / 30;  // 1 / the video's frame rate
  double foot_per_shank = 0.3;     // length of the foot end, shanks
  void Check() const;              // throws InputError naming the field
};

// Throws InputError naming the file when it cannot be written.
void WriteBvh(const std::string& path, const Trajectories3D& t,
              const BvhOptions& options = {});

}  // namespace coplanar
