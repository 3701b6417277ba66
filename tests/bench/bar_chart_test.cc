#include "bar_chart.h"

#include <gtest/gtest.h>

#include <stdexcept>

namespace burrow::bench {
namespace {

TEST(LinearTickStep, IsOneTwoOrFiveTimesAPowerOfTenGivingAtMostFiveSteps) {
  EXPECT_DOUBLE_EQ(linear_tick_step(10.0), 2.0);
  EXPECT_DOUBLE_EQ(linear_tick_step(7.0), 2.0);  // 7 / 5 = 1.4 -> 2
  EXPECT_DOUBLE_EQ(linear_tick_step(1.0), 0.2);
  EXPECT_DOUBLE_EQ(linear_tick_step(50.0), 10.0);
  EXPECT_NEAR(linear_tick_step(0.3), 0.1, 1e-15);  // 0.06 -> 0.1
  EXPECT_DOUBLE_EQ(linear_tick_step(20.0), 5.0);   // 4 -> 5
}

// The default 960 x 480 picture: plot area x 40..940, y 40..450 (410 px high). One group of two
// series: bars from x = 40 + 90 = 130, 360 px wide each.
TEST(DrawBarChart, BarHeightsAreProportionalToTheValues) {
  const io::Rgb red{200, 0, 0}, blue{0, 0, 200};
  const io::RgbImage img = draw_bar_chart(1, {{"a", red, {1.0}}, {"b", blue, {0.5}}});
  ASSERT_EQ(img.width(), 960);
  ASSERT_EQ(img.height(), 480);
  // The axis goes up to 1.0 (a multiple of the 0.2 step): bar a fills the plot height,
  // bar b half of it (its top at 450 - 205 = 245).
  EXPECT_EQ(img.at(300, 42), red);
  EXPECT_EQ(img.at(300, 448), red);
  EXPECT_EQ(img.at(600, 247), blue);
  EXPECT_EQ(img.at(600, 448), blue);
  EXPECT_NE(img.at(600, 241), blue);
  EXPECT_NE(img.at(300, 36), red);
  // The legend: a square per series, in order, at the top left.
  EXPECT_EQ(img.at(55, 20), red);
  EXPECT_EQ(img.at(79, 20), blue);
}

TEST(DrawBarChart, LogScaleSpansDecadesFromTheFloor) {
  const io::Rgb green{0, 150, 0};
  BarChartOptions o;
  o.log_scale = true;
  o.log_floor = 0.01;
  // 0.01 .. 100: four decades over 410 px; the value 1 reaches 450 - 205 = 245.
  const io::RgbImage img = draw_bar_chart(2, {{"g", green, {100.0, 1.0}}}, o);
  const int second_bar_x = 40 + 450 + 45 + 100;  // group 2 starts at 490, its bar 45 px in
  EXPECT_EQ(img.at(second_bar_x, 247), green);
  EXPECT_NE(img.at(second_bar_x, 241), green);
  EXPECT_EQ(img.at(100, 42), green);  // 100 is the top of the axis
}

TEST(DrawBarChart, RejectsAnEmptyChart) {
  EXPECT_THROW(draw_bar_chart(0, {{"a", {}, {1.0}}}), std::invalid_argument);
  EXPECT_THROW(draw_bar_chart(1, {}), std::invalid_argument);
}

}  // namespace
}  // namespace burrow::bench
