#include "coplanar/io/trc.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "coplanar/core/error.h"
#include "coplanar/core/output_dir.h"

namespace coplanar {

std::string TrcMarkerName(const std::string& leg, const std::string& joint) {
  auto capitalised = [](std::string s) {
    if (!s.empty()) s[0] = static_cast<char>(std::toupper(s[0]));
    return s;
  };
  std::string prefix;
  if (leg == "right") {
    prefix = "R";
  } else if (leg == "left") {
    prefix = "L";
  } else {
    prefix = capitalised(leg);
  }
  return prefix + "." + capitalised(joint);
}

namespace {

std::string Fixed(double v, int decimals) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*f", decimals, v);
  return buffer;
}

std::string Coordinate(double v, int digits) {
  if (!std::isfinite(v)) return "";
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*g", digits, v);
  return buffer;
}

double RateFromTimes(const std::vector<double>& t) {
  if (t.size() < 2) return 0.0;
  const double span = t.back() - t.front();
  if (!(span > 0)) return 0.0;
  return (t.size() - 1) / span;
}

}  // namespace

std::string TrcUnit(const std::string& unit, TrcUnits units) {
  return unit == "m" && units == TrcUnits::kMillimetres ? "mm" : unit;
}

Eigen::Vector3d TrcPoint(const JointTrajectory& j, size_t row,
                         const std::string& unit, const TrcOptions& options) {
  const bool world = options.axes == TrcAxes::kWorld;
  const Eigen::Vector3d p = !world ? j.camera[row]
                            : j.world.size() > row
                                ? j.world[row]
                                : Eigen::Vector3d::Constant(NAN);
  if (!p.allFinite()) return Eigen::Vector3d::Constant(NAN);
  const double scale =
      unit == "m" && options.units == TrcUnits::kMillimetres ? 1000.0 : 1.0;
  const double sign = options.axes == TrcAxes::kYUp ? -1.0 : 1.0;
  return scale * Eigen::Vector3d(p.x(), sign * p.y(), sign * p.z());
}

void WriteTrc(const std::string& path, const Trajectories3D& t,
              const TrcOptions& options) {
  OutputFile out(path);
  double rate = options.rate_hz > 0 ? options.rate_hz : RateFromTimes(t.time_s);
  if (!(rate > 0)) rate = 1.0;  // one frame or no time: a harmless default
  const int n_markers = static_cast<int>(t.joints.size());
  out << "PathFileType\t4\t(X/Y/Z)\t" << options.file_name << "\n";
  out << "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\t"
         "OrigDataStartFrame\tOrigNumFrames\n";
  const int first_frame = t.num_frames() > 0 ? t.frame.front() + 1 : 1;
  const std::string units = TrcUnit(t.unit, options.units);
  out << Fixed(rate, 2) << '\t' << Fixed(rate, 2) << '\t' << t.num_frames()
      << '\t' << n_markers << '\t' << units << '\t' << Fixed(rate, 2) << '\t'
      << first_frame << '\t' << t.num_frames() << "\n";
  // As OpenSim writes it (TRCFileAdapter::extendWrite): a tab after every
  // name and value. Its reader drops an empty field at the end of a line,
  // so a row whose last marker is a gap without the trailing tab is one
  // field short and the whole file is rejected (RowLengthMismatch).
  out << "Frame#\tTime\t";
  for (const JointTrajectory& j : t.joints) {
    out << TrcMarkerName(j.leg, j.joint) << "\t\t\t";
  }
  out << "\n\t\t";
  for (int m = 1; m <= n_markers; ++m) {
    out << 'X' << m << "\tY" << m << "\tZ" << m << '\t';
  }
  out << "\n\n";
  for (size_t i = 0; i < t.frame.size(); ++i) {
    // Frame# counts from 1 in TRC; keep the video's numbering (+1).
    out << t.frame[i] + 1 << '\t' << Fixed(t.time_s[i], 6) << '\t';
    for (const JointTrajectory& j : t.joints) {
      const Eigen::Vector3d p = TrcPoint(j, i, t.unit, options);
      // A gap is three empty fields: both of OpenSim's readers take it as
      // missing (legacy MarkerData: three tabs in a row), "NaN" only the
      // newer one.
      if (!p.allFinite()) {
        out << "\t\t\t";
        continue;
      }
      out << Coordinate(p.x(), options.digits) << '\t'
          << Coordinate(p.y(), options.digits) << '\t'
          << Coordinate(p.z(), options.digits) << '\t';
    }
    out << '\n';
  }
  out.Close();
}

