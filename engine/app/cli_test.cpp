// The comma lists of the command line (cli::parse_list and the choice and
// on/off lists built on it), which every `bench` sweep option parses with.
// tests/cli_test.cpp checks the options themselves as a user meets them.
#include "engine/app/cli.h"

#include <gtest/gtest.h>

#include <functional>

namespace shafts::cli {
namespace {

const std::vector<std::string> kOffsets = {"interleaved", "midpoint"};

// The message of the UsageError `f` throws, or what happened instead.
std::string usage_error(const std::function<void()>& f) {
  try {
    f();
  } catch (const UsageError& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("not a UsageError: ") + e.what();
  }
  return "no error";
}

TEST(CliList, ItemsComeInTheOrderGiven) {
  EXPECT_EQ(parse_choice_list("--slice-offsets", "midpoint,interleaved", kOffsets),
            (std::vector<std::string>{"midpoint", "interleaved"}));
  EXPECT_EQ(parse_choice_list("--slice-offsets", "interleaved,midpoint", kOffsets),
            (std::vector<std::string>{"interleaved", "midpoint"}));
  EXPECT_EQ(parse_on_off_list("--epipolar-trees", "off,on"), (std::vector<bool>{false, true}));
  EXPECT_EQ(parse_on_off_list("--shaft-culling", "on,off"), (std::vector<bool>{true, false}));
  auto scale = [](const std::string& item) { return parse_double("--shaft-scale", item, 0.1, 1); };
  EXPECT_EQ(parse_list("--shaft-scale", "1,0.5,0.25", scale),
            (std::vector<double>{1.0, 0.5, 0.25}));
}

TEST(CliList, OneItemIsAListOfOne) {
  EXPECT_EQ(parse_choice_list("--slice-offsets", "midpoint", kOffsets),
            (std::vector<std::string>{"midpoint"}));
  EXPECT_EQ(parse_on_off_list("--epipolar-trees", "on"), (std::vector<bool>{true}));
  auto count = [](const std::string& item) { return parse_int("--slices", item, 1, 512); };
  EXPECT_EQ(parse_list("--slices", "16", count), (std::vector<int>{16}));
}

TEST(CliList, AnUnknownItemNamesTheOptionAndTheAllowedValues) {
  EXPECT_EQ(usage_error([] { parse_choice_list("--slice-offsets", "midpoint,random", kOffsets); }),
            "--slice-offsets: expected one of interleaved|midpoint, got 'random'");
  EXPECT_EQ(usage_error([] { parse_on_off_list("--shaft-culling", "on,yes"); }),
            "--shaft-culling: expected one of on|off, got 'yes'");
  auto scale = [](const std::string& item) { return parse_double("--shaft-scale", item, 0.5, 1); };
  EXPECT_EQ(usage_error([&] { parse_list("--shaft-scale", "1,0.25", scale); }),
            "--shaft-scale: expected a number in [0.5, 1], got '0.25'");
}

TEST(CliList, AnEmptyItemIsRefusedWhereverItIs) {
  EXPECT_EQ(
      usage_error([] { parse_choice_list("--slice-offsets", "midpoint,,interleaved", kOffsets); }),
      "--slice-offsets: an empty item in 'midpoint,,interleaved'");
  for (const char* v : {"", ",", ",on", "on,", "on,,off"})
    EXPECT_EQ(usage_error([&] { parse_on_off_list("--epipolar-trees", v); }),
              "--epipolar-trees: an empty item in '" + std::string(v) + "'")
        << "'" << v << "'";
}

TEST(CliList, AValueGivenTwiceIsRefusedUnlessRepeatsAreAllowed) {
  EXPECT_EQ(usage_error([] { parse_on_off_list("--epipolar-trees", "off,on,off"); }),
            "--epipolar-trees: 'off' is given twice");
  EXPECT_EQ(
      usage_error([] { parse_choice_list("--slice-offsets", "midpoint,midpoint", kOffsets); }),
      "--slice-offsets: 'midpoint' is given twice");
  // The same value in another spelling is the same value.
  auto scale = [](const std::string& item) { return parse_double("--shaft-scale", item, 0.1, 1); };
  EXPECT_EQ(usage_error([&] { parse_list("--shaft-scale", "0.5,1,0.50", scale); }),
            "--shaft-scale: '0.50' is given twice");
  // A vector's components may repeat (`bench --volume-dims 64,64,32`).
  auto dim = [](const std::string& item) { return parse_int("--volume-dims", item, 1, 1024); };
  EXPECT_EQ(parse_list("--volume-dims", "64,64,32", dim, true), (std::vector<int>{64, 64, 32}));
}

}  // namespace
}  // namespace shafts::cli
