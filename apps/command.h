#pragma once
// The `coplanar` binary's subcommands. Each cmd_*.cc registers one command:
// a thin parser from flags into a stage's options, then a library call.
#include <string>
#include <vector>

namespace coplanar::cli {

using CommandFn = int (*)(int argc, char** argv);

struct Command {
  std::string name;
  std::string summary;
  CommandFn run;
};

bool RegisterCommand(const std::string& name, const std::string& summary,
                     CommandFn run);
const std::vector<Command>& Commands();

// Registers `fn` as subcommand `name` at start-up.
#define COPLANAR_COMMAND(name, summary, fn) \
  static const bool registered_##fn =       \
      ::coplanar::cli::RegisterCommand(name, summary, fn)

// GNU-style flag parser: `--name value`, `--name=value`, `--flag`,
// positionals; `--help` prints the generated usage. Bad values throw
// InputError naming the flag.
class ArgParser {
 public:
  ArgParser(std::string command, std::string description);

  void AddPositional(const std::string& name, std::string* value,
                     const std::string& help, bool required = true);
  // Every further positional argument (at least one), e.g. a list of files.
  void AddPositionalList(const std::string& name,
                         std::vector<std::string>* values,
                         const std::string& help);
  void AddFlag(const std::string& name, bool* value, const std::string& help);
  void AddOption(const std::string& name, std::string* value,
                 const std::string& help);
  void AddOption(const std::string& name, int* value, const std::string& help);
  void AddOption(const std::string& name, double* value,
                 const std::string& help);
  void AddOption(const std::string& name, unsigned long long* value,
                 const std::string& help);

  // Sane bounds of a numeric option (docs/reliability.md): a given value
  // outside them is an InputError naming the flag. Options named in
  // FlagBounds() get theirs when added; this sets or replaces them.
  struct Bounds {
    double min, max;
    bool min_open = false;  // min itself is not allowed
    bool zero_ok = false;   // 0 (the option's "unset") is allowed too
  };
  void Bound(const std::string& name, const Bounds& bounds);

  // argv[0] is the subcommand name. Returns false when --help was printed
  // (the command then returns 0).
  bool Parse(int argc, char** argv);
  // True when the user gave --name explicitly.
  bool Given(const std::string& name) const;
  std::string Usage() const;

 private:
  enum class Kind { kFlag, kString, kInt, kDouble, kUint64 };
  struct Option {
    std::string name;
    Kind kind;
    void* value;
    std::string help;
    std::string default_text;
    bool required = false;
    bool given = false;
    bool bounded = false;
    Bounds bounds{0, 0};
  };
  void Assign(Option& option, const std::string& text);
  Option* FindOption(const std::string& name);
  void AddNumber(Option option);
  std::string command_;
  std::string description_;
  std::vector<Option> options_;
  std::vector<Option> positionals_;
  std::string list_name_, list_help_;
  std::vector<std::string>* list_ = nullptr;
};

// `message` with the options' field names the CLI sets from flags
// ("WindowOptions.min_frames = 1: ...") replaced by the flags
// ("--window-min = 1: ..."): a user knows the flag, not the struct.
std::string WithFlagNames(const std::string& message);

// The bounds of every numeric flag, by flag name (the same name means the
// same quantity in every command).
const std::vector<std::pair<std::string, ArgParser::Bounds>>& FlagBounds();

}  // namespace coplanar::cli