namespace {

std::vector<std::string> SplitTabs(std::string line) {
  if (!line.empty() && line.back() == '\r') line.pop_back();
  std::vector<std::string> fields;
  std::string field;
  for (char c : line) {
    if (c == '\t') {
      fields.push_back(field);
      field.clear();
    } else {
      field += c;
    }
  }
  fields.push_back(field);
  return fields;
}

std::string Trim(const std::string& s) {
  size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

}  // namespace

TrcFile ReadTrcFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) ThrowInputError(path, "cannot open TRC file");
  TrcFile trc;
  std::string line;
  int line_no = 0;
  auto fail = [&](const std::string& what) {
    ThrowInputError(path, "line " + std::to_string(line_no) + ": " + what);
  };
  auto next = [&]() {
    if (!std::getline(in, line)) fail("unexpected end of TRC header");
    ++line_no;
    return SplitTabs(line);
  };
  auto number = [&](const std::string& text) {
    std::string s = Trim(text);
    char* end = nullptr;
    double v = std::strtod(s.c_str(), &end);
    if (s.empty() || *end != '\0') fail("'" + s + "' is not a number");
    return v;
  };
  // Checked before the cast: a count of 4.9e38 is not an int (fuzz/).
  auto integer = [&](const std::string& text) {
    const double v = number(text);
    if (!(std::fabs(v) < 2147483648.0)) {
      fail("'" + Trim(text) + "' is not an integer in range");
    }
    return static_cast<int>(v);
  };
  auto f = next();
  if (f.empty() || Trim(f[0]) != "PathFileType" || f.size() < 2) {
    fail("not a TRC file (no PathFileType)");
  }
  trc.path_file_type = integer(f[1]);
  auto names = next();
  auto values = next();
  if (names.empty() || Trim(names[0]) != "DataRate") fail("no DataRate line");
  for (size_t i = 0; i < names.size() && i < values.size(); ++i) {
    const std::string key = Trim(names[i]);
    const std::string& v = values[i];
    if (key == "DataRate") trc.data_rate = number(v);
    if (key == "CameraRate") trc.camera_rate = number(v);
    if (key == "NumFrames") trc.num_frames = integer(v);
    if (key == "NumMarkers") trc.num_markers = integer(v);
    if (key == "Units") trc.units = Trim(v);
    if (key == "OrigDataRate") trc.orig_data_rate = number(v);
    if (key == "OrigDataStartFrame") {
      trc.orig_data_start_frame = integer(v);
    }
    if (key == "OrigNumFrames") trc.orig_num_frames = integer(v);
  }
  auto header = next();
  if (header.size() < 2 || Trim(header[0]) != "Frame#") fail("no Frame# line");
  for (size_t i = 2; i < header.size(); ++i) {
    std::string name = Trim(header[i]);
    if (!name.empty()) trc.markers.push_back(name);
  }
  next();  // X1 Y1 Z1 ...
  const size_t width = 3 * trc.markers.size();
  while (std::getline(in, line)) {
    ++line_no;
    auto fields = SplitTabs(line);
    if (fields.empty() || Trim(fields[0]).empty()) continue;  // blank line
    trc.frame.push_back(integer(fields[0]));
    trc.time_s.push_back(fields.size() > 1 ? number(fields[1]) : NAN);
    std::vector<double> row(width, NAN);
    for (size_t c = 0; c < width && c + 2 < fields.size(); ++c) {
      const std::string s = Trim(fields[c + 2]);
      if (!s.empty()) row[c] = number(s);
    }
    for (size_t c = width + 2; c < fields.size(); ++c) {
      if (!Trim(fields[c]).empty()) {
        ++trc.rows_with_extra_columns;
        break;
      }
    }
    trc.rows.push_back(std::move(row));
  }
  return trc;
}

}  // namespace coplanar
