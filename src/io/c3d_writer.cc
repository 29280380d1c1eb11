// C3D writer (Intel floats) from the public specification (www.c3d.org);
// see include/coplanar/io/c3d.h. Laid out as Vicon Nexus lays it out:
// header block 1, parameters from block 2, 3D data from DATA_START.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "coplanar/core/error.h"
#include "coplanar/core/output_dir.h"
#include "coplanar/io/c3d.h"

namespace coplanar {
namespace {

constexpr size_t kBlock = 512;
constexpr int kIntel = 84;
constexpr int kMaxLabel = 255;     // a dimension is one byte
constexpr int kMaxPerArray = 255;  // more strings continue in KEY2, KEY3 ...
// POINT:SCALE < 0 says "floats"; its size scales the residual (unit/word).
constexpr float kFloatScale = -1.0f;
constexpr int kMaxGap = 0;  // header word 6: we interpolate nothing

void PutU8(std::string* b, int v) { b->push_back(static_cast<char>(v & 0xFF)); }
void PutI16(std::string* b, int v) {
  PutU8(b, v);
  PutU8(b, v >> 8);
}
void PutF32(std::string* b, float f) {
  uint32_t bits;
  std::memcpy(&bits, &f, 4);
  for (int i = 0; i < 4; ++i) PutU8(b, static_cast<int>(bits >> (8 * i)));
}
void SetI16(std::string* b, size_t at, int v) {
  (*b)[at] = static_cast<char>(v & 0xFF);
  (*b)[at + 1] = static_cast<char>((v >> 8) & 0xFF);
}
void SetF32(std::string* b, size_t at, float f) {
  std::string tmp;
  PutF32(&tmp, f);
  b->replace(at, 4, tmp);
}

// The parameter section: groups and their parameters, each record linked
// to the next by a 16-bit offset (0 ends the section).
class ParameterWriter {
 public:
  explicit ParameterWriter(std::string path) : path_(std::move(path)) {}

  void Group(int id, const std::string& name, const std::string& what) {
    group_ = id;
    Record(name, -id, std::string(), what);
  }
  void Int(const std::string& name, int v, const std::string& what = "") {
    std::string body;
    PutU8(&body, 2);
    PutU8(&body, 0);  // scalar
    PutI16(&body, v);
    Record(name, group_, body, what);
  }
  void Float(const std::string& name, float v, const std::string& what = "") {
    Floats(name, {v}, {}, what);
  }
  void Ints(const std::string& name, const std::vector<int>& v,
            const std::string& what = "") {
    std::string body;
    PutU8(&body, 2);
    PutU8(&body, 1);
    PutU8(&body, static_cast<int>(v.size()));
    for (int x : v) PutI16(&body, x);
    Record(name, group_, body, what);
  }
  // Floats with dimensions `dims` (empty: a scalar).
  void Floats(const std::string& name, const std::vector<float>& v,
              const std::vector<int>& dims, const std::string& what = "") {
    std::string body;
    PutU8(&body, 4);
    PutU8(&body, static_cast<int>(dims.size()));
    for (int d : dims) PutU8(&body, d);
    for (float x : v) PutF32(&body, x);
    Record(name, group_, body, what);
  }
  // One string (1-D char array).
  void Text(const std::string& name, const std::string& s,
            const std::string& what = "") {
    Check(s);
    std::string body;
    PutU8(&body, -1);
    PutU8(&body, 1);
    PutU8(&body, static_cast<int>(s.size()));
    body += s;
    Record(name, group_, body, what);
  }
  // Strings as [length, count] padded with spaces; more than 255 go on in
  // NAME2, NAME3 ... (as LABELS2 continues LABELS).
  void Texts(const std::string& name, const std::vector<std::string>& v,
             const std::string& what = "") {
    for (size_t start = 0, part = 1; start < std::max<size_t>(v.size(), 1);
         start += kMaxPerArray, ++part) {
      const size_t end = std::min(v.size(), start + kMaxPerArray);
      size_t length = 1;
      for (size_t i = start; i < end; ++i) {
        Check(v[i]);
        length = std::max(length, v[i].size());
      }
      std::string body;
      PutU8(&body, -1);
      PutU8(&body, 2);
      PutU8(&body, static_cast<int>(length));
      PutU8(&body, static_cast<int>(end - start));
      for (size_t i = start; i < end; ++i) {
        body += v[i] + std::string(length - v[i].size(), ' ');
      }
      Record(part == 1 ? name : name + std::to_string(part), group_, body,
             what);
    }
  }
  // The section padded to whole blocks, with its 4-byte block header.
  std::string Section() {
    if (last_offset_ != std::string::npos) SetI16(&bytes_, last_offset_, 0);
    std::string out;
    PutU8(&out, 1);     // first parameter block (customary)
    PutU8(&out, 0x50);  // C3D key
    const size_t blocks = (4 + bytes_.size() + 2 + kBlock - 1) / kBlock;
    if (blocks > 255) ThrowInputError(path_, "too many C3D parameters");
    PutU8(&out, static_cast<int>(blocks));
    PutU8(&out, kIntel);
    out += bytes_;
    out.resize(blocks * kBlock, '\0');
    return out;
  }

