#pragma once
// OpenSim Storage (.mot) of the knee angles, as Sports2D and Pose2Sim
// write them: a header (name, version=1, nRows, nColumns, inDegrees=yes,
// endheader), then tab-separated rows with `time` first. Columns
// `knee_angle_r`, `knee_angle_l` (`knee_angle_<leg>` for other legs):
// knee flexion in degrees, positive flexed (Rajagopal's knee_angle_r);
// then `hip_flexion_r`, `hip_flexion_l` when every leg has hip flexion
// (LegAngles::hip_flexion_deg; analysis/hip_flexion.h says what it is).
#include <string>

#include "coplanar/io/angles.h"

namespace coplanar {

// "knee_angle_r" for "right", "knee_angle_l" for "left".
std::string MotKneeColumn(const std::string& leg);
// "hip_flexion_r" for "right", "hip_flexion_l" for "left".
std::string MotHipColumn(const std::string& leg);

// Throws InputError naming the file when it cannot be written.
void WriteMot(const std::string& path, const AnglesResult& angles,
              const std::string& name = "angles");

}  // namespace coplanar
