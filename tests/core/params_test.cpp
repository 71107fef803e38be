#include <gtest/gtest.h>

#include <cmath>

#include "core/params.h"

namespace trackbench {
namespace {

TEST(Params, RejectsNumberOutsideItsExclusiveBoundWithTheRuleInTheMessage) {
  const auto spec = ParamSpec::number("k_rho", 0.2, "1/s", "gain").greater_than(0);
  EXPECT_FALSE(check_value(spec, 0.5).has_value());
  const auto err = check_value(spec, -0.2);
  ASSERT_TRUE(err.has_value());
  EXPECT_EQ(*err, "expected a number (> 0), got -0.2");
  EXPECT_TRUE(check_value(spec, 0.0).has_value());
}

TEST(Params, RejectsNanAndInfinityEvenWithoutBounds) {
  const auto spec = ParamSpec::number("x", 0.0, "m", "");
  EXPECT_TRUE(check_value(spec, std::nan("")).has_value());
  EXPECT_TRUE(check_value(spec, HUGE_VAL).has_value());
}

TEST(Params, RejectsStringOutsideItsChoices) {
  const auto spec = ParamSpec::string("direction", std::string("ccw"), "").one_of({"ccw", "cw"});
  const auto err = check_value(spec, std::string("left"));
  ASSERT_TRUE(err.has_value());
  EXPECT_EQ(*err, "expected a string (one of: ccw, cw), got 'left'");
}

TEST(Params, ChecksListLengthAndMatrixShape) {
  const auto list = ParamSpec::number_list("center", NumberList{0, 0}, "m", "").with_length(2);
  EXPECT_EQ(*check_value(list, NumberList{1, 2, 3}), "expected a list of numbers (2 numbers), got 3 numbers");
  const auto mat = ParamSpec::number_matrix("schedule", std::nullopt, "", "").with_shape(-1, 3);
  EXPECT_FALSE(check_value(mat, NumberMatrix{{0, 1, 2}, {1, 2, 3}}).has_value());
  EXPECT_TRUE(check_value(mat, NumberMatrix{{0, 1, 2}, {1, 2}}).has_value());
}

TEST(Params, FormatsValuesAsShortestRoundTrippingYaml) {
  EXPECT_EQ(format_value(0.1), "0.1");
  EXPECT_EQ(format_value(NumberMatrix{{0, 1.5}, {2, -3}}), "[[0, 1.5], [2, -3]]");
  EXPECT_EQ(format_value(true), "true");
  EXPECT_EQ(std::stod(format_value(1.0 / 3.0)), 1.0 / 3.0);
}

TEST(Params, DefaultsOfRefusesARequiredKey) {
  EXPECT_THROW(defaults_of({ParamSpec::number("x", std::nullopt, "m", "")}), std::invalid_argument);
  const ParamSet set = defaults_of({ParamSpec::integer("n", 10, "")});
  EXPECT_EQ(set.integer("n"), 10);
}

}  // namespace
}  // namespace trackbench
