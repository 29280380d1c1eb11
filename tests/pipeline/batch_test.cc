// `coplanar batch`: one result folder per clip, failed clips listed and not
// stopping the others, reruns skip what is done, and shards (run here with
// GNU parallel, as a user spreads them over machines) add up to the
// unsharded batch with no clip run twice.
#include "coplanar/pipeline/batch.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>

#include "coplanar/core/csv.h"
#include "coplanar/core/error.h"
#include "pipeline/pipeline_test_util.h"

namespace coplanar {
namespace {

namespace fs = std::filesystem;

// batch.csv as rows keyed by clip, without the wall-clock column.
std::map<std::string, std::string> BatchRows(const std::string& path) {
  std::map<std::string, std::string> rows;
  CsvReader csv(path, {"clip", "video", "status", "exit_code", "seconds",
                       "frames", "min_leg_coverage_pct",
                       "max_leg_median_rms_px", "warnings", "error"});
  while (csv.Next()) {
    std::string row;
    for (const char* column :
         {"video", "status", "exit_code", "frames", "min_leg_coverage_pct",
          "max_leg_median_rms_px", "warnings", "error"}) {
      row += csv.Text(column) + "|";
    }
    EXPECT_TRUE(rows.emplace(csv.Text("clip"), row).second)
        << "clip listed twice: " << csv.Text("clip");
  }
  return rows;
}

int CountStatus(const std::map<std::string, std::string>& rows,
                const std::string& status) {
  return static_cast<int>(std::count_if(rows.begin(), rows.end(), [&](auto& r) {
    return r.second.find("|" + status + "|") != std::string::npos;
  }));
}

// A 12-clip manifest: two short synth clips five times each (folder names
// from their folders), a file that is not a video and a missing one.
struct Batch {
  testing::TempDir dir{"batch"};
  std::string manifest;
  Batch() {
    for (const int direction : {0, 20}) {
      SynthOptions o = testing::DefaultScenario(direction, 24);
      o.width = 640;
      o.height = 360;
      testing::MakeClip("batch-" + std::to_string(direction), o);
    }
    const std::string a = testing::ClipRoot() / "batch-0";
    const std::string b = testing::ClipRoot() / "batch-20";
    testing::WriteText(dir / "broken.mp4", "not a video\n");
    std::string text = "video,camera,thigh_length\n";
    for (int i = 0; i < 5; ++i) {
      text += a + "/clip.mp4," + a + "/camera.yml,0.44\n";
      text += b + "/clip.mp4," + b + "/camera.yml,\n";
    }
    text += "broken.mp4," + a + "/camera.yml,\n";
    text += "missing.mp4," + a + "/camera.yml,\n";
    manifest = dir / "manifest.csv";
    testing::WriteText(manifest, text);
  }
};

TEST(BatchCommand, RunsEveryClipListsFailuresAndSkipsDoneClipsOnRerun) {
  Batch batch;
  const std::string out = batch.dir / "out";
  const auto first = testing::RunCoplanar(
      "batch " + batch.manifest + " --out " + out + " -j 2 -- --no-overlay");
  EXPECT_EQ(first.exit_code, 3) << first.output;  // some clips failed
  const auto rows = BatchRows(out + "/batch.csv");
  ASSERT_EQ(rows.size(), 12u);
  EXPECT_EQ(CountStatus(rows, "done"), 10);
  EXPECT_EQ(CountStatus(rows, "failed"), 2);
  ASSERT_TRUE(rows.count("broken") && rows.count("missing"));
  EXPECT_NE(rows.at("broken").find("broken.mp4: not a video"),
            std::string::npos)
      << rows.at("broken");
  EXPECT_NE(rows.at("missing").find("missing.mp4"), std::string::npos);
  for (const auto& [clip, row] : rows) {
    if (row.find("|done|") == std::string::npos) continue;
    EXPECT_TRUE(fs::exists(out + "/" + clip + "/trajectories.csv")) << clip;
    EXPECT_FALSE(fs::exists(out + "/" + clip + "/overlay.mp4"))
        << "flags after -- reach every run";
  }
  EXPECT_TRUE(rows.count("batch-0_clip_5") && rows.count("batch-20_clip"));

  const auto again = testing::RunCoplanar("batch " + batch.manifest +
                                          " --out " + out + " -- --no-overlay");
  EXPECT_EQ(again.exit_code, 3);
  EXPECT_NE(again.output.find("ran 2, skipped 10 already done"),
            std::string::npos)
      << again.output;
  EXPECT_EQ(BatchRows(out + "/batch.csv"), rows);
}

TEST(BatchCommand, ShardsUnderGnuParallelAddUpToTheWholeBatch) {
  Batch batch;
  const std::string whole = batch.dir / "whole";
  const std::string sharded = batch.dir / "sharded";
  testing::RunCoplanar("batch " + batch.manifest + " --out " + whole +
                       " --quiet -- --no-overlay");
  // Three shards at once into one folder, as three machines sharing it.
  const std::string command = "parallel --will-cite " +
                              std::string(COPLANAR_BINARY) + " batch " +
                              batch.manifest + " --out " + sharded +
                              " --shard {}/3 -- --no-overlay ::: 0 1 2 > " +
                              (batch.dir / "shards.log") + " 2>&1";
  const int status = std::system(command.c_str());
  EXPECT_NE(status, 0);  // the shards holding the broken clips say so
  EXPECT_EQ(BatchRows(sharded + "/batch.csv"), BatchRows(whole + "/batch.csv"));
  // Every clip was run by exactly one shard: one "done"/"failed" line each.
  const std::string log = testing::ReadText(batch.dir / "shards.log");
  std::multiset<std::string> ran;
  std::istringstream lines(log);
  std::string line;
  while (std::getline(lines, line)) {
    const size_t colon = line.find(": ");
    if (colon == std::string::npos) continue;
    const std::string rest = line.substr(colon + 2);
    if (rest.rfind("done (", 0) == 0 || rest.rfind("failed (", 0) == 0) {
      ran.insert(line.substr(0, colon));
    }
  }
  EXPECT_EQ(ran.size(), 12u) << log;
  EXPECT_EQ(std::set<std::string>(ran.begin(), ran.end()).size(), 12u) << log;
}

TEST(BatchCommand, BadShardIsAOneLineErrorNamingTheFlag) {
  Batch batch;
  for (const char* shard : {"3/3", "1", "-1/2", "a/b"}) {
    const auto r =
        testing::RunCoplanar("batch " + batch.manifest + " --out " +
                             (batch.dir / "x") + " --shard " + shard);
    EXPECT_EQ(r.exit_code, 2) << shard;
    EXPECT_NE(r.output.find("--shard"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(batch.dir / "x")) << "nothing written on bad input";
  }
}

TEST(BatchClips, NamesAreUniqueAndShardsPartitionTheList) {
  testing::TempDir dir("batch-names");
  fs::create_directories(dir / "cam1");
  fs::create_directories(dir / "cam2");
  for (const char* f : {"cam1/walk.mp4", "cam2/walk.mp4", "run.mp4"}) {
    testing::WriteText(dir / f, "x");
  }
  testing::WriteText(dir / "m.csv",
                     "video,name\ncam1/walk.mp4,\ncam2/walk.mp4,\nrun.mp4,\n"
                     "run.mp4,\nrun.mp4,trial 7\n");
  const std::vector<BatchClip> clips = ReadBatchClips({dir / "m.csv"});
  std::vector<std::string> names;
  for (const BatchClip& c : clips) names.push_back(c.name);
  EXPECT_EQ(names, (std::vector<std::string>{"cam1_walk", "cam2_walk", "run",
                                             "run_2", "trial_7"}));
  EXPECT_EQ(clips[0].video, dir / "cam1/walk.mp4")
      << "relative to the manifest";
  std::multiset<std::string> union_of_shards;
  for (int i = 0; i < 3; ++i) {
    for (const BatchClip& c : ShardOf(clips, i, 3))
      union_of_shards.insert(c.name);
  }
  EXPECT_EQ(union_of_shards,
            std::multiset<std::string>(names.begin(), names.end()));
  testing::WriteText(dir / "bad.csv", "video,thigh_length\nrun.mp4,-3\n");
  EXPECT_THROW(ReadBatchClips({dir / "bad.csv"}), InputError);
}

}  // namespace
}  // namespace coplanar
