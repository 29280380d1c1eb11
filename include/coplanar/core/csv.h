#pragma once
// Minimal CSV reading and writing for the file contract (docs/reference.md
// "Files"): comma separated, one header line, '.' decimal, NaN for missing
// values.
#include <cstdio>
#include <fstream>
#include <string>
#include <unordered_map>
#include <vector>

namespace coplanar {

class CsvReader {
 public:
  // Throws InputError naming the file when it cannot be opened, is empty,
  // or lacks one of `required_columns`.
  CsvReader(const std::string& path,
            const std::vector<std::string>& required_columns);

  // Reads the next non-empty row; false at end of file. Throws when the row
  // has a different number of fields than the header.
  bool Next();

  bool Has(const std::string& column) const;
  const std::string& Text(const std::string& column) const;
  // Parses a number; "NaN"/"nan"/"" give NaN. Throws naming file and line.
  double Number(const std::string& column) const;
  // Like Number() but NaN and infinities are an error.
  double FiniteNumber(const std::string& column) const;
  int Integer(const std::string& column) const;

  const std::string& path() const { return path_; }
  int line() const { return line_; }
  [[noreturn]] void Fail(const std::string& problem) const;

 private:
  size_t Index(const std::string& column) const;
  std::string path_;
  std::ifstream in_;
  std::unordered_map<std::string, size_t> columns_;
  std::vector<std::string> fields_;
  int line_ = 0;
};

// A user's text quoted for a message: control bytes as \xNN, cut after 40
// characters (a 309-digit number is not printed whole).
std::string Shown(const std::string& text);

// Formats a double for CSV: "NaN" for non-finite, else %.*g with `digits`.
std::string CsvNumber(double value, int digits = 9);

// Splits one CSV line on commas (no quoting: the contract has none); trims
// spaces and a trailing '\r'.
std::vector<std::string> SplitCsvLine(const std::string& line);

}  // namespace coplanar
