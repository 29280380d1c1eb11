#pragma once
// Hand-written SVG plots for report.html: a chart with nice ticks, lines
// that break at NaN (long clips decimated to min/max per pixel column),
// bands and rectangles. Plain strings, no dependency.
#include <cmath>
#include <string>
#include <vector>

namespace coplanar::report {

// "&amp;" etc. for text and attribute values.
std::string HtmlEscape(const std::string& text);
// A number with `digits` significant digits ("–" when not finite).
std::string Fmt(double value, int digits = 3);

struct Range {
  double lo = NAN, hi = NAN;  // NaN: empty
  // Grows to include v (NaN ignored).
  void Include(double v);
  bool Valid() const { return lo < hi; }
};
// The range of finite values (empty when none).
Range RangeOf(const std::vector<double>& values);

class SvgChart {
 public:
  // A plot of width x height view-box units with axes and tick labels.
  SvgChart(std::string id, std::string aria_label, Range x, Range y,
           std::string x_label, std::string y_label, int width = 720,
           int height = 230);
  // Makes one unit of x as long as one unit of y on screen (for the 3D
  // views), widening the narrower range about its centre.
  void EqualAspect();
  // y up by default; `flip_y` draws larger y lower (image rows).
  void FlipY() { flip_y_ = true; }

  void Line(const std::vector<double>& x, const std::vector<double>& y,
            const std::string& colour, double width = 1.6,
            const std::string& dash = "", double opacity = 1.0);
  // A filled band between lo and hi (breaks at NaN).
  void Band(const std::vector<double>& x, const std::vector<double>& lo,
            const std::vector<double>& hi, const std::string& colour,
            double opacity = 0.2);
  void VerticalLine(double x, const std::string& colour,
                    const std::string& dash = "3,3");
  void Legend(
      const std::vector<std::pair<std::string, std::string>>& colour_and_name);
  std::string Svg() const;

 private:
  double Px(double x) const;
  double Py(double y) const;
  std::string id_, aria_;
  Range x_, y_;
  std::string x_label_, y_label_;
  int width_, height_;
  bool flip_y_ = false;
  std::string body_;
  std::string legend_;
};

// A path "M.. L.." through the finite points, new sub-path after a NaN.
std::string PathData(const std::vector<double>& px,
                     const std::vector<double>& py);

}  // namespace coplanar::report
