#include "coplanar/core/tracks.h"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <stdexcept>

#include "coplanar/core/csv.h"
#include "coplanar/core/error.h"
#include "coplanar/core/output_dir.h"

namespace coplanar {

const char* ToString(MarkerStatus status) {
  switch (status) {
    case MarkerStatus::kDetected:
      return "detected";
    case MarkerStatus::kPredicted:
      return "predicted";
    case MarkerStatus::kLost:
      return "lost";
  }
  return "lost";
}

MarkerStatus MarkerStatusFromString(const std::string& name) {
  if (name == "detected") return MarkerStatus::kDetected;
  if (name == "predicted") return MarkerStatus::kPredicted;
  if (name == "lost") return MarkerStatus::kLost;
  throw std::invalid_argument("unknown marker status '" + name +
                              "' (detected|predicted|lost)");
}

const MarkerTrack* Tracks2D::Find(const std::string& leg,
                                  const std::string& joint) const {
  for (const MarkerTrack& m : markers) {
    if (m.leg == leg && m.joint == joint) return &m;
  }
  return nullptr;
}

MarkerTrack* Tracks2D::Find(const std::string& leg, const std::string& joint) {
  for (MarkerTrack& m : markers) {
    if (m.leg == leg && m.joint == joint) return &m;
  }
  return nullptr;
}

std::vector<std::string> Tracks2D::Legs() const {
  std::vector<std::string> legs;
  for (const MarkerTrack& m : markers) {
    bool seen = false;
    for (const auto& l : legs) seen = seen || l == m.leg;
    if (!seen) legs.push_back(m.leg);
  }
  return legs;
}

int Tracks2D::AddFrame(int frame_index, double time) {
  frame.push_back(frame_index);
  time_s.push_back(time);
  for (MarkerTrack& m : markers) {
    m.pixel.emplace_back(NAN, NAN);
    m.status.push_back(MarkerStatus::kLost);
    m.sd_px.resize(m.pixel.size(), NAN);
  }
  return num_frames() - 1;
}

MarkerTrack& Tracks2D::AddMarker(const std::string& leg,
                                 const std::string& joint) {
  MarkerTrack m;
  m.leg = leg;
  m.joint = joint;
  m.pixel.assign(frame.size(), Eigen::Vector2d(NAN, NAN));
  m.status.assign(frame.size(), MarkerStatus::kLost);
  m.sd_px.assign(frame.size(), NAN);
  markers.push_back(std::move(m));
  return markers.back();
}

Tracks2D ReadTracksCsv(const std::string& path, double fps) {
  CsvReader csv(path, {"frame", "leg", "joint", "u", "v"});
  const bool has_time = csv.Has("time_s");
  const bool has_status = csv.Has("status");
  const bool has_sd = csv.Has("sd_px");
  Tracks2D tracks;
  tracks.fps = fps;
  std::map<int, int> row_of_frame;
  struct Row {
    int frame;
    double time;
    std::string leg, joint;
    Eigen::Vector2d pixel;
    MarkerStatus status;
    double sd_px;
  };
  std::vector<Row> rows;
  while (csv.Next()) {
    Row row;
    row.frame = csv.Integer("frame");
    if (row.frame < 0) csv.Fail("negative frame index");
    row.leg = csv.Text("leg");
    row.joint = csv.Text("joint");
    if (row.leg.empty() || row.joint.empty()) csv.Fail("empty leg or joint");
    row.pixel = {csv.Number("u"), csv.Number("v")};
    const bool finite =
        std::isfinite(row.pixel.x()) && std::isfinite(row.pixel.y());
    if (has_status) {
      try {
        row.status = MarkerStatusFromString(csv.Text("status"));
      } catch (const std::invalid_argument& e) {
        csv.Fail(e.what());
      }
      if (row.status != MarkerStatus::kLost && !finite) {
        csv.Fail("u,v (" + Shown(csv.Text("u")) + ", " + Shown(csv.Text("v")) +
                 ") are not finite but status is '" + csv.Text("status") + "'");
      }
    } else {
      row.status = finite ? MarkerStatus::kDetected : MarkerStatus::kLost;
    }
    if (row.status == MarkerStatus::kLost) row.pixel = {NAN, NAN};
    row.sd_px = has_sd ? csv.Number("sd_px") : NAN;
    if (row.sd_px < 0) csv.Fail("negative sd_px");
    row.time = has_time ? csv.Number("time_s")
                        : (fps > 0 ? row.frame / fps : row.frame);
    rows.push_back(row);
  }
  if (rows.empty()) ThrowInputError(path, "no data rows");
  // Frames in increasing order; each frame's time from its first row.
  std::map<int, double> time_of_frame;
  for (const Row& row : rows) time_of_frame.emplace(row.frame, row.time);
  for (const auto& [frame, time] : time_of_frame) {
    row_of_frame[frame] = tracks.AddFrame(frame, time);
  }
  for (const Row& row : rows) {
    MarkerTrack* m = tracks.Find(row.leg, row.joint);
    if (!m) m = &tracks.AddMarker(row.leg, row.joint);
    const int i = row_of_frame[row.frame];
    m->pixel[i] = row.pixel;
    m->status[i] = row.status;
    m->sd_px[i] = row.sd_px;
  }
  return tracks;
}

void RoundAsWritten(Tracks2D* tracks) {
  auto round = [](double& value) {
    if (std::isfinite(value))
      value = std::strtod(CsvNumber(value).c_str(), nullptr);
  };
  for (double& t : tracks->time_s) round(t);
  for (MarkerTrack& m : tracks->markers) {
    for (Eigen::Vector2d& p : m.pixel) {
      round(p.x());
      round(p.y());
    }
    for (double& sd : m.sd_px) round(sd);
  }
}

void WriteTracksCsv(const std::string& path, const Tracks2D& tracks) {
  OutputFile out(path);
  out << "frame,time_s,leg,joint,u,v,status,sd_px\n";
  for (int i = 0; i < tracks.num_frames(); ++i) {
    for (const MarkerTrack& m : tracks.markers) {
      out << tracks.frame[i] << ',' << CsvNumber(tracks.time_s[i]) << ','
          << m.leg << ',' << m.joint << ',' << CsvNumber(m.pixel[i].x()) << ','
          << CsvNumber(m.pixel[i].y()) << ',' << ToString(m.status[i]) << ','
          << CsvNumber(m.Sd(i)) << '\n';
    }
  }
  out.Close();
}

}  // namespace coplanar
