// The clip model through `coplanar run` and through `coplanar solve` on the
// tracks that run wrote: the same trajectories; the same seed, the same
// files; and the spread of the accuracy over seeds.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "coplanar/io/eval.h"
#include "pipeline/pipeline_test_util.h"

namespace coplanar {
namespace {

std::string FileText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string RunArgs(const testing::Clip& clip, const std::string& out,
                    int seed) {
  return "run " + clip.video() + " --camera " + clip.camera() + " --markers " +
         clip.markers() + " --out " + out +
         " --clip-model --thigh-length 0.44 --no-overlay --no-report --quiet"
         " --seed " +
         std::to_string(seed);
}

const testing::Clip& Walk() {
  return testing::MakeClip("clip-model-walk", testing::DefaultScenario(20, 60));
}

TEST(ClipModelRun, RunAndSolveGiveTheSameTrajectories) {
  const testing::Clip& clip = Walk();
  testing::TempDir dir("clip-run-solve");
  const auto run = testing::RunCoplanar(RunArgs(clip, dir / "run", 1));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const auto solve = testing::RunCoplanar(
      "solve " + (dir / "run/tracks2d.csv") + " --camera " +
      (dir / "run/camera.yml") + " --out " + (dir / "solve") +
      " --clip-model --thigh-length 0.44 --seed 1 --quiet");
  ASSERT_EQ(solve.exit_code, 0) << solve.output;
  const Trajectories3D a = ReadTrajectoriesCsv(dir / "run/trajectories.csv");
  const Trajectories3D b = ReadTrajectoriesCsv(dir / "solve/trajectories.csv");
  ASSERT_EQ(a.joints.size(), b.joints.size());
  int points = 0;
  for (const JointTrajectory& x : a.joints) {
    const JointTrajectory* y = b.Find(x.leg, x.joint);
    ASSERT_TRUE(y) << x.leg << " " << x.joint;
    ASSERT_EQ(x.camera.size(), y->camera.size());
    for (size_t f = 0; f < x.camera.size(); ++f) {
      EXPECT_EQ(x.source[f], y->source[f]) << x.leg << x.joint << " " << f;
      for (int i = 0; i < 3; ++i) {
        const double p = x.camera[f][i], q = y->camera[f][i];
        EXPECT_TRUE((std::isnan(p) && std::isnan(q)) || p == q)
            << x.leg << " " << x.joint << " frame " << f << ": " << p << " vs "
            << q;
      }
      if (x.sd.size() == x.camera.size() && y->sd.size() == y->camera.size()) {
        const double p = x.sd[f], q = y->sd[f];
        EXPECT_TRUE((std::isnan(p) && std::isnan(q)) || p == q);
      }
      points += x.camera[f].allFinite();
    }
  }
  EXPECT_GT(points, 0);
}

// Same seed: byte-identical result files. Five seeds (the windows' genetic
// search): the model's accuracy spreads by at most 0.05 % / 0.05 deg per
// leg (measured: none; planar walk at 20 deg, 60 frames: right 0.17 % /
// 0.07 deg, left 1.45 % / 1.57 deg -- the far knee misses the planar
// 1-deg target that the windows meet, one reason the model is not the
// default yet).
TEST(ClipModelRun, SameSeedSameFilesAndSeedsAgree) {
  const testing::Clip& clip = Walk();
  testing::TempDir dir("clip-seeds");
  const auto first = testing::RunCoplanar(RunArgs(clip, dir / "a", 1));
  const auto again = testing::RunCoplanar(RunArgs(clip, dir / "b", 1));
  ASSERT_EQ(first.exit_code, 0) << first.output;
  ASSERT_EQ(again.exit_code, 0) << again.output;
  for (const char* file : {"trajectories.csv", "angles.csv", "planes.csv"}) {
    EXPECT_EQ(FileText(dir / (std::string("a/") + file)),
              FileText(dir / (std::string("b/") + file)))
        << file;
  }
  Trajectories3D truth = ReadTrajectoriesCsv(clip.truth());
  truth.unit = "m";
  // Per leg: the lowest and highest P-MPJPE and knee RMSE over the seeds.
  std::map<std::string, std::array<double, 4>> spread;
  for (int seed = 1; seed <= 5; ++seed) {
    const std::string out = dir / ("s" + std::to_string(seed));
    const auto run = testing::RunCoplanar(RunArgs(clip, out, seed));
    ASSERT_EQ(run.exit_code, 0) << run.output;
    const EvalResult r =
        Evaluate(truth, ReadTrajectoriesCsv(out + "/trajectories.csv"));
    for (const LegMetrics& m : r.legs) {
      std::printf("seed %d %-5s P-MPJPE %.3f %% knee %.3f deg cover %.1f %%\n",
                  seed, m.leg.c_str(), m.pmpjpe_pct_thigh, m.knee_rmse_deg,
                  m.coverage_pct);
      auto it =
          spread.try_emplace(m.leg, std::array<double, 4>{1e9, -1e9, 1e9, -1e9})
              .first;
      std::array<double, 4>& s = it->second;
      s[0] = std::min(s[0], m.pmpjpe_pct_thigh);
      s[1] = std::max(s[1], m.pmpjpe_pct_thigh);
      s[2] = std::min(s[2], m.knee_rmse_deg);
      s[3] = std::max(s[3], m.knee_rmse_deg);
      EXPECT_GE(m.coverage_pct, 95.0) << m.leg << " seed " << seed;
    }
  }
  ASSERT_EQ(spread.size(), 2u);
  for (const auto& [leg, s] : spread) {
    std::printf("%s over 5 seeds: P-MPJPE %.3f-%.3f %%, knee %.3f-%.3f deg\n",
                leg.c_str(), s[0], s[1], s[2], s[3]);
    EXPECT_LE(s[1] - s[0], 0.05) << leg;
    EXPECT_LE(s[3] - s[2], 0.05) << leg;
  }
}

}  // namespace
}  // namespace coplanar
