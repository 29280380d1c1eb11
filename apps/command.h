#pragma once
// The `coplanar` binary's subcommands. Each cmd_*.cc registers one command:
// a thin parser from flags into a stage's options, then a library call.
#include <deque>
#include <functional>
#include <memory>
#include <string>
#include <utility>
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
// InputError naming the flag. Every command gets -q/--quiet and
// -v/--verbose; -o is --out where a command has --out. A bool option
// `--x` has `--no-x` for false; an option file line (`x: false`) works
// for every option (docs/cli.md "Option files").
class ArgParser {
 public:
  ArgParser(std::string command, std::string description);

  void AddPositional(const std::string& name, std::string* value,
                     const std::string& help, bool required = true);
  // Every further positional argument (at least one), e.g. a list of files.
  void AddPositionalList(const std::string& name,
                         std::vector<std::string>* values,
                         const std::string& help);
  // A switch: `--name` sets *value = true (an option file may say false).
  void AddFlag(const std::string& name, bool* value, const std::string& help);
  // A bool with both spellings: `--name` true, `--no-name` false; the help
  // shows `--[no-]name` and the default.
  void AddBool(const std::string& name, bool* value, const std::string& help);
  // Valued options; `placeholder` names the value's unit or form
  // (METRES, DEGREES, N, FILE, DIR). Without one: N (integers), NUMBER,
  // TEXT.
  void AddOption(const std::string& name, std::string* value,
                 const std::string& help);
  void AddOption(const std::string& name, int* value, const std::string& help);
  void AddOption(const std::string& name, double* value,
                 const std::string& help);
  void AddOption(const std::string& name, unsigned long long* value,
                 const std::string& help);
  void AddOption(const std::string& name, const std::string& placeholder,
                 std::string* value, const std::string& help);
  void AddOption(const std::string& name, const std::string& placeholder,
                 int* value, const std::string& help);
  void AddOption(const std::string& name, const std::string& placeholder,
                 double* value, const std::string& help);
  void AddOption(const std::string& name, const std::string& placeholder,
                 unsigned long long* value, const std::string& help);
  // A text option read and written through functions (an enum, a list):
  // `set` throws InputError for a bad value.
  void AddText(const std::string& name, const std::string& placeholder,
               const std::string& help, std::function<std::string()> get,
               std::function<void(const std::string&)> set);
  // Called after --name is assigned (a shortcut that sets other fields).
  void OnSet(const std::string& name, std::function<void()> then);
  // Storage the parser owns, for a shortcut's value.
  double* OwnedDouble(double initial);

  // Another spelling of an option: `old` (e.g. `gate`, or `no-overlay` for
  // `no-write-overlay`) resolves to `target`; listed under the option.
  void Alias(const std::string& old, const std::string& target);
  // Drops an option (a command that sets that field from elsewhere).
  void Remove(const std::string& name);
  // The option is not written by --dump-options (an output path).
  void NotDumped(const std::string& name);
  // The struct field an option sets ("WindowOptions.min_frames"), for
  // error messages (WithFlagNames) and the help.
  void SetField(const std::string& name, const std::string& field);

  // Sane bounds of a numeric option (docs/reliability.md): a given value
  // outside them is an InputError naming the flag. Options named in
  // FlagBounds() get theirs when added; this sets or replaces them.
  struct Bounds {
    double min, max;
    bool min_open = false;  // min itself is not allowed
    bool zero_ok = false;   // 0 (the option's "unset") is allowed too
  };
  void Bound(const std::string& name, const Bounds& bounds);

  // Adds --options FILE (read an option file where it stands: later flags
  // override it) and --dump-options FILE (write every option after
  // parsing, docs/cli.md "Option files").
  void EnableOptionFiles();

  // argv[0] is the subcommand name. Returns false when --help was printed
  // (the command then returns 0). Sets SetQuiet(quiet()).
  bool Parse(int argc, char** argv);
  // True when the user gave --name (or an option file set it).
  bool Given(const std::string& name) const;
  bool quiet() const { return quiet_; }
  bool verbose() const { return verbose_; }
  std::string Usage() const;
  // Every option (canonical name) with its value now, `name: value` lines.
  std::string DumpOptions() const;
  // The canonical names of the options, in help order.
  std::vector<std::string> OptionNames() const;

 private:
  enum class Kind { kFlag, kBool, kString, kInt, kDouble, kUint64, kText };
  struct Option {
    std::string name;
    Kind kind = Kind::kFlag;
    void* value = nullptr;
    std::string help;
    std::string placeholder;
    std::string default_text;
    double default_number = 0;  // numeric options: the default value
    bool required = false;
    bool given = false;
    bool bounded = false;
    Bounds bounds{0, 0};
    bool dumped = true;
    std::string field;
    std::vector<std::string> aliases;
    std::function<std::string()> get;
    std::function<void(const std::string&)> set;
    std::function<void()> then;
  };
  static Option Make(const std::string& name, Kind kind, void* value,
                     const std::string& help, const std::string& placeholder,
                     const std::string& default_text);
  void Assign(Option& option, const std::string& text,
              const std::string& spelled = "");
  Option* FindOption(const std::string& name);
  const Option* FindOption(const std::string& name) const;
  // `name` as typed (an alias, `no-x`) -> the option and, for `no-x` of a
  // bool, negate = true.
  Option* Resolve(const std::string& name, bool* negate);
  Option& Require(const std::string& name);
  void AddValued(Option option);
  std::string ValueText(const Option& option) const;
  void ReadOptionFile(const std::string& path);
  void WriteOptionFile(const std::string& path) const;
  std::string command_;
  std::string description_;
  std::vector<Option> options_;
  std::vector<Option> positionals_;
  std::vector<std::pair<std::string, std::string>> aliases_;  // old -> name
  std::string list_name_, list_help_;
  std::vector<std::string>* list_ = nullptr;
  std::deque<std::unique_ptr<double>> owned_;
  bool quiet_ = false, verbose_ = false;
  bool option_files_ = false;
  bool reading_file_ = false;  // ReadOptionFile() is assigning
  std::string options_file_, dump_file_;
};

// `message` with the options' field names the CLI sets from flags
// ("WindowOptions.min_frames = 1: ...") replaced by the flags
// ("--window-min = 1: ..."): a user knows the flag, not the struct. The
// fields are those the running command's options registered (stage_flags).
std::string WithFlagNames(const std::string& message);
// Records field -> flag for WithFlagNames (ArgParser::SetField does).
void RecordFlagOfField(const std::string& field, const std::string& flag);

// The bounds of every numeric flag, by flag name (the same name means the
// same quantity in every command).
const std::vector<std::pair<std::string, ArgParser::Bounds>>& FlagBounds();

// Lines of SolveResult::BriefReport(): the summary (windows = false: the
// clip model and "solved N legs ... unit") or the per-window lines, which
// commands print only with -v.
std::string SolveReportLines(const std::string& report, bool windows);

}  // namespace coplanar::cli