 private:
  void Check(const std::string& s) const {
    if (s.size() > kMaxLabel) {
      ThrowInputError(path_, "C3D string longer than 255 characters: '" +
                                 s.substr(0, 40) + "...'");
    }
  }
  // nchars, id, name, offset to next, body, description.
  void Record(const std::string& name, int id, const std::string& body,
              const std::string& what) {
    Check(name);
    Check(what);
    PutU8(&bytes_, static_cast<int>(name.size()));
    PutU8(&bytes_, id);
    bytes_ += name;
    last_offset_ = bytes_.size();
    // From this word to the next record: itself, the body, the description.
    const size_t next = 2 + body.size() + 1 + what.size();
    if (next > 32767)
      ThrowInputError(path_, "C3D parameter " + name + " too large");
    PutI16(&bytes_, static_cast<int>(next));
    bytes_ += body;
    PutU8(&bytes_, static_cast<int>(what.size()));
    bytes_ += what;
  }
  std::string path_;
  std::string bytes_;
  int group_ = 0;
  size_t last_offset_ = std::string::npos;
};

// The EVENT group: each event's label, context, time (minutes, seconds)
// and Vicon's icon.
void WriteEventGroup(const C3dFile& c3d, const std::string& path,
                     ParameterWriter* writer) {
  ParameterWriter& p = *writer;
  p.Group(4, "EVENT", "Events");
  const int n = static_cast<int>(c3d.events.size());
  p.Int("USED", n, "Number of events");
  if (n > 0) {
    std::vector<std::string> labels, contexts, descriptions, subjects;
    std::vector<float> times;
    std::vector<int> icons, flags;
    for (const C3dEvent& e : c3d.events) {
      labels.push_back(e.label);
      contexts.push_back(e.context);
      descriptions.push_back(e.description);
      subjects.push_back("");
      const double minutes = std::floor(e.time_s / 60.0);
      times.push_back(static_cast<float>(minutes));
      times.push_back(static_cast<float>(e.time_s - 60.0 * minutes));
      // Vicon's icons: 1 foot strike, 2 foot off, 0 general.
      icons.push_back(e.label == "Foot Strike" ? 1
                      : e.label == "Foot Off"  ? 2
                                               : 0);
      flags.push_back(0);
    }
    if (n > 255) ThrowInputError(path, "more than 255 C3D events");
    p.Texts("CONTEXTS", contexts, "Context of each event");
    p.Texts("LABELS", labels, "Label of each event");
    p.Texts("DESCRIPTIONS", descriptions, "Description of each event");
    p.Texts("SUBJECTS", subjects, "Subject of each event");
    p.Floats("TIMES", times, {2, n}, "Minutes, seconds of each event");
    p.Ints("ICON_IDS", icons);
    p.Ints("GENERIC_FLAGS", flags);
  }
}

// The parameter section; data_start is patched in once its size is known.
std::string ParameterSection(const C3dFile& c3d, const std::string& path,
                             int data_start, int first, long last) {
  const int points = static_cast<int>(c3d.labels.size());
  const long frames = c3d.num_frames();
  ParameterWriter p(path);
  p.Group(1, "POINT", "3-D point parameters");
  p.Int("USED", points, "Number of points per frame");
  if (frames <= 32767) {
    p.Int("FRAMES", static_cast<int>(frames), "Number of frames");
  } else {
    p.Float("FRAMES", static_cast<float>(frames), "Number of frames");
  }
  p.Int("DATA_START", data_start, "First block of 3-D data");
  p.Float("SCALE", kFloatScale, "Negative: floating-point data");
  p.Float("RATE", static_cast<float>(c3d.rate_hz), "Frames per second");
  p.Text("UNITS", c3d.units, "Unit of the coordinates");
  p.Texts("LABELS", c3d.labels, "Point labels");
  p.Texts("DESCRIPTIONS", std::vector<std::string>(points, ""),
          "Point descriptions");
  p.Group(2, "ANALOG", "Analog channels");
  p.Int("USED", 0, "Number of analog channels");
  p.Float("RATE", static_cast<float>(c3d.rate_hz), "Samples per second");
  p.Group(3, "TRIAL", "Trial");
  // First and last frame as two 16-bit words each (low, high).
  p.Ints("ACTUAL_START_FIELD", {first & 0xFFFF, first >> 16});
  p.Ints("ACTUAL_END_FIELD",
         {static_cast<int>(last & 0xFFFF), static_cast<int>(last >> 16)});
  WriteEventGroup(c3d, path, &p);
  p.Group(5, "MANUFACTURER", "Who wrote the file");
  p.Text("COMPANY", "coplanar");
  return p.Section();
}

}  // namespace

void WriteC3dFile(const std::string& path, const C3dFile& c3d) {
  const int points = static_cast<int>(c3d.labels.size());
  const long frames = c3d.num_frames();
  if (points > 65535) ThrowInputError(path, "more than 65535 C3D points");
  if (!(c3d.rate_hz > 0) || !std::isfinite(c3d.rate_hz)) {
    ThrowInputError(path, "C3D rate must be positive");
  }
  for (const auto& row : c3d.points) {
    if (static_cast<int>(row.size()) != points) {
      ThrowInputError(path, "C3D frame with " + std::to_string(row.size()) +
                                " points for " + std::to_string(points) +
                                " labels");
    }
  }
  const int first = std::max(1, c3d.first_frame);
  // The header's frame numbers are 16-bit: a longer clip keeps its count in
  // POINT:FRAMES (float) and TRIAL:ACTUAL_END_FIELD (two words).
  const long last = first + frames - 1;
  const int header_last = static_cast<int>(std::min<long>(last, 65535));
  if (first > 65535) ThrowInputError(path, "C3D first frame above 65535");

  std::string parameters = ParameterSection(c3d, path, 0, first, last);
  const int data_start = static_cast<int>(2 + parameters.size() / kBlock);
  if (data_start > 65535) ThrowInputError(path, "C3D parameters too large");
  parameters = ParameterSection(c3d, path, data_start, first, last);

  std::string header(kBlock, '\0');
  header[0] = 2;  // parameters from block 2
  header[1] = 0x50;
  SetI16(&header, 2, points);
  SetI16(&header, 4, 0);  // analog samples per frame
  SetI16(&header, 6, first);
  SetI16(&header, 8, header_last);
  SetI16(&header, 10, kMaxGap);
  SetF32(&header, 12, kFloatScale);
  SetI16(&header, 16, data_start);
  SetI16(&header, 18, 0);  // analog samples per channel per frame
  SetF32(&header, 20, static_cast<float>(c3d.rate_hz));
  // Word 148: 12345 says the header's event section (words 149-) is laid
  // out as the specification says; we put no events there (EVENT group).
  SetI16(&header, 2 * 147, 12345);

  AtomicFile atomic(path);
  OutputFile out(atomic.temp_path());
  out.write(header.data(), header.size());
  out.write(parameters.data(), parameters.size());
  std::string frame_bytes;
  size_t data_bytes = 0;
  for (const auto& row : c3d.points) {
    frame_bytes.clear();
    for (const Eigen::Vector3d& p : row) {
      const bool present = p.allFinite();
      for (int k = 0; k < 3; ++k)
        PutF32(&frame_bytes, present ? static_cast<float>(p[k]) : 0.0f);
      PutF32(&frame_bytes, present ? 0.0f : -1.0f);  // the residual word
    }
    out.write(frame_bytes.data(), frame_bytes.size());
    data_bytes += frame_bytes.size();
  }
  // Pad the data to whole blocks (at least one, so DATA_START exists).
  const size_t padded =
      std::max<size_t>(kBlock, (data_bytes + kBlock - 1) / kBlock * kBlock);
  const std::string pad(padded - data_bytes, '\0');
  out.write(pad.data(), pad.size());
  out.Close();
  atomic.Commit();
}

}  // namespace coplanar
