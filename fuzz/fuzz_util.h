#pragma once
// libFuzzer helpers: the parsers read files, so each input is written to
// one file per process (in /dev/shm when it exists: no disk traffic).
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <string>

#include "coplanar/core/error.h"
#include "coplanar/core/progress.h"

namespace coplanar::fuzz {

// Runs one parser on the input file: an InputError is the expected answer
// to bad bytes (exit 2); anything else escapes and is a finding.
template <typename Parser>
void Parse(const std::string& path, Parser parse) {
  SetQuiet(true);
  try {
    parse(path);
  } catch (const InputError&) {
  }
}

inline std::string WriteInput(const uint8_t* data, size_t size,
                              const std::string& extension) {
  static const std::string dir =
      access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
  const std::string path =
      dir + "/coplanar-fuzz-" + std::to_string(getpid()) + extension;
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) std::abort();
  if (size > 0 && std::fwrite(data, 1, size, f) != size) std::abort();
  std::fclose(f);
  return path;
}

}  // namespace coplanar::fuzz
