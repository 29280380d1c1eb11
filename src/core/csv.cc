#include "coplanar/core/csv.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>

#include "coplanar/core/error.h"

namespace coplanar {

std::string Shown(const std::string& text) {
  constexpr size_t kMax = 40;
  std::string shown;
  for (char c : text.substr(0, kMax)) {
    const unsigned char u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7f) {
      char hex[8];
      std::snprintf(hex, sizeof(hex), "\\x%02X", u);
      shown += hex;
    } else {
      shown += c;
    }
  }
  if (text.size() > kMax) shown += "...";
  return "'" + shown + "'";
}

std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> fields;
  std::string field;
  auto flush = [&]() {
    size_t begin = field.find_first_not_of(" \t\r");
    size_t end = field.find_last_not_of(" \t\r");
    fields.push_back(begin == std::string::npos
                         ? std::string()
                         : field.substr(begin, end - begin + 1));
    field.clear();
  };
  for (char c : line) {
    if (c == ',') {
      flush();
    } else {
      field.push_back(c);
    }
  }
  flush();
  return fields;
}

CsvReader::CsvReader(const std::string& path,
                     const std::vector<std::string>& required_columns)
    : path_(path), in_(path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    ThrowInputError(path, "is a folder, not a CSV file");
  }
  if (!in_) ThrowInputError(path, "cannot open file");
  std::string header;
  while (std::getline(in_, header)) {
    ++line_;
    if (header.find_first_not_of(" \t\r") != std::string::npos) break;
    header.clear();
  }
  if (header.empty()) ThrowInputError(path, "file is empty (no CSV header)");
  // A UTF-8 byte-order mark (spreadsheets write one) is not part of the
  // first column's name.
  if (header.compare(0, 3, "\xEF\xBB\xBF") == 0) header.erase(0, 3);
  std::vector<std::string> names = SplitCsvLine(header);
  for (size_t i = 0; i < names.size(); ++i) {
    // A repeated name would make the row's width and the columns disagree
    // (found by fuzz/fuzz_tracks_csv).
    if (!columns_.emplace(names[i], i).second) {
      ThrowInputError(path, "line " + std::to_string(line_) + ": column " +
                                Shown(names[i]) +
                                " appears twice in the header");
    }
  }
  for (const std::string& name : required_columns) {
    if (!columns_.count(name)) {
      std::string clean = header;
      if (!clean.empty() && clean.back() == '\r') clean.pop_back();
      ThrowInputError(
          path, "missing column '" + name + "' (header is '" + clean + "')");
    }
  }
}

bool CsvReader::Next() {
  std::string text;
  while (std::getline(in_, text)) {
    ++line_;
    if (text.find_first_not_of(" \t\r") == std::string::npos) continue;
    fields_ = SplitCsvLine(text);
    if (fields_.size() != columns_.size()) {
      Fail("expected " + std::to_string(columns_.size()) + " fields, found " +
           std::to_string(fields_.size()));
    }
    return true;
  }
  return false;
}

void CsvReader::Fail(const std::string& problem) const {
  ThrowInputError(path_, "line " + std::to_string(line_) + ": " + problem);
}

bool CsvReader::Has(const std::string& column) const {
  return columns_.count(column) > 0;
}

size_t CsvReader::Index(const std::string& column) const {
  auto it = columns_.find(column);
  if (it == columns_.end()) Fail("no column '" + column + "'");
  return it->second;
}

const std::string& CsvReader::Text(const std::string& column) const {
  return fields_[Index(column)];
}

double CsvReader::Number(const std::string& column) const {
  const std::string& text = Text(column);
  if (text.empty() || text == "NaN" || text == "nan" || text == "NAN") {
    return std::numeric_limits<double>::quiet_NaN();
  }
  char* end = nullptr;
  double value = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0') {
    Fail("column '" + column + "': " + Shown(text) + " is not a number");
  }
  return value;
}

double CsvReader::FiniteNumber(const std::string& column) const {
  double value = Number(column);
  if (!std::isfinite(value)) {
    Fail("column '" + column + "' is " + Shown(Text(column)) +
         ", a finite number is required");
  }
  return value;
}

int CsvReader::Integer(const std::string& column) const {
  const std::string& text = Text(column);
  char* end = nullptr;
  errno = 0;
  const long value = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0') {
    Fail("column '" + column + "': " + Shown(text) + " is not an integer");
  }
  // Out of int's range: refused, never wrapped (2^32 + n is not n).
  if (errno == ERANGE || value < std::numeric_limits<int>::min() ||
      value > std::numeric_limits<int>::max()) {
    Fail("column '" + column + "': " + Shown(text) +
         " is out of range (|n| < 2^31)");
  }
  return static_cast<int>(value);
}

std::string CsvNumber(double value, int digits) {
  if (!std::isfinite(value)) return "NaN";
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*g", digits, value);
  return buffer;
}

}  // namespace coplanar
