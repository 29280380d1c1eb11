#include "command.h"

#include <cctype>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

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
  AddNumber({name, Kind::kInt, value, help, std::to_string(*value), false});
}

void ArgParser::AddOption(const std::string& name, double* value,
                          const std::string& help) {
  AddNumber({name, Kind::kDouble, value, help, CsvNumber(*value, 6), false});
}

void ArgParser::AddNumber(Option option) {
  for (const auto& [flag, bounds] : FlagBounds()) {
    if (flag == option.name) {
      option.bounded = true;
      option.bounds = bounds;
    }
  }
  options_.push_back(std::move(option));
}

void ArgParser::Bound(const std::string& name, const Bounds& bounds) {
  Option* option = FindOption(name);
  if (!option) throw std::logic_error("Bound(): no option --" + name);
  option->bounded = true;
  option->bounds = bounds;
}

std::string WithFlagNames(const std::string& message) {
  static const std::vector<std::pair<std::string, std::string>> flags = {
      {"SolveOptions.links", "--links"},
      {"SolveOptions.known_thigh_length_m", "--thigh-length"},
      {"SolveOptions.max_fill_frames", "--fill-frames"},
      {"SolveOptions.max_joint_offset", "--max-joint-offset"},
      {"SolveOptions.max_untied_joint_offset", "--max-untied-joint-offset"},
      {"SolveOptions.pelvis_axis_weight", "--pelvis-axis-weight"},
      {"SolveOptions.pelvis_sd_thigh", "--pelvis-sd"},
      {"SolveOptions.model", "--model"},
      {"WindowOptions.min_frames", "--window-min"},
      {"WindowOptions.max_frames", "--window-max"},
      {"WindowOptions.threshold_px", "--window-threshold"},
      {"WindowOptions.overlap_frames", "--window-overlap"},
      {"GeneticOptions.population_size", "--ga-population"},
      {"GeneticOptions.max_generations", "--ga-generations"},
      {"GeneticOptions.bits_per_gene", "--ga-bits"},
      {"GeneticOptions.gene_ranges", "--ga-range"},
      {"TrackerOptions.max_predicted_frames", "--max-predicted"},
      {"TrackerOptions.gate_leg_fraction", "--gate"},
      {"TrackerOptions.link_tolerance", "--link-tolerance"},
      {"TrackerOptions.returning_cover_score", "--returning-cover-score"},
      {"DetectOptions.min_circularity", "--min-circularity"},
      {"DetectOptions.max_asymmetry", "--max-asymmetry"},
      {"DetectOptions.max_edge_deficit_px", "--max-edge-deficit"},
      {"TrackVideoOptions.decode_threads", "--threads"},
  };
  std::string text = message;
  for (const auto& [field, flag] : flags) {
    for (size_t at = text.find(field); at != std::string::npos;
         at = text.find(field, at + flag.size())) {
      const size_t end = at + field.size();
      // Whole names only (min_frames, not min_frames_extra).
      if (end < text.size() &&
          (std::isalnum(static_cast<unsigned char>(text[end])) ||
           text[end] == '_')) {
        continue;
      }
      text.replace(at, field.size(), flag);
    }
  }
  return text;
}

