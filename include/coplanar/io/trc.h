#pragma once
// OpenSim TRC writer (PathFileType 4, tab separated). Markers are named
// `R.Waist`, `L.Knee`, ... (first letter of the leg, capitalised joint).
// Written as OpenSim writes it: a tab after every name and value; missing
// points are three empty fields (both of OpenSim's readers take them as a
// gap).
#include <string>
#include <vector>

#include "coplanar/core/trajectories.h"

namespace coplanar {

enum class TrcAxes {
  // The world (floor) frame, JointTrajectory::world: x walking direction,
  // y up, z right, origin on the floor (OpenSim's ground frame).
  kWorld,
  // x right, y up, z towards the camera: the camera frame turned 180° about
  // x, so that y is up as OpenSim and Blender expect. (Right-handed.)
  kYUp,
  // The camera frame as in trajectories.csv: x right, y down, z forward.
  kCamera,
};

enum class TrcUnits {
  kMetres,       // "m" (points in metres), else the trajectories' unit
  kMillimetres,  // "mm" when the points are in metres
};

struct TrcOptions {
  TrcAxes axes = TrcAxes::kYUp;
  TrcUnits units = TrcUnits::kMetres;
  double rate_hz = 0.0;  // DataRate; <= 0: from the time column
  int digits = 6;        // significant digits of coordinates
  // Written into the PathFileType line (the file's own name, by custom).
  std::string file_name = "trajectories.trc";
};

// "R.Waist" from ("right", "waist"); unknown legs keep their name
// ("third" -> "Third.Waist").
std::string TrcMarkerName(const std::string& leg, const std::string& joint);

// The unit written: "mm" for metres with TrcUnits::kMillimetres, else
// `unit` (the trajectories').
std::string TrcUnit(const std::string& unit, TrcUnits units);

// Row `row` of `j` as the TRC writes it (axes and unit of `options`;
// `unit` is the trajectories'); NaN for a gap. The C3D export uses it too.
Eigen::Vector3d TrcPoint(const JointTrajectory& j, size_t row,
                         const std::string& unit, const TrcOptions& options);

// Units: "m" when the trajectories are in metres, else their relative unit
// (e.g. "thigh"). Throws InputError naming the file on a write failure.
void WriteTrc(const std::string& path, const Trajectories3D& trajectories,
              const TrcOptions& options = {});

// The parsed header of a TRC file and its data (tests; reading back).
struct TrcFile {
  int path_file_type = 0;
  double data_rate = 0, camera_rate = 0;
  int num_frames = 0, num_markers = 0;
  std::string units;
  double orig_data_rate = 0;
  int orig_data_start_frame = 0, orig_num_frames = 0;
  std::vector<std::string> markers;
  std::vector<int> frame;
  std::vector<double> time_s;
  // rows[i][3*m + c]: coordinate c of marker m in row i; NaN for a gap.
  std::vector<std::vector<double>> rows;
  // Rows with values in columns beyond the named markers (ignored): a
  // recorded file whose header names fewer markers than its data holds.
  int rows_with_extra_columns = 0;
};

// Reads a TRC file (tab separated; CRLF tolerated; short rows padded with
// gaps; columns beyond the named markers counted, not read). The one TRC
// reader: synth's ReadTrc() converts its result. Throws InputError naming
// the file and line on a malformed header.
TrcFile ReadTrcFile(const std::string& path);

}  // namespace coplanar
