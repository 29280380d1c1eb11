// trajectories.c3d holds what trajectories.trc and events.csv hold: the
// same markers, unit, rate, frame numbers, points and gaps, and the events.
#include "coplanar/analysis/c3d_export.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "analysis/gait_test_util.h"
#include "coplanar/analysis/exports.h"
#include "coplanar/core/csv.h"
#include "test_util.h"

namespace coplanar {
namespace {

constexpr double kFps = 50.0;

struct Written {
  C3dFile c3d;
  TrcFile trc;
  ExportResult result;
};

Written WriteAll(Trajectories3D t, const std::string& dir,
                 const ExportOptions& options) {
  Written w;
  w.result.filtered = t;
  w.result.frame.valid = true;  // points are in the world frame already
  w.result.gait = AnalyseGait(t, ComputeAngles(t), kFps);
  WriteExports(w.result, kFps, options,
               [&](const std::string& name) { return dir + "/" + name; });
  w.c3d = ReadC3dFile(dir + "/trajectories.c3d");
  if (options.write_trc) w.trc = ReadTrcFile(dir + "/trajectories.trc");
  return w;
}

TEST(TrajectoriesC3d, SameMarkersPointsGapsAndEventsAsTheTrcAndEventsCsv) {
  Trajectories3D t = testing::MakeHandGait(300, kFps);
  // Gaps: the last marker for a stretch, everything for one frame.
  for (int i = 100; i < 110; ++i) t.joints.back().world[i].setConstant(NAN);
  for (JointTrajectory& j : t.joints) j.world[7].setConstant(NAN);
  // The video's numbering: the trajectories start at frame 12.
  for (int& f : t.frame) f += 12;
  testing::TempDir dir("c3dexp");
  ExportOptions options;
  options.SetExports("trc,c3d,csv");
  options.trc.units = TrcUnits::kMillimetres;
  const Written w = WriteAll(t, dir.str(), options);
  const C3dFile& c = w.c3d;
  const TrcFile& trc = w.trc;
  EXPECT_EQ(c.labels, trc.markers);
  EXPECT_EQ(c.labels[0], "R.Waist");
  EXPECT_EQ(c.units, "mm");
  EXPECT_EQ(c.units, trc.units);
  EXPECT_DOUBLE_EQ(c.rate_hz, trc.data_rate);
  EXPECT_EQ(c.first_frame, trc.frame.front());  // 13
  EXPECT_EQ(c.first_frame, 13);
  ASSERT_EQ(c.num_frames(), static_cast<int>(trc.rows.size()));
  int gaps = 0;
  for (int f = 0; f < c.num_frames(); ++f) {
    for (size_t m = 0; m < c.labels.size(); ++m) {
      const Eigen::Vector3d& p = c.points[f][m];
      const double* q = &trc.rows[f][3 * m];
      ASSERT_EQ(p.allFinite(), std::isfinite(q[0])) << f << " " << m;
      if (!p.allFinite()) {
        ++gaps;
        continue;
      }
      for (int k = 0; k < 3; ++k)  // TRC: 6 digits, C3D: floats (7)
        ASSERT_NEAR(p[k], q[k], 1e-5 * std::max(1.0, std::abs(q[k])));
      // Millimetres in the world frame: y up, the waist above the floor.
      if (c.labels[m] == "R.Waist") {
        EXPECT_NEAR(p.y(), 850.0, 1e-3);
      }
    }
  }
  EXPECT_EQ(gaps, 10 + 6);
  // Events: events.csv's, with Vicon's labels and contexts, on the C3D's
  // clock (frame 1 at 0 s): time * rate + 1 is the TRC's Frame#.
  CsvReader events(dir / "events.csv", {"leg", "event", "frame", "time_s"});
  std::vector<std::vector<std::string>> rows;
  while (events.Next()) {
    rows.push_back(
        {events.Text("leg"), events.Text("event"), events.Text("frame")});
  }
  ASSERT_GE(rows.size(), 16u);
  ASSERT_EQ(c.events.size(), rows.size());
  for (size_t i = 0; i < rows.size(); ++i) {
    const C3dEvent& e = c.events[i];
    EXPECT_EQ(e.label,
              rows[i][1] == "heel_strike" ? "Foot Strike" : "Foot Off");
    EXPECT_EQ(e.context, rows[i][0] == "right" ? "Right" : "Left");
    EXPECT_EQ(static_cast<int>(std::lround(e.time_s * c.rate_hz)) + 1,
              std::stoi(rows[i][2]) + 1);
  }
}

TEST(TrajectoriesC3d, NoEventsAndNoFramesStillWriteReadableFiles) {
  testing::TempDir dir("c3dexp");
  ExportOptions options;
  options.SetExports("c3d");
  Written w = WriteAll(testing::MakeHandGait(20, kFps), dir.str(), options);
  EXPECT_TRUE(w.result.gait.events.empty());  // 0.4 s: no stride
  EXPECT_EQ(w.c3d.num_frames(), 20);
  EXPECT_TRUE(w.c3d.events.empty());
  Trajectories3D empty = testing::MakeHandGait(0, kFps);
  ExportResult r;
  r.filtered = empty;
  WriteExports(r, kFps, options,
               [&](const std::string& name) { return dir / name; });
  const C3dFile c = ReadC3dFile(dir / "trajectories.c3d");
  EXPECT_EQ(c.num_frames(), 0);
  EXPECT_EQ(c.labels.size(), 6u);
}

TEST(TrajectoriesC3d, ExportListNamesC3d) {
  ExportOptions o;
  EXPECT_TRUE(o.write_c3d);  // in the default 'all'
  o.SetExports("trc");
  EXPECT_FALSE(o.write_c3d);
  o.SetExports("c3d");
  EXPECT_TRUE(o.write_c3d);
  EXPECT_FALSE(o.write_trc);
}

}  // namespace
}  // namespace coplanar
