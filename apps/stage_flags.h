#pragma once
// One registration per options struct (as COLMAP's OptionManager does):
// every field of a stage's options becomes a flag, so every command that
// runs the stage (track, solve, run) accepts the same flags with the same
// help, placeholder and default.
//
// The rule (docs/cli.md "Flags and options"): the flag is the struct's
// prefix followed by the field's name with '_' -> '-', a trailing unit
// (_px, _m, _deg, _frames, _thigh, _s, _hz, _dir, _path) dropped -- the
// placeholder names the unit instead (--window-threshold PIXELS for
// WindowOptions::threshold_px). A bool field `x` is --x / --no-x. Older
// spellings stay as aliases (--gate, --ga-population, --model-points).
// A field added to one of these structs must be registered here (the test
// Cli.EveryOptionFieldHasAFlag checks it).
#include <string>

#include "command.h"

namespace coplanar {
struct AnchorOptions;
struct AnimationOptions;
struct ButterworthOptions;
struct GaitAnalysisOptions;
struct OverlayOptions;
struct VideoWriterOptions;
struct WorldFrameOptions;
struct ReportOptions;
struct ClipModelOptions;
struct DetectOptions;
struct GeneticOptions;
struct LabelOptions;
struct RefineOptions;
struct SolveOptions;
struct TrackVideoOptions;
struct TrackerOptions;
struct WindowOptions;
}  // namespace coplanar

namespace coplanar::cli {

// The flag of `field` of a struct whose flags start with `prefix`.
std::string FlagOfField(const std::string& prefix, const std::string& field);

// One struct's fields as flags; SetField() records each for WithFlagNames
// ("WindowOptions.min_frames" -> "--window-min").
class StructFlags {
 public:
  StructFlags(ArgParser* parser, std::string struct_name, std::string prefix)
      : parser_(parser),
        struct_name_(std::move(struct_name)),
        prefix_(std::move(prefix)) {}
  template <typename T>
  void Add(const char* field, T* value, const std::string& placeholder,
           const std::string& help) {
    parser_->AddOption(FlagOfField(prefix_, field), placeholder, value, help);
    Record(field);
  }
  void Add(const char* field, bool* value, const std::string& help) {
    parser_->AddBool(FlagOfField(prefix_, field), value, help);
    Record(field);
  }
  void Text(const char* field, const std::string& placeholder,
            const std::string& help, std::function<std::string()> get,
            std::function<void(const std::string&)> set) {
    parser_->AddText(FlagOfField(prefix_, field), placeholder, help,
                     std::move(get), std::move(set));
    Record(field);
  }
  // `old` keeps working for the field's flag (`no-` + flag for false).
  void Alias(const std::string& old, const char* field, bool negated = false) {
    parser_->Alias(old, (negated ? "no-" : "") + FlagOfField(prefix_, field));
  }

 private:
  void Record(const char* field) {
    parser_->SetField(FlagOfField(prefix_, field), struct_name_ + "." + field);
  }
  ArgParser* parser_;
  std::string struct_name_, prefix_;
};

// `o->field` registered under its own name.
#define COPLANAR_FIELD(flags, o, field, ...) \
  (flags).Add(#field, &(o)->field, __VA_ARGS__)

void AddDetectFlags(ArgParser* parser, DetectOptions* o);
void AddTrackerFlags(ArgParser* parser, TrackerOptions* o);
void AddLabelFlags(ArgParser* parser, LabelOptions* o);
// Pass 1: the three above and TrackVideoOptions' own fields (not markers
// and progress: --markers FILE and --quiet).
void AddTrackVideoFlags(ArgParser* parser, TrackVideoOptions* o);

void AddWindowFlags(ArgParser* parser, WindowOptions* o);
void AddGeneticFlags(ArgParser* parser, GeneticOptions* o);
void AddRefineFlags(ArgParser* parser, RefineOptions* o);
void AddClipModelFlags(ArgParser* parser, ClipModelOptions* o);
// The solver: SolveOptions' fields and the four above.
void AddSolveFlags(ArgParser* parser, SolveOptions* o);
void AddAnchorFlags(ArgParser* parser, AnchorOptions* o);

// Outputs (output_flags.cc): animation.mp4, report.html, the exports'
// low-pass filter.
void AddAnimationFlags(ArgParser* parser, AnimationOptions* o);
void AddReportFlags(ArgParser* parser, ReportOptions* o);
void AddFilterFlags(ArgParser* parser, ButterworthOptions* o);
// overlay.mp4's drawing, the videos' encoder, the world frame and the gait
// events.
void AddOverlayFlags(ArgParser* parser, OverlayOptions* o);
void AddVideoWriterFlags(ArgParser* parser, VideoWriterOptions* o);
void AddWorldFrameFlags(ArgParser* parser, WorldFrameOptions* o);
void AddGaitFlags(ArgParser* parser, GaitAnalysisOptions* o);

}  // namespace coplanar::cli
