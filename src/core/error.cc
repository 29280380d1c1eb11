#include "coplanar/core/error.h"

#include <csignal>
#include <cstring>

namespace coplanar {

namespace {
volatile std::sig_atomic_t g_signal = 0;

extern "C" void RecordSignal(int signal) { g_signal = signal; }
}  // namespace

void ThrowInputError(const std::string& path, const std::string& problem) {
  throw InputError(path + ": " + problem);
}

Interrupted::Interrupted(int signal)
    : std::runtime_error(std::string("interrupted by ") +
                         (signal == SIGINT    ? "SIGINT"
                          : signal == SIGTERM ? "SIGTERM"
                                              : "a signal")),
      signal_(signal) {}

void InstallInterruptHandlers() {
  struct sigaction action;
  std::memset(&action, 0, sizeof(action));
  action.sa_handler = RecordSignal;
  sigemptyset(&action.sa_mask);
  // The default action returns for a second signal: a user pressing Ctrl-C
  // twice gets the process ended at once.
  action.sa_flags = SA_RESETHAND;
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

int InterruptSignal() { return g_signal; }

void ThrowIfInterrupted() {
  if (g_signal != 0) throw Interrupted(g_signal);
}

}  // namespace coplanar
