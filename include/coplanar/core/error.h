#pragma once
// Errors that reach the user. InputError means the user's input (a file, a
// flag) is bad: the CLI prints its one-line message and exits with 2. Any
// other exception is an internal failure: exit 1.
#include <sstream>
#include <stdexcept>
#include <string>

namespace coplanar {

class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message)
      : std::runtime_error(message) {}
};

// "PATH: PROBLEM", the form every message about a file takes.
[[noreturn]] void ThrowInputError(const std::string& path,
                                  const std::string& problem);

// "FIELD = VALUE: RULE", the form every XxxOptions::Check() throws.
template <typename T>
[[noreturn]] void ThrowBadOption(const std::string& field, const T& value,
                                 const std::string& rule) {
  std::ostringstream s;
  s << field << " = " << value << ": " << rule;
  throw InputError(s.str());
}

// SIGINT / SIGTERM (DESIGN: stop at the next frame). The handlers only
// record the signal; the decode and encode loops call ThrowIfInterrupted()
// once per frame, so the exception unwinds through every RAII guard
// (staging folder, temporaries, created parents) before main() returns
// 128 + signal (130 for SIGINT, 143 for SIGTERM).
class Interrupted : public std::runtime_error {
 public:
  explicit Interrupted(int signal);
  int signal() const { return signal_; }

 private:
  int signal_;
};

// Installs the recording handlers for SIGINT and SIGTERM (the CLI does, at
// start-up). With nothing to clean up (no staging folder registered) a
// signal ends the process at once, as by default. Otherwise it is recorded,
// and when the run has not stopped at a frame within kInterruptGraceSeconds
// (a long solve, a parser stuck in a library) the registered paths are
// removed from the handler and the process exits 128 + signal. A second
// signal of the same kind ends the process at once.
void InstallInterruptHandlers();
constexpr int kInterruptGraceSeconds = 3;

// Paths removed when a signal has to end the process from its handler:
// kind 't' a folder tree, 'f' a file, 'd' a folder when empty. Returns a
// slot for UnregisterInterruptCleanup (-1 when all 16 are taken).
int RegisterInterruptCleanup(const std::string& path, char kind);
void UnregisterInterruptCleanup(int slot);
// While held (the folder swap), the handler's cleanup waits: it never
// removes a staging folder that is being renamed into place.
void HoldInterruptCleanup(bool hold);
// Called by the folder swap the moment the new result is in place (held:
// no cleanup runs meanwhile). From then on a signal no longer stops the
// run: the exit status says what the folder holds (0: the new result;
// 130/143: the previous one, untouched), until the next
// RegisterInterruptCleanup (a new run in the same process).
void MarkResultCommitted();
// The recorded signal, 0 when none arrived.
int InterruptSignal();
// Throws Interrupted when a signal was recorded.
void ThrowIfInterrupted();

// Exit codes of the CLI.
constexpr int kExitOk = 0;
constexpr int kExitInternal = 1;
constexpr int kExitBadInput = 2;
inline int ExitCodeOf(const Interrupted& e) { return 128 + e.signal(); }

}  // namespace coplanar
