#include "mvf/util/text_table.h"

#include <gtest/gtest.h>

namespace mvf {
namespace {

TEST(TextTable, AlignsColumns) {
  TextTable table({"method", "time s"});
  table.AddRow({"ours", FormatFixed(1.23456, 2)});
  table.AddRow({"baseline", "10.00"});
  EXPECT_EQ(table.ToString(),
            "method    time s\n"
            "----------------\n"
            "ours        1.23\n"
            "baseline   10.00\n");
}

}  // namespace
}  // namespace mvf
