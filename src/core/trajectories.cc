#include "coplanar/core/trajectories.h"

#include <cmath>
#include <fstream>
#include <map>

#include "coplanar/core/csv.h"
#include "coplanar/core/error.h"
#include "coplanar/core/output_dir.h"

namespace coplanar {

const char* ToString(PointSource source) {
  switch (source) {
    case PointSource::kMeasured:
      return "measured";
    case PointSource::kModel:
      return "model";
    case PointSource::kMissing:
      return "missing";
  }
  return "missing";
}

const JointTrajectory* Trajectories3D::Find(const std::string& leg,
                                            const std::string& joint) const {
  for (const auto& j : joints) {
    if (j.leg == leg && j.joint == joint) return &j;
  }
  return nullptr;
}

JointTrajectory* Trajectories3D::Find(const std::string& leg,
                                      const std::string& joint) {
  for (auto& j : joints) {
    if (j.leg == leg && j.joint == joint) return &j;
  }
  return nullptr;
}

JointTrajectory& Trajectories3D::Add(const std::string& leg,
                                     const std::string& joint) {
  JointTrajectory j;
  j.leg = leg;
  j.joint = joint;
  j.camera.assign(frame.size(), Eigen::Vector3d::Constant(NAN));
  j.window.assign(frame.size(), -1);
  j.source.assign(frame.size(), PointSource::kMissing);
  joints.push_back(std::move(j));
  return joints.back();
}

std::vector<std::string> Trajectories3D::Legs() const {
  std::vector<std::string> legs;
  for (const auto& j : joints) {
    bool seen = false;
    for (const auto& l : legs) seen = seen || l == j.leg;
    if (!seen) legs.push_back(j.leg);
  }
  return legs;
}

void WriteTrajectoriesCsv(const std::string& path, const Trajectories3D& t) {
  OutputFile out(path);
  out << "frame,time_s,leg,joint,x,y,z,window,source,wx,wy,wz,sd\n";
  const Eigen::Vector3d none = Eigen::Vector3d::Constant(NAN);
  for (int i = 0; i < t.num_frames(); ++i) {
    for (const auto& j : t.joints) {
      const Eigen::Vector3d& p = j.camera[i];
      out << t.frame[i] << ',' << CsvNumber(t.time_s[i]) << ',' << j.leg << ','
          << j.joint << ',' << CsvNumber(p.x()) << ',' << CsvNumber(p.y())
          << ',' << CsvNumber(p.z()) << ',' << j.window[i] << ','
          << ToString(j.source[i]);
      const Eigen::Vector3d& w = j.world.empty() ? none : j.world[i];
      out << ',' << CsvNumber(w.x()) << ',' << CsvNumber(w.y()) << ','
          << CsvNumber(w.z()) << ','
          << CsvNumber(i < int(j.sd.size()) ? j.sd[i] : NAN) << '\n';
    }
  }
  out.Close();
}

Trajectories3D ReadTrajectoriesCsv(const std::string& path) {
  CsvReader csv(path, {"frame", "leg", "joint", "x", "y", "z"});
  const bool has_time = csv.Has("time_s");
  const bool has_window = csv.Has("window");
  const bool has_visible = csv.Has("visible");
  const bool has_source = csv.Has("source");
  const bool has_world = csv.Has("wx") && csv.Has("wy") && csv.Has("wz");
  const bool has_sd = csv.Has("sd");
  struct Row {
    int frame;
    double time;
    std::string leg, joint;
    Eigen::Vector3d p, w;
    int window;
    PointSource source;
    double sd;
  };
  std::vector<Row> rows;
  std::map<int, double> time_of_frame;
  while (csv.Next()) {
    Row r;
    r.frame = csv.Integer("frame");
    r.time = has_time ? csv.Number("time_s") : r.frame;
    r.leg = csv.Text("leg");
    r.joint = csv.Text("joint");
    r.p = {csv.Number("x"), csv.Number("y"), csv.Number("z")};
    r.w = has_world ? Eigen::Vector3d(csv.Number("wx"), csv.Number("wy"),
                                      csv.Number("wz"))
                    : Eigen::Vector3d(Eigen::Vector3d::Constant(NAN));
    r.window = has_window ? csv.Integer("window") : -1;
    r.sd = has_sd ? csv.Number("sd") : NAN;
    const bool finite = r.p.allFinite();
    r.source = finite ? PointSource::kMeasured : PointSource::kMissing;
    if (has_source && finite && csv.Text("source") == "model") {
      r.source = PointSource::kModel;
    }
    if (has_visible && finite && csv.Integer("visible") == 0) {
      r.source = PointSource::kModel;
    }
    time_of_frame.emplace(r.frame, r.time);
    rows.push_back(r);
  }
  if (rows.empty()) ThrowInputError(path, "no data rows");
  Trajectories3D t;
  std::map<int, int> index_of_frame;
  for (const auto& [frame, time] : time_of_frame) {
    index_of_frame[frame] = static_cast<int>(t.frame.size());
    t.frame.push_back(frame);
    t.time_s.push_back(time);
  }
  for (const Row& r : rows) {
    JointTrajectory* j = t.Find(r.leg, r.joint);
    if (!j) j = &t.Add(r.leg, r.joint);
    const int i = index_of_frame[r.frame];
    j->camera[i] = r.p;
    j->window[i] = r.window;
    j->source[i] = r.source;
    if (has_world) {
      j->world.resize(t.num_frames(), Eigen::Vector3d::Constant(NAN));
      j->world[i] = r.w;
    }
    if (has_sd) {
      j->sd.resize(t.frame.size(), NAN);
      j->sd[i] = r.sd;
    }
  }
  return t;
}

}  // namespace coplanar
