// coplanar report DIR: report.html for an existing result folder.
#include <cstdio>
#include <filesystem>

#include "command.h"
#include "coplanar/core/error.h"
#include "coplanar/core/output_dir.h"
#include "coplanar/report/report.h"
#include "result_folder.h"
#include "stage_flags.h"

namespace coplanar::cli {
namespace {

int RunReport(int argc, char** argv) {
  std::string dir, out;
  ReportOptions options;
  ArgParser p("report",
              "Write report.html for a result folder of `coplanar run` (or "
              "`coplanar solve`): one self-contained page with the input and "
              "camera, coverage, windows, knee flexion, 3D paths, reprojection "
              "error, overlay stills and warnings. Uses the folder's files "
              "only; nothing is fetched from the network.");
  p.AddPositional("DIR", &dir, "result folder (has summary.json)");
  p.AddOption("out", "FILE", &out, "output file (default DIR/report.html)");
  AddReportFlags(&p, &options);
  p.Alias("stills", "report-thumbnails");
  p.Alias("still-width", "report-thumbnail-width");
  if (!p.Parse(argc, argv)) return kExitOk;
  RequireResultFolder(dir);
  if (out.empty()) out = (std::filesystem::path(dir) / "report.html").string();
  AtomicFile file(out);
  const ReportResult result = WriteReport(dir, file.temp_path(), options);
  file.Commit();
  AddToFolderWhenInside(dir, out);  // a page written there belongs to it
  std::printf("%s: %d plots, %zu stills\n", out.c_str(), result.plots,
              result.still_frames.size());
  for (const std::string& note : result.notes) {
    std::printf("  not shown: %s\n", note.c_str());
  }
  return kExitOk;
}

}  // namespace

COPLANAR_COMMAND("report", "write report.html for an existing result folder",
                 RunReport);

}  // namespace coplanar::cli
