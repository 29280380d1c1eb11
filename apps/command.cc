#include "command.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "coplanar/core/csv.h"
#include "coplanar/core/error.h"

namespace coplanar::cli {

namespace {
std::vector<Command>& Registry() {
  static std::vector<Command> commands;
  return commands;
}
}  // namespace

bool RegisterCommand(const std::string& name, const std::string& summary,
                     CommandFn run) {
  Registry().push_back({name, summary, run});
  return true;
}

const std::vector<Command>& Commands() { return Registry(); }

ArgParser::ArgParser(std::string command, std::string description)
    : command_(std::move(command)), description_(std::move(description)) {}

void ArgParser::AddPositional(const std::string& name, std::string* value,
                              const std::string& help, bool required) {
  Option o{name, Kind::kString, value, help, *value, required};
  positionals_.push_back(o);
}

void ArgParser::AddFlag(const std::string& name, bool* value,
                        const std::string& help) {
  options_.push_back({name, Kind::kFlag, value, help, "", false});
}

void ArgParser::AddOption(const std::string& name, std::string* value,
                          const std::string& help) {
  options_.push_back({name, Kind::kString, value, help, *value, false});
}

void ArgParser::AddOption(const std::string& name, int* value,
                          const std::string& help) {
  options_.push_back(
      {name, Kind::kInt, value, help, std::to_string(*value), false});
}

void ArgParser::AddOption(const std::string& name, double* value,
                          const std::string& help) {
  options_.push_back(
      {name, Kind::kDouble, value, help, CsvNumber(*value, 6), false});
}

void ArgParser::AddOption(const std::string& name, unsigned long long* value,
                          const std::string& help) {
  options_.push_back(
      {name, Kind::kUint64, value, help, std::to_string(*value), false});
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

void ArgParser::Assign(Option& option, const std::string& text) {
  const std::string flag = "--" + option.name;
  auto fail = [&](const std::string& what) {
    throw InputError(flag + ": '" + text + "' is not " + what);
  };
  char* end = nullptr;
  errno = 0;
  switch (option.kind) {
    case Kind::kFlag:
      *static_cast<bool*>(option.value) = true;
      break;
    case Kind::kString:
      *static_cast<std::string*>(option.value) = text;
      break;
    case Kind::kInt: {
      long v = std::strtol(text.c_str(), &end, 10);
      if (text.empty() || *end != '\0' || errno) fail("an integer");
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
      if (text.empty() || *end != '\0' || !std::isfinite(v)) fail("a number");
      *static_cast<double*>(option.value) = v;
      break;
    }
  }
  option.given = true;
}

bool ArgParser::Parse(int argc, char** argv) {
  size_t next_positional = 0;
  for (int i = 1; i < argc; ++i) {
    std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      std::printf("%s", Usage().c_str());
      return false;
    }
    if (arg.size() > 2 && arg.compare(0, 2, "--") == 0) {
      std::string name = arg.substr(2), value;
      bool has_value = false;
      size_t eq = name.find('=');
      if (eq != std::string::npos) {
        value = name.substr(eq + 1);
        name = name.substr(0, eq);
        has_value = true;
      }
      Option* option = FindOption(name);
      if (!option) {
        throw InputError("unknown option --" + name + " (see coplanar " +
                         command_ + " --help)");
      }
      if (option->kind == Kind::kFlag) {
        if (has_value) throw InputError("--" + name + " takes no value");
        Assign(*option, "");
        continue;
      }
      if (!has_value) {
        if (i + 1 >= argc) throw InputError("--" + name + " needs a value");
        value = argv[++i];
      }
      Assign(*option, value);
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
    s << "  --" << o.name;
    if (o.kind != Kind::kFlag) s << " VALUE";
    s << "\n      " << o.help;
    if (o.kind != Kind::kFlag && !o.default_text.empty()) {
      s << " (default: " << o.default_text << ")";
    }
    s << "\n";
  }
  s << "  --help\n      show this help\n";
  return s.str();
}

}  // namespace coplanar::cli
