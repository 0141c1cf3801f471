// The checks shared by every reader: printable message text, path-component names, step
// counts that cannot overflow, duplicates, and the JSON structure limits.
#include "io/input_checks.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <string>

namespace {

using namespace slamlab::input_checks;

TEST(Printable, EscapesControlBytesAndKeepsTextAfterANul) {
  const std::string text("a\nb\tc\0d\x1b[2Je\x7f", 13);
  EXPECT_EQ(printable(text), "a\\nb\\tc\\x00d\\x1b[2Je\\x7f");
}

TEST(Printable, KeepsValidUtf8AndEscapesInvalidBytes) {
  EXPECT_EQ(printable("caf\xc3\xa9 \xe2\x82\xac"), "caf\xc3\xa9 \xe2\x82\xac");
  EXPECT_EQ(printable("x\xff y"), "x\\xff y");
  EXPECT_EQ(printable("\xc3"), "\\xc3");                    // cut sequence
  EXPECT_EQ(printable("\xc0\xaf"), "\\xc0\\xaf");           // overlong '/'
  EXPECT_EQ(printable("\xed\xa0\x80"), "\\xed\\xa0\\x80");  // a surrogate
  EXPECT_EQ(printable("\xc2\x9b"), "\\u009b");              // C1 control
}

TEST(Printable, IsIdempotentAndCutsOnCharacters) {
  const std::string once = printable(std::string("\x01\xff\\x", 4));
  EXPECT_EQ(printable(once), once);
  EXPECT_EQ(printable("\xc3\xa9\xc3\xa9\xc3\xa9", 2), "\xc3\xa9\xc3\xa9...");
  EXPECT_EQ(printable("abc", 3), "abc");
  EXPECT_EQ(quoted(std::string(100, 'x'), 5), "\"xxxxx...\"");
}

TEST(PathComponent, RefusesWhatWouldLeaveOrBreakTheFolder) {
  for (const std::string& bad :
       {std::string(), std::string("."), std::string(".."), std::string("a/b"), std::string("a\\b"),
        std::string("a\nb"), std::string("a\0b", 3), std::string("\xff"),
        std::string(kMaxNameBytes + 1, 'a')}) {
    SCOPED_TRACE(printable(bad));
    EXPECT_TRUE(path_component_problem(bad).has_value());
  }
  for (const std::string good : {"run", "...", ".hidden", "slam-clutter_2", "caf\xc3\xa9"}) {
    EXPECT_FALSE(path_component_problem(good).has_value()) << good;
  }
  EXPECT_FALSE(path_component_problem(std::string(kMaxNameBytes, 'a')).has_value());
  EXPECT_NE(path_component_problem("a/b")->find("byte 2"), std::string::npos);
}

TEST(StepCount, CountsWholeStepsAndRefusesWhatCannotBeCounted) {
  EXPECT_EQ(step_count(10.0, 0.1), 100u);  // 10 / 0.1 is 99.99999999999999 in double
  EXPECT_EQ(step_count(0.05, 0.1), 0u);
  EXPECT_EQ(step_count(static_cast<double>(kMaxSteps), 1.0), kMaxSteps);
  EXPECT_FALSE(step_count(static_cast<double>(kMaxSteps) + 1.0, 1.0));
  EXPECT_FALSE(step_count(1e19, 0.1));
  EXPECT_FALSE(step_count(10.0, 1e-300));  // the quotient overflows to infinity
  EXPECT_FALSE(step_count(1e308, 1e-10));
  EXPECT_FALSE(step_count(10.0, 0.0));
  EXPECT_FALSE(step_count(-1.0, 0.1));
  EXPECT_FALSE(step_count(std::numeric_limits<double>::quiet_NaN(), 0.1));
}

TEST(Coordinates, RangeIsFiniteAndBounded) {
  EXPECT_TRUE(coordinate_in_range(-kMaxCoordinate_m));
  EXPECT_FALSE(coordinate_in_range(1e308));
  EXPECT_FALSE(coordinate_in_range(std::numeric_limits<double>::infinity()));
}

TEST(FirstDuplicate, NamesBothPlaces) {
  EXPECT_FALSE(first_duplicate(std::vector<int>{1, 2, 3}));
  const auto d = first_duplicate(std::vector<std::string>{"ekf", "ukf", "pf", "ukf", "ekf"});
  ASSERT_TRUE(d);
  EXPECT_EQ(d->first, 1u);
  EXPECT_EQ(d->second, 3u);
}

TEST(LineColumn, CountsCharactersNotBytes) {
  EXPECT_EQ(line_column("ab\n\xc3\xa9x", 5), std::make_pair(std::size_t{2}, std::size_t{2}));
  EXPECT_EQ(line_column("ab", 100), std::make_pair(std::size_t{1}, std::size_t{3}));
}

TEST(JsonText, AcceptsOrdinaryDocuments) {
  EXPECT_FALSE(check_json_text(R"({"a": [1, 2, {"b": "x]}"}], "c": {"a": 1}})"));
  EXPECT_FALSE(check_json_text(R"(["a", "a", {"k": 1}, {"k": 2}])"));
  EXPECT_FALSE(check_json_text(R"({"s": "quote \" and brace {"})"));
}

TEST(JsonText, FindsDeepNestingWithoutRecursion) {
  const std::string deep = "{\"a\": " + std::string(100000, '[');
  const auto problem = check_json_text(deep);
  ASSERT_TRUE(problem);
  EXPECT_EQ(problem->offset, 6 + kMaxNestingDepth - 1);
  EXPECT_NE(problem->expected.find("nested at most 64 levels"), std::string::npos);
  EXPECT_EQ(problem->path.rfind("a[0][0]", 0), 0u) << problem->path;
  // Brackets inside strings do not count.
  EXPECT_FALSE(check_json_text("[\"" + std::string(1000, '[') + "\"]"));
  EXPECT_FALSE(check_json_text(std::string(kMaxNestingDepth, '[')));
}

TEST(JsonText, FindsAKeyGivenTwiceWithItsPath) {
  const std::string text = R"({"x": [0, {"k": 1, "j": 2, "k": 3}]})";
  const auto problem = check_json_text(text);
  ASSERT_TRUE(problem);
  EXPECT_EQ(problem->path, "x[1].k");
  EXPECT_EQ(problem->offset, text.rfind("\"k\""));
  EXPECT_EQ(problem->expected, "each key once in its object");
}

TEST(JsonText, FindsAnOverlongString) {
  const std::string text = "{\"d\": \"" + std::string(kMaxStringBytes + 1, 'x') + "\"}";
  const auto problem = check_json_text(text);
  ASSERT_TRUE(problem);
  EXPECT_EQ(problem->path, "d");
  EXPECT_EQ(problem->found, "a string of 1048577 bytes");
  EXPECT_FALSE(check_json_text("\"" + std::string(kMaxStringBytes, 'x') + "\""));
}

}  // namespace
