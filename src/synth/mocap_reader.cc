// TRC and C3D readers for recorded marker motion.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

#include "coplanar/core/error.h"
#include "coplanar/core/progress.h"
#include "coplanar/io/c3d.h"
#include "coplanar/io/trc.h"
#include "coplanar/synth/mocap.h"

namespace coplanar {
namespace {

const double kNaN = std::nan("");

std::string Trim(const std::string& s) {
  size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

std::string Lower(std::string s) {
  for (char& c : s)
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

int MocapData::Find(const std::string& label) const {
  return FindMarkerLabel(labels, label);
}

int MocapData::CountValid(int index) const {
  int n = 0;
  for (const auto& frame : points) n += frame[index].allFinite();
  return n;
}

double MetresPerUnit(const std::string& unit, const std::string& path) {
  const std::string u = Lower(Trim(unit));
  if (u == "mm" || u == "millimeters" || u == "millimetres") return 0.001;
  if (u == "cm") return 0.01;
  if (u == "m" || u == "meters" || u == "metres") return 1.0;
  if (u == "in" || u == "inch" || u == "inches") return 0.0254;
  ThrowInputError(path, "unknown length unit '" + unit + "'");
}

// ---------------------------------------------------------------- TRC

// The one TRC reader (io/trc.h, ReadTrcFile); here the motion's metres and
// the warnings a recorded file's inconsistencies deserve.
MocapData ReadTrc(const std::string& path) {
  const TrcFile trc = ReadTrcFile(path);
  MocapData data;
  data.path = path;
  data.labels = trc.markers;
  const int named = static_cast<int>(data.labels.size());
  if (named == 0) ThrowInputError(path, "no marker names on line 4");
  if (trc.rows.empty()) ThrowInputError(path, "no data rows");
  data.units = trc.units.empty() ? "mm" : trc.units;
  const double scale = MetresPerUnit(data.units, path);
  if (trc.num_markers != named) {
    Warn(path + ": header says NumMarkers " + std::to_string(trc.num_markers) +
         " but names " + std::to_string(named) +
         " markers; reading the named ones");
  }
  for (const std::vector<double>& r : trc.rows) {
    std::vector<Eigen::Vector3d> row(named, Eigen::Vector3d::Constant(kNaN));
    for (int m = 0; m < named; ++m) {
      const Eigen::Vector3d p(r[3 * m], r[3 * m + 1], r[3 * m + 2]);
      if (p.allFinite()) row[m] = p * scale;
    }
    data.points.push_back(std::move(row));
  }
  if (trc.num_frames != data.num_frames()) {
    Warn(path + ": header says NumFrames " + std::to_string(trc.num_frames) +
         " but " + std::to_string(data.num_frames()) +
         " rows follow; reading the rows");
  }
  if (trc.rows_with_extra_columns > 0) {
    Warn(path + ": " + std::to_string(trc.rows_with_extra_columns) +
         " rows hold values in columns beyond the " + std::to_string(named) +
         " named markers (ignored)");
  }
  int rows_with_data = 0;
  for (const auto& row : data.points) {
    rows_with_data +=
        std::any_of(row.begin(), row.end(),
                    [](const Eigen::Vector3d& p) { return p.allFinite(); });
  }
  if (rows_with_data < data.num_frames()) {
    Warn(path + ": only " + std::to_string(rows_with_data) + " of " +
         std::to_string(data.num_frames()) +
         " rows hold data for the named markers");
  }
  double rate = trc.data_rate > 0 ? trc.data_rate : trc.camera_rate;
  const std::vector<double>& t = trc.time_s;
  if (!(rate > 0) && t.size() >= 2 && std::isfinite(t[0]) &&
      std::isfinite(t[1]) && t[1] > t[0]) {
    rate = 1.0 / (t[1] - t[0]);
    Warn(path + ": no DataRate in the header; " + std::to_string(rate) +
         " Hz from the Time column");
  }
  if (!(rate > 0) || !std::isfinite(rate))
    ThrowInputError(path, "no valid DataRate");
  data.rate_hz = rate;
  return data;
}

// ---------------------------------------------------------------- C3D

// The one C3D reader (io/c3d.h); motion wants metres and frames.
MocapData ReadC3d(const std::string& path) {
  const C3dFile c3d = ReadC3dFile(path);
  if (c3d.num_frames() <= 0) {
    ThrowInputError(path, "C3D file holds no frame data");
  }
  MocapData data;
  data.path = path;
  data.labels = c3d.labels;
  data.rate_hz = c3d.rate_hz;
  data.units = c3d.units;
  const double metres = MetresPerUnit(data.units, path);
  data.points = c3d.points;
  for (auto& row : data.points) {
    for (Eigen::Vector3d& p : row) p *= metres;  // NaN stays NaN
  }
  return data;
}

MocapData ReadMocap(const std::string& path) {
  const size_t dot = path.rfind('.');
  const std::string ext =
      dot == std::string::npos ? "" : Lower(path.substr(dot + 1));
  std::ifstream probe(path, std::ios::binary);
  if (!probe) ThrowInputError(path, "cannot open motion file (missing?)");
  if (ext == "trc") return ReadTrc(path);
  if (ext == "c3d") return ReadC3d(path);
  ThrowInputError(path, "unknown motion file type (use .trc or .c3d)");
}

}  // namespace coplanar
