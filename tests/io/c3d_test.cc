#include "coplanar/io/c3d.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <sstream>

#include "coplanar/core/error.h"
#include "test_util.h"

namespace coplanar {
namespace {

std::string Mocap(const std::string& name) {
  return std::string(COPLANAR_TEST_DATA_DIR) + "/mocap/" + name;
}

int CountValid(const C3dFile& f, int marker) {
  int n = 0;
  for (const auto& row : f.points) n += row[marker].allFinite();
  return n;
}

double Degrees(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / M_PI;
}

// ------------------------------------------------------------ real files

TEST(ReadC3dFile, IntelFloatPlugInGaitFile) {
  const C3dFile f = ReadC3dFile(Mocap("btk_PiG_Motion3_FF.c3d"));
  EXPECT_EQ(f.processor, 84);
  EXPECT_TRUE(f.is_float);
  EXPECT_DOUBLE_EQ(f.rate_hz, 100.0);
  EXPECT_EQ(f.num_frames(), 293);
  EXPECT_EQ(f.first_frame, 725);
  EXPECT_EQ(f.units, "mm");
  EXPECT_EQ(f.analog_per_frame, 340);  // analog samples skipped per frame
  ASSERT_EQ(f.labels.size(), 97u);
  const char* markers[] = {"LASI", "RASI", "LPSI", "RPSI", "LTHI", "LKNE",
                           "LTIB", "LANK", "LHEE", "LTOE", "RTHI", "RKNE",
                           "RTIB", "RANK", "RHEE", "RTOE"};
  for (int i = 0; i < 16; ++i) {
    EXPECT_EQ(f.labels[i], markers[i]);
    EXPECT_EQ(CountValid(f, i), 293) << markers[i];  // no gaps in markers
  }
  EXPECT_EQ(f.labels[18], "LFEO");
  EXPECT_EQ(f.labels[96], "LHipMoment");
  // Gaps: unlabelled "*3" holds 2 frames, kinetics only during stance.
  EXPECT_EQ(CountValid(f, f.Find("*3")), 2);
  EXPECT_EQ(CountValid(f, f.Find("RAnklePower")), 152);
  EXPECT_EQ(f.Find("rkne"), f.Find("RKNE"));  // tolerant matching
  // Nexus's EVENT group: 3 foot strikes and 3 foot offs per side.
  ASSERT_EQ(f.events.size(), 12u);
  EXPECT_EQ(f.events[0].label, "Foot Strike");
  EXPECT_EQ(f.events[0].context, "Left");
  EXPECT_EQ(f.events[0].description, "The instant the heel strikes the ground");
  EXPECT_NEAR(f.events[0].time_s, 7.85, 1e-5);
  EXPECT_EQ(f.events[11].label, "Foot Off");
  EXPECT_EQ(f.events[11].context, "Right");
  EXPECT_NEAR(f.events[11].time_s, 10.14, 1e-5);
  // Every event lies within the trial (frames 725..1017 at 100 Hz).
  for (const C3dEvent& e : f.events) {
    EXPECT_GE(e.time_s * f.rate_hz, f.first_frame - 1);
    EXPECT_LE(e.time_s * f.rate_hz, f.first_frame + f.num_frames());
  }
}

TEST(ReadC3dFile, DecIntegerFileWithGapsAndAnalogs) {
  const C3dFile f = ReadC3dFile(Mocap("btk_c3dorg_sample09_PlugInC3D.c3d"));
  EXPECT_EQ(f.processor, 85);
  EXPECT_FALSE(f.is_float);
  EXPECT_NEAR(f.rate_hz, 60.0, 1e-6);
  EXPECT_EQ(f.num_frames(), 281);
  EXPECT_EQ(f.first_frame, 1);
  EXPECT_EQ(f.analog_per_frame, 720);
  ASSERT_EQ(f.labels.size(), 86u);
  EXPECT_EQ(f.labels[0], "RKNE");  // as BTK's tests list them
  EXPECT_EQ(f.labels[1], "RTOE");
  EXPECT_EQ(f.labels[2], "RTIB");
  EXPECT_EQ(f.labels[3], "RASI");
  EXPECT_EQ(f.labels[85], "RHipPower");
  // Gaps (residual < 0): the marker counts of this file.
  EXPECT_EQ(CountValid(f, f.Find("RKNE")), 254);
  EXPECT_EQ(CountValid(f, f.Find("RTHI")), 183);
  EXPECT_EQ(CountValid(f, f.Find("LTIB")), 147);
  ASSERT_EQ(f.events.size(), 8u);
  EXPECT_EQ(f.events[0].label, "Foot Strike");
  EXPECT_EQ(f.events[0].context, "Right");
  EXPECT_NEAR(f.events[0].time_s, 67.0 / 60.0, 1e-4);  // frame 67 at 60 Hz
  EXPECT_EQ(f.events[1].label, "Foot Off");
  EXPECT_EQ(f.events[1].context, "Left");
  // Integers times POINT:SCALE give millimetres: a shank is ~0.4-0.5 m.
  const int knee = f.Find("RKNE"), ankle = f.Find("RANK");
  for (const auto& row : f.points) {
    if (row[knee].allFinite() && row[ankle].allFinite()) {
      EXPECT_GT((row[knee] - row[ankle]).norm(), 350.0);
      EXPECT_LT((row[knee] - row[ankle]).norm(), 600.0);
    }
  }
}

// The Plug-in Gait file holds the knee three ways: the knee marker (LKNE),
// the knee joint centre Nexus computed from it (LFEO, with the femur's
// axes LFEA/LFEL/LFEP: LFEP is the hip centre) and the knee angles it
// computed (LKneeAnglesV, x = flexion). At several frames the marker must
// sit (knee width 102 mm + marker 14 mm) / 2 = 58 mm from the centre along
// the femur's lateral axis, and the flexion from the femur and tibia axes
// (in the femur's sagittal plane) must equal the stored angle: points read
// from 60 different offsets in each frame agree with each other.
TEST(ReadC3dFile, PlugInGaitKneeMarkerMatchesTheModelsKneeAtSeveralFrames) {
  const C3dFile f = ReadC3dFile(Mocap("btk_PiG_Motion3_FF.c3d"));
  int checked = 0;
  for (const std::string side : {"L", "R"}) {
    const int kne = f.Find(side + "KNE"), feo = f.Find(side + "FEO"),
              fea = f.Find(side + "FEA"), fel = f.Find(side + "FEL"),
              fep = f.Find(side + "FEP"), tio = f.Find(side + "TIO"),
              tip = f.Find(side + "TIP"), angles = f.Find(side + "KneeAnglesV");
    for (int i : {kne, feo, fea, fel, fep, tio, tip, angles}) ASSERT_GE(i, 0);
    const double lateral_sign = side == "L" ? 1.0 : -1.0;
    for (int frame = 0; frame < f.num_frames(); frame += 29) {
      const auto& p = f.points[frame];
      const Eigen::Vector3d lateral = (p[fel] - p[feo]).normalized();
      const Eigen::Vector3d anterior = (p[fea] - p[feo]).normalized();
      const Eigen::Vector3d marker = p[kne] - p[feo];
      EXPECT_NEAR(marker.norm(), 58.0, 0.01) << side << " frame " << frame;
      EXPECT_NEAR(lateral_sign * marker.dot(lateral), 58.0, 0.01);
      EXPECT_NEAR(marker.dot(anterior), 0.0, 0.01);
      // Thigh and shank long axes, projected on the femur's sagittal plane.
      Eigen::Vector3d thigh = p[feo] - p[fep], shank = p[tio] - p[tip];
      thigh -= thigh.dot(lateral) * lateral;
      shank -= shank.dot(lateral) * lateral;
      EXPECT_NEAR(Degrees(thigh, shank), std::abs(p[angles].x()), 0.02)
          << side << " frame " << frame;
      ++checked;
    }
  }
  EXPECT_EQ(checked, 22);
}

TEST(ReadC3dFile, BadFilesAreInputErrorsNamingTheFile) {
  testing::TempDir dir("c3d");
  const std::string good = Mocap("btk_PiG_Motion3_FF.c3d");
  std::ifstream in(good, std::ios::binary);
  std::stringstream bytes;
  bytes << in.rdbuf();
  const std::string real = bytes.str();
  std::string bad_key = real;
  bad_key[1] = 0x51;
  std::string bad_processor = real;
  bad_processor[512 + 3] = 90;
  testing::WriteText(dir / "short.c3d", "short");
  testing::WriteText(dir / "key.c3d", bad_key);
  testing::WriteText(dir / "proc.c3d", bad_processor);
  testing::WriteText(dir / "cut.c3d", real.substr(0, 1024 + 100));
  for (const std::string& p :
       {dir / "short.c3d", dir / "key.c3d", dir / "proc.c3d", dir / "cut.c3d",
        dir / "missing.c3d"}) {
    try {
      const C3dFile f = ReadC3dFile(p);
      // A cut file may keep its header and parameters: then no frames.
      EXPECT_EQ(p, dir / "cut.c3d");
      EXPECT_EQ(f.num_frames(), 0);
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(p + ": ", 0), 0u) << e.what();
    }
  }
}

// ------------------------------------------------------------ round trip

C3dFile MakeFile(int frames, int markers) {
  C3dFile c;
  c.rate_hz = 29.97;
  c.units = "m";
  c.first_frame = 5;
  for (int m = 0; m < markers; ++m) c.labels.push_back("M" + std::to_string(m));
  if (markers >= 2) c.labels[1] = "R.Knee";
  for (int f = 0; f < frames; ++f) {
    std::vector<Eigen::Vector3d> row;
    for (int m = 0; m < markers; ++m) {
      Eigen::Vector3d p(0.1 * f + m, std::sin(0.3 * f) - 0.25 * m,
                        -1.0 / (1 + f + m));
      // Gaps: the last marker every third frame, all markers at frame 2.
      if ((m == markers - 1 && f % 3 == 0) || f == 2) p.setConstant(NAN);
      row.push_back(p);
    }
    c.points.push_back(row);
  }
  return c;
}

void ExpectSame(const C3dFile& a, const C3dFile& b) {
  EXPECT_EQ(a.labels, b.labels);
  EXPECT_EQ(a.units, b.units);
  EXPECT_EQ(a.first_frame, b.first_frame);
  EXPECT_EQ(static_cast<float>(a.rate_hz), static_cast<float>(b.rate_hz));
  ASSERT_EQ(a.num_frames(), b.num_frames());
  for (int f = 0; f < a.num_frames(); ++f) {
    for (size_t m = 0; m < a.labels.size(); ++m) {
      const Eigen::Vector3d& p = a.points[f][m];
      const Eigen::Vector3d& q = b.points[f][m];
      ASSERT_EQ(p.allFinite(), q.allFinite()) << f << " " << m;
      if (!p.allFinite()) continue;
      for (int k = 0; k < 3; ++k)  // floats: exactly the float of the value
        ASSERT_EQ(static_cast<float>(p[k]), static_cast<float>(q[k]));
    }
  }
  ASSERT_EQ(a.events.size(), b.events.size());
  for (size_t i = 0; i < a.events.size(); ++i) {
    EXPECT_EQ(a.events[i].label, b.events[i].label);
    EXPECT_EQ(a.events[i].context, b.events[i].context);
    EXPECT_EQ(a.events[i].description, b.events[i].description);
    EXPECT_NEAR(a.events[i].time_s, b.events[i].time_s, 1e-5);
  }
}

TEST(WriteC3dFile, ReadsBackPointsGapsLabelsRateAndEvents) {
  testing::TempDir dir("c3d");
  C3dFile c = MakeFile(50, 6);
  c.events = {{"Foot Strike", "Right", "", 0.2},
              {"Foot Off", "Left", "", 1.234567},
              {"Foot Strike", "Left", "heel", 75.5}};  // past a minute
  WriteC3dFile(dir / "t.c3d", c);
  const C3dFile r = ReadC3dFile(dir / "t.c3d");
  EXPECT_EQ(r.processor, 84);
  EXPECT_TRUE(r.is_float);
  EXPECT_EQ(r.analog_per_frame, 0);
  ExpectSame(c, r);
  // Whole blocks, as the format lays it out, and nothing left behind.
  std::ifstream in(dir / "t.c3d", std::ios::binary | std::ios::ate);
  EXPECT_EQ(static_cast<long>(in.tellg()) % 512, 0);
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.str())) {
    (void)e;
    ++files;
  }
  EXPECT_EQ(files, 1);  // no temporary left
}