const std::vector<std::pair<std::string, ArgParser::Bounds>>& FlagBounds() {
  using B = ArgParser::Bounds;
  constexpr double kDeg = 360, kHuge = 1e6;
  // Upper limits keep memory and time sane (a GA population of 2e9 asked
  // for 18.7 GB) and lengths physical; they are wide, not tuned.
  static const std::vector<std::pair<std::string, B>> bounds = {
      // solver
      {"ga-population", {4, 100000}},
      {"ga-generations", {1, 100000}},
      {"ga-bits", {1, 30}},
      {"ga-range", {0, 1000, true}},
      {"window-min", {2, 100000}},
      {"window-max", {2, 10000000, false, true}},
      {"window-threshold", {0, 10000, true}},
      {"window-overlap", {0, 100000}},
      {"fill-frames", {0, 100000}},
      {"pelvis-sd", {0, 100, true}},
      {"pelvis-axis-weight", {0, 1}},
      {"max-joint-offset", {0, 10}},
      {"max-untied-joint-offset", {0, 10}},
      // camera and lengths (metres, pixels, degrees)
      {"thigh-length", {0.01, 10, false, true}},
      {"shank-length", {0.01, 10}},
      {"hip-width", {0.01, 10}},
      {"focal-px", {1, kHuge, false, true}},
      {"focal", {1, kHuge, false, true}},
      {"hfov", {0.5, 175}},
      {"principal-x", {-kHuge, kHuge}},
      {"principal-y", {-kHuge, kHuge}},
      {"k1", {-100, 100}},
      {"fps", {0, 10000, true, true}},
      // tracking
      {"max-predicted", {0, 100000}},
      {"gate", {0, 100, true}},
      {"link-tolerance", {0, 10, true}},
      {"min-circularity", {0, 1}},
      {"max-asymmetry", {-1, 100}},
      {"max-edge-deficit", {-1, 10000}},
      {"returning-cover-score", {0, 1000}},
      {"threads", {0, 256}},
      // rendering
      {"view-azimuth", {-kDeg, kDeg}},
      {"view-elevation", {-90, 90}},
      // synth
      {"width", {2, 16384}},
      {"height", {2, 16384}},
      {"frames", {1, 1000000}},
      {"duration", {0, 36000}},
      {"crf", {0, 51}},
      {"camera-height", {-100, 100}},
      {"camera-pitch", {-90, 90}},
      {"direction", {-kDeg, kDeg}},
      {"distance", {0, 1000, true}},
      {"lateral-offset", {-1000, 1000}},
      {"cadence", {0, 400, true}},
      {"speed", {0, 20}},
      {"stride", {0, 10}},
      {"hip-range", {0, 180}},
      {"knee-peak", {0, 180}},
      {"pelvis-rotation", {-90, 90}},
      {"pelvis-obliquity", {-90, 90}},
      {"hip-adduction", {-90, 90}},
      {"phase", {-kHuge, kHuge}},
      {"motion-start", {0, kHuge}},
      {"marker-radius", {0, 1, true}},
      {"noise", {0, 255}},
      {"blur", {0, 100}},
      {"brightness", {0, 10}},
      {"light-gradient", {-10, 10}},
      {"flicker", {0, 1}},
      {"texture", {0, 100}},
  };
  return bounds;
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

// The user's text for a message: a 309-digit number is cut short.
std::string Quoted(const std::string& text) {
  return "'" + (text.size() > 40 ? text.substr(0, 37) + "..." : text) + "'";
}

void ArgParser::Assign(Option& option, const std::string& text) {
  const std::string flag = "--" + option.name;
  auto fail = [&](const std::string& what) {
    throw InputError(flag + ": " + Quoted(text) + " is not " + what);
  };
  auto check_bounds = [&](double v) {
    if (!option.bounded) return;
    const Bounds& b = option.bounds;
    if (b.zero_ok && v == 0) return;
    const bool low = b.min_open ? !(v > b.min) : !(v >= b.min);
    if (low || !(v <= b.max)) {
      throw InputError(flag + ": " + Quoted(text) + " is out of range (" +
                       (b.min_open ? "> " + CsvNumber(b.min, 6) + " and <= "
                                   : CsvNumber(b.min, 6) + " .. ") +
                       CsvNumber(b.max, 6) + (b.zero_ok ? ", or 0" : "") +
                       ")");
    }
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
      if (text.empty() || *end != '\0' || errno || v < INT_MIN ||
          v > INT_MAX) {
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
    if (o.bounded) {
      const Bounds& b = o.bounds;
      s << " [" << (b.min_open ? "> " + CsvNumber(b.min, 6) + " .. "
                               : CsvNumber(b.min, 6) + " .. ")
        << CsvNumber(b.max, 6) << (b.zero_ok ? ", or 0" : "") << "]";
    }
    s << "\n";
  }
  s << "  --help\n      show this help\n";
  return s.str();
}

}  // namespace coplanar::cli
