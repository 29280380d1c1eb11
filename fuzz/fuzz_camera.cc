// libFuzzer target: Camera::Load on arbitrary bytes.
// Bad input must be an InputError (exit 2); any other exception, a crash
// or a sanitizer report is a finding (docs/reliability.md).
#include <cstdint>
#include <string>

#include "coplanar/core/camera.h"
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace coplanar;
  const std::string path = fuzz::WriteInput(data, size, ".yml");
  fuzz::Parse(path, [](const std::string& p) { Camera::Load(p); });
  return 0;
}
