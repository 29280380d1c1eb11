#pragma once
// Labelled 2D marker tracks: the output of tracking and the input of the
// solver (`tracks2d.csv`: frame,time_s,leg,joint,u,v,status).
#include <Eigen/Core>
#include <string>
#include <vector>

namespace coplanar {

enum class MarkerStatus { kDetected, kPredicted, kLost };
const char* ToString(MarkerStatus status);
// Throws std::invalid_argument on an unknown name.
MarkerStatus MarkerStatusFromString(const std::string& name);

// One marker (leg, joint) over all frames of the clip.
struct MarkerTrack {
  std::string leg;    // "right", "left", ...
  std::string joint;  // "waist", "knee", "ankle", ...
  std::vector<Eigen::Vector2d> pixel;  // distorted image pixels; NaN if lost
  std::vector<MarkerStatus> status;
};

struct Tracks2D {
  std::vector<int> frame;      // frame index of each row (usually 0..N-1)
  std::vector<double> time_s;  // presentation time of each frame, seconds
  std::vector<MarkerTrack> markers;
  double fps = 0.0;            // 0 when unknown
  int image_width = 0;         // 0 when unknown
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

// Reads `frame,leg,joint,u,v[,time_s,status]`. Missing time_s: from `fps`
// when > 0, else frame index. Missing status: `detected` when u,v finite,
// else `lost`. Throws InputError naming the file and line.
Tracks2D ReadTracksCsv(const std::string& path, double fps = 0.0);
void WriteTracksCsv(const std::string& path, const Tracks2D& tracks);

}  // namespace coplanar
