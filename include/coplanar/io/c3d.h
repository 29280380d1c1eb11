#pragma once
// C3D (www.c3d.org, "The C3D File Format User Guide"): the binary file of
// gait labs. Written from the public specification, no library:
//   - a 512-byte header block (parameter block, point count, analog samples
//     per frame, first/last frame, scale, data start block, rate);
//   - a parameter section of groups and parameters (POINT:USED, LABELS,
//     RATE, UNITS, SCALE, DATA_START, FRAMES; ANALOG:USED, RATE; EVENT:USED,
//     LABELS, CONTEXTS, TIMES (minutes, seconds) ...);
//   - 3D frames: per point X Y Z and a residual word (negative = missing),
//     then the frame's analog samples; integers scaled by POINT:SCALE or
//     floats (POINT:SCALE < 0).
// The reader takes Intel (processor 84), DEC (85, VAX F_floating) and MIPS
// (86, big-endian) files, integer and float. The writer writes Intel floats.
// See docs/files.md.
#include <Eigen/Core>
#include <string>
#include <vector>

namespace coplanar {

// Index of `label` in `labels`: exact, then case-insensitive ignoring '.',
// '_', ' ', '-' and a "Subject:" prefix ("R.Knee" finds "rknee" and
// "Pat:R_KNEE"); -1 when absent.
int FindMarkerLabel(const std::vector<std::string>& labels,
                    const std::string& label);

struct C3dEvent {
  std::string label;        // "Foot Strike", "Foot Off" (EVENT:LABELS)
  std::string context;      // "Left", "Right", "General" (EVENT:CONTEXTS)
  std::string description;  // EVENT:DESCRIPTIONS, may be empty
  double time_s = 0;        // EVENT:TIMES minutes * 60 + seconds
};

struct C3dFile {
  std::vector<std::string> labels;  // POINT:LABELS (+ LABELS2 ...), trimmed
  double rate_hz = 0;               // POINT:RATE (else the header's)
  std::string units = "mm";         // POINT:UNITS as the file states it
  int first_frame = 1;              // header word 4 (1-based)
  // points[frame][point] in `units`; NaN where the residual is negative
  // (missing) and, as older writers mark gaps, where X = Y = Z = 0.
  std::vector<std::vector<Eigen::Vector3d>> points;
  std::vector<C3dEvent> events;  // the EVENT group, in the file's order
  // What the file is (reading only; the writer ignores them).
  int processor = 84;        // 84 Intel, 85 DEC, 86 MIPS
  bool is_float = true;      // POINT:SCALE < 0
  int analog_per_frame = 0;  // header word 3 (channels x samples)

  int num_frames() const { return static_cast<int>(points.size()); }
  int Find(const std::string& label) const {  // FindMarkerLabel
    return FindMarkerLabel(labels, label);
  }
};

// Reads a C3D file. Inconsistencies (header vs POINT:USED, frames cut
// short) are reported with Warn(). Throws InputError naming the file on
// input it cannot read (not C3D, truncated, unknown processor, no rate).
C3dFile ReadC3dFile(const std::string& path);

// Writes `c3d` as Intel float C3D (POINT:SCALE -1, residual -1 for a
// missing point, 0 for a present one), no analog channels, the EVENT group
// from `events`. 0 frames or 0 events give a valid file. Written to a
// temporary name and renamed (OutputFile); throws InputError naming the
// file on a write failure or a label/field too long for C3D (255 chars).
void WriteC3dFile(const std::string& path, const C3dFile& c3d);

}  // namespace coplanar
