#include "mvf/util/text_table.h"

#include <algorithm>
#include <cstdio>

namespace mvf {

std::string TextTable::ToString() const {
  std::vector<std::size_t> widths;
  for (const auto& row : rows_) {
    widths.resize(std::max(widths.size(), row.size()), 0);
    for (std::size_t c = 0; c < row.size(); ++c) widths[c] = std::max(widths[c], row[c].size());
  }
  std::string text;
  for (std::size_t r = 0; r < rows_.size(); ++r) {
    for (std::size_t c = 0; c < rows_[r].size(); ++c) {
      const std::string& cell = rows_[r][c];
      // First column left-aligned (labels), the others right-aligned (numbers).
      const std::string padding(widths[c] - cell.size(), ' ');
      text += c == 0 ? cell + padding : padding + cell;
      if (c + 1 < rows_[r].size()) text += "  ";
    }
    text += "\n";
    if (r == 0) {
      std::size_t total = 0;
      for (std::size_t w : widths) total += w + 2;
      text += std::string(total > 2 ? total - 2 : 0, '-') + "\n";
    }
  }
  return text;
}

std::string FormatFixed(double value, int decimals) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.*f", decimals, value);
  return buffer;
}

}  // namespace mvf
