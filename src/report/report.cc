#include "coplanar/report/report.h"

#include <filesystem>
#include <string>

#include "coplanar/core/error.h"
#include "coplanar/core/output_dir.h"
#include "report_data.h"
#include "svg.h"

namespace coplanar {
namespace fs = std::filesystem;
using report::HtmlEscape;

void ReportOptions::Check() const {
  if (thumbnails < 0 || thumbnails > 12) {
    ThrowBadOption("ReportOptions.thumbnails", thumbnails,
                   "must be in [0, 12]");
  }
  if (thumbnail_width < 64 || thumbnail_width > 1920) {
    ThrowBadOption("ReportOptions.thumbnail_width", thumbnail_width,
                   "must be in [64, 1920] pixels");
  }
  if (jpeg_quality < 1 || jpeg_quality > 100) {
    ThrowBadOption("ReportOptions.jpeg_quality", jpeg_quality,
                   "must be in [1, 100]");
  }
}

namespace {

const char* kCss = R"CSS(
:root{--fg:#1d232b;--muted:#5b6673;--card:#fff;--bg:#eef1f4;--line:#d5dbe1}
*{box-sizing:border-box}
body{margin:0;font:15px/1.45 system-ui,-apple-system,"Segoe UI",Roboto,sans-serif;color:var(--fg);background:var(--bg)}
header{background:#1d232b;color:#fff;padding:14px 18px}
header h1{margin:0;font-size:20px}
header p{margin:2px 0 0;color:#c9d1d9;font-size:13px;word-break:break-all}
main{max-width:1180px;margin:0 auto;padding:12px}
section{background:var(--card);border:1px solid var(--line);border-radius:8px;padding:12px 14px;margin:0 0 12px}
h2{font-size:16px;margin:0 0 8px}
.grid{display:grid;grid-template-columns:repeat(auto-fit,minmax(330px,1fr));gap:12px}
.kv{display:grid;grid-template-columns:max-content 1fr;gap:2px 12px;font-size:14px}
.kv dt{color:var(--muted)}.kv dd{margin:0;word-break:break-word}
.scroll{overflow-x:auto}
table{border-collapse:collapse;font-size:13px;width:100%}
th,td{border-bottom:1px solid var(--line);padding:3px 6px;text-align:right;white-space:nowrap}
th:first-child,td:first-child{text-align:left}
svg.plot{width:100%;height:auto;display:block}
svg .frame{fill:#fafbfc;stroke:#aab4be;stroke-width:1}
svg .grid{stroke:#e3e7eb;stroke-width:1}
svg .tk{font-size:11px;fill:#5b6673}
svg .al{font-size:12px;fill:#1d232b}
svg .lg{font-size:11px;fill:#1d232b}
.warn{background:#fff6e0;border-color:#e7c66b}
.warn li{margin:2px 0}
.stills{display:grid;grid-template-columns:repeat(auto-fit,minmax(240px,1fr));gap:10px}
figure{margin:0}figure img{width:100%;height:auto;border-radius:4px;display:block}
figcaption{font-size:13px;color:var(--muted)}
.key span{display:inline-block;width:12px;height:12px;border-radius:2px;margin:0 4px 0 10px;vertical-align:-1px}
.note{color:var(--muted);font-size:13px}
#selfcheck{display:none}
@media (max-width:600px){main{padding:6px}section{padding:10px 8px}
 svg .tk{font-size:17px}svg .al{font-size:19px}svg .lg{font-size:17px}
 .kv{grid-template-columns:1fr}.kv dt{margin-top:4px}}
)CSS";

// Records script errors and every plot's rendered size into the page, so a
// headless browser's --dump-dom shows whether everything drew.
const char* kCheckScript = R"JS(
window.__reportErrors = [];
window.addEventListener('error', function (e) {
  window.__reportErrors.push(String(e.message || e.type));
}, true);
window.addEventListener('load', function () {
  var out = {plots: [], stills: [], errors: window.__reportErrors};
  document.querySelectorAll('svg.plot').forEach(function (el) {
    var r = el.getBoundingClientRect();
    out.plots.push({id: el.id, w: Math.round(r.width), h: Math.round(r.height),
                    marks: el.querySelectorAll('path,rect,circle,line').length});
  });
  document.querySelectorAll('img.still').forEach(function (el) {
    out.stills.push({id: el.id, w: el.naturalWidth, h: el.naturalHeight});
  });
  var node = document.getElementById('selfcheck');
  node.textContent = JSON.stringify(out);
  node.setAttribute('data-done', '1');
});
)JS";

}  // namespace

ReportResult WriteReport(const std::string& dir, const std::string& out_path,
                         const ReportOptions& options) {
  options.Check();
  ReportResult result;
  const report::ReportData data =
      report::ReadReportData(dir, options, &result.notes);
  const std::string& input = data.input;

  // --- Page. ---
  std::string html;
  html +=
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n"
      "<meta name=\"viewport\" content=\"width=device-width, "
      "initial-scale=1\">\n<title>coplanar report: " +
      HtmlEscape(fs::path(input).filename().string()) + "</title>\n";
  html += "<script>" + std::string(kCheckScript) + "</script>\n";
  html += "<style>" + std::string(kCss) + "</style>\n</head><body>\n";
  html += "<header><h1>coplanar report</h1><p>" + HtmlEscape(input) +
          "</p></header>\n<main>\n";

  html += report::WarningsSection(data);
  html += report::InputSection(data);
  html += report::CoverageSection(data, &result.plots);
  html += report::WindowsSection(data);
  html += report::KneeSection(data, &result.plots);
  html += report::PathsSection(data, &result.plots);
  html += report::ReprojectionSection(data, &result.plots);
  html += report::StillsSection(data);
  for (const report::Still& s : data.stills) {
    result.still_frames.push_back(s.frame);
  }
  if (!result.notes.empty()) {
    html += "<section id=\"notes\"><h2>Not shown</h2><ul class=\"note\">";
    for (const std::string& n : result.notes) {
      html += "<li>" + HtmlEscape(n) + "</li>";
    }
    html += "</ul></section>\n";
  }
  html += "<pre id=\"selfcheck\"></pre>\n</main></body></html>\n";

  WriteTextFile(out_path, html);
  return result;
}

}  // namespace coplanar
