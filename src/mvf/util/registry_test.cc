#include "mvf/util/registry.h"

#include <map>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "mvf/util/options_json.h"
#include "mvf/util/registry_json.h"

namespace mvf {
namespace {

using ::testing::HasSubstr;

// A seam of greeters, with two backends: one whose options nest and hold a map with free keys
// (as DOPE's weights per object do), and one that reads a file (its stamp).
class Greeter {
 public:
  virtual ~Greeter() = default;
  virtual std::string Greet() const = 0;
};

struct PoliteOptions {
  struct Tone {
    double warmth = 0.5;  // in [0, 1]
  } tone;
  std::map<std::string, std::string> names;  // free keys
  bool Check(std::string* why) const {
    return OptionChecks(why).InRange("tone.warmth", tone.warmth, 0.0, 1.0);
  }
};
MVF_DEFINE_OPTIONS_JSON(PoliteOptions::Tone, warmth)
MVF_DEFINE_OPTIONS_JSON(PoliteOptions, tone, names)

struct ScriptedOptions {
  std::string script;
  bool Check(std::string* why) const { return OptionChecks(why).That(!script.empty(), "script", script, "needs a file"); }
};
MVF_DEFINE_OPTIONS_JSON(ScriptedOptions, script)

class Polite final : public Greeter {
 public:
  Polite(const PoliteOptions& options, const std::string& who) : options_(options), who_(who) {}
  std::string Greet() const override { return "good day, " + who_ + " (" + std::to_string(options_.tone.warmth) + ")"; }

