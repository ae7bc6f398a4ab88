// APA-style results text.
#include "tava/stats/format.hpp"

#include <gtest/gtest.h>

#include <limits>

namespace {

using namespace tava::stats;

TEST(Format, PValues) {
  EXPECT_EQ(format_p(0.0004), "p < .001");
  EXPECT_EQ(format_p(0.0), "p < .001");
  EXPECT_EQ(format_p(0.0231), "p = .023");
  EXPECT_EQ(format_p(0.5), "p = .500");
  EXPECT_EQ(format_p(1.0), "p = 1.000");
  EXPECT_EQ(format_p(std::nullopt), "p undefined");
}

TEST(Format, FTestAsThePaperWritesIt) {
  EXPECT_EQ(format_f_test(2, 46, 14.1578, 0.00001), "F(2, 46) = 14.16, p < .001");
  EXPECT_EQ(format_f_test(1.5213, 34.99, 3.2, 0.0612), "F(1.52, 34.99) = 3.20, p = .061");
  EXPECT_EQ(format_f_test(1, 9, std::numeric_limits<double>::infinity(), 0.0), "F(1, 9) = ∞, p < .001");
  EXPECT_EQ(format_f_test(2, 4, std::nullopt, std::nullopt), "F(2, 4) = undefined, p undefined");
}

TEST(Format, NumbersAndMarks) {
  EXPECT_EQ(fixed(-0.0001, 2), "0.00");
  EXPECT_EQ(fixed(-1.5, 1), "−1.5");
  EXPECT_EQ(fixed(-std::numeric_limits<double>::infinity(), 2), "−∞");
  EXPECT_EQ(no_leading_zero(0.3812, 2), ".38");
  EXPECT_EQ(no_leading_zero(-0.051, 2), "−.05");
  EXPECT_EQ(format_df(46.0), "46");
  EXPECT_EQ(format_df(46.004), "46.00");
  EXPECT_EQ(significance_mark(0.0009), "***");
  EXPECT_EQ(significance_mark(0.009), "**");
  EXPECT_EQ(significance_mark(0.049), "*");
  EXPECT_EQ(significance_mark(0.05), "");
  EXPECT_EQ(significance_mark(std::nullopt), "");
}

}  // namespace
