// Flag names of the options' fields (for error messages), the flags'
// bounds, and the solver report's verbosity.
#include <cctype>
#include <sstream>

#include "command.h"

namespace coplanar::cli {

namespace {
std::vector<std::pair<std::string, std::string>>& FieldFlags() {
  static std::vector<std::pair<std::string, std::string>> flags;
  return flags;
}
}  // namespace

void RecordFlagOfField(const std::string& field, const std::string& flag) {
  for (auto& [f, g] : FieldFlags()) {
    if (f == field) {
      g = flag;
      return;
    }
  }
  FieldFlags().push_back({field, flag});
}

std::string WithFlagNames(const std::string& message) {
  std::string text = message;
  for (const auto& [field, flag] : FieldFlags()) {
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

std::string SolveReportLines(const std::string& report, bool windows) {
  std::istringstream in(report);
  std::string line, out;
  while (std::getline(in, line)) {
    // Per-window lines are indented (SolveResult::BriefReport).
    const bool window_line = !line.empty() && line[0] == ' ';
    if (!line.empty() && window_line == windows) out += line + "\n";
  }
  return out;
}

const std::vector<std::pair<std::string, ArgParser::Bounds>>& FlagBounds() {
  using B = ArgParser::Bounds;
  constexpr double kDeg = 360, kHuge = 1e6;
  // Upper limits keep memory and time sane (a GA population of 2e9 asked
  // for 18.7 GB) and lengths physical; they are wide, not tuned.
  static const std::vector<std::pair<std::string, B>> bounds = {
      // solver
      {"ga-population-size", {4, 100000}},
      {"ga-max-generations", {1, 100000}},
      {"ga-bits-per-gene", {1, 30}},
      {"ga-range", {0, 1000, true}},
      {"window-min", {2, 100000}},
      {"window-max", {2, 10000000, false, true}},
      {"window-threshold", {0, 10000, true}},
      {"window-overlap", {0, 100000}},
      {"max-fill", {0, 100000}},
      // counts and iteration limits that set memory or time (issue 16
      // made them flags; Check() gives their lower limits)
      {"window-step", {1, 100000}},
      {"window-max-gap", {0, 100000}},
      {"ga-elite-count", {0, 100000}},
      {"ga-mating-pool-size", {0, 100000}},
      {"ga-tournament-size", {1, 100000}},
      {"ga-stall-generations", {0, 100000}},
      {"refine-max-iterations", {1, 100000}},
      {"clip-max-iterations", {1, 100000}},
      {"anchor-min-anchors", {1, 100}},
      {"pelvis-sd", {0, 100, true}},
      {"pelvis-axis-weight", {0, 1}},
      {"max-joint-offset", {0, 10}},
      {"max-untied-joint-offset", {0, 10}},
      // camera and lengths (metres, pixels, degrees)
      {"thigh-length", {0.01, 10, false, true}},
      {"known-thigh-length", {0.01, 10, false, true}},
      {"shank-length", {0.01, 10}},
      {"hip-width", {0.01, 10}},
      {"focal", {1, kHuge, false, true}},
      {"hfov", {0.5, 175}},
      {"principal-x", {-kHuge, kHuge}},
      {"principal-y", {-kHuge, kHuge}},
      {"k1", {-100, 100}},
      {"fps", {0, 10000, true, true}},
      // tracking
      {"max-predicted", {0, 100000}},
      {"gate-leg-fraction", {0, 100, true}},
      {"link-tolerance", {0, 10, true}},
      {"min-circularity", {0, 1}},
      {"max-asymmetry", {-1, 100}},
      {"max-edge-deficit", {-1, 10000}},
      {"returning-cover-score", {0, 1000}},
      {"decode-threads", {0, 256}},
      // rendering
      {"view-azimuth", {-kDeg, kDeg}},
      {"view-elevation", {-90, 90}},
      {"view-width", {16, 16384}},
      {"view-height", {16, 16384}},
      {"view-trail", {0, 100000}},
      {"overlay-marker-radius", {0, 100, true}},
      {"overlay-line-width", {0, 50, true}},
      {"overlay-text-scale", {0, 10, true}},
      {"video-crf", {0, 51}},
      {"video-threads", {0, 256}},
      {"gait-cycle-samples", {2, 10001}},
      {"gait-min-event-separation", {0, 60, true}},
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

}  // namespace coplanar::cli
