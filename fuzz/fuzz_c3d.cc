// libFuzzer target: the C3D reader (io's ReadC3dFile, and synth's ReadC3d
// on top of it) on arbitrary bytes, and the writer on what it accepted:
// what the reader returns must write and read back unchanged.
// Bad input must be an InputError (exit 2); any other exception, a crash,
// a sanitizer report or a round trip that changes the data is a finding
// (docs/reliability.md).
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "coplanar/io/c3d.h"
#include "coplanar/synth/mocap.h"
#include "fuzz_util.h"

namespace {

bool SameFloat(double a, double b) {
  return (std::isnan(a) && std::isnan(b)) ||
         static_cast<float>(a) == static_cast<float>(b);
}

void RoundTrip(const std::string& path) {
  using namespace coplanar;
  const C3dFile read = ReadC3dFile(path);
  const std::string copy = path + ".copy.c3d";
  WriteC3dFile(copy, read);  // InputError for what C3D cannot hold
  const C3dFile back = ReadC3dFile(copy);
  bool same = back.labels == read.labels && back.units == read.units &&
              back.num_frames() == read.num_frames() &&
              back.events.size() == read.events.size() &&
              SameFloat(back.rate_hz, read.rate_hz);
  for (int f = 0; same && f < read.num_frames(); ++f) {
    for (size_t m = 0; same && m < read.labels.size(); ++m) {
      for (int k = 0; k < 3; ++k)
        same = same && SameFloat(read.points[f][m][k], back.points[f][m][k]);
    }
  }
  if (!same) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace coplanar;
  const std::string path = fuzz::WriteInput(data, size, ".c3d");
  fuzz::Parse(path, [](const std::string& p) { ReadC3d(p); });
  fuzz::Parse(path, RoundTrip);
  return 0;
}
