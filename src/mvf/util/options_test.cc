#include "mvf/util/options.h"

#include <gtest/gtest.h>

#include "mvf/util/options_json.h"

namespace mvf {
namespace {

struct InnerOptions {
  double tolerance = 0.5;  // > 0
  bool Check(std::string* why) const { return OptionChecks(why).Greater("tolerance", tolerance, 0); }
};

enum class Colour { kRed, kGreen };
MVF_DEFINE_ENUM_NAMES(Colour, {Colour::kRed, "red"}, {Colour::kGreen, "green"});

struct OuterOptions {
  int count = 3;
  Colour colour = Colour::kRed;
  std::vector<int> sizes = {1, 2};
  InnerOptions inner;
  bool Check(std::string* why) const {
    return OptionChecks(why).InRange("count", count, 1, 10).Part("inner", inner);
  }
};
MVF_DEFINE_OPTIONS_JSON(InnerOptions, tolerance)
MVF_DEFINE_OPTIONS_JSON(OuterOptions, count, colour, sizes, inner)

// A struct with a field the binding leaves out: the spans of the bound fields leave a gap.
struct Unbound {
  double a = 0;
  int b = 0;  // not bound below
  double c = 0;
};
static_assert(options_internal::CoversStruct({{offsetof(Unbound, a), 8, 8}, {offsetof(Unbound, b), 4, 4},
                                              {offsetof(Unbound, c), 8, 8}},
                                             sizeof(Unbound), alignof(Unbound)));
static_assert(!options_internal::CoversStruct({{offsetof(Unbound, a), 8, 8}, {offsetof(Unbound, c), 8, 8}},
                                              sizeof(Unbound), alignof(Unbound)));
// A field left out at the end, and fields out of order.
static_assert(!options_internal::CoversStruct({{offsetof(Unbound, a), 8, 8}, {offsetof(Unbound, b), 4, 4}},
                                              sizeof(Unbound), alignof(Unbound)));
static_assert(!options_internal::CoversStruct({{offsetof(Unbound, b), 4, 4}, {offsetof(Unbound, a), 8, 8},
                                               {offsetof(Unbound, c), 8, 8}},
                                              sizeof(Unbound), alignof(Unbound)));

TEST(OptionChecks, NameTheFullKeyAndTheValue) {
  OuterOptions options;
  std::string why;
  EXPECT_TRUE(options.Check(&why));
  options.inner.tolerance = -0.25;
  EXPECT_FALSE(options.Check(&why));
  EXPECT_EQ(why, "inner.tolerance = -0.25: must be > 0");
  options.count = 0;  // the first failure is the message
  EXPECT_FALSE(options.Check(&why));
  EXPECT_EQ(why, "count = 0: must be in [1, 10]");
  EXPECT_FALSE(options.Check(nullptr));
}

TEST(OptionChecks, FormatValuesOfEveryKind) {
  std::string why;
  EXPECT_FALSE(OptionChecks(&why).That(false, "levels", std::vector<int>{1, 1}, "must be distinct"));
  EXPECT_EQ(why, "levels = [1, 1]: must be distinct");
  EXPECT_FALSE(OptionChecks(&why).That(false, "device", std::string("gpu"), "must be cpu"));
  EXPECT_EQ(why, "device = \"gpu\": must be cpu");
  EXPECT_FALSE(OptionChecks(&why).InOpenClosed("share", std::nan(""), 0.0, 1.0));
  EXPECT_EQ(why, "share = nan: must be in (0, 1]");
}

TEST(OptionsJson, RoundTripsAndKeepsDefaultsOfAbsentKeys) {
  OuterOptions options;
  options.count = 7;
  options.colour = Colour::kGreen;
  options.sizes = {4};
  options.inner.tolerance = 0.125;
  const nlohmann::json json = options;
  EXPECT_EQ(json, nlohmann::json::parse(R"({"count": 7, "colour": "green", "sizes": [4], "inner": {"tolerance": 0.125}})"));
  const OuterOptions back = json.get<OuterOptions>();
  EXPECT_EQ(nlohmann::json(back), json);
  const OuterOptions partial = nlohmann::json::parse(R"({"count": 5})").get<OuterOptions>();
  EXPECT_EQ(partial.count, 5);
  EXPECT_EQ(partial.colour, Colour::kRed);
  EXPECT_EQ(partial.inner.tolerance, 0.5);
}

TEST(EnumNames, ReadOnlyTheListedNames) {
  EXPECT_EQ(EnumName(Colour::kGreen), "green");
  EXPECT_EQ(ParseEnum<Colour>("red"), Colour::kRed);
  EXPECT_EQ(EnumChoices<Colour>(), "red, green");
  try {
    ParseEnum<Colour>("blue");
    FAIL() << "an unknown name must throw";
  } catch (const std::runtime_error& error) {
    EXPECT_STREQ(error.what(), "unknown choice 'blue' (one of: red, green)");
  }
  EXPECT_THROW(nlohmann::json::parse(R"({"colour": "blue"})").get<OuterOptions>(), std::runtime_error);
  EXPECT_THROW(nlohmann::json::parse(R"({"colour": 1})").get<OuterOptions>(), std::runtime_error);
}

}  // namespace
}  // namespace mvf
