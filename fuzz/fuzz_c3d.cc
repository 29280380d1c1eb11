// libFuzzer target: ReadC3d on arbitrary bytes.
// Bad input must be an InputError (exit 2); any other exception, a crash
// or a sanitizer report is a finding (docs/reliability.md).
#include <cstdint>

#include "coplanar/synth/mocap.h"
#include "coplanar/core/error.h"
#include "coplanar/core/progress.h"
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace coplanar;
  SetQuiet(true);
  const std::string path = fuzz::WriteInput(data, size, ".c3d");
  try {
    ReadC3d(path);
  } catch (const InputError&) {
  }
  return 0;
}
