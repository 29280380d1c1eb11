#pragma once
// Pass 1 of the pipeline (docs/reference.md "Pipeline"): decode -> detect ->
// track
// -> label, streaming, one frame at a time. What `coplanar track` runs and
// what `coplanar run` reuses.
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "coplanar/core/markers.h"
#include "coplanar/core/tracks.h"
#include "coplanar/detect/detector.h"
#include "coplanar/label/labeller.h"
#include "coplanar/track/tracker.h"
#include "coplanar/video/video_reader.h"

namespace coplanar {

struct TrackVideoOptions {
  DetectOptions detect;
  TrackerOptions track;
  LabelOptions label;
  MarkerSet markers = MarkerSet::Default();
  // Search only windows around the tracker's predictions when every leg
  // has a marker in place (full frame otherwise). Much faster on large
  // frames; the result is the same unless clutter far from the legs
  // matters.
  bool search_windows = true;
  int decode_threads = 0;  // decoder threads; 0 = automatic
  // Read a video that ends early (see VideoReaderOptions) with a warning.
  bool allow_truncated = false;
  bool progress = true;  // progress line on stderr (also see SetQuiet)
  void Check() const;    // throws InputError naming the bad field
};

// Per-marker counts over the clip.
struct MarkerReport {
  std::string leg, joint;
  int detected = 0, predicted = 0, lost = 0;
  int first_detected = -1, last_detected = -1;  // frame rows; -1 = never
  // Runs of frames without a detection between two detections.
  int gaps = 0;
  int longest_gap = 0;  // frames
};

struct TrackReport {
  std::string video;
  int frames = 0;
  double fps = 0;
  int width = 0, height = 0;
  std::vector<MarkerReport> markers;
  std::vector<std::string> legs_found, legs_missing;
  // Per leg: flagged rows -> reason (see Labeller).
  std::map<std::string, std::map<int, std::string>> implausible;
  long dropped_predictions = 0;
  TrackerStats tracker;
  long full_frame_searches = 0;  // frames searched whole
  long window_searches = 0;      // frames searched in windows only
  double seconds_decode = 0, seconds_detect = 0, seconds_track = 0;
  // Mean fraction of a frame's pixels converted to BGR (the detector's
  // windows and blobs; 1 = every pixel, as when searching whole frames).
  double converted_fraction = 0;

  // Fills frames, markers (counts, gaps) from labelled tracks.
  void CountTracks(const Tracks2D& tracks);
  // A short human-readable report (a few lines per marker).
  std::string ToString() const;
};

struct TrackVideoResult {
  Tracks2D tracks;  // fps and image size filled
  TrackReport report;
  double seconds_decode = 0;  // decoding
  double seconds_detect = 0;
  double seconds_track = 0;       // tracking and labelling
  double converted_fraction = 0;  // see TrackReport
};

// Called after each frame is labelled with the frame and all rows so far.
// Rows up to TrackerOptions::history_frames back may still be revised
// (a leg acquired late is filled in backwards).
// `frame.bgr` holds the whole frame (converted for the callback).
using TrackFrameCallback =
    std::function<void(const VideoFrame& frame, const Tracks2D& tracks)>;

// Streams the video once. Throws InputError naming the file when it cannot
// be read, or when no markers of any leg's colour were found (naming each
// leg and its hue range); warns when only some legs were found.
TrackVideoResult TrackVideo(const std::string& video_path,
                            const TrackVideoOptions& options,
                            const TrackFrameCallback& on_frame = {});

// "leg 'right' (hue 45-75)" for the message above.
std::string DescribeLegColour(const LegMarkers& leg);

}  // namespace coplanar
