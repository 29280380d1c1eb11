// coplanar batch: many clips, one `coplanar run` each, a batch.csv summary.
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "command.h"
#include "coplanar/core/error.h"
#include "coplanar/pipeline/batch.h"

namespace coplanar::cli {
namespace {

// Exit status when every clip was handled but some failed (2 stays "the
// batch's own input is bad", as for every command).
constexpr int kExitSomeClipsFailed = 3;

int RunBatchCommand(int argc, char** argv) {
  BatchOptions o;
  std::string shard = "0/1";
  // Flags after `--` go to every `coplanar run`; `-j N` is `--jobs N`.
  std::vector<std::string> own = {argv[0]};
  bool passthrough = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (passthrough) {
      o.run_args.push_back(arg);
    } else if (arg == "--") {
      passthrough = true;
    } else if (arg == "-j") {
      own.push_back("--jobs");
    } else if (arg.size() > 2 && arg.compare(0, 2, "-j") == 0 &&
               arg[2] != '-') {
      own.push_back("--jobs=" + arg.substr(2));
    } else {
      own.push_back(arg);
    }
  }
  std::vector<char*> own_argv;
  for (std::string& a : own) own_argv.push_back(a.data());

  ArgParser parser(
      "batch",
      "Runs `coplanar run` on many clips: one output folder per clip under "
      "--out, and --out/batch.csv with each clip's status, coverage, RMS px, "
      "warnings and error. A failed clip never stops the others; running the "
      "batch again skips the clips already done. --shard I/N runs a "
      "deterministic share of the clips (clip k when k % N == I), so Slurm "
      "job arrays or GNU parallel can spread a collection over machines "
      "sharing --out. Flags after `--` are passed to every `coplanar run` "
      "(e.g. -- --no-overlay --seed 2). Exit status: 0 every clip of this "
      "shard done, 3 some of them failed (listed in batch.csv), 2 bad input "
      "to the batch itself.");
  parser.AddPositionalList(
      "CLIPS", &o.inputs,
      "video files, or manifest CSVs with a `video` column and optional "
      "`camera`, `thigh_length` (metres) and `name` columns (paths relative "
      "to the manifest)");
  parser.AddOption("out", "DIR", &o.out_dir,
                   "output folder (created if absent)");
  parser.AddOption("camera", "FILE", &o.camera_path,
                   "camera file for clips without their own");
  parser.AddOption("jobs", "N", &o.jobs,
                   "clips run at once on this machine (-j N)");
  parser.AddOption("shard", "I/N", &shard,
                   "I/N: run only clip k with k % N == I (0 <= I < N)");
  parser.AddFlag("force", &o.force, "rerun clips already done");
  if (!parser.Parse(static_cast<int>(own_argv.size()), own_argv.data())) {
    return kExitOk;
  }
  ParseShard(shard, &o.shard_index, &o.shard_count);
  o.progress = !parser.quiet();  // -q: no line per clip on stderr

  const BatchResult r = RunBatch(o);
  const int done = static_cast<int>(r.rows.size()) - r.failed - r.pending;
  std::printf(
      "%d clips: %d done, %d failed, %d pending (other shards); this shard "
      "ran %d, skipped %d already done\nwrote %s\n",
      static_cast<int>(r.rows.size()), done, r.failed, r.pending, r.ran,
      r.skipped, r.csv_path.c_str());
  return r.failed_in_shard > 0 ? kExitSomeClipsFailed : kExitOk;
}

}  // namespace

COPLANAR_COMMAND("batch", "run many clips, one output folder each, batch.csv",
                 RunBatchCommand);

}  // namespace coplanar::cli
