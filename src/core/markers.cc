#include "coplanar/core/markers.h"

#include <cmath>
#include <opencv2/core.hpp>
#include <set>

#include "config_tree.h"
#include "coplanar/core/csv.h"
#include "coplanar/core/error.h"
#include "coplanar/core/output_dir.h"

namespace coplanar {

bool HsvRange::Contains(int h, int s, int v) const {
  const bool hue_ok = hue_min <= hue_max ? (h >= hue_min && h <= hue_max)
                                         : (h >= hue_min || h <= hue_max);
  return hue_ok && s >= saturation_min && s <= saturation_max &&
         v >= value_min && v <= value_max;
}

MarkerSet MarkerSet::Default() {
  MarkerSet set;
  LegMarkers right;
  right.name = "right";
  right.joints = {"waist", "knee", "ankle"};
  right.colour = {45, 75, 100, 255, 60, 255};
  right.paint_b = 0, right.paint_g = 220, right.paint_r = 0;
  LegMarkers left;
  left.name = "left";
  left.joints = {"waist", "knee", "ankle"};
  left.colour = {140, 170, 100, 255, 60, 255};
  left.paint_b = 220, left.paint_g = 0, left.paint_r = 220;
  set.legs = {right, left};
  return set;
}

namespace {
MarkerSet ReadMarkerSetFile(const std::string& path) {
  const ConfigNode root = ReadConfigFile(path);
  MarkerSet set;
  // Numbers read as doubles and range-checked before any cast to int (a
  // cast of .Inf or 1e300 is undefined).
  auto number = [&](const ConfigNode& n, const std::string& what) {
    if (!n.IsNumber()) {
      ThrowInputError(path,
                      what + " is not a number" +
                          (n.line ? " (line " + std::to_string(n.line) + ")"
                                  : std::string()));
    }
    return n.Number();
  };
  auto integer = [&](const ConfigNode& n, const std::string& what, int lo,
                     int hi) {
    const double v = number(n, what);
    if (!(v >= lo && v <= hi) || v != std::floor(v)) {
      ThrowInputError(path, what + " = " + std::to_string(v) +
                                ": need an integer in " + std::to_string(lo) +
                                " .. " + std::to_string(hi));
    }
    return static_cast<int>(v);
  };
  if (!root["min_radius_px"].Missing()) {
    set.min_radius_px = number(root["min_radius_px"], "min_radius_px");
  }
  if (!root["max_radius_px"].Missing()) {
    set.max_radius_px = number(root["max_radius_px"], "max_radius_px");
  }
  const ConfigNode& legs = root["legs"];
  if (!legs.IsSequence()) ThrowInputError(path, "no 'legs' list");
  for (const ConfigNode& node : legs.items) {
    LegMarkers leg;
    const ConfigNode& name = node["name"];
    if (name.IsScalar()) leg.name = name.text;
    if (leg.name.empty()) ThrowInputError(path, "a leg has no 'name'");
    const ConfigNode& joints = node["joints"];
    if (!joints.IsSequence() || joints.size() == 0) {
      ThrowInputError(path, "leg '" + leg.name + "' has no 'joints' list");
    }
    for (const ConfigNode& j : joints.items) {
      if (!j.IsScalar() || j.IsNumber() || j.text.empty()) {
        ThrowInputError(path, "leg '" + leg.name + "': a joint is not a name");
      }
      leg.joints.push_back(j.text);
    }
    const ConfigNode& hsv = node["hsv"];
    if (!hsv.IsSequence() || hsv.size() != 6) {
      ThrowInputError(path, "leg '" + leg.name +
                                "': 'hsv' must be [hue_min, hue_max, "
                                "sat_min, sat_max, val_min, val_max]");
    }
    const std::string hsv_what = "leg '" + leg.name + "': hsv";
    leg.colour = {integer(hsv[0], hsv_what + " hue_min", 0, 180),
                  integer(hsv[1], hsv_what + " hue_max", 0, 180),
                  integer(hsv[2], hsv_what + " sat_min", 0, 255),
                  integer(hsv[3], hsv_what + " sat_max", 0, 255),
                  integer(hsv[4], hsv_what + " val_min", 0, 255),
                  integer(hsv[5], hsv_what + " val_max", 0, 255)};
    const ConfigNode& paint = node["paint_bgr"];
    if (paint.IsSequence() && paint.size() == 3) {
      const std::string what = "leg '" + leg.name + "': paint_bgr";
      leg.paint_b = integer(paint[0], what, 0, 255);
      leg.paint_g = integer(paint[1], what, 0, 255);
      leg.paint_r = integer(paint[2], what, 0, 255);
    }
    set.legs.push_back(leg);
  }
  set.Check(path);
  return set;
}
}  // namespace

MarkerSet MarkerSet::Load(const std::string& path) {
  return ReadMarkerSetFile(path);
}

void MarkerSet::Save(const std::string& path) const {
  // Into memory, then one checked write (FileStorage reports no write
  // error: a full disk would leave an empty file).
  cv::FileStorage fs(".yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  fs << "min_radius_px" << min_radius_px << "max_radius_px" << max_radius_px;
  fs << "legs"
     << "[";
  for (const LegMarkers& leg : legs) {
    fs << "{"
       << "name" << leg.name << "joints"
       << "[";
    for (const auto& j : leg.joints) fs << j;
    fs << "]"
       << "hsv"
       << "[:" << leg.colour.hue_min << leg.colour.hue_max
       << leg.colour.saturation_min << leg.colour.saturation_max
       << leg.colour.value_min << leg.colour.value_max << "]";
    fs << "paint_bgr"
       << "[:" << leg.paint_b << leg.paint_g << leg.paint_r << "]"
       << "}";
  }
  fs << "]";
  WriteTextFile(path, fs.releaseAndGetString());
}

void MarkerSet::Check(const std::string& what) const {
  if (legs.empty()) ThrowInputError(what, "marker set has no legs");
  // Radii finite and within a frame (16384 px, the largest video size).
  if (!(min_radius_px > 0) || !(max_radius_px >= min_radius_px) ||
      !(max_radius_px <= 16384)) {
    ThrowInputError(what,
                    "need 0 < min_radius_px <= max_radius_px <= 16384 "
                    "(got " +
                        CsvNumber(min_radius_px) + ", " +
                        CsvNumber(max_radius_px, 6) + ")");
  }
  std::set<std::string> names;
  for (const LegMarkers& leg : legs) {
    if (leg.name.empty()) ThrowInputError(what, "a leg has no name");
    if (!names.insert(leg.name).second) {
      ThrowInputError(what, "two legs are named '" + leg.name + "'");
    }
    if (leg.joints.size() < 2) {
      ThrowInputError(what, "leg '" + leg.name + "' needs >= 2 joints");
    }
    std::set<std::string> joints;
    for (const std::string& j : leg.joints) {
      if (j.empty())
        ThrowInputError(what, "leg '" + leg.name + "': a joint has no name");
      if (!joints.insert(j).second) {
        ThrowInputError(
            what, "leg '" + leg.name + "' has two joints named '" + j + "'");
      }
    }
    const HsvRange& c = leg.colour;
    if (c.hue_min < 0 || c.hue_min > 180 || c.hue_max < 0 || c.hue_max > 180 ||
        c.saturation_min < 0 || c.saturation_max > 255 || c.value_min < 0 ||
        c.value_max > 255 || c.saturation_min > c.saturation_max ||
        c.value_min > c.value_max) {
      ThrowInputError(what, "leg '" + leg.name + "': HSV range out of bounds");
    }
  }
}

const LegMarkers* MarkerSet::FindLeg(const std::string& name) const {
  for (const LegMarkers& leg : legs) {
    if (leg.name == name) return &leg;
  }
  return nullptr;
}

}  // namespace coplanar
