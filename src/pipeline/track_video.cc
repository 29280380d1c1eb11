#include "coplanar/pipeline/track_video.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <memory>
#include <sstream>

#include "coplanar/core/error.h"
#include "coplanar/core/progress.h"

namespace coplanar {
namespace {

using Clock = std::chrono::steady_clock;
double Seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

}  // namespace

void TrackVideoOptions::Check() const {
  detect.Check();
  track.Check();
  label.Check();
  markers.Check("marker set");
  if (decode_threads < 0 || decode_threads > 256) {
    ThrowBadOption("TrackVideoOptions.decode_threads", decode_threads,
                   "need 0 .. 256");
  }
}

std::string DescribeLegColour(const LegMarkers& leg) {
  std::ostringstream s;
  s << "leg '" << leg.name << "' (hue " << leg.colour.hue_min << "-"
    << leg.colour.hue_max << ")";
  return s.str();
}

void TrackReport::CountTracks(const Tracks2D& tracks) {
  frames = tracks.num_frames();
  markers.clear();
  for (const MarkerTrack& t : tracks.markers) {
    MarkerReport r;
    r.leg = t.leg;
    r.joint = t.joint;
    int run = 0;
    for (int f = 0; f < static_cast<int>(t.status.size()); ++f) {
      switch (t.status[f]) {
        case MarkerStatus::kDetected:
          ++r.detected;
          if (r.first_detected < 0) r.first_detected = f;
          if (r.last_detected >= 0 && run > 0) {
            ++r.gaps;
            r.longest_gap = std::max(r.longest_gap, run);
          }
          r.last_detected = f;
          run = 0;
          continue;
        case MarkerStatus::kPredicted:
          ++r.predicted;
          break;
        case MarkerStatus::kLost:
          ++r.lost;
          break;
      }
      ++run;
    }
    markers.push_back(r);
  }
}

std::string TrackReport::ToString() const {
  std::ostringstream s;
  s << "video: " << video << "\n";
  s << "frames: " << frames << " (" << width << "x" << height << ", "
    << std::fixed << std::setprecision(3) << fps << " fps)\n";
  s << "legs found:";
  for (const auto& l : legs_found) s << " " << l;
  if (legs_found.empty()) s << " none";
  if (!legs_missing.empty()) {
    s << "; not found:";
    for (const auto& l : legs_missing) s << " " << l;
  }
  s << "\n";
  s << "marker          detected  predicted  lost  gaps  longest gap\n";
  for (const MarkerReport& m : markers) {
    const std::string name = m.leg + "." + m.joint;
    s << std::left << std::setw(14) << name << std::right << std::setw(10)
      << m.detected << std::setw(11) << m.predicted << std::setw(6) << m.lost
      << std::setw(6) << m.gaps << std::setw(13) << m.longest_gap;
    if (frames > 0) {
      s << "   (" << std::setprecision(1) << 100.0 * m.detected / frames
        << "% detected)";
    }
    s << "\n";
  }
  for (const auto& [leg, rows] : implausible) {
    if (rows.empty()) continue;
    s << "implausible frames, leg " << leg << ": " << rows.size() << " (";
    int shown = 0;
    for (const auto& [row, reason] : rows) {
      if (shown++ == 5) {
        s << ", ...";
        break;
      }
      s << (shown > 1 ? ", " : "") << row << ": " << reason;
    }
    s << ")\n";
  }
  if (dropped_predictions > 0) {
    s << "predictions dropped (out of order): " << dropped_predictions << "\n";
  }
  s << "tracker: " << tracker.reacquired << " re-acquisitions, "
    << tracker.backfilled << " rows filled in at acquisition, "
    << tracker.refused_partial << " partly hidden blobs and "
    << tracker.refused_geometry << " blobs off the chain refused\n";
  s << "search: " << full_frame_searches << " full frames, " << window_searches
    << " in windows";
  if (converted_fraction > 0) {
    s << "; " << std::fixed << std::setprecision(1) << 100 * converted_fraction
      << " % of the pixels converted to BGR";
  }
  s << "\n";
  const double total = seconds_decode + seconds_detect + seconds_track;
  s << std::setprecision(2) << "time: decode " << seconds_decode
    << " s, detect " << seconds_detect << " s, track " << seconds_track << " s";
  if (total > 0 && frames > 0) {
    s << std::setprecision(1) << " (" << frames / total << " frames/s; detect+"
      << "track " << frames / std::max(1e-9, seconds_detect + seconds_track)
      << " frames/s)";
  }
  s << "\n";
  return s.str();
}

// Which legs were found (acquired, with detected rows); none is an input
// error that says what was seen, a missing one a warning.
void ReportLegsFound(const std::string& video_path, const MarkerSet& markers,
                     const MarkerTracker& tracker, int frames,
                     TrackReport* out) {
  TrackReport& report = *out;
  // A leg counts as found when it was acquired and has detected rows.
  std::vector<const LegMarkers*> missing;
  for (size_t l = 0; l < markers.legs.size(); ++l) {
    const LegMarkers& leg = markers.legs[l];
    int detected = 0;
    for (const MarkerReport& m : report.markers) {
      if (m.leg == leg.name) detected += m.detected;
    }
    if (tracker.LegFound(static_cast<int>(l)) && detected > 0) {
      report.legs_found.push_back(leg.name);
    } else {
      report.legs_missing.push_back(leg.name);
      missing.push_back(&leg);
    }
  }
  if (report.legs_found.empty()) {
    std::ostringstream s;
    s << "no markers found of ";
    for (size_t i = 0; i < missing.size(); ++i) {
      s << (i == 0                    ? ""
            : i + 1 == missing.size() ? " nor "
                                      : ", ")
        << DescribeLegColour(*missing[i]);
    }
    s << " in " << frames << " frames";
    long blobs = 0;
    for (long b : report.tracker.blobs_per_leg) blobs += b;
    if (blobs > 0) {
      s << " (" << blobs
        << " blob detections of these colours, but none formed a moving, "
           "rigid chain of a leg's markers)";
    }
    s << "; check the marker colours (--markers FILE)";
    ThrowInputError(video_path, s.str());
  }
  for (const LegMarkers* leg : missing) {
    Warn(video_path + ": no markers found of " + DescribeLegColour(*leg) +
         "; its rows are all 'lost'");
  }
}

TrackVideoResult TrackVideo(const std::string& video_path,
                            const TrackVideoOptions& options,
                            const TrackFrameCallback& on_frame) {
  options.Check();
  VideoReaderOptions reader_options;
  reader_options.threads = options.decode_threads;
  reader_options.allow_truncated = options.allow_truncated;
  // The detector converts only what it reads (its windows) to BGR.
  reader_options.bgr_on_demand = true;
  VideoReader reader(video_path, reader_options);
  MarkerDetector detector(options.markers, options.detect);
  MarkerTracker tracker(options.markers, options.track);
  Labeller labeller(options.markers, options.label);

  TrackVideoResult result;
  Tracks2D& tracks = result.tracks;
  tracks.fps = reader.fps();
  tracks.image_width = reader.width();
  tracks.image_height = reader.height();
  labeller.AddMarkers(&tracks);
  TrackReport& report = result.report;
  report.video = video_path;

  std::unique_ptr<Progress> progress;
  if (options.progress) {
    progress = std::make_unique<Progress>("track", reader.frame_count());
  }
  VideoFrame frame;
  std::vector<SearchWindow> windows;
  for (;;) {
    const auto t0 = Clock::now();
    if (!reader.Read(&frame)) break;
    const auto t1 = Clock::now();
    bool full = true;
    if (options.search_windows) {
      windows = tracker.SearchWindows(frame.pixels.width(),
                                      frame.pixels.height(), &full);
    }
    const std::vector<Detection> detections =
        detector.Detect(&frame.pixels, full ? nullptr : &windows);
    result.converted_fraction += frame.pixels.converted_fraction();
    (full ? report.full_frame_searches : report.window_searches)++;
    const auto t2 = Clock::now();
    const TrackerFrame& current = tracker.Update(detections);
    const int row = tracks.AddFrame(frame.index, frame.time_s);
    const int revised = tracker.first_revised_frame();
    if (revised >= 0) {
      for (int r = revised; r < row; ++r) {
        if (const TrackerFrame* past = tracker.Recent(r)) {
          labeller.Label(r, *past, &tracks);
        }
      }
    }
    labeller.Label(row, current, &tracks);
    const auto t3 = Clock::now();
    result.seconds_decode += Seconds(t0, t1);
    result.seconds_detect += Seconds(t1, t2);
    result.seconds_track += Seconds(t2, t3);
    if (tracks.image_width == 0) {
      tracks.image_width = frame.pixels.width();
      tracks.image_height = frame.pixels.height();
    }
    if (on_frame) {
      frame.bgr = frame.pixels.Bgr();  // the whole frame for the caller
      on_frame(frame, tracks);
      frame.bgr.release();
    }
    if (progress) progress->Update(row + 1);
  }
  // Joints back in the last frames, confirmed at the end (with backfill).
  tracker.Finish();
  if (tracker.first_revised_frame() >= 0) {
    for (int r = tracker.first_revised_frame(); r < tracks.num_frames(); ++r) {
      if (const TrackerFrame* past = tracker.Recent(r)) {
        labeller.Label(r, *past, &tracks);
      }
    }
  }
  if (progress) progress->Finish();
  if (tracks.num_frames() == 0) {
    ThrowInputError(video_path, "no frames could be decoded");
  }
  if (!(tracks.fps > 0) && tracks.num_frames() > 1) {
    const double span = tracks.time_s.back() - tracks.time_s.front();
    if (span > 0) tracks.fps = (tracks.num_frames() - 1) / span;
  }

  report.frames = tracks.num_frames();
  report.fps = tracks.fps;
  report.width = tracks.image_width;
  report.height = tracks.image_height;
  report.CountTracks(tracks);
  report.implausible = labeller.implausible();
  report.dropped_predictions = labeller.dropped_predictions();
  report.tracker = tracker.stats();
  report.seconds_decode = result.seconds_decode;
  report.seconds_detect = result.seconds_detect;
  report.seconds_track = result.seconds_track;
  if (report.frames > 0) result.converted_fraction /= report.frames;
  report.converted_fraction = result.converted_fraction;

  ReportLegsFound(video_path, options.markers, tracker, tracks.num_frames(),
                  &report);
  return result;
}

}  // namespace coplanar
