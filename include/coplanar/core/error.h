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

// Exit codes of the CLI.
constexpr int kExitOk = 0;
constexpr int kExitInternal = 1;
constexpr int kExitBadInput = 2;

}  // namespace coplanar
