#pragma once
// Recorded marker motion for `coplanar synth --motion`: TRC and C3D read by
// the io module's readers (io/trc.h ReadTrcFile, io/c3d.h ReadC3dFile),
// converted to metres, with warnings for a recorded file's inconsistencies.
#include <Eigen/Core>
#include <string>
#include <vector>

namespace coplanar {

struct MocapData {
  std::string path;
  std::vector<std::string> labels;  // marker names, trimmed
  double rate_hz = 0.0;             // samples per second
  std::string units = "mm";         // as stated by the file
  // points[frame][marker], in metres, in the lab frame; NaN when missing.
  std::vector<std::vector<Eigen::Vector3d>> points;
  int num_frames() const { return static_cast<int>(points.size()); }
  // Index of a label (exact, then case-insensitive ignoring '.', '_', ' ');
  // -1 when absent.
  int Find(const std::string& label) const;
  // Frames where marker `index` is finite.
  int CountValid(int index) const;
};

// Reads what the file holds; inconsistencies between a TRC header and its
// data (marker or frame counts) are reported with Warn(). Throws InputError
// naming the file on unreadable input.
MocapData ReadTrc(const std::string& path);
MocapData ReadC3d(const std::string& path);
// By extension (.trc / .c3d, case-insensitive).
MocapData ReadMocap(const std::string& path);

// Scale from a length unit name ("mm", "cm", "m", "in") to metres; throws
// InputError naming `path` for an unknown unit.
double MetresPerUnit(const std::string& unit, const std::string& path);

}  // namespace coplanar
