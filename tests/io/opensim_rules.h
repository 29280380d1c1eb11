#pragma once
// The rules OpenSim's two TRC readers apply, written down from their source
// (opensim-core OpenSim/Common/TRCFileAdapter.cpp + FileAdapter::tokenize,
// used by inverse kinematics; the legacy MarkerData::readTRCFile +
// SimmIO readCoordinatesFromString, used by the Scale tool), so a test can
// tell whether OpenSim would load a file without OpenSim installed.
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

namespace coplanar::testing {

// FileAdapter::tokenize: every delimiter ends a token (empty ones kept);
// what follows the last delimiter is a token only when non-empty. Tokens
// are trimmed of white space.
inline std::vector<std::string> OpenSimTokenize(const std::string& line,
                                                const std::string& delims) {
  auto trim = [](std::string s) {
    const char* ws = " \t\r\n";
    const size_t a = s.find_first_not_of(ws);
    if (a == std::string::npos) return std::string();
    return s.substr(a, s.find_last_not_of(ws) - a + 1);
  };
  std::vector<std::string> tokens;
  size_t start = 0, end;
  while ((end = line.find_first_of(delims, start)) != std::string::npos) {
    tokens.push_back(trim(line.substr(start, end - start)));
    start = end + 1;
  }
  if (line.size() > start) tokens.push_back(trim(line.substr(start)));
  return tokens;
}

inline void EraseEmpty(std::vector<std::string>* v) {
  std::vector<std::string> kept;
  for (auto& s : *v)
    if (!s.empty()) kept.push_back(s);
  *v = kept;
}

struct OpenSimTrc {
  std::string error;  // empty when OpenSim would load the file
  int num_frames = 0, num_markers = 0;
  std::string units;
  std::vector<std::string> labels;
  std::vector<double> time;
  // points[row][marker*3 + c]; NaN where the reader sees a gap.
  std::vector<std::vector<double>> points;
};

// TRCFileAdapter::extendRead (OpenSim 4.x).
inline OpenSimTrc ReadTrcAsTrcFileAdapter(const std::string& path) {
  OpenSimTrc r;
  std::ifstream in(path);
  if (!in) {
    r.error = "FileDoesNotExist";
    return r;
  }
  auto next_line = [&]() {
    std::string line;
    while (std::getline(in, line)) {
      auto t = OpenSimTokenize(line, "\t\r");
      if (!t.empty()) return t;
    }
    return std::vector<std::string>{};
  };
  std::string header;
  std::getline(in, header);
  auto h = OpenSimTokenize(header, " \t\r");
  EraseEmpty(&h);
  if (h.empty() || h[0] != "PathFileType") {
    r.error = "MissingHeader";
    return r;
  }
  const std::vector<std::string> expected_keys = {
      "DataRate", "CameraRate",   "NumFrames",          "NumMarkers",
      "Units",    "OrigDataRate", "OrigDataStartFrame", "OrigNumFrames"};
  auto keys = next_line();
  EraseEmpty(&keys);
  if (keys != expected_keys) {
    r.error = "IncorrectNumMetaDataKeys/UnexpectedMetaDataKey";
    return r;
  }
  auto values = next_line();
  EraseEmpty(&values);
  if (values.size() != keys.size()) {
    r.error = "MetaDataLengthMismatch";
    return r;
  }
  r.num_frames = std::atoi(values[2].c_str());
  r.num_markers = std::atoi(values[3].c_str());
  r.units = values[4];
  auto labels = next_line();
  EraseEmpty(&labels);
  if (static_cast<int>(labels.size()) != r.num_markers + 2) {
    r.error = "IncorrectNumColumnLabels";
    return r;
  }
  if (labels[0] != "Frame#" || labels[1] != "Time") {
    r.error = "UnexpectedColumnLabel";
    return r;
  }
  r.labels.assign(labels.begin() + 2, labels.end());
  auto xyz = next_line();
  EraseEmpty(&xyz);
  for (int m = 1; m <= r.num_markers; ++m) {
    int j = 0;
    for (const char* letter : {"X", "Y", "Z"}) {
      const size_t ind = (m - 1) * 3 + j++;
      if (ind >= xyz.size() || xyz[ind] != letter + std::to_string(m)) {
        r.error = "UnexpectedColumnLabel (XYZ line)";
        return r;
      }
    }
  }
  const size_t expected = 3 * r.labels.size() + 2;
  for (auto row = next_line(); !row.empty(); row = next_line()) {
    if (row.size() != expected) {
      r.error = "RowLengthMismatch: row " + std::to_string(r.time.size() + 1) +
                " has " + std::to_string(row.size()) + " fields, expected " +
                std::to_string(expected);
      return r;
    }
    std::vector<double> p(3 * r.labels.size(), NAN);
    for (size_t c = 2; c < expected; c += 3) {
      if (row[c].empty() || row[c + 1].empty() || row[c + 2].empty()) continue;
      for (int k = 0; k < 3; ++k) p[c - 2 + k] = std::stod(row[c + k]);
    }
    r.time.push_back(std::stod(row[1]));
    r.points.push_back(p);
  }
  return r;
}

// MarkerData::readTRCFile (legacy, the Scale tool): coordinates are read
// tab by tab; three tabs in a row are a missing marker. The header's
// NumFrames caps the rows; markers are named tab-delimited.
inline OpenSimTrc ReadTrcAsMarkerData(const std::string& path) {
  OpenSimTrc r;
  std::ifstream in(path);
  std::string line;
  std::vector<std::string> lines;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(line);
  }
  if (lines.size() < 6) {
    r.error = "short header";
    return r;
  }
  auto values = OpenSimTokenize(lines[2], " \t");
  EraseEmpty(&values);
  if (values.size() < 8) {
    r.error = "Could not read line 3";
    return r;
  }
  r.num_frames = std::atoi(values[2].c_str());
  r.num_markers = std::atoi(values[3].c_str());
  r.units = values[4];
  auto names = OpenSimTokenize(lines[3], "\t");
  EraseEmpty(&names);
  if (static_cast<int>(names.size()) - 2 < r.num_markers) {
    r.error = "Could not read all marker names";
    return r;
  }
  r.labels.assign(names.begin() + 2, names.begin() + 2 + r.num_markers);
  size_t li = 5;  // line 5 holds X1 Y1 Z1 ...; one blank line may follow
  if (li < lines.size() && lines[li].empty()) ++li;
  for (; li < lines.size(); ++li) {
    if (lines[li].find_first_not_of(" \t") == std::string::npos) continue;
    if (static_cast<int>(r.time.size()) == r.num_frames) break;
    std::string s = lines[li];
    // Frame number and time: white space separated numbers.
    char* end = nullptr;
    std::strtol(s.c_str(), &end, 10);
    s = end;
    const double time = std::strtod(s.c_str(), &end);
    s = end;
    std::vector<double> p;
    // readCoordinatesFromString, repeated until it fails.
    while (static_cast<int>(p.size()) < 3 * r.num_markers) {
      int tabs = 0, n = 0;
      double v[3];
      while (!s.empty()) {
        if (s[0] == '\t') {
          ++tabs;
          s.erase(0, 1);
        } else {
          const char* b = s.c_str();
          while (*b == ' ') ++b;
          char* e = nullptr;
          const double value = std::strtod(b, &e);
          if (e == b) break;  // not a number: the line ends here
          v[n++] = value;
          s = e;
          tabs = 0;
        }
        if (tabs == 3) {
          v[0] = v[1] = v[2] = NAN;
          n = 3;
        }
        if (n == 3) break;
      }
      if (n != 3) break;
      p.insert(p.end(), v, v + 3);
    }
    if (static_cast<int>(p.size()) < 3 * r.num_markers) {
      r.error = "missing data in row " + std::to_string(r.time.size() + 1);
      return r;
    }
    r.time.push_back(time);
    r.points.push_back(p);
  }
  return r;
}

}  // namespace coplanar::testing
