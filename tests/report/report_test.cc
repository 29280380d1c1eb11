#include "coplanar/report/report.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>

#include "coplanar/core/error.h"
#include "coplanar/core/trajectories.h"
#include "coplanar/io/json.h"
#include "pipeline/pipeline_test_util.h"
#include "test_util.h"

namespace coplanar {
namespace {
namespace fs = std::filesystem;

// One `coplanar run` result (with overlay.mp4) shared by the tests: a side
// view where the far leg is hidden behind the near one for a while.
const std::string& ResultDir() {
  static const std::string dir = [] {
    const testing::Clip& clip =
        testing::MakeClip("report", testing::DefaultScenario(0.0, 45));
    const std::string out = testing::ClipRoot() / "report-run";
    RunOptions o = testing::RunOptionsFor(clip, out);
    o.write_overlay = true;
    o.write_animation = false;
    o.animation.width = 320;
    o.animation.height = 180;
    Run(o);
    return out;
  }();
  return dir;
}

int Count(const std::string& text, const std::string& what) {
  int n = 0;
  for (size_t at = text.find(what); at != std::string::npos;
       at = text.find(what, at + what.size())) {
    ++n;
  }
  return n;
}

// The <svg> element with this id, up to its end tag.
std::string SvgById(const std::string& html, const std::string& id) {
  const size_t start = html.find("<svg class=\"plot\" id=\"" + id + "\"");
  if (start == std::string::npos) return "";
  return html.substr(start, html.find("</svg>", start) - start);
}

TEST(Report, RunWritesASelfContainedPageWithEveryPlot) {
  const std::string html = testing::ReadText(ResultDir() + "/report.html");
  ASSERT_FALSE(html.empty());
  for (const char* id :
       {"coverage-strip", "knee", "paths-side", "paths-top", "reprojection"}) {
    const std::string svg = SvgById(html, id);
    EXPECT_FALSE(svg.empty()) << id;
    EXPECT_NE(svg.find(std::string(id) == "coverage-strip" ? "<rect" : "<path"),
              std::string::npos)
        << id << " has no data";
  }
  // Nothing from the network: no external script, style, image or font.
  EXPECT_EQ(html.find("src=\"http"), std::string::npos);
  EXPECT_EQ(html.find("href=\"http"), std::string::npos);
  EXPECT_EQ(html.find("url(http"), std::string::npos);
  EXPECT_EQ(html.find("@import"), std::string::npos);
  // Stills are inline JPEGs (base64 of FF D8: "/9j/").
  EXPECT_GE(Count(html, "src=\"data:image/jpeg;base64,/9j/"), 2);
  // A phone gets a page scaled to its width.
  EXPECT_NE(html.find("name=\"viewport\""), std::string::npos);
  // Windows table lists every plane of planes.csv.
  const std::string planes = testing::ReadText(ResultDir() + "/planes.csv");
  const int windows = Count(planes, "\n") - 1;
  ASSERT_GT(windows, 0);
  const size_t table = html.find("id=\"windows\"");
  ASSERT_NE(table, std::string::npos);
  EXPECT_EQ(Count(html.substr(table, html.find("</table>", table) - table),
                  "<tr><td>"),
            windows);
  // summary.json lists the report among the outputs.
  EXPECT_NE(
      testing::ReadText(ResultDir() + "/summary.json").find("\"report.html\""),
      std::string::npos);
}

TEST(Report, ReportCommandRebuildsTheSamePageFromTheFolder) {
  testing::TempDir tmp("report");
  const std::string out = tmp / "again.html";
  const testing::CommandResult r =
      testing::RunCoplanar("report " + ResultDir() + " --out " + out);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(testing::ReadText(out),
            testing::ReadText(ResultDir() + "/report.html"));
  // A page added inside the result folder joins its manifest, so that a
  // later run may still replace the folder.
  const testing::CommandResult inside = testing::RunCoplanar(
      "report " + ResultDir() + " --out " + ResultDir() + "/again.html");
  ASSERT_EQ(inside.exit_code, 0) << inside.output;
  EXPECT_NE(
      testing::ReadText(ResultDir() + "/.coplanar-output").find("again.html\n"),
      std::string::npos);
}

TEST(Report, FolderWithoutSummaryIsExitTwoNamingIt) {
  testing::TempDir tmp("report");
  const testing::CommandResult r = testing::RunCoplanar("report " + tmp.str());
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("summary.json"), std::string::npos) << r.output;
  EXPECT_EQ(testing::CountEntries(tmp.str()), 0);  // nothing left behind
}

// Copies the result without overlay.mp4 (faster) for edits of its files.
std::string CopyResult(const testing::TempDir& tmp) {
  const std::string dir = tmp / "result";
  fs::create_directories(dir);
  for (const auto& e : fs::directory_iterator(ResultDir())) {
    if (e.path().extension() == ".mp4") continue;
    fs::copy(e.path(), fs::path(dir) / e.path().filename());
  }
  return dir;
}

TEST(Report, AnglesSdAndGaitCyclesAreDrawnWhenTheirColumnsExist) {
  testing::TempDir tmp("report");
  const std::string dir = CopyResult(tmp);
  // Before: no sd column, no cycles (a run writes both now: keep its
  // angles.csv's first five columns and drop its cycles.csv).
  {
    std::ifstream in(dir + "/angles.csv");
    std::string line, text;
    while (std::getline(in, line)) {
      size_t cut = 0;
      for (int k = 0; k < 5 && cut != std::string::npos; ++k) {
        cut = line.find(',', k == 0 ? 0 : cut + 1);
      }
      text += (cut == std::string::npos ? line : line.substr(0, cut)) + "\n";
    }
    testing::WriteText(dir + "/angles.csv", text);
    fs::remove(dir + "/cycles.csv");
  }
  ReportResult before = WriteReport(dir, tmp / "before.html");
  const std::string html_before = testing::ReadText(tmp / "before.html");
  EXPECT_EQ(SvgById(html_before, "knee").find("fill-opacity"),
            std::string::npos);
  EXPECT_TRUE(SvgById(html_before, "knee-cycles").empty());
  EXPECT_TRUE(before.still_frames.empty());  // no overlay.mp4 here
  // Add sd_deg and a filtered column to angles.csv, and a cycles.csv.
  {
    std::ifstream in(dir + "/angles.csv");
    std::string line, text;
    std::getline(in, line);
    text = line + ",sd_deg,knee_flexion_filtered_deg\n";
    while (std::getline(in, line)) text += line + ",2.5,NaN\n";
    testing::WriteText(dir + "/angles.csv", text);
    std::string cycles = "leg,cycle,percent,knee_flexion_deg\n";
    for (int c = 0; c < 3; ++c) {
      for (int p = 0; p <= 100; p += 2) {
        cycles += "right," + std::to_string(c) + "," + std::to_string(p) + "," +
                  std::to_string(30 + c + 25 * std::sin(p * 0.0628)) + "\n";
      }
    }
    testing::WriteText(dir + "/cycles.csv", cycles);
    // The gait module's aggregated form for the other leg.
    std::string aggregated =
        "leg,percent,knee_flexion_mean_deg,knee_flexion_sd_deg,cycles\n";
    for (int p = 0; p <= 100; ++p) {
      aggregated += "left," + std::to_string(p) + "," +
                    std::to_string(30 + 25 * std::sin(p * 0.0628)) + ",4,2\n";
    }
    testing::WriteText(dir + "/cycles-aggregated.csv", aggregated);
  }
  ReportResult after = WriteReport(dir, tmp / "after.html");
  const std::string html = testing::ReadText(tmp / "after.html");
  EXPECT_NE(SvgById(html, "knee").find("fill-opacity"), std::string::npos);
  const std::string cycles_svg = SvgById(html, "knee-cycles");
  ASSERT_FALSE(cycles_svg.empty());
  EXPECT_NE(cycles_svg.find("3 cycles"), std::string::npos);
  EXPECT_EQ(after.plots, before.plots + 1);
  fs::rename(dir + "/cycles-aggregated.csv", dir + "/cycles.csv");
  WriteReport(dir, tmp / "aggregated.html");
  const std::string aggregated_svg =
      SvgById(testing::ReadText(tmp / "aggregated.html"), "knee-cycles");
  EXPECT_NE(aggregated_svg.find("left (2 cycles)"), std::string::npos);
  EXPECT_NE(aggregated_svg.find("fill-opacity"), std::string::npos);
}

TEST(Report, PathsAreInTheFloorFrameWhenTheRunFoundOne) {
  testing::TempDir tmp("report-paths");
  const std::string dir = CopyResult(tmp);
  WriteReport(dir, tmp / "world.html");
  const std::string world =
      SvgById(testing::ReadText(tmp / "world.html"), "paths-side");
  ASSERT_FALSE(world.empty());
  EXPECT_NE(world.find("walking direction"), std::string::npos);
  EXPECT_NE(world.find("above the floor"), std::string::npos);
  // Without the world columns: the camera's axes.
  Trajectories3D t = ReadTrajectoriesCsv(dir + "/trajectories.csv");
  for (JointTrajectory& j : t.joints) j.world.clear();
  WriteTrajectoriesCsv(dir + "/trajectories.csv", t);
  WriteReport(dir, tmp / "camera.html");
  const std::string camera =
      SvgById(testing::ReadText(tmp / "camera.html"), "paths-side");
  EXPECT_NE(camera.find("camera right"), std::string::npos);
  EXPECT_EQ(camera.find("walking direction"), std::string::npos);
}

TEST(ReportOptions, BadFieldIsNamed) {
  ReportOptions o;
  o.jpeg_quality = 0;
  try {
    o.Check();
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("ReportOptions.jpeg_quality"),
              std::string::npos);
  }
}

