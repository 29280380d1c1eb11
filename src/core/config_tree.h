#pragma once
// The tree of a small configuration file (camera, marker set). YAML is read
// with libyaml, the reference C parser (OpenCV 4.6's own YAML parser never
// returns on some malformed files: tests/data/fuzz/); OpenCV FileStorage's
// XML and JSON files are read by OpenCV and converted to the same tree, so
// the camera and marker-set readers have one code path.
#include <string>
#include <utility>
#include <vector>

namespace coplanar {

struct ConfigNode {
  enum class Kind { kMissing, kScalar, kSequence, kMap };
  Kind kind = Kind::kMissing;
  std::string text;     // a scalar's text, as written
  bool quoted = false;  // a quoted scalar is a string, never a number
  int line = 0;         // 1-based line of the node, 0 when not known
  std::vector<std::pair<std::string, ConfigNode>> entries;  // a map's
  std::vector<ConfigNode> items;                            // a sequence's

  bool Missing() const { return kind == Kind::kMissing; }
  bool IsMap() const { return kind == Kind::kMap; }
  bool IsSequence() const { return kind == Kind::kSequence; }
  bool IsScalar() const { return kind == Kind::kScalar; }
  // A plain scalar that reads as a YAML number: 12, -1.5, 1., .5, 3e-2,
  // .inf, -.Inf, .nan.
  bool IsNumber() const;
  double Number() const;  // NaN unless IsNumber()
  // A map's entry, or a missing node (never throws).
  const ConfigNode& operator[](const std::string& key) const;
  size_t size() const { return IsMap() ? entries.size() : items.size(); }
  const ConfigNode& operator[](size_t i) const { return items.at(i); }
};

// Reads PATH: the root must be a map. Throws InputError "PATH: PROBLEM"
// (with the line) for a file that cannot be read, is not YAML/XML/JSON, holds
// more than one document, aliases, duplicate keys, or nests too deeply.
ConfigNode ReadConfigFile(const std::string& path);

}  // namespace coplanar
