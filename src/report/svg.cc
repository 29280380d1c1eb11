#include "svg.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace coplanar::report {

std::string HtmlEscape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string Fmt(double value, int digits) {
  if (!std::isfinite(value)) return "&ndash;";
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*g", digits, value);
  return buf;
}

void Range::Include(double v) {
  if (!std::isfinite(v)) return;
  if (!std::isfinite(lo) || !std::isfinite(hi)) {
    lo = hi = v;
    return;
  }
  lo = std::min(lo, v);
  hi = std::max(hi, v);
}

Range RangeOf(const std::vector<double>& values) {
  Range r;
  for (double v : values) r.Include(v);
  return r;
}

namespace {

// A one-decimal coordinate: enough for a 720-unit view box.
std::string C(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.1f", v);
  return buf;
}

// Tick positions at 1, 2 or 5 times a power of ten, about `count` of them.
std::vector<double> NiceTicks(double lo, double hi, int count) {
  std::vector<double> ticks;
  if (!(hi > lo)) return ticks;
  const double raw = (hi - lo) / count;
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    step = m * mag;
    if (step >= raw) break;
  }
  for (double t = std::ceil(lo / step) * step; t <= hi + 1e-9 * step;
       t += step) {
    ticks.push_back(std::abs(t) < 1e-12 * step ? 0.0 : t);
  }
  return ticks;
}

constexpr double kLeft = 52, kRight = 12, kTop = 14, kBottom = 34;

}  // namespace

std::string PathData(const std::vector<double>& px,
                     const std::vector<double>& py) {
  std::string d;
  bool pen_down = false;
  for (size_t i = 0; i < px.size() && i < py.size(); ++i) {
    if (!std::isfinite(px[i]) || !std::isfinite(py[i])) {
      pen_down = false;
      continue;
    }
    d += pen_down ? "L" : "M";
    d += C(px[i]) + " " + C(py[i]);
    pen_down = true;
  }
  return d;
}

SvgChart::SvgChart(std::string id, std::string aria_label, Range x, Range y,
                   std::string x_label, std::string y_label, int width,
                   int height)
    : id_(std::move(id)),
      aria_(std::move(aria_label)),
      x_(x),
      y_(y),
      x_label_(std::move(x_label)),
      y_label_(std::move(y_label)),
      width_(width),
      height_(height) {
  // A flat or empty range gets some extent so that the axes still draw.
  for (Range* r : {&x_, &y_}) {
    if (!std::isfinite(r->lo) || !std::isfinite(r->hi)) *r = Range{0, 1};
    if (!(r->hi > r->lo)) {
      const double pad = std::max(1.0, std::abs(r->lo) * 0.1);
      r->lo -= pad;
      r->hi += pad;
    }
  }
}

void SvgChart::EqualAspect() {
  const double w = width_ - kLeft - kRight, h = height_ - kTop - kBottom;
  const double sx = (x_.hi - x_.lo) / w, sy = (y_.hi - y_.lo) / h;
  if (sx > sy) {
    const double c = 0.5 * (y_.lo + y_.hi), half = 0.5 * sx * h;
    y_ = {c - half, c + half};
  } else {
    const double c = 0.5 * (x_.lo + x_.hi), half = 0.5 * sy * w;
    x_ = {c - half, c + half};
  }
}

double SvgChart::Px(double x) const {
  return kLeft + (x - x_.lo) / (x_.hi - x_.lo) * (width_ - kLeft - kRight);
}

double SvgChart::Py(double y) const {
  const double t = (y - y_.lo) / (y_.hi - y_.lo);
  const double h = height_ - kTop - kBottom;
  return flip_y_ ? kTop + t * h : kTop + (1 - t) * h;
}

void SvgChart::Line(const std::vector<double>& x, const std::vector<double>& y,
                    const std::string& colour, double width,
                    const std::string& dash, double opacity) {
  // Long clips: keep each pixel column's first, lowest and highest point
  // (the shape a screen can show) instead of every frame.
  std::vector<double> px, py;
  const size_t n = std::min(x.size(), y.size());
  const double plot_w = width_ - kLeft - kRight;
  const bool decimate = n > 3 * plot_w;
  int column = -1;
  size_t lo_i = 0, hi_i = 0;
  auto flush = [&]() {
    if (column < 0) return;
    const size_t a = std::min(lo_i, hi_i), b = std::max(lo_i, hi_i);
    px.push_back(Px(x[a]));
    py.push_back(Py(y[a]));
    if (b != a) {
      px.push_back(Px(x[b]));
      py.push_back(Py(y[b]));
    }
  };
  for (size_t i = 0; i < n; ++i) {
    const bool finite = std::isfinite(x[i]) && std::isfinite(y[i]);
    if (!decimate) {
      px.push_back(finite ? Px(x[i]) : NAN);
      py.push_back(finite ? Py(y[i]) : NAN);
      continue;
    }
    if (!finite) {
      flush();
      column = -1;
      px.push_back(NAN);
      py.push_back(NAN);
      continue;
    }
    const int c = static_cast<int>(std::floor(Px(x[i])));
    if (c != column) {
      flush();
      column = c;
      lo_i = hi_i = i;
    } else {
      if (y[i] < y[lo_i]) lo_i = i;
      if (y[i] > y[hi_i]) hi_i = i;
    }
  }
  if (decimate) flush();
  const std::string d = PathData(px, py);
  if (d.empty()) return;
  body_ += "<path d=\"" + d + "\" fill=\"none\" stroke=\"" + colour +
           "\" stroke-width=\"" + C(width) + "\" stroke-linejoin=\"round\"";
  if (!dash.empty()) body_ += " stroke-dasharray=\"" + dash + "\"";
  if (opacity < 1) body_ += " stroke-opacity=\"" + Fmt(opacity, 2) + "\"";
  body_ += "/>\n";
}

