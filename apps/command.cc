#include "command.h"

#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

#include "coplanar/core/csv.h"
#include "coplanar/core/error.h"
#include "coplanar/core/progress.h"

namespace coplanar::cli {

namespace {
std::vector<Command>& Registry() {
  static std::vector<Command> commands;
  return commands;
}

std::string DefaultPlaceholder(const char* kind) { return kind; }
}  // namespace

bool RegisterCommand(const std::string& name, const std::string& summary,
                     CommandFn run) {
  Registry().push_back({name, summary, run});
  return true;
}

const std::vector<Command>& Commands() { return Registry(); }

ArgParser::ArgParser(std::string command, std::string description)
    : command_(std::move(command)), description_(std::move(description)) {}

ArgParser::Option ArgParser::Make(const std::string& name, Kind kind,
                                  void* value, const std::string& help,
                                  const std::string& placeholder,
                                  const std::string& default_text) {
  Option o;
  o.name = name;
  o.kind = kind;
  o.value = value;
  o.help = help;
  o.placeholder = placeholder;
  o.default_text = default_text;
  return o;
}

void ArgParser::AddPositional(const std::string& name, std::string* value,
                              const std::string& help, bool required) {
  Option o = Make(name, Kind::kString, value, help, name, *value);
  o.required = required;
  positionals_.push_back(o);
}

void ArgParser::AddFlag(const std::string& name, bool* value,
                        const std::string& help) {
  options_.push_back(Make(name, Kind::kFlag, value, help, "", ""));
}

void ArgParser::AddBool(const std::string& name, bool* value,
                        const std::string& help) {
  options_.push_back(
      Make(name, Kind::kBool, value, help, "", *value ? "on" : "off"));
}

void ArgParser::AddOption(const std::string& name, std::string* value,
                          const std::string& help) {
  AddOption(name, DefaultPlaceholder("TEXT"), value, help);
}
void ArgParser::AddOption(const std::string& name, int* value,
                          const std::string& help) {
  AddOption(name, DefaultPlaceholder("N"), value, help);
}
void ArgParser::AddOption(const std::string& name, double* value,
                          const std::string& help) {
  AddOption(name, DefaultPlaceholder("NUMBER"), value, help);
}
void ArgParser::AddOption(const std::string& name, unsigned long long* value,
                          const std::string& help) {
  AddOption(name, DefaultPlaceholder("N"), value, help);
}

void ArgParser::AddOption(const std::string& name,
                          const std::string& placeholder, std::string* value,
                          const std::string& help) {
  AddValued(Make(name, Kind::kString, value, help, placeholder, *value));
}
void ArgParser::AddOption(const std::string& name,
                          const std::string& placeholder, int* value,
                          const std::string& help) {
  Option o =
      Make(name, Kind::kInt, value, help, placeholder, std::to_string(*value));
  o.default_number = *value;
  AddValued(std::move(o));
}
void ArgParser::AddOption(const std::string& name,
                          const std::string& placeholder, double* value,
                          const std::string& help) {
  Option o =
      Make(name, Kind::kDouble, value, help, placeholder, CsvNumber(*value, 6));
  o.default_number = *value;
  AddValued(std::move(o));
}
void ArgParser::AddOption(const std::string& name,
                          const std::string& placeholder,
                          unsigned long long* value, const std::string& help) {
  AddValued(Make(name, Kind::kUint64, value, help, placeholder,
                 std::to_string(*value)));
}

void ArgParser::AddText(const std::string& name, const std::string& placeholder,
                        const std::string& help,
                        std::function<std::string()> get,
                        std::function<void(const std::string&)> set) {
  Option o = Make(name, Kind::kText, nullptr, help, placeholder, get());
  o.get = std::move(get);
  o.set = std::move(set);
  AddValued(std::move(o));
}

void ArgParser::AddValued(Option option) {
  if (FindOption(option.name)) {
    throw std::logic_error("option --" + option.name + " added twice");
  }
  for (const auto& [flag, bounds] : FlagBounds()) {
    if (flag == option.name) {
      option.bounded = true;
      option.bounds = bounds;
    }
  }
  options_.push_back(std::move(option));
}

void ArgParser::OnSet(const std::string& name, std::function<void()> then) {
  Require(name).then = std::move(then);
}

double* ArgParser::OwnedDouble(double initial) {
  owned_.push_back(std::make_unique<double>(initial));
  return owned_.back().get();
}

void ArgParser::Alias(const std::string& old, const std::string& target) {
  bool negate = false;
  Option* option = Resolve(target, &negate);
  if (!option) throw std::logic_error("Alias(): no option --" + target);
  if (FindOption(old)) throw std::logic_error("Alias(): --" + old + " exists");
  aliases_.push_back({old, target});
  option->aliases.push_back(old);
}

void ArgParser::Remove(const std::string& name) {
  Require(name);
  for (size_t i = 0; i < options_.size(); ++i) {
    if (options_[i].name == name) options_.erase(options_.begin() + i);
  }
  for (size_t i = aliases_.size(); i-- > 0;) {
    bool negate = false;
    if (!Resolve(aliases_[i].second, &negate)) {
      aliases_.erase(aliases_.begin() + i);
    }
  }
}

void ArgParser::NotDumped(const std::string& name) {
  Require(name).dumped = false;
}

void ArgParser::SetField(const std::string& name, const std::string& field) {
  Require(name).field = field;
  RecordFlagOfField(field, "--" + name);
}

void ArgParser::Bound(const std::string& name, const Bounds& bounds) {
  Option& option = Require(name);
  option.bounded = true;
  option.bounds = bounds;
}

void ArgParser::EnableOptionFiles() {
  AddOption("options", "FILE", &options_file_,
            "read options from FILE (`flag: value` lines, as "
            "--dump-options writes); flags after it override it");
  AddOption("dump-options", "FILE", &dump_file_,
            "write every option of this run to FILE (`flag: value` lines; "
            "--options FILE repeats the run)");
  NotDumped("options");
  NotDumped("dump-options");
  option_files_ = true;
}

void ArgParser::AddPositionalList(const std::string& name,
                                  std::vector<std::string>* values,
                                  const std::string& help) {
  list_name_ = name;
  list_help_ = help;
  list_ = values;
}

ArgParser::Option* ArgParser::FindOption(const std::string& name) {
  for (Option& o : options_) {
    if (o.name == name) return &o;
  }
  return nullptr;
}

const ArgParser::Option* ArgParser::FindOption(const std::string& name) const {
  for (const Option& o : options_) {
    if (o.name == name) return &o;
  }
  return nullptr;
}

ArgParser::Option& ArgParser::Require(const std::string& name) {
  Option* option = FindOption(name);
  if (!option) throw std::logic_error("no option --" + name);
  return *option;
}

ArgParser::Option* ArgParser::Resolve(const std::string& name, bool* negate) {
  *negate = false;
  for (const auto& [old, target] : aliases_) {
    if (old == name) return Resolve(target, negate);
  }
  if (Option* option = FindOption(name)) return option;
  if (name.compare(0, 3, "no-") == 0) {
    Option* option = FindOption(name.substr(3));
    if (option && option->kind == Kind::kBool) {
      *negate = true;
      return option;
    }
  }
  return nullptr;
}

// The user's text for a message: a 309-digit number is cut short.
std::string Quoted(const std::string& text) {
  return "'" + (text.size() > 40 ? text.substr(0, 37) + "..." : text) + "'";
}

void ArgParser::Assign(Option& option, const std::string& text,
                       const std::string& spelled) {
  // Messages name the flag as the user wrote it (an alias too).
  const std::string flag = "--" + (spelled.empty() ? option.name : spelled);
  auto fail = [&](const std::string& what) {
    throw InputError(flag + ": " + Quoted(text) + " is not " + what);
  };
  auto check_bounds = [&](double v) {
    if (!option.bounded) return;
    const Bounds& b = option.bounds;
    if (b.zero_ok && v == 0) return;
    // An option file states every default, also an "unset" one outside
    // the bounds (--hfov 0): what not giving the flag means.
    if (reading_file_ && v == option.default_number) return;
    const bool low = b.min_open ? !(v > b.min) : !(v >= b.min);
    if (low || !(v <= b.max)) {
      throw InputError(flag + ": " + Quoted(text) + " is out of range (" +
                       (b.min_open ? "> " + CsvNumber(b.min, 6) + " and <= "
                                   : CsvNumber(b.min, 6) + " .. ") +
                       CsvNumber(b.max, 6) + (b.zero_ok ? ", or 0" : "") + ")");
    }
  };
  char* end = nullptr;
  errno = 0;
  switch (option.kind) {
    case Kind::kFlag:
    case Kind::kBool:
      // "" from the command line (`--x`); an option file says true/false.
      if (text != "" && text != "true" && text != "false") {
        fail("true or false");
      }
      *static_cast<bool*>(option.value) = text != "false";
      break;
    case Kind::kString:
      *static_cast<std::string*>(option.value) = text;
      break;
    case Kind::kText:
      try {
        option.set(text);
      } catch (const InputError& e) {
        const std::string what = e.what();
        throw InputError(what.compare(0, flag.size(), flag) == 0
                             ? what
                             : flag + ": " + what);
      }
      break;
    case Kind::kInt: {
      long v = std::strtol(text.c_str(), &end, 10);
      if (text.empty() || *end != '\0' || errno || v < INT_MIN || v > INT_MAX) {
        fail("an integer (" + std::to_string(INT_MIN) + " .. " +
             std::to_string(INT_MAX) + ")");
      }
      check_bounds(static_cast<double>(v));
      *static_cast<int*>(option.value) = static_cast<int>(v);
      break;
    }
    case Kind::kUint64: {
      if (!text.empty() && text[0] == '-') fail("a non-negative integer");
      unsigned long long v = std::strtoull(text.c_str(), &end, 10);
      if (text.empty() || *end != '\0' || errno) fail("a non-negative integer");
      *static_cast<unsigned long long*>(option.value) = v;
      break;
    }
    case Kind::kDouble: {
      double v = std::strtod(text.c_str(), &end);
      if (text.empty() || *end != '\0' || !std::isfinite(v)) {
        fail("a finite number");
      }
      check_bounds(v);
      *static_cast<double*>(option.value) = v;
      break;
    }
  }
  option.given = true;
  if (option.then) option.then();
}

bool ArgParser::Parse(int argc, char** argv) {
  size_t next_positional = 0;
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      std::printf("%s", Usage().c_str());
      return false;
    }
    if (arg == "-q" || arg == "--quiet") {
      quiet_ = true;
      continue;
    }
    if (arg == "-v" || arg == "--verbose") {
      verbose_ = true;
      continue;
    }
    if (arg == "-o" && FindOption("out")) arg = "--out";
    if (arg.size() > 2 && arg.compare(0, 2, "--") == 0) {
      std::string name = arg.substr(2), value;
      bool has_value = false;
      size_t eq = name.find('=');
      if (eq != std::string::npos) {
        value = name.substr(eq + 1);
        name = name.substr(0, eq);
        has_value = true;
      }
      bool negate = false;
      Option* option = Resolve(name, &negate);
      if (!option) {
        throw InputError("unknown option --" + name + " (see coplanar " +
                         command_ + " --help)");
      }
      if (option->kind == Kind::kFlag || option->kind == Kind::kBool) {
        if (has_value) throw InputError("--" + name + " takes no value");
        Assign(*option, negate ? "false" : "", name);
        continue;
      }
      if (!has_value) {
        if (i + 1 >= argc) throw InputError("--" + name + " needs a value");
        value = argv[++i];
      }
      Assign(*option, value, name);
      if (option_files_ && option->name == "options") ReadOptionFile(value);
      continue;
    }
    if (next_positional >= positionals_.size() && list_) {
      list_->push_back(arg);
      continue;
    }
    if (next_positional >= positionals_.size()) {
      throw InputError("unexpected argument '" + arg + "' (see coplanar " +
                       command_ + " --help)");
    }
    Assign(positionals_[next_positional++], arg);
  }
  if (list_ && list_->empty()) {
    throw InputError("missing argument " + list_name_ + " (see coplanar " +
                     command_ + " --help)");
  }
  for (const Option& p : positionals_) {
    if (p.required && !p.given) {
      throw InputError("missing argument " + p.name + " (see coplanar " +
                       command_ + " --help)");
    }
  }
  SetQuiet(quiet_);
  if (option_files_ && !dump_file_.empty()) WriteOptionFile(dump_file_);
  return true;
}

