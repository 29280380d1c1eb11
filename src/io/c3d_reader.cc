// C3D reader from the public specification (www.c3d.org); see
// include/coplanar/io/c3d.h for what it reads.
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

namespace coplanar {
namespace {

constexpr size_t kBlock = 512;  // C3D's unit of file layout, bytes
constexpr int kIntel = 84, kDec = 85, kMips = 86;

std::string Trim(const std::string& s) {
  size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && (std::isspace(static_cast<unsigned char>(s[b - 1])) ||
                   s[b - 1] == '\0')) {
    --b;
  }
  return s.substr(a, b - a);
}

std::string Upper(std::string s) {
  for (char& c : s)
    c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

// Bounds-checked access to the file's bytes in its processor's byte order.
class C3dBytes {
 public:
  C3dBytes(std::string bytes, std::string path)
      : bytes_(std::move(bytes)), path_(std::move(path)) {}
  size_t size() const { return bytes_.size(); }
  void Need(size_t offset, size_t n) const {
    if (offset > bytes_.size() || n > bytes_.size() - offset) {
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
    return processor == kMips ? static_cast<uint16_t>(a << 8 | b)
                              : static_cast<uint16_t>(b << 8 | a);
  }
  int16_t I16(size_t o) const { return static_cast<int16_t>(U16(o)); }
  float F32(size_t o) const {
    Need(o, 4);
    uint8_t b[4];
    std::memcpy(b, bytes_.data() + o, 4);
    uint32_t bits;
    float f;
    if (processor == kMips) {
      bits = uint32_t(b[0]) << 24 | uint32_t(b[1]) << 16 | uint32_t(b[2]) << 8 |
             b[3];
    } else if (processor == kDec) {
      // VAX F_floating: the 16-bit words swapped, exponent bias 129 vs
      // IEEE's 127 (hidden bit 0.1f vs 1.f): the IEEE value of the swapped
      // bits divided by 4.
      bits = uint32_t(b[1]) << 24 | uint32_t(b[0]) << 16 | uint32_t(b[3]) << 8 |
             b[2];
      std::memcpy(&f, &bits, 4);
      return f / 4.0f;
    } else {
      bits = uint32_t(b[3]) << 24 | uint32_t(b[2]) << 16 | uint32_t(b[1]) << 8 |
             b[0];
    }
    std::memcpy(&f, &bits, 4);
    return f;
  }
  std::string Text(size_t o, size_t n) const {
    Need(o, n);
    return bytes_.substr(o, n);
  }
  int processor = kIntel;

 private:
  std::string bytes_;
  std::string path_;
};

struct Parameter {
  int type = 0;           // -1 char, 1 byte, 2 int16, 4 float
  std::vector<int> dims;  // first dimension varies fastest
  size_t data = 0;        // byte offset of the values
  size_t Count() const {  // elements (a scalar has no dimensions)
    size_t n = 1;
    for (int d : dims) n *= static_cast<size_t>(d);
    return n;
  }
};

class Parameters {
 public:
  Parameters(const C3dBytes& c3d, size_t start, size_t end) : c3d_(c3d) {
    std::map<int, std::string> groups;
    std::vector<std::pair<std::pair<int, std::string>, Parameter>> raw;
    size_t o = start + 4;
    end = std::min(end, c3d.size());
    while (o + 2 <= end) {
      const int nchars = std::abs(c3d.I8(o));  // negative: locked
      const int id = c3d.I8(o + 1);            // negative: a group
      if (nchars == 0 || id == 0) break;
      const std::string name = Upper(Trim(c3d.Text(o + 2, nchars)));
      const size_t offset_pos = o + 2 + nchars;
      const int next = c3d.I16(offset_pos);  // from offset_pos; 0: the last
      if (id < 0) {
        groups[-id] = name;
      } else {
        Parameter p;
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
    for (const auto& [key, p] : raw) {
      const auto g = groups.find(key.first);
      if (g != groups.end()) params_[g->second + ":" + key.second] = p;
    }
  }

  const Parameter* Find(const std::string& key) const {
    auto it = params_.find(key);
    return it == params_.end() ? nullptr : &it->second;
  }
  // Element i as a number (int16 read unsigned when `unsigned16`, as counts
  // are); NaN when absent or not numeric.
  double Number(const std::string& key, size_t i = 0,
                bool unsigned16 = false) const {
    const Parameter* p = Find(key);
    if (!p || i >= p->Count()) return NAN;
    switch (p->type) {
      case 4:
        return c3d_.F32(p->data + 4 * i);
      case 2:
        return unsigned16 ? c3d_.U16(p->data + 2 * i)
                          : c3d_.I16(p->data + 2 * i);
      case 1:
        return c3d_.U8(p->data + i);
      default:
        return NAN;
    }
  }
  std::vector<double> Numbers(const std::string& key) const {
    std::vector<double> out;
    const Parameter* p = Find(key);
    if (!p) return out;
    const size_t n = std::min(p->Count(), c3d_.size());  // bounded by bytes
    for (size_t i = 0; i < n; ++i) out.push_back(Number(key, i));
    return out;
  }
  // A char array [length, count...] as trimmed strings.
  std::vector<std::string> Strings(const std::string& key) const {
    std::vector<std::string> out;
    const Parameter* p = Find(key);
    if (!p || p->type != -1) return out;
    if (p->dims.empty()) return {Trim(c3d_.Text(p->data, 1))};
    const size_t length = p->dims[0];
    const size_t count = length == 0 ? 0 : p->Count() / length;
    c3d_.Need(p->data, length * count);
    for (size_t i = 0; i < count; ++i)
      out.push_back(Trim(c3d_.Text(p->data + i * length, length)));
    return out;
  }
  // KEY, KEY2, KEY3 ... (C3D continues arrays of more than 255 strings).
  std::vector<std::string> StringsContinued(const std::string& key) const {
    std::vector<std::string> out = Strings(key);
    for (int k = 2; Find(key + std::to_string(k)); ++k) {
      const std::vector<std::string> more = Strings(key + std::to_string(k));
      out.insert(out.end(), more.begin(), more.end());
    }
    return out;
  }

 private:
  const C3dBytes& c3d_;
  std::map<std::string, Parameter> params_;
};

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

}  // namespace

int FindMarkerLabel(const std::vector<std::string>& labels,
                    const std::string& label) {
  for (size_t i = 0; i < labels.size(); ++i) {
    if (labels[i] == label) return static_cast<int>(i);
  }
  const std::string want = Normalise(label);
  for (size_t i = 0; i < labels.size(); ++i) {
    if (Normalise(labels[i]) == want) return static_cast<int>(i);
  }
  return -1;
}

// The 3D points of n_frames frames from byte `base`, frame_bytes apart
// (integer words times abs_scale, or floats); gaps stay NaN.
void ReadPoints(const C3dBytes& c3d, size_t base, size_t frame_bytes,
                long n_frames, int points, double abs_scale, C3dFile* out) {
  C3dFile& file = *out;
  const size_t value_size = file.is_float ? 4 : 2;
  const Eigen::Vector3d missing = Eigen::Vector3d::Constant(NAN);
  file.points.assign(n_frames, std::vector<Eigen::Vector3d>(points, missing));
  for (long f = 0; f < n_frames; ++f) {
    const size_t fo = base + f * frame_bytes;
    for (int m = 0; m < points; ++m) {
      const size_t po = fo + static_cast<size_t>(m) * 4 * value_size;
      double x, y, z;
      bool present;
      if (file.is_float) {
        x = c3d.F32(po), y = c3d.F32(po + 4), z = c3d.F32(po + 8);
        // The residual word as a float: negative (-1) marks a gap; what
        // truncates to 0 or more is a point (as BTK casts it to int16).
        present = c3d.F32(po + 12) > -1.0f;
      } else {
        x = c3d.I16(po) * abs_scale, y = c3d.I16(po + 2) * abs_scale;
        z = c3d.I16(po + 4) * abs_scale;
        present = c3d.I16(po + 6) >= 0;
      }
      // Older writers mark a gap with X = Y = Z = 0 and residual 0.
      present = present && !(x == 0 && y == 0 && z == 0) && std::isfinite(x) &&
                std::isfinite(y) && std::isfinite(z);
      if (present) file.points[f][m] = Eigen::Vector3d(x, y, z);
    }
  }
}

// Events: EVENT:TIMES is [2, n] (minutes, seconds).
void ReadEvents(const Parameters& params, const std::string& path,
                C3dFile* out) {
  C3dFile& file = *out;
  const double used_events = params.Number("EVENT:USED", 0, true);
  if (std::isfinite(used_events) && used_events > 0) {
    const std::vector<double> times = params.Numbers("EVENT:TIMES");
    const std::vector<std::string> labels = params.Strings("EVENT:LABELS");
    const std::vector<std::string> contexts = params.Strings("EVENT:CONTEXTS");
    const std::vector<std::string> descriptions =
        params.Strings("EVENT:DESCRIPTIONS");
    const size_t n =
        std::min(static_cast<size_t>(used_events), times.size() / 2);
    if (n < used_events) {
      Warn(path + ": EVENT:USED says " + std::to_string(int(used_events)) +
           " events but EVENT:TIMES holds " + std::to_string(n));
    }
    for (size_t i = 0; i < n; ++i) {
      C3dEvent e;
      e.time_s = times[2 * i] * 60.0 + times[2 * i + 1];
      if (i < labels.size()) e.label = labels[i];
      if (i < contexts.size()) e.context = contexts[i];
      if (i < descriptions.size()) e.description = descriptions[i];
      file.events.push_back(e);
    }
  }
}

C3dFile ReadC3dFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) ThrowInputError(path, "cannot open C3D file");
  std::ostringstream s;
  s << in.rdbuf();
  C3dBytes c3d(s.str(), path);
  if (c3d.size() < kBlock)
    ThrowInputError(path, "not a C3D file (shorter than one block)");
  const int param_block = c3d.U8(0);
  if (c3d.U8(1) != 0x50 || param_block < 2) {
    ThrowInputError(path, "not a C3D file (bad header key)");
  }
  const size_t param_start = static_cast<size_t>(param_block - 1) * kBlock;
  // The processor type (83 + 1/2/3) decides the byte order of everything,
  // the header included.
  const int proc = c3d.U8(param_start + 3);
  if (proc < kIntel || proc > kMips) {
    ThrowInputError(path, "unknown C3D processor type " + std::to_string(proc));
  }
  c3d.processor = proc;
  C3dFile file;
  file.processor = proc;
  const int header_points = c3d.U16(2);
  file.analog_per_frame = c3d.U16(4);
  file.first_frame = c3d.U16(6);
  const int last_frame = c3d.U16(8);
  const float header_scale = c3d.F32(12);
  const int header_data_block = c3d.U16(16);
  const float header_rate = c3d.F32(20);

  const size_t param_blocks = std::max<size_t>(1, c3d.U8(param_start + 2));
  const Parameters params(c3d, param_start,
                          param_start + kBlock * param_blocks);

  const double used = params.Number("POINT:USED", 0, /*unsigned16=*/true);
  const int points =
      std::isfinite(used) ? static_cast<int>(used) : header_points;
  if (points != header_points) {
    Warn(path + ": header says " + std::to_string(header_points) +
         " points, POINT:USED " + std::to_string(points) +
         "; using POINT:USED");
  }
  double scale = params.Number("POINT:SCALE");
  if (!std::isfinite(scale) || scale == 0) scale = header_scale;
  if (!std::isfinite(scale) || scale == 0) {
    ThrowInputError(path, "no valid POINT:SCALE");
  }
  file.is_float = scale < 0;
  file.rate_hz = params.Number("POINT:RATE");
  if (!(file.rate_hz > 0) || !std::isfinite(file.rate_hz))
    file.rate_hz = header_rate;
  if (!(file.rate_hz > 0) || !std::isfinite(file.rate_hz)) {
    ThrowInputError(path, "no valid POINT:RATE");
  }
  const std::vector<std::string> units = params.Strings("POINT:UNITS");
  file.units = units.empty() || units[0].empty() ? "mm" : units[0];
  file.labels = params.StringsContinued("POINT:LABELS");
  for (int i = static_cast<int>(file.labels.size()); i < points; ++i)
    file.labels.push_back("Point" + std::to_string(i + 1));
  file.labels.resize(points);

  // Frames: the header's 16-bit range; POINT:FRAMES (unsigned or float)
  // carries more than 65535.
  long frames = static_cast<long>(last_frame) - file.first_frame + 1;
  const double param_frames = params.Number("POINT:FRAMES", 0, true);
  if (last_frame == 65535 && std::isfinite(param_frames) &&
      param_frames > frames && param_frames < 1e9) {
    frames = static_cast<long>(param_frames);
  }
  if (frames < 0) {
    ThrowInputError(
        path, "C3D header's last frame " + std::to_string(last_frame) +
                  " is before its first " + std::to_string(file.first_frame));
  }
  const double start_param = params.Number("POINT:DATA_START", 0, true);
  const long start_block = std::isfinite(start_param) && start_param >= 1
                               ? static_cast<long>(start_param)
                               : header_data_block;
  if (start_block < 1) ThrowInputError(path, "no valid POINT:DATA_START");
  const size_t value_size = file.is_float ? 4 : 2;
  const double abs_scale = std::abs(scale);
  const size_t frame_bytes =
      (static_cast<size_t>(points) * 4 + file.analog_per_frame) * value_size;
  const size_t base = static_cast<size_t>(start_block - 1) * kBlock;
  const size_t available =
      c3d.size() > base ? (c3d.size() - base) / std::max<size_t>(1, frame_bytes)
                        : 0;
  long n_frames = frames;
  if (available < static_cast<size_t>(frames)) {
    Warn(path + ": header says " + std::to_string(frames) +
         " frames but the file holds " + std::to_string(available) +
         "; reading those");
    n_frames = static_cast<long>(available);
  }
  ReadPoints(c3d, base, frame_bytes, n_frames, points, abs_scale, &file);
  ReadEvents(params, path, &file);
  return file;
}

}  // namespace coplanar