void SvgChart::Band(const std::vector<double>& x, const std::vector<double>& lo,
                    const std::vector<double>& hi, const std::string& colour,
                    double opacity) {
  // One closed polygon per run of finite samples.
  const size_t n = std::min({x.size(), lo.size(), hi.size()});
  size_t i = 0;
  while (i < n) {
    while (i < n && !(std::isfinite(x[i]) && std::isfinite(lo[i]) &&
                      std::isfinite(hi[i]))) {
      ++i;
    }
    size_t j = i;
    while (j < n && std::isfinite(x[j]) && std::isfinite(lo[j]) &&
           std::isfinite(hi[j])) {
      ++j;
    }
    if (j > i) {
      std::string d;
      for (size_t k = i; k < j; ++k) {
        d += (k == i ? "M" : "L") + C(Px(x[k])) + " " + C(Py(hi[k]));
      }
      for (size_t k = j; k-- > i;) d += "L" + C(Px(x[k])) + " " + C(Py(lo[k]));
      body_ += "<path d=\"" + d + "Z\" fill=\"" + colour +
               "\" fill-opacity=\"" + Fmt(opacity, 2) +
               "\" stroke=\"none\"/>\n";
    }
    i = j;
  }
}

void SvgChart::VerticalLine(double x, const std::string& colour,
                            const std::string& dash) {
  if (!std::isfinite(x) || x < x_.lo || x > x_.hi) return;
  body_ += "<line x1=\"" + C(Px(x)) + "\" x2=\"" + C(Px(x)) + "\" y1=\"" +
           C(kTop) + "\" y2=\"" + C(height_ - kBottom) + "\" stroke=\"" +
           colour + "\" stroke-width=\"1\" stroke-dasharray=\"" + dash +
           "\"/>\n";
}

void SvgChart::Legend(
    const std::vector<std::pair<std::string, std::string>>& entries) {
  double x = kLeft + 8;
  for (const auto& [colour, name] : entries) {
    legend_ += "<rect x=\"" + C(x) + "\" y=\"" + C(kTop + 4) +
               "\" width=\"12\" height=\"4\" fill=\"" + colour + "\"/>";
    legend_ += "<text x=\"" + C(x + 16) + "\" y=\"" + C(kTop + 10) +
               "\" class=\"lg\">" + HtmlEscape(name) + "</text>\n";
    x += 28 + 10.0 * name.size();  // room for the phone's larger font
  }
}

std::string SvgChart::Svg() const {
  std::string s = "<svg class=\"plot\" id=\"" + id_ + "\" viewBox=\"0 0 " +
                  std::to_string(width_) + " " + std::to_string(height_) +
                  "\" role=\"img\" aria-label=\"" + HtmlEscape(aria_) +
                  "\" preserveAspectRatio=\"xMidYMid meet\">\n";
  const double x0 = kLeft, x1 = width_ - kRight, y0 = kTop,
               y1 = height_ - kBottom;
  s += "<rect x=\"" + C(x0) + "\" y=\"" + C(y0) + "\" width=\"" + C(x1 - x0) +
       "\" height=\"" + C(y1 - y0) + "\" class=\"frame\"/>\n";
  for (double t : NiceTicks(x_.lo, x_.hi, 8)) {
    s += "<line x1=\"" + C(Px(t)) + "\" x2=\"" + C(Px(t)) + "\" y1=\"" + C(y0) +
         "\" y2=\"" + C(y1) + "\" class=\"grid\"/>";
    s += "<text x=\"" + C(Px(t)) + "\" y=\"" + C(y1 + 13) +
         "\" class=\"tk\" text-anchor=\"middle\">" + Fmt(t, 4) + "</text>\n";
  }
  for (double t : NiceTicks(y_.lo, y_.hi, 5)) {
    s += "<line x1=\"" + C(x0) + "\" x2=\"" + C(x1) + "\" y1=\"" + C(Py(t)) +
         "\" y2=\"" + C(Py(t)) + "\" class=\"grid\"/>";
    s += "<text x=\"" + C(x0 - 4) + "\" y=\"" + C(Py(t) + 4) +
         "\" class=\"tk\" text-anchor=\"end\">" + Fmt(t, 4) + "</text>\n";
  }
  s += "<text x=\"" + C(0.5 * (x0 + x1)) + "\" y=\"" + C(height_ - 4.0) +
       "\" class=\"al\" text-anchor=\"middle\">" + HtmlEscape(x_label_) +
       "</text>\n";
  s += "<text transform=\"translate(12 " + C(0.5 * (y0 + y1)) +
       ") rotate(-90)\" class=\"al\" text-anchor=\"middle\">" +
       HtmlEscape(y_label_) + "</text>\n";
  // Lines stay inside the plot area.
  s += "<clipPath id=\"" + id_ + "-clip\"><rect x=\"" + C(x0) + "\" y=\"" +
       C(y0) + "\" width=\"" + C(x1 - x0) + "\" height=\"" + C(y1 - y0) +
       "\"/></clipPath>\n";
  s += "<g clip-path=\"url(#" + id_ + "-clip)\">\n" + body_ + "</g>\n" +
       legend_ + "</svg>\n";
  return s;
}

}  // namespace coplanar::report
