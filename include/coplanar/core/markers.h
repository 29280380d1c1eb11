#pragma once
// The marker protocol (docs/reference.md "Markers"): legs, their joints top to
// bottom, each leg's colour as an HSV range, and the expected marker size.
#include <string>
#include <vector>

namespace coplanar {

// OpenCV HSV ranges: hue 0..180, saturation and value 0..255. When
// hue_min > hue_max the range wraps through 0 (red).
struct HsvRange {
  int hue_min = 0;
  int hue_max = 180;
  int saturation_min = 0;
  int saturation_max = 255;
  int value_min = 0;
  int value_max = 255;
  bool Contains(int h, int s, int v) const;
};

struct LegMarkers {
  std::string name;                 // "right", "left"
  std::vector<std::string> joints;  // top to bottom: waist, knee, ankle
  HsvRange colour;
  // BGR colour synth paints and the overlay uses for this leg.
  int paint_b = 0, paint_g = 0, paint_r = 0;
};

struct MarkerSet {
  std::vector<LegMarkers> legs;
  double min_radius_px = 3.0;   // smallest marker radius accepted, pixels
  double max_radius_px = 40.0;  // largest marker radius accepted, pixels

  // Right leg green, left leg magenta; waist, knee, ankle.
  static MarkerSet Default();
  // OpenCV FileStorage YAML (see README "Marker-set file"). Throws
  // InputError naming the file and the bad field.
  static MarkerSet Load(const std::string& path);
  void Save(const std::string& path) const;
  void Check(const std::string& what) const;
  const LegMarkers* FindLeg(const std::string& name) const;
};

}  // namespace coplanar
