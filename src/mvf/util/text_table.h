#pragma once

#include <string>
#include <vector>

namespace mvf {

// A plain-text table with aligned columns, for the CLI and benchmark reports (returns text;
// printing is the caller's).
class TextTable {
 public:
  explicit TextTable(std::vector<std::string> header) : rows_{std::move(header)} {}
  void AddRow(std::vector<std::string> row) { rows_.push_back(std::move(row)); }
  // Columns padded to their widest cell, a rule under the header, one line per row.
  std::string ToString() const;

 private:
  std::vector<std::vector<std::string>> rows_;
};

// Fixed-point formatting for table cells: FormatFixed(0.12345, 3) == "0.123".
std::string FormatFixed(double value, int decimals);

}  // namespace mvf
