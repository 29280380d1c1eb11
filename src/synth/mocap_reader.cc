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

std::string Normalise(const std::string& s) {
  std::string base = s;
  const size_t colon = base.rfind(':');  // "Subject:RKNE"
  if (colon != std::string::npos) base = base.substr(colon + 1);
  std::string out;
  for (char c : base) {
    if (c == '.' || c == '_' || c == ' ' || c == '-') continue;
    out += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  return out;
}

std::vector<std::string> SplitTabs(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  for (char c : line) {
    if (c == '\t') {
      fields.push_back(field);
      field.clear();
    } else if (c != '\r' && c != '\n') {
      field += c;
    }
  }
  fields.push_back(field);
  return fields;
}

bool ParseDouble(const std::string& text, double* value) {
  const std::string t = Trim(text);
  if (t.empty()) return false;
  char* end = nullptr;
  *value = std::strtod(t.c_str(), &end);
  return end && *end == '\0' && std::isfinite(*value);
}

std::string Lower(std::string s) {
  for (char& c : s)
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

int MocapData::Find(const std::string& label) const {
  for (size_t i = 0; i < labels.size(); ++i) {
    if (labels[i] == label) return static_cast<int>(i);
  }
  const std::string want = Normalise(label);
  for (size_t i = 0; i < labels.size(); ++i) {
    if (Normalise(labels[i]) == want) return static_cast<int>(i);
  }
  return -1;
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

MocapData ReadTrc(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) ThrowInputError(path, "cannot open TRC file");
  std::vector<std::string> lines;
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(line);
  }
  if (lines.size() < 5 || lines[0].rfind("PathFileType", 0) != 0) {
    ThrowInputError(path, "not a TRC file (no PathFileType header)");
  }
  MocapData data;
  data.path = path;
  // Line 2: names of header values, line 3: the values.
  const std::vector<std::string> keys = SplitTabs(lines[1]);
  const std::vector<std::string> values = SplitTabs(lines[2]);
  std::map<std::string, std::string> header;
  for (size_t i = 0; i < keys.size() && i < values.size(); ++i) {
    header[Trim(keys[i])] = Trim(values[i]);
  }
  double rate = 0;
  if (!ParseDouble(header["DataRate"], &rate) || !(rate > 0)) {
    ParseDouble(header["CameraRate"], &rate);
  }
  data.units = header.count("Units") && !header["Units"].empty()
                   ? header["Units"]
                   : "mm";
  const double scale = MetresPerUnit(data.units, path);
  // Line 4: Frame# Time NAME1 <tab> <tab> NAME2 ...
  const std::vector<std::string> name_fields = SplitTabs(lines[3]);
  if (name_fields.size() < 3 || Trim(name_fields[0]).rfind("Frame", 0) != 0) {
    ThrowInputError(path, "line 4 must start with 'Frame#' and 'Time'");
  }
  for (size_t i = 2; i < name_fields.size(); ++i) {
    const std::string name = Trim(name_fields[i]);
    if (!name.empty()) data.labels.push_back(name);
  }
  const int named = static_cast<int>(data.labels.size());
  if (named == 0) ThrowInputError(path, "no marker names on line 4");
  double header_markers = 0;
  if (ParseDouble(header["NumMarkers"], &header_markers) &&
      header_markers != named) {  // compared as doubles: no int cast of 1e25
    Warn(path + ": header says NumMarkers " + header["NumMarkers"] +
         " but names " + std::to_string(named) +
         " markers; reading the named ones");
  }
  // Data rows start after the X1 Y1 Z1 line (and blank lines).
  size_t first = 4;
  if (first < lines.size() && lines[first].find("X1") != std::string::npos)
    ++first;
  int extra_rows = 0;
  std::vector<double> times;
  for (size_t li = first; li < lines.size(); ++li) {
    if (Trim(lines[li]).empty()) continue;
    const std::vector<std::string> f = SplitTabs(lines[li]);
    double frame_no = 0;
    if (!ParseDouble(f[0], &frame_no)) {
      ThrowInputError(path, "line " + std::to_string(li + 1) +
                                ": frame number expected, got '" + f[0] + "'");
    }
    double t = kNaN;
    if (f.size() > 1) ParseDouble(f[1], &t);
    times.push_back(t);
    std::vector<Eigen::Vector3d> row(named, Eigen::Vector3d::Constant(kNaN));
    for (int m = 0; m < named; ++m) {
      double xyz[3];
      bool ok = true;
      for (int k = 0; k < 3; ++k) {
        const size_t c = 2 + 3 * m + k;
        ok = ok && c < f.size() && ParseDouble(f[c], &xyz[k]);
      }
      if (ok) row[m] = Eigen::Vector3d(xyz[0], xyz[1], xyz[2]) * scale;
    }
    for (size_t c = 2 + 3 * named; c < f.size(); ++c) {
      if (!Trim(f[c]).empty()) {
        ++extra_rows;
        break;
      }
    }
    data.points.push_back(std::move(row));
  }
  if (data.points.empty()) ThrowInputError(path, "no data rows");
  double header_frames = 0;
  if (ParseDouble(header["NumFrames"], &header_frames) &&
      header_frames != data.num_frames()) {  // as doubles: no int cast
    Warn(path + ": header says NumFrames " + header["NumFrames"] + " but " +
         std::to_string(data.num_frames()) + " rows follow; reading the rows");
  }
  if (extra_rows > 0) {
    Warn(path + ": " + std::to_string(extra_rows) +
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
  if (!(rate > 0) && times.size() >= 2 && std::isfinite(times[0]) &&
      std::isfinite(times[1]) && times[1] > times[0]) {
    rate = 1.0 / (times[1] - times[0]);
    Warn(path + ": no DataRate in the header; " + std::to_string(rate) +
         " Hz from the Time column");
  }
  if (!(rate > 0)) ThrowInputError(path, "no valid DataRate");
  data.rate_hz = rate;
  return data;
}

// ---------------------------------------------------------------- C3D

namespace {

enum class Processor { kIntel = 84, kDec = 85, kMips = 86 };

class C3dBytes {
 public:
  C3dBytes(std::string bytes, std::string path)
      : bytes_(std::move(bytes)), path_(std::move(path)) {}
  size_t size() const { return bytes_.size(); }
  void Need(size_t offset, size_t n) const {
    if (offset + n > bytes_.size()) {
      ThrowInputError(path_, "C3D file is truncated (needs byte " +
                                 std::to_string(offset + n) + " of " +
                                 std::to_string(bytes_.size()) + ")");
    }
  }
  uint8_t U8(size_t o) const {
    Need(o, 1);
    return static_cast<uint8_t>(bytes_[o]);
  }
  int8_t I8(size_t o) const { return static_cast<int8_t>(U8(o)); }
  uint16_t U16(size_t o) const {
    Need(o, 2);
    const uint8_t a = U8(o), b = U8(o + 1);
    return processor == Processor::kMips ? static_cast<uint16_t>(a << 8 | b)
                                         : static_cast<uint16_t>(b << 8 | a);
  }
  int16_t I16(size_t o) const { return static_cast<int16_t>(U16(o)); }
  float F32(size_t o) const {
    Need(o, 4);
    uint8_t b[4];
    std::memcpy(b, bytes_.data() + o, 4);
    uint32_t bits;
    if (processor == Processor::kIntel) {
      bits = uint32_t(b[3]) << 24 | uint32_t(b[2]) << 16 | uint32_t(b[1]) << 8 |
             b[0];
    } else if (processor == Processor::kMips) {
      bits = uint32_t(b[0]) << 24 | uint32_t(b[1]) << 16 | uint32_t(b[2]) << 8 |
             b[3];
    } else {
      // DEC F_floating: 16-bit words swapped, exponent bias 128 vs 127 and
      // mantissa 0.1f vs 1.f: the IEEE value of the swapped bits / 4.
      bits = uint32_t(b[1]) << 24 | uint32_t(b[0]) << 16 | uint32_t(b[3]) << 8 |
             b[2];
      float f;
      std::memcpy(&f, &bits, 4);
      return f / 4.0f;
    }
    float f;
    std::memcpy(&f, &bits, 4);
    return f;
  }
  std::string Text(size_t o, size_t n) const {
    Need(o, n);
    return bytes_.substr(o, n);
  }
  Processor processor = Processor::kIntel;

 private:
  std::string bytes_;
  std::string path_;
};

struct C3dParameter {
  int type = 0;  // -1 char, 1 byte, 2 int16, 4 float
  std::vector<int> dims;
  size_t data = 0;  // byte offset of the values
};

}  // namespace

MocapData ReadC3d(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) ThrowInputError(path, "cannot open C3D file");
  std::ostringstream s;
  s << in.rdbuf();
  C3dBytes c3d(s.str(), path);
  if (c3d.size() < 512)
    ThrowInputError(path, "not a C3D file (shorter than one block)");
  const int param_block = c3d.U8(0);
  if (c3d.U8(1) != 0x50 || param_block < 2) {
    ThrowInputError(path, "not a C3D file (bad header key)");
  }
  const size_t param_start = static_cast<size_t>(param_block - 1) * 512;
  const int proc = c3d.U8(param_start + 3);
  if (proc < 84 || proc > 86) {
    ThrowInputError(path, "unknown C3D processor type " + std::to_string(proc));
  }
  c3d.processor = static_cast<Processor>(proc);
  const int header_points = c3d.U16(2);
  const int analog_per_frame = c3d.U16(4);
  const int first_frame = c3d.U16(6);
  const int last_frame = c3d.U16(8);
  const float header_scale = c3d.F32(12);
  const int data_block = c3d.U16(16);
  const float header_rate = c3d.F32(20);

  // Parameters: GROUP:NAME -> location.
  std::map<int, std::string> groups;
  std::vector<std::pair<std::pair<int, std::string>, C3dParameter>> raw;
  size_t o = param_start + 4;
  const size_t param_end =
      param_start + 512 * std::max<size_t>(1, c3d.U8(param_start + 2));
  while (o + 2 < std::min(param_end, c3d.size())) {
    const int nchars = std::abs(c3d.I8(o));
    const int id = c3d.I8(o + 1);
    if (nchars == 0) break;
    const std::string name = Trim(c3d.Text(o + 2, nchars));
    const size_t offset_pos = o + 2 + nchars;
    const int next = c3d.I16(offset_pos);
    if (id < 0) {
      groups[-id] = name;
    } else {
      C3dParameter p;
      size_t q = offset_pos + 2;
      p.type = c3d.I8(q);
      const int ndims = c3d.U8(q + 1);
      q += 2;
      for (int d = 0; d < ndims; ++d) p.dims.push_back(c3d.U8(q + d));
      p.data = q + ndims;
      raw.push_back({{id, name}, p});
    }
    if (next <= 0) break;
    o = offset_pos + next;
  }
  std::map<std::string, C3dParameter> params;
  for (const auto& [key, p] : raw) {
    const auto g = groups.find(key.first);
    params[(g == groups.end() ? "?" : g->second) + ":" + key.second] = p;
  }
  auto find = [&](const std::string& key) -> const C3dParameter* {
    auto it = params.find(key);
    return it == params.end() ? nullptr : &it->second;
  };
  auto number = [&](const std::string& key, double fallback) {
    const C3dParameter* p = find(key);
    if (!p) return fallback;
    if (p->type == 4) return static_cast<double>(c3d.F32(p->data));
    if (p->type == 2) return static_cast<double>(c3d.I16(p->data));
    if (p->type == 1) return static_cast<double>(c3d.U8(p->data));
    return fallback;
  };
  auto strings = [&](const std::string& key) {
    std::vector<std::string> out;
    const C3dParameter* p = find(key);
    if (!p || p->type != -1 || p->dims.empty()) return out;
    const int len = p->dims[0];
    const int count = p->dims.size() > 1 ? p->dims[1] : 1;
    for (int i = 0; i < count; ++i)
      out.push_back(Trim(c3d.Text(p->data + i * len, len)));
    return out;
  };

  MocapData data;
  data.path = path;
  const C3dParameter* used_param = find("POINT:USED");
  const int points =
      used_param ? static_cast<int>(c3d.U16(used_param->data)) : header_points;
  if (points != header_points) {
    Warn(path + ": header says " + std::to_string(header_points) +
         " points, POINT:USED " + std::to_string(points) +
         "; using POINT:USED");
  }
  const double scale = number("POINT:SCALE", header_scale);
  data.rate_hz = number("POINT:RATE", header_rate);
  if (!(data.rate_hz > 0)) data.rate_hz = header_rate;
  if (!(data.rate_hz > 0)) ThrowInputError(path, "no valid POINT:RATE");
  std::vector<std::string> units = strings("POINT:UNITS");
  data.units = units.empty() || units[0].empty() ? "mm" : units[0];
  const double metres = MetresPerUnit(data.units, path);
  data.labels = strings("POINT:LABELS");
  const std::vector<std::string> more = strings("POINT:LABELS2");
  data.labels.insert(data.labels.end(), more.begin(), more.end());
  if (static_cast<int>(data.labels.size()) < points) {
    for (int i = static_cast<int>(data.labels.size()); i < points; ++i) {
      data.labels.push_back("Point" + std::to_string(i + 1));
    }
  }
  data.labels.resize(points);
  const C3dParameter* start_param = find("POINT:DATA_START");
  const int start_block = start_param ? c3d.U16(start_param->data) : data_block;
  const bool is_float = scale < 0;
  const size_t value_size = is_float ? 4 : 2;
  const double abs_scale = std::abs(scale);
  const int frames = last_frame - first_frame + 1;
  if (frames <= 0) ThrowInputError(path, "C3D header has no frames");
  const size_t frame_bytes =
      (static_cast<size_t>(points) * 4 + analog_per_frame) * value_size;
  size_t base = static_cast<size_t>(start_block - 1) * 512;
  const size_t available =
      c3d.size() > base ? (c3d.size() - base) / std::max<size_t>(1, frame_bytes)
                        : 0;
  int n_frames = frames;
  if (available < static_cast<size_t>(frames)) {
    Warn(path + ": header says " + std::to_string(frames) +
         " frames but the file holds " + std::to_string(available) +
         "; reading those");
    n_frames = static_cast<int>(available);
  }
  if (n_frames <= 0) ThrowInputError(path, "C3D file holds no frame data");
  data.points.assign(n_frames, std::vector<Eigen::Vector3d>(points));
  for (int f = 0; f < n_frames; ++f) {
    const size_t fo = base + f * frame_bytes;
    for (int m = 0; m < points; ++m) {
      const size_t po = fo + static_cast<size_t>(m) * 4 * value_size;
      double x, y, z, residual;
      if (is_float) {
        x = c3d.F32(po), y = c3d.F32(po + 4), z = c3d.F32(po + 8);
        residual = c3d.F32(po + 12);
      } else {
        x = c3d.I16(po) * abs_scale, y = c3d.I16(po + 2) * abs_scale;
        z = c3d.I16(po + 4) * abs_scale;
        residual = c3d.I16(po + 6);
      }
      const bool valid = residual >= 0 && !(x == 0 && y == 0 && z == 0) &&
                         std::isfinite(x) && std::isfinite(y) &&
                         std::isfinite(z);
      data.points[f][m] =
          valid ? Eigen::Vector3d(Eigen::Vector3d(x, y, z) * metres)
                : Eigen::Vector3d(Eigen::Vector3d::Constant(kNaN));
    }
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
