// Option files (docs/cli.md "Option files"): `--dump-options FILE` writes
// every option of a command as `flag: value` lines, `--options FILE` reads
// them back. Doubles are written with as many significant digits (15..17)
// as it takes to read back the same double: the run repeats bit for bit.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "command.h"
#include "coplanar/core/error.h"
#include "coplanar/core/output_dir.h"

namespace coplanar::cli {

namespace {

std::string Trim(const std::string& text) {
  const size_t first = text.find_first_not_of(" \t\r");
  if (first == std::string::npos) return "";
  const size_t last = text.find_last_not_of(" \t\r");
  return text.substr(first, last - first + 1);
}

// A text value as written: quoted when it would not read back as itself.
std::string QuotedIfNeeded(const std::string& text) {
  const bool plain =
      !text.empty() && Trim(text) == text && text[0] != '"' && text[0] != '#';
  if (plain) return text;
  std::string quoted = "\"";
  for (char c : text) {
    if (c == '"' || c == '\\') quoted += '\\';
    quoted += c;
  }
  return quoted + "\"";
}

// `value` of a line: "..." unquoted (\" and \\ escapes), else as is.
bool Unquote(const std::string& value, std::string* text) {
  if (value.empty() || value[0] != '"') {
    *text = value;
    return true;
  }
  text->clear();
  for (size_t i = 1; i < value.size(); ++i) {
    if (value[i] == '\\' && i + 1 < value.size()) {
      *text += value[++i];
    } else if (value[i] == '"') {
      return i + 1 == value.size();
    } else {
      *text += value[i];
    }
  }
  return false;  // no closing quote
}

}  // namespace

std::string ArgParser::ValueText(const Option& option) const {
  switch (option.kind) {
    case Kind::kFlag:
    case Kind::kBool:
      return *static_cast<const bool*>(option.value) ? "true" : "false";
    case Kind::kString:
      return QuotedIfNeeded(*static_cast<const std::string*>(option.value));
    case Kind::kText:
      return QuotedIfNeeded(option.get());
    case Kind::kInt:
      return std::to_string(*static_cast<const int*>(option.value));
    case Kind::kUint64:
      return std::to_string(
          *static_cast<const unsigned long long*>(option.value));
    case Kind::kDouble: {
      // The shortest text that reads back as the same double (17
      // significant digits always do).
      const double value = *static_cast<const double*>(option.value);
      char text[40];
      for (int digits = 15; digits <= 17; ++digits) {
        std::snprintf(text, sizeof(text), "%.*g", digits, value);
        if (std::strtod(text, nullptr) == value) break;
      }
      return text;
    }
  }
  return "";
}

std::string ArgParser::DumpOptions() const {
  std::ostringstream s;
  s << "# coplanar " << command_
    << " options: one `flag: value` per line (docs/cli.md \"Option "
       "files\");\n# read back with coplanar "
    << command_ << " --options FILE\n";
  for (const Option& o : options_) {
    if (!o.dumped) continue;
    s << o.name << ": " << ValueText(o) << "\n";
  }
  return s.str();
}

void ArgParser::WriteOptionFile(const std::string& path) const {
  AtomicFile file(path);
  WriteTextFile(file.temp_path(), DumpOptions());
  file.Commit();
}

void ArgParser::ReadOptionFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) ThrowInputError(path, "cannot open the option file");
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    const std::string where = "line " + std::to_string(number) + ": ";
    const std::string text = Trim(line);
    if (text.empty() || text[0] == '#') continue;
    const size_t colon = text.find(':');
    if (colon == std::string::npos) {
      ThrowInputError(path, where + "not `flag: value`");
    }
    std::string key = Trim(text.substr(0, colon)), value;
    if (key.compare(0, 2, "--") == 0) key = key.substr(2);
    if (!Unquote(Trim(text.substr(colon + 1)), &value)) {
      ThrowInputError(path, where + "unterminated quote");
    }
    bool negate = false;
    Option* option = Resolve(key, &negate);
    if (!option || option->name == "options" ||
        option->name == "dump-options") {
      ThrowInputError(path, where + "unknown option '" + key +
                                "' (see coplanar " + command_ + " --help)");
    }
    if (negate) {
      if (value != "true" && value != "false") {
        ThrowInputError(path, where + "--" + key + ": '" + value +
                                  "' is not true or false");
      }
      value = value == "true" ? "false" : "true";
    }
    reading_file_ = true;
    try {
      Assign(*option, value, negate ? option->name : key);
    } catch (const InputError& e) {
      reading_file_ = false;
      ThrowInputError(path, where + e.what());
    }
    reading_file_ = false;
  }
  if (in.bad()) ThrowInputError(path, "read failed");
}

}  // namespace coplanar::cli