// --- The page in a real browser (Debian's chromium, installed by
// scripts/setup). ---

std::string Chromium() {
  for (const char* name : {"chromium", "chromium-browser", "google-chrome"}) {
    const std::string which =
        std::string("command -v ") + name + " >/dev/null 2>&1";
    if (std::system(which.c_str()) == 0) return name;
  }
  return "";
}

// Runs headless chromium on `url` with `args`; stdout into `out`, stderr
// into `err`. Returns the exit status.
int RunChromium(const std::string& args, const std::string& url,
                const std::string& profile, const std::string& out,
                const std::string& err) {
  const std::string command =
      Chromium() +
      " --headless --no-sandbox --disable-gpu --disable-quic --no-first-run "
      "--disable-background-networking --disable-component-update "
      "--disable-sync --enable-logging=stderr --v=0 --user-data-dir=" +
      profile + " " + args + " '" + url + "' >" + out + " 2>" + err;
  return std::system(command.c_str());
}

TEST(ReportBrowser, EveryPlotRendersWithoutErrorsAndAScreenshotIsSaved) {
  ASSERT_FALSE(Chromium().empty())
      << "chromium not found: scripts/setup installs it";
  const std::string page = fs::absolute(ResultDir() + "/report.html").string();
  const std::string html = testing::ReadText(page);
  const int plots_in_page = Count(html, "<svg class=\"plot\"");
  const int stills_in_page = Count(html, "<img class=\"still\"");
  ASSERT_GT(plots_in_page, 0);
  testing::TempDir tmp("browser");
  const std::string url = "file://" + page;
  // A laptop-sized window; the page's own script writes what rendered.
  ASSERT_EQ(RunChromium("--window-size=1280,900 --dump-dom", url,
                        tmp / "profile-dom", tmp / "dom.html", tmp / "dom.err"),
            0)
      << testing::ReadText(tmp / "dom.err");
  const std::string dom = testing::ReadText(tmp / "dom.html");
  const std::regex selfcheck("<pre id=\"selfcheck\"[^>]*>([^<]*)</pre>");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(dom, m, selfcheck)) << dom.substr(0, 2000);
  const Json check = Json::Parse(m[1].str());
  const Json& plots = *check.Get("plots");
  ASSERT_EQ(static_cast<int>(plots.size()), plots_in_page);
  for (size_t i = 0; i < plots.size(); ++i) {
    const Json& p = plots.at(i);
    SCOPED_TRACE(p.Get("id")->string());
    EXPECT_GT(p.Get("w")->number(), 200);  // wide on a laptop
    EXPECT_GT(p.Get("h")->number(), 40);
    EXPECT_GT(p.Get("marks")->number(), 3);
  }
  const Json& stills = *check.Get("stills");
  ASSERT_EQ(static_cast<int>(stills.size()), stills_in_page);
  for (size_t i = 0; i < stills.size(); ++i) {
    EXPECT_GT(stills.at(i).Get("w")->number(), 0) << "a still did not decode";
  }
  EXPECT_EQ(check.Get("errors")->size(), 0u) << m[1].str();
  // No console message at all: the page logs nothing when it works.
  EXPECT_EQ(testing::ReadText(tmp / "dom.err").find(":CONSOLE("),
            std::string::npos)
      << testing::ReadText(tmp / "dom.err");

  // Screenshots for people to look at, in the build tree: a laptop and a
  // phone.
  for (const auto& [name, size] :
       {std::pair<std::string, std::string>{"report_laptop.png", "1280,2600"},
        {"report_phone.png", "390,2400"}}) {
    const std::string png = fs::absolute(name).string();
    fs::remove(png);
    EXPECT_EQ(
        RunChromium(
            "--hide-scrollbars --window-size=" + size + " --screenshot=" + png,
            url, tmp / ("profile-" + name), tmp / "shot.out", tmp / "shot.err"),
        0)
        << testing::ReadText(tmp / "shot.err");
    EXPECT_GT(fs::exists(png) ? fs::file_size(png) : 0, 20000u) << png;
    std::printf("[screenshot] %s\n", png.c_str());
  }
}

}  // namespace
}  // namespace coplanar
