// coplanar: monocular leg motion capture with the coplanar constraint.
#include <malloc.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

#include "command.h"
#include "coplanar/core/error.h"
#include "coplanar/version.h"

namespace {

void PrintHelp() {
  std::printf(
      "coplanar %s - 3D leg motion from one video (Pan & Ma coplanar "
      "constraint)\n\nusage: coplanar COMMAND [options]\n\ncommands:\n",
      COPLANAR_VERSION);
  for (const auto& c : coplanar::cli::Commands()) {
    std::printf("  %-10s %s\n", c.name.c_str(), c.summary.c_str());
  }
  std::printf(
      "  %-10s %s\n  %-10s %s\n\nRun 'coplanar COMMAND --help' for a "
      "command's options.\n",
      "help", "show this help, or 'help COMMAND'", "version",
      "print the version");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || !std::strcmp(argv[1], "help") ||
      !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")) {
    if (argc >= 3 && !std::strcmp(argv[1], "help")) {
      for (const auto& c : coplanar::cli::Commands()) {
        if (c.name == argv[2]) {
          char help[] = "--help";
          char* args[] = {argv[2], help, nullptr};
          return c.run(2, args);
        }
      }
      std::fprintf(stderr, "coplanar: error: unknown command '%s'\n", argv[2]);
      return coplanar::kExitBadInput;
    }
    PrintHelp();
    return argc < 2 ? coplanar::kExitBadInput : coplanar::kExitOk;
  }
  const std::string name = argv[1];
  if (name == "version" || name == "--version") {
    std::printf("coplanar %s\n", COPLANAR_VERSION);
    return coplanar::kExitOk;
  }
  coplanar::InstallInterruptHandlers();
  // Video frames (2.7 MB at 720p, 6.2 MB at 1080p) are allocated and freed
  // every frame. Above glibc's mmap threshold each one is a fresh mapping
  // whose pages fault in and are zeroed again (a quarter of `run`'s CPU):
  // keep them on the heap and keep the freed heap for the next frame.
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  for (const auto& c : coplanar::cli::Commands()) {
    if (c.name != name) continue;
    try {
      const int code = c.run(argc - 1, argv + 1);
      // Printed results are output too (`coplanar eval > /full/disk`).
      if (std::fflush(stdout) != 0 || std::ferror(stdout)) {
        throw coplanar::InputError(
            std::string("standard output: write failed: ") +
            std::strerror(errno));
      }
      return code;
    } catch (const coplanar::Interrupted& e) {
      // Unwinding removed the staging folder and temporaries.
      std::fprintf(stderr,
                   "coplanar %s: %s: stopped, nothing written (a previous "
                   "result is unchanged)\n",
                   name.c_str(), e.what());
      return coplanar::ExitCodeOf(e);
    } catch (const coplanar::InputError& e) {
      std::fprintf(stderr, "coplanar %s: error: %s\n", name.c_str(),
                   coplanar::cli::WithFlagNames(e.what()).c_str());
      return coplanar::kExitBadInput;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "coplanar %s: internal error: %s\n", name.c_str(),
                   e.what());
      return coplanar::kExitInternal;
    }
  }
  std::fprintf(stderr,
               "coplanar: error: unknown command '%s' (see coplanar help)\n",
               name.c_str());
  return coplanar::kExitBadInput;
}
