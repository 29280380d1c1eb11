#pragma once
// Labelled 2D marker tracks: the output of tracking and the input of the
// solver (`tracks2d.csv`: frame,time_s,leg,joint,u,v,status,sd_px).
#include <Eigen/Core>
#include <cmath>
#include <string>
#include <vector>

namespace coplanar {

enum class MarkerStatus { kDetected, kPredicted, kLost };
const char* ToString(MarkerStatus status);
// Throws std::invalid_argument on an unknown name.
MarkerStatus MarkerStatusFromString(const std::string& name);

// One marker (leg, joint) over all frames of the clip.
struct MarkerTrack {
  std::string leg;                     // "right", "left", ...
  std::string joint;                   // "waist", "knee", "ankle", ...
  std::vector<Eigen::Vector2d> pixel;  // distorted image pixels; NaN if lost
  std::vector<MarkerStatus> status;
  // Position sd of a detected row, pixels, per image axis (the detector's:
  // a whole marker's from its size and contrast, a partly covered one's
  // from its circle fit); NaN when unknown or not detected. May be shorter
  // than `pixel` (rows built without it): read it through Sd().
  std::vector<double> sd_px;
  double Sd(int row) const {
    return row >= 0 && row < static_cast<int>(sd_px.size()) ? sd_px[row] : NAN;
  }
  void SetSd(int row, double sd) {
    if (row >= static_cast<int>(sd_px.size())) sd_px.resize(row + 1, NAN);
    if (row >= 0) sd_px[row] = sd;
  }
};

struct Tracks2D {
  std::vector<int> frame;      // frame index of each row (usually 0..N-1)
  std::vector<double> time_s;  // presentation time of each frame, seconds
  std::vector<MarkerTrack> markers;
  double fps = 0.0;     // 0 when unknown
  int image_width = 0;  // 0 when unknown
  int image_height = 0;

  int num_frames() const { return static_cast<int>(frame.size()); }
  // nullptr when absent.
  const MarkerTrack* Find(const std::string& leg,
                          const std::string& joint) const;
  MarkerTrack* Find(const std::string& leg, const std::string& joint);
  // Legs in order of first appearance.
  std::vector<std::string> Legs() const;
  // Adds a frame to every marker (pixel NaN, status lost) and returns index.
  int AddFrame(int frame_index, double time_s);
  MarkerTrack& AddMarker(const std::string& leg, const std::string& joint);
};

// Reads `frame,leg,joint,u,v[,time_s,status,sd_px]`. Missing time_s: from
// `fps` when > 0, else frame index. Missing status: `detected` when u,v
// finite, else `lost`. Missing sd_px (older files): NaN. Throws InputError
// naming the file and line.
Tracks2D ReadTracksCsv(const std::string& path, double fps = 0.0);
void WriteTracksCsv(const std::string& path, const Tracks2D& tracks);
// Rounds times, pixels and sds to what WriteTracksCsv writes, so that
// solving these tracks and solving the file read back give the same
// result (`coplanar run` solves what it writes to tracks2d.csv).
void RoundAsWritten(Tracks2D* tracks);

}  // namespace coplanar
