#include "mvf/util/markup.h"

#include <gtest/gtest.h>

namespace mvf {
namespace {

TEST(EscapeMarkup, EscapesWhatXmlAndHtmlReserveAndKeepsTheRest) {
  EXPECT_EQ(EscapeMarkup(R"(box "A" <1> & cup's)"), "box &quot;A&quot; &lt;1&gt; &amp; cup's");
  EXPECT_EQ(EscapeMarkup("plain_name-2"), "plain_name-2");
  EXPECT_EQ(EscapeMarkup(""), "");
}

}  // namespace
}  // namespace mvf
