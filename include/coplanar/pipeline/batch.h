#pragma once
// `coplanar batch`: many clips, one `coplanar run` each, one output folder
// per clip and a batch.csv summary. Spreading a collection over machines is
// left to the schedulers people already have (Slurm job arrays, GNU
// parallel): --shard I/N takes a deterministic share of the clip list, and
// every shard writing into the same --out (a shared file system) fills in
// the same batch.csv. There is no scheduler here, only a local pool of at
// most `jobs` child processes.
//
// Each clip runs as a child process (`coplanar run ... --out OUT/NAME`), so
// a clip that fails, or crashes, never stops the others; its error line and
// log are kept under OUT/.batch/. A clip whose OUT/NAME/summary.json exists
// is done and is skipped when the batch runs again (`force` redoes it).
#include <string>
#include <vector>

namespace coplanar {

// One clip to run. From a manifest CSV row (`video` required; `camera`,
// `thigh_length` in metres and `name` optional; relative paths are
// relative to the manifest's folder) or from a video given directly.
struct BatchClip {
  std::string name;           // output sub-folder; unique within the batch
  std::string video;          // path of the video
  std::string camera;         // camera file; empty = BatchOptions::camera_path
  double thigh_length_m = 0;  // > 0: passed as --thigh-length
};

struct BatchOptions {
  // Manifest CSV files (name ends in .csv) and video files, in order.
  std::vector<std::string> inputs;
  std::string out_dir;      // one sub-folder per clip, batch.csv, .batch/
  std::string camera_path;  // camera for clips without their own
  int jobs = 1;             // clips run at once on this machine, 1..256
  int shard_index = 0;      // --shard I/N: this process runs clip k when
  int shard_count = 1;      //   k % N == I (I in 0..N-1, k in list order)
  bool force = false;       // rerun clips already done
  bool progress = true;     // one line per clip on stderr
  // Flags added to every `coplanar run` (e.g. --no-overlay, --seed 3).
  std::vector<std::string> run_args;
  // The binary to run clips with: this one by default.
  std::string coplanar_exe = "/proc/self/exe";
  void Check() const;  // throws InputError naming the bad flag
};

// One row of batch.csv.
struct BatchRow {
  std::string clip;
  std::string video;
  // done | failed | pending (not yet run by any shard).
  std::string status;
  int exit_code = -1;                // of `coplanar run`; -1 if not run
  double seconds = 0;                // wall-clock of the clip's run
  int frames = 0;                    // frames in the video (summary.json)
  double min_leg_coverage_pct = 0;   // worst leg: frames reconstructed, %
  double max_leg_median_rms_px = 0;  // worst leg's median reprojection RMS
  int warnings = 0;                  // warnings in summary.json
  std::string error;                 // the run's error line when failed
};

struct BatchResult {
  std::vector<BatchRow> rows;  // every clip of the batch, all shards
  int ran = 0;                 // clips this process ran
  int skipped = 0;             // clips of this shard already done
  int failed = 0;              // clips of the batch whose status is failed
  int failed_in_shard = 0;     // of them, clips of this shard
  int pending = 0;             // clips no shard has finished yet
  std::string csv_path;        // OUT/batch.csv
};

// Reads the inputs into the batch's clip list, names unique in list order
// (the video's file stem, then _2, _3 ...). Throws InputError naming the
// manifest and line on a bad row.
std::vector<BatchClip> ReadBatchClips(const std::vector<std::string>& inputs);

// The clips of shard `index` of `count` (k % count == index).
std::vector<BatchClip> ShardOf(const std::vector<BatchClip>& clips, int index,
                               int count);

// Runs this shard's clips, then rewrites OUT/batch.csv from the state of
// every clip (under a lock, so shards sharing OUT do not mix their writes).
BatchResult RunBatch(const BatchOptions& options);

// Parses "I/N" (0 <= I < N); throws InputError naming --shard.
void ParseShard(const std::string& text, int* index, int* count);

}  // namespace coplanar
