#pragma once
// trajectories.c3d: the exported points (the TRC's frame, unit and marker
// names) and the gait events as Vicon Nexus writes them in the EVENT group
// (labels "Foot Strike" / "Foot Off", contexts "Right" / "Left"), so that
// Nexus, Mokka, BTK, ezc3d or OpenSim's C3D adapter find them. See
// docs/files.md.
#include <string>

#include "coplanar/analysis/gait.h"
#include "coplanar/core/trajectories.h"
#include "coplanar/io/c3d.h"
#include "coplanar/io/trc.h"

namespace coplanar {

// The C3D of `t` as the TRC of `trc` would hold it (axes, unit, names,
// Frame# = video frame + 1), rows by video frame (a frame the trajectories
// skip is a gap), at `rate_hz`; events at (video frame) / rate, the C3D's
// clock, on which frame 1 is at 0 s.
C3dFile MakeC3d(const Trajectories3D& t, const GaitResult& gait, double rate_hz,
                const TrcOptions& trc);

// "Foot Strike" for heel_strike, "Foot Off" for toe_off (Vicon's labels);
// "Right" / "Left" for the legs (other legs capitalised).
std::string C3dEventLabel(const std::string& event);
std::string C3dEventContext(const std::string& leg);

// MakeC3d, then WriteC3dFile (temporary name, renamed).
void WriteTrajectoriesC3d(const std::string& path, const Trajectories3D& t,
                          const GaitResult& gait, double rate_hz,
                          const TrcOptions& trc);

}  // namespace coplanar
