#include "coplanar/core/progress.h"

#include <unistd.h>

#include <cstdio>

namespace coplanar {
namespace {
bool g_quiet = false;
}

void SetQuiet(bool quiet) { g_quiet = quiet; }
bool IsQuiet() { return g_quiet; }

void Warn(const std::string& message) {
  std::fprintf(stderr, "warning: %s\n", message.c_str());
}

void Info(const std::string& message) {
  if (!g_quiet) std::fprintf(stderr, "%s\n", message.c_str());
}

Progress::Progress(std::string stage, long total)
    : stage_(std::move(stage)),
      total_(total),
      start_(std::chrono::steady_clock::now()),
      last_(start_) {}

Progress::~Progress() { Finish(); }

void Progress::Update(long done) {
  done_ = done;
  if (g_quiet) return;
  auto now = std::chrono::steady_clock::now();
  if (now - last_ < std::chrono::milliseconds(500)) return;
  last_ = now;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double rate = elapsed > 0 ? done / elapsed : 0;
  const bool tty = ::isatty(STDERR_FILENO);
  if (total_ > 0) {
    const double eta = rate > 0 ? (total_ - done) / rate : 0;
    std::fprintf(stderr, "%s%s: %ld/%ld frames, %.1f frames/s, ETA %.0f s%s",
                 tty ? "\r" : "", stage_.c_str(), done, total_, rate, eta,
                 tty ? "   " : "\n");
  } else {
    std::fprintf(stderr, "%s%s: %ld frames, %.1f frames/s%s", tty ? "\r" : "",
                 stage_.c_str(), done, rate, tty ? "   " : "\n");
  }
  printed_ = true;
}

void Progress::Finish() {
  if (finished_) return;
  finished_ = true;
  if (g_quiet || !printed_) return;
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_)
          .count();
  std::fprintf(stderr, "%s%s: %ld frames in %.1f s (%.1f frames/s)\n",
               ::isatty(STDERR_FILENO) ? "\r" : "", stage_.c_str(), done_,
               elapsed, elapsed > 0 ? done_ / elapsed : 0.0);
}

}  // namespace coplanar