bool ArgParser::Given(const std::string& name) const {
  for (const Option& o : options_) {
    if (o.name == name) return o.given;
  }
  for (const Option& o : positionals_) {
    if (o.name == name) return o.given;
  }
  return false;
}

std::vector<std::string> ArgParser::OptionNames() const {
  std::vector<std::string> names;
  for (const Option& o : options_) names.push_back(o.name);
  return names;
}

std::string ArgParser::Usage() const {
  std::ostringstream s;
  s << "usage: coplanar " << command_;
  for (const Option& p : positionals_) {
    s << (p.required ? " " : " [") << p.name << (p.required ? "" : "]");
  }
  if (list_) s << " " << list_name_ << "...";
  s << " [options]\n\n" << description_ << "\n\n";
  for (const Option& p : positionals_) {
    s << "  " << p.name << "\n      " << p.help << "\n";
  }
  if (list_) s << "  " << list_name_ << "...\n      " << list_help_ << "\n";
  s << "options:\n";
  for (const Option& o : options_) {
    s << "  --" << (o.kind == Kind::kBool ? "[no-]" : "") << o.name;
    if (o.name == "out") s << ", -o";
    if (!o.placeholder.empty()) s << " " << o.placeholder;
    s << "\n      " << o.help;
    if (o.kind != Kind::kFlag && !o.default_text.empty()) {
      s << " (default: " << o.default_text << ")";
    }
    if (o.bounded) {
      const Bounds& b = o.bounds;
      s << " ["
        << (b.min_open ? "> " + CsvNumber(b.min, 6) + " .. "
                       : CsvNumber(b.min, 6) + " .. ")
        << CsvNumber(b.max, 6) << (b.zero_ok ? ", or 0" : "") << "]";
    }
    if (!o.aliases.empty()) {
      s << "; also";
      for (size_t i = 0; i < o.aliases.size(); ++i) {
        s << (i ? ", --" : " --") << o.aliases[i];
      }
    }
    s << "\n";
  }
  s << "  -q, --quiet\n      no progress or reports on stderr (errors and "
       "warnings still)\n";
  s << "  -v, --verbose\n      also the full reports on stderr (the "
       "solver's per-window lines)\n";
  s << "  -h, --help\n      show this help\n";
  return s.str();
}

}  // namespace coplanar::cli
