#include "coplanar/core/error.h"

#include <dirent.h>
#include <fcntl.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <climits>
#include <csignal>
#include <cstring>

namespace coplanar {

namespace {
volatile std::sig_atomic_t g_signal = 0;

// Cleanup registry read by the signal handlers: fixed storage, no
// allocation, a slot becomes visible only after its path is complete.
struct CleanupSlot {
  char path[PATH_MAX];
  char kind;
  volatile std::sig_atomic_t used;
};
CleanupSlot g_cleanup[16];

// Async-signal-safe removal of a folder tree (openat, getdents64,
// unlinkat only).
void RemoveTree(int parent, const char* name, int depth) {
  if (::unlinkat(parent, name, 0) == 0 || depth > 8) return;
  const int fd = ::openat(parent, name, O_RDONLY | O_DIRECTORY | O_NOFOLLOW);
  if (fd < 0) return;
  char buffer[4096];
  for (;;) {
    const long n = ::syscall(SYS_getdents64, fd, buffer, sizeof(buffer));
    if (n <= 0) break;
    for (long at = 0; at < n;) {
      struct Entry {
        unsigned long long ino;
        long long off;
        unsigned short reclen;
        unsigned char type;
        char name[1];
      };
      const Entry* e = reinterpret_cast<const Entry*>(buffer + at);
      if (std::strcmp(e->name, ".") != 0 && std::strcmp(e->name, "..") != 0) {
        RemoveTree(fd, e->name, depth + 1);
      }
      at += e->reclen;
    }
  }
  ::close(fd);
  ::unlinkat(parent, name, AT_REMOVEDIR);
}

volatile std::sig_atomic_t g_hold = 0;
// Set once the run's result has been swapped into place (MarkResultCommitted).
volatile std::sig_atomic_t g_committed = 0;

extern "C" void CleanUpAndExit(int) {
  if (g_hold) {
    ::alarm(1);
    return;
  }
  for (CleanupSlot& slot : g_cleanup) {
    if (!slot.used) continue;
    if (slot.kind == 't') RemoveTree(AT_FDCWD, slot.path, 0);
    if (slot.kind == 'f') ::unlink(slot.path);
    if (slot.kind == 'd') ::rmdir(slot.path);
  }
  ::_exit(128 + g_signal);
}

bool AnyCleanup() {
  for (const CleanupSlot& slot : g_cleanup) {
    if (slot.used) return true;
  }
  return false;
}

extern "C" void RecordSignal(int signal) {
  // The new result is complete and in place: the run ends in moments with
  // exit 0, which is what the folder holds. (SA_RESETHAND: a second signal
  // still ends the process at once.)
  if (g_committed) return;
  if (!AnyCleanup()) {  // nothing to undo: end now, as by default
    std::signal(signal, SIG_DFL);
    ::raise(signal);
    return;
  }
  g_signal = signal;
  // The frame loops notice within milliseconds; a long solve or a stuck
  // library call gets the cleanup from here.
  std::signal(SIGALRM, CleanUpAndExit);
  ::alarm(kInterruptGraceSeconds);
}
}  // namespace

int RegisterInterruptCleanup(const std::string& path, char kind) {
  if (path.size() >= PATH_MAX) return -1;
  // Something to undo again: a new run (a library caller's second output
  // folder) is interruptible like the first.
  g_committed = 0;
  for (int i = 0; i < 16; ++i) {
    if (g_cleanup[i].used) continue;
    std::memcpy(g_cleanup[i].path, path.c_str(), path.size() + 1);
    g_cleanup[i].kind = kind;
    g_cleanup[i].used = 1;
    return i;
  }
  return -1;
}

void HoldInterruptCleanup(bool hold) { g_hold = hold ? 1 : 0; }

void MarkResultCommitted() {
  g_committed = 1;
  g_signal = 0;
  ::alarm(0);
}

void UnregisterInterruptCleanup(int slot) {
  if (slot >= 0 && slot < 16) g_cleanup[slot].used = 0;
}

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
  // SA_RESTART: a read or write the signal interrupts is resumed, not
  // failed with EINTR (which a run would report as a bad file, exit 2).
  action.sa_flags = SA_RESETHAND | SA_RESTART;
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

int InterruptSignal() { return g_signal; }

void ThrowIfInterrupted() {
  if (g_signal != 0) throw Interrupted(g_signal);
}

}  // namespace coplanar
