// libFuzzer target: ReadTracksCsv, ReadTrajectoriesCsv on arbitrary bytes.
// Bad input must be an InputError (exit 2); any other exception, a crash
// or a sanitizer report is a finding (docs/reliability.md).
#include <cstdint>

#include "coplanar/core/tracks.h"
#include "coplanar/core/trajectories.h"
#include "coplanar/core/error.h"
#include "coplanar/core/progress.h"
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace coplanar;
  SetQuiet(true);
  const std::string path = fuzz::WriteInput(data, size, ".csv");
  try {
    ReadTracksCsv(path);
  } catch (const InputError&) {
  }
  try {
    ReadTrajectoriesCsv(path);
  } catch (const InputError&) {
  }
  return 0;
}
