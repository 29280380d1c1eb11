#include "coplanar/core/markers.h"

#include <opencv2/core.hpp>

#include "coplanar/core/error.h"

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

MarkerSet MarkerSet::Load(const std::string& path) {
  cv::FileStorage fs;
  try {
    if (!fs.open(path, cv::FileStorage::READ)) {
      ThrowInputError(path, "cannot open marker-set file");
    }
  } catch (const cv::Exception&) {
    ThrowInputError(path, "not an OpenCV FileStorage YAML marker-set file");
  }
  MarkerSet set;
  if (!fs["min_radius_px"].empty()) set.min_radius_px = fs["min_radius_px"];
  if (!fs["max_radius_px"].empty()) set.max_radius_px = fs["max_radius_px"];
  cv::FileNode legs = fs["legs"];
  if (legs.empty() || !legs.isSeq()) {
    ThrowInputError(path, "no 'legs' list");
  }
  for (const cv::FileNode& node : legs) {
    LegMarkers leg;
    leg.name = static_cast<std::string>(node["name"]);
    if (leg.name.empty()) ThrowInputError(path, "a leg has no 'name'");
    cv::FileNode joints = node["joints"];
    if (joints.empty() || !joints.isSeq()) {
      ThrowInputError(path, "leg '" + leg.name + "' has no 'joints' list");
    }
    for (const cv::FileNode& j : joints) {
      leg.joints.push_back(static_cast<std::string>(j));
    }
    cv::FileNode hsv = node["hsv"];
    if (hsv.empty() || !hsv.isSeq() || hsv.size() != 6) {
      ThrowInputError(path, "leg '" + leg.name +
                                "': 'hsv' must be [hue_min, hue_max, "
                                "sat_min, sat_max, val_min, val_max]");
    }
    leg.colour = {static_cast<int>(hsv[0]), static_cast<int>(hsv[1]),
                  static_cast<int>(hsv[2]), static_cast<int>(hsv[3]),
                  static_cast<int>(hsv[4]), static_cast<int>(hsv[5])};
    cv::FileNode paint = node["paint_bgr"];
    if (!paint.empty() && paint.isSeq() && paint.size() == 3) {
      leg.paint_b = static_cast<int>(paint[0]);
      leg.paint_g = static_cast<int>(paint[1]);
      leg.paint_r = static_cast<int>(paint[2]);
    }
    set.legs.push_back(leg);
  }
  set.Check(path);
  return set;
}

void MarkerSet::Save(const std::string& path) const {
  cv::FileStorage fs(path, cv::FileStorage::WRITE);
  if (!fs.isOpened()) ThrowInputError(path, "cannot write marker-set file");
  fs << "min_radius_px" << min_radius_px << "max_radius_px" << max_radius_px;
  fs << "legs" << "[";
  for (const LegMarkers& leg : legs) {
    fs << "{" << "name" << leg.name << "joints" << "[";
    for (const auto& j : leg.joints) fs << j;
    fs << "]" << "hsv" << "[:" << leg.colour.hue_min << leg.colour.hue_max
       << leg.colour.saturation_min << leg.colour.saturation_max
       << leg.colour.value_min << leg.colour.value_max << "]";
    fs << "paint_bgr" << "[:" << leg.paint_b << leg.paint_g << leg.paint_r
       << "]" << "}";
  }
  fs << "]";
}

void MarkerSet::Check(const std::string& what) const {
  if (legs.empty()) ThrowInputError(what, "marker set has no legs");
  if (!(min_radius_px > 0) || !(max_radius_px >= min_radius_px)) {
    ThrowInputError(what, "need 0 < min_radius_px <= max_radius_px");
  }
  for (const LegMarkers& leg : legs) {
    if (leg.joints.size() < 2) {
      ThrowInputError(what, "leg '" + leg.name + "' needs >= 2 joints");
    }
    const HsvRange& c = leg.colour;
    if (c.hue_min < 0 || c.hue_max > 180 || c.saturation_min < 0 ||
        c.saturation_max > 255 || c.value_min < 0 || c.value_max > 255 ||
        c.saturation_min > c.saturation_max || c.value_min > c.value_max) {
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
