#include "deploy/cli/flag_parser.h"

#include <gtest/gtest.h>

#include <vector>

namespace evolve {
namespace {

bool Parse(FlagParser& f, std::vector<std::string> args) {
  std::vector<char*> argv = {const_cast<char*>("prog")};
  for (auto& a : args) argv.push_back(a.data());
  return f.Parse(static_cast<int>(argv.size()), argv.data());
}

// A parser of one flag `name` (default `word`), given `value` unless it is empty; `read` reads it.
template <typename Read>
auto ReadOne(const std::string& name, const std::string& word, const std::string& value, Read read) {
  FlagParser f("evolve test", "a test");
  f.Add(name, word, name);
  std::vector<std::string> args;
  if (!value.empty()) args = {"--" + name, value};
  Parse(f, args);
  return read(f);
}

// The UsageError text of `call`, or "" when it does not throw.
template <typename Call>
std::string UsageMessage(Call call) {
  try {
    call();
  } catch (const UsageError& e) {
    return e.what();
  }
  return "";
}

FlagParser Make() {
  FlagParser f("evolve test", "a test");
  f.Add("suite", "", "suite name", true);
  f.Add("size", "128", "size");
  f.AddSwitch("json", "json out");
  return f;
}

TEST(FlagParser, ParsesValuesSwitchesAndDefaults) {
  FlagParser f = Make();
  ASSERT_TRUE(Parse(f, {"--suite", "goal", "--json"}));
  EXPECT_EQ(f.Get("suite"), "goal");
  EXPECT_EQ(f.GetInt("size", 8, 2048), 128);
  EXPECT_FALSE(f.Has("size"));
  EXPECT_TRUE(f.Switch("json"));
  FlagParser g = Make();
  ASSERT_TRUE(Parse(g, {"--suite=long", "--size=64"}));
  EXPECT_EQ(g.Get("suite"), "long");
  EXPECT_EQ(g.GetInt("size", 8, 2048), 64);
}

TEST(FlagParser, ErrorsNameTheFlagAndWhatIsAccepted) {
  auto message = [](std::vector<std::string> args) {
    FlagParser f = Make();
    try {
      Parse(f, args);
      f.GetInt("size", 8, 2048);
    } catch (const UsageError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message({"--suite", "a", "--bogus", "1"}).find("unknown flag --bogus"), std::string::npos);
  EXPECT_NE(message({"--suite", "a", "--bogus", "1"}).find("--size"), std::string::npos);
  EXPECT_NE(message({}).find("--suite is required"), std::string::npos);
  EXPECT_NE(message({"--suite"}).find("needs a value"), std::string::npos);
  EXPECT_NE(message({"--suite", "a", "--size", "big"}).find("must be an integer, got 'big'"), std::string::npos);
  EXPECT_NE(message({"--suite", "a", "--size", "4"}).find("must be in [8, 2048], got 4"), std::string::npos);
  EXPECT_NE(message({"--suite", "a", "stray"}).find("unexpected argument 'stray'"), std::string::npos);
}

TEST(FlagParser, ANumberOrAWord) {
  auto get = [](const std::string& value) {
    return ReadOne("decay", "off", value, [](FlagParser& f) { return f.GetDoubleOr("decay", {"off"}, -2, 2); });
  };
  EXPECT_EQ(get(""), std::nullopt) << "the default word";
  EXPECT_EQ(get("0.5"), 0.5);
  auto message = [&](const std::string& value) { return UsageMessage([&] { get(value); }); };
  EXPECT_NE(message("on").find("--decay must be 'off' or a number in [-2, 2], got 'on'"), std::string::npos);
  EXPECT_NE(message("3").find("--decay must be in [-2, 2], got 3"), std::string::npos);
  // Several words: each one reads as nullopt, and the message names them all.
  auto two = [](const std::string& value) {
    return ReadOne("decay", "auto", value, [](FlagParser& f) { return f.GetDoubleOr("decay", {"auto", "off"}, -2, 2); });
  };
  EXPECT_EQ(two(""), std::nullopt);
  EXPECT_EQ(two("off"), std::nullopt);
  EXPECT_EQ(two("1"), 1.0);
  EXPECT_NE(UsageMessage([&] { two("on"); }).find("--decay must be 'auto', 'off' or a number in [-2, 2], got 'on'"),
            std::string::npos);
}

TEST(FlagParser, AnIntegerOrAWord) {
  auto get = [](const std::string& value) {
    return ReadOne("steps", "auto", value, [](FlagParser& f) { return f.GetIntOr("steps", "auto", 1, 100); });
  };
  EXPECT_EQ(get(""), std::nullopt) << "the default word";
  EXPECT_EQ(get("7"), 7);
  auto message = [&](const std::string& value) { return UsageMessage([&] { get(value); }); };
  EXPECT_NE(message("many").find("--steps must be 'auto' or an integer in [1, 100], got 'many'"), std::string::npos);
  EXPECT_NE(message("2.5").find("'auto' or an integer"), std::string::npos);
  EXPECT_NE(message("0").find("--steps must be in [1, 100], got 0"), std::string::npos);
}

TEST(FlagParser, HelpStopsParsingAndListsFlags) {
  FlagParser f = Make();
  testing::internal::CaptureStdout();
  EXPECT_FALSE(Parse(f, {"--help"}));
  const std::string out = testing::internal::GetCapturedStdout();
  EXPECT_NE(out.find("--suite"), std::string::npos);
  EXPECT_NE(out.find("(default: 128)"), std::string::npos);
}

}  // namespace
}  // namespace evolve
