#pragma once
// What report.html shows, read from a result folder (report_data.cc), and
// the page's sections drawn from it (report_sections.cc). Internal to the
// report module.
#include <array>
#include <map>
#include <string>
#include <vector>

#include "coplanar/core/camera.h"
#include "coplanar/core/markers.h"
#include "coplanar/core/tracks.h"
#include "coplanar/core/trajectories.h"
#include "coplanar/io/json.h"
#include "coplanar/report/report.h"

namespace coplanar::report {

// A CSV file of the contract as columns of text, so that columns other
// stages add (sd, sd_deg, filtered angles) are found by name.
struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  int Col(const std::string& name) const;  // -1 when absent
  double Num(size_t row, int col) const;   // NaN when absent or not a number
  const std::string& Text(size_t row, int col) const;  // "" when absent
};

// Empty table (no header) when the file is absent.
Table ReadTable(const std::string& path);

// A summary.json member by its path of keys: nullptr, NaN or "" when absent.
const Json* Path(const Json& j, std::initializer_list<const char*> keys);
double JNum(const Json& j, std::initializer_list<const char*> keys);
std::string JStr(const Json& j, std::initializer_list<const char*> keys);

// Per row of a leg: all its joints measured, some from the model, or not
// all of them reconstructed.
enum Coverage { kMeasured = 0, kModel = 1, kMissing = 2 };

// Runs of equal values: (first row, last row, value).
std::vector<std::array<int, 3>> Runs(const std::vector<int>& v);

struct LegData {
  std::string leg;
  std::string colour;
  std::vector<const JointTrajectory*> chain;              // top to bottom
  std::vector<int> coverage;                              // per row, Coverage
  std::vector<double> knee, knee_sd;                      // per row, degrees
  std::map<std::string, std::vector<double>> knee_other;  // extra columns
  std::vector<double> reprojection_px;  // per row, RMS over markers
};

struct Still {
  int frame = -1;
  std::string caption;
  std::string jpeg_base64;
};

// Everything the page draws. Rows are trajectories.csv's.
struct ReportData {
  std::string dir;
  Json summary;
  Trajectories3D traj;
  int num_rows = 0;
  std::map<int, int> row_of_frame;
  std::vector<double> frames;  // trajectories.csv's frame numbers
  std::string input, unit;     // summary.json's input path and units
  MarkerSet markers;
  std::vector<LegData> legs;
  bool have_knee_sd = false;
  Table planes;                                           // planes.csv
  std::map<std::string, std::vector<double>> window_rms;  // per leg, per row
  bool have_reprojection = false;
  std::vector<Still> stills;                 // with their JPEGs
  std::string File(const char* name) const;  // dir/name
};

// Reads `dir` (summary.json and trajectories.csv required; throws
// InputError naming the file) and picks and decodes the stills; what
// cannot be shown goes to `notes`.
ReportData ReadReportData(const std::string& dir, const ReportOptions& options,
                          std::vector<std::string>* notes);

// The page's sections, in page order; each empty when it has nothing to
// show. `plots` counts the SVG plots drawn.
std::string WarningsSection(const ReportData& d);
std::string InputSection(const ReportData& d);
std::string CoverageSection(const ReportData& d, int* plots);
std::string WindowsSection(const ReportData& d);
std::string KneeSection(const ReportData& d, int* plots);
std::string PathsSection(const ReportData& d, int* plots);
std::string ReprojectionSection(const ReportData& d, int* plots);
std::string StillsSection(const ReportData& d);

}  // namespace coplanar::report