 private:
  PoliteOptions options_;
  std::string who_;
};

using Greeters = BackendRegistry<Greeter, const std::string&>;

const Greeters& TestGreeters() {
  static const Greeters registry = [] {
    Greeters greeters("greeter");
    AddBackend<PoliteOptions>(&greeters, "polite", "says good day",
                              std::function<std::unique_ptr<Greeter>(const PoliteOptions&, const std::string&)>(
                                  [](const PoliteOptions& options, const std::string& who) {
                                    return std::make_unique<Polite>(options, who);
                                  }));
    AddBackend<ScriptedOptions>(
        &greeters, "scripted", "reads its lines from a file",
        std::function<std::unique_ptr<Greeter>(const ScriptedOptions&, const std::string&)>(
            [](const ScriptedOptions&, const std::string&) -> std::unique_ptr<Greeter> { return nullptr; }),
        std::function<std::string(const ScriptedOptions&)>(
            [](const ScriptedOptions& options) { return "stamp of " + options.script; }));
    return greeters;
  }();
  return registry;
}

// Options that hold two choices of the seam, one of them nested, as a level's options do.
struct InnerChoiceOptions {
  BackendChoice greeter{TestGreeters(), "scripted"};
  bool Check(std::string* why) const { return OptionChecks(why).Part("greeter", greeter); }
};
struct OuterChoiceOptions {
  BackendChoice greeter{TestGreeters(), "polite"};
  InnerChoiceOptions inner;
  bool Check(std::string* why) const { return OptionChecks(why).Part("greeter", greeter).Part("inner", inner); }
};
MVF_DEFINE_OPTIONS_JSON(InnerChoiceOptions, greeter)
MVF_DEFINE_OPTIONS_JSON(OuterChoiceOptions, greeter, inner)

TEST(BackendRegistry, ListsAndFindsItsBackendsAndMakesThem) {
  const Greeters& greeters = TestGreeters();
  EXPECT_EQ(greeters.Names(), (std::vector<std::string>{"polite", "scripted"}));
  EXPECT_EQ(greeters.Choices(), "polite, scripted");
  EXPECT_TRUE(greeters.Has("scripted"));
  EXPECT_FALSE(greeters.Has("rude"));
  EXPECT_EQ(greeters.Info("polite").summary, "says good day");
  try {
    greeters.Info("rude");
    FAIL() << "an unknown name must throw";
  } catch (const std::runtime_error& error) {
    EXPECT_STREQ(error.what(), "unknown greeter 'rude' (one of: polite, scripted)");
  }
  EXPECT_EQ(greeters.DefaultOptions("polite"), nlohmann::json::parse(R"({"tone": {"warmth": 0.5}, "names": {}})"));
  EXPECT_EQ(greeters.Make("polite", nlohmann::json::parse(R"({"tone": {"warmth": 1.0}, "names": {}})"), "Ada")->Greet(),
            "good day, Ada (1.000000)");
  EXPECT_EQ(greeters.Stamp("polite", greeters.DefaultOptions("polite")), "");  // reads no file
  EXPECT_EQ(greeters.Stamp("scripted", nlohmann::json::parse(R"({"script": "a.txt"})")), "stamp of a.txt");

  Greeters copy("greeter");
  copy.Add({"same", "", {}, {}, {}}, {});
  EXPECT_THROW(copy.Add({"same", "", {}, {}, {}}, {}), std::logic_error);
}

TEST(BackendChoice, MergesGivenOptionsOverDefaultsAndChecksTheChosenOne) {
  BackendChoice choice(TestGreeters(), "polite");
  choice.SetOptions("polite", {{"tone", {{"warmth", 0.75}}}});
  EXPECT_EQ(choice.ChosenOptions(), nlohmann::json::parse(R"({"tone": {"warmth": 0.75}, "names": {}})"));
  std::string why;
  EXPECT_TRUE(choice.Check(&why));
  choice.SetOptions("polite", {{"tone", {{"warmth", 2.0}}}});
  EXPECT_FALSE(choice.Check(&why));
  EXPECT_EQ(why, "polite.tone.warmth = 2: must be in [0, 1]");
  choice.SetBackend("scripted");  // the other backend's defaults fail its own check
  EXPECT_FALSE(choice.Check(&why));
  EXPECT_EQ(why, "scripted.script = \"\": needs a file");
  choice.SetBackend("rude");
  EXPECT_FALSE(choice.Check(&why));
  EXPECT_EQ(why, "backend = \"rude\": not a greeter (one of: polite, scripted)");
}

// A misspelt key given through SetOptions used to be kept and ignored by the check.
TEST(BackendChoice, SetOptionsRejectsAKeyTheBackendLacksAndNamesIt) {
  BackendChoice choice(TestGreeters(), "polite");
  const auto error_of = [&](const std::string& name, const nlohmann::json& options) -> std::string {
    try {
      choice.SetOptions(name, options);
    } catch (const std::runtime_error& error) {
      return error.what();
    }
    return "";
  };
  EXPECT_EQ(error_of("polite", {{"tnoe", {{"warmth", 0.75}}}}), "greeter 'polite': unknown option 'tnoe'");
  EXPECT_EQ(error_of("polite", {{"tone", {{"wramth", 0.75}}}}), "greeter 'polite': unknown option 'tone.wramth'");
  EXPECT_EQ(error_of("rude", nlohmann::json::object()), "unknown greeter 'rude' (one of: polite, scripted)");
  EXPECT_EQ(error_of("polite", {{"names", {{"anyone", "Ada"}}}}), "");  // a map's keys are free
  EXPECT_EQ(choice.ChosenOptions()["names"]["anyone"], "Ada");
  // From JSON the same: the backends' keys are checked as they are read.
  OuterChoiceOptions options;
  EXPECT_THAT([&] { nlohmann::json::parse(R"({"greeter": {"scripted": {"scirpt": "a"}}})").get_to(options); },
              ::testing::ThrowsMessage<std::runtime_error>(HasSubstr("greeter 'scripted': unknown option 'scirpt'")));
}

TEST(BackendChoice, JsonHoldsTheChoiceAndEveryBackendsOptions) {
  OuterChoiceOptions options;
  options.greeter.SetOptions("polite", {{"names", {{"x", "Ada"}}}});
  options.inner.greeter.SetOptions("scripted", {{"script", "lines.txt"}});
  const nlohmann::json json = options;
  EXPECT_EQ(json["greeter"]["backend"], "polite");
  EXPECT_EQ(json["greeter"]["scripted"]["script"], "");  // the defaults of a backend not chosen
  EXPECT_EQ(json["inner"]["greeter"]["scripted"]["script"], "lines.txt");
  const OuterChoiceOptions read = json.get<OuterChoiceOptions>();
  EXPECT_EQ(nlohmann::json(read), json);
  std::string why;
  EXPECT_TRUE(read.Check(&why)) << why;
  EXPECT_THROW(nlohmann::json::array().get_to(options.greeter), std::runtime_error);
}

// A choice that knows its registry's interface makes the backend; a question only some backends
// answer is asked of their options by type, not by name (the SIFT pass a refiner wants).
TEST(TypedBackendChoice, MakesTheChosenBackendAndReadsItsOptionsByType) {
  Greeters::Choice choice(TestGreeters(), "polite");
  choice.SetOptions("polite", {{"tone", {{"warmth", 1.0}}}});
  EXPECT_EQ(choice.Make("Ada")->Greet(), "good day, Ada (1.000000)");
  const Greeters::Choice copy = choice;
  EXPECT_EQ(copy.Make("Bo")->Greet(), "good day, Bo (1.000000)");
  ASSERT_TRUE(ChosenOptionsIf<PoliteOptions>(choice).has_value());
  EXPECT_EQ(ChosenOptionsIf<PoliteOptions>(choice)->tone.warmth, 1.0);
  EXPECT_FALSE(ChosenOptionsIf<ScriptedOptions>(choice).has_value());
  choice.SetBackend("scripted");
  EXPECT_FALSE(ChosenOptionsIf<PoliteOptions>(choice).has_value());
  EXPECT_EQ(ChosenOptionsIf<ScriptedOptions>(choice)->script, "");
}

// The key of a level's options covers the files of every backend chosen in them, however deep,
// without anyone listing the backends (Level 2's key once left its segmenter's out).
TEST(OptionsWithStamps, CoversEveryChosenBackendInOrder) {
  OuterChoiceOptions options;
  options.inner.greeter.SetOptions("scripted", {{"script", "lines.txt"}});
  const std::vector<std::string> parts = OptionsWithStamps(options);
  ASSERT_EQ(parts.size(), 3u);
  EXPECT_EQ(parts[0], nlohmann::json::array({nlohmann::json(options)}).dump());
  EXPECT_EQ(parts[1], "");  // polite reads no file
  EXPECT_EQ(parts[2], "stamp of lines.txt");
  options.inner.greeter.SetOptions("scripted", {{"script", "other.txt"}});
  EXPECT_EQ(OptionsWithStamps(options)[2], "stamp of other.txt");
  EXPECT_EQ(OptionsWithStamps(options.inner, options.greeter).size(), 3u);  // several options, one array

  // Only while a recorder lives, and into the innermost.
  BackendStampRecorder outer;
  nlohmann::json written = options.greeter;
  {
    BackendStampRecorder inner;
    written = options.inner;
    EXPECT_EQ(inner.stamps(), std::vector<std::string>{"stamp of other.txt"});
  }
  EXPECT_EQ(outer.stamps(), std::vector<std::string>{""});
}

}  // namespace
}  // namespace mvf