TEST(WriteC3dFile, ZeroEventsZeroFramesAndManyLabelsStayReadable) {
  testing::TempDir dir("c3d");
  for (const C3dFile& c :
       {MakeFile(10, 3), MakeFile(0, 6), MakeFile(0, 0), MakeFile(4, 300)}) {
    WriteC3dFile(dir / "t.c3d", c);
    const C3dFile r = ReadC3dFile(dir / "t.c3d");
    ExpectSame(c, r);
    EXPECT_TRUE(r.events.empty());
  }
}

TEST(WriteC3dFile, RefusesWhatC3dCannotHold) {
  testing::TempDir dir("c3d");
  C3dFile c = MakeFile(3, 2);
  c.labels[0] = std::string(300, 'x');
  EXPECT_THROW(WriteC3dFile(dir / "a.c3d", c), InputError);
  c = MakeFile(3, 2);
  c.points[1].pop_back();
  EXPECT_THROW(WriteC3dFile(dir / "b.c3d", c), InputError);
  c = MakeFile(3, 2);
  c.rate_hz = 0;
  EXPECT_THROW(WriteC3dFile(dir / "c.c3d", c), InputError);
  EXPECT_FALSE(std::filesystem::exists(dir / "a.c3d"));
}

}  // namespace
}  // namespace coplanar
