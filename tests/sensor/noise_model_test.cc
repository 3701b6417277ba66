#include "burrow/sensor/noise_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace burrow::sensor {
namespace {

TEST(RgbdNoiseModel, DefaultsMatchClosedForm) {
  const RgbdNoiseModel m;
  EXPECT_EQ(m.validation_error(), std::nullopt);
  EXPECT_DOUBLE_EQ(m.min_range_m, 0.2);
  EXPECT_DOUBLE_EQ(m.max_range_m, 10.0);
  // sigma = 1 mm + 2.4 mm/m^2 r^2.
  EXPECT_NEAR(m.sigma(0.0), 0.001, 1e-15);
  EXPECT_NEAR(m.sigma(1.0), 0.0034, 1e-15);
  EXPECT_NEAR(m.sigma(10.0), 0.241, 1e-15);
  EXPECT_NEAR(m.variance(1.0), 0.0034 * 0.0034, 1e-18);
  EXPECT_NEAR(m.variance(5.0), 0.061 * 0.061, 1e-15);
  EXPECT_NEAR(m.variance(10.0), 0.241 * 0.241, 1e-15);
}

TEST(RgbdNoiseModel, CustomCoefficients) {
  RgbdNoiseModel m;
  m.sigma0_m = 0.002;
  m.k_per_m = 0.005;
  for (double r : {0.3, 1.7, 4.2, 9.9}) {
    const double s = 0.002 + 0.005 * r * r;
    EXPECT_NEAR(m.sigma(r), s, 1e-15) << r;
    EXPECT_NEAR(m.variance(r), s * s, 1e-15) << r;
  }
}

TEST(RgbdNoiseModel, FromStereoIsIntelRmsFormula) {
  // Intel: RMS error [mm] = distance[mm]^2 * subpixel / (focal_px * baseline[mm]).
  const double subpixel = 0.08, focal_px = 674.0, baseline_mm = 50.0;
  const RgbdNoiseModel m = RgbdNoiseModel::from_stereo(subpixel, focal_px, baseline_mm / 1000.0);
  for (double d_mm : {500.0, 2000.0, 7000.0}) {
    const double rms_mm = d_mm * d_mm * subpixel / (focal_px * baseline_mm);
    EXPECT_NEAR((m.sigma(d_mm / 1000.0) - m.sigma0_m) * 1000.0, rms_mm, 1e-9) << d_mm;
  }
  // The default k is this D435 value rounded.
  EXPECT_NEAR(m.k_per_m, RgbdNoiseModel{}.k_per_m, 0.05e-3);
}

TEST(LidarNoiseModel, DefaultsMatchClosedForm) {
  const LidarNoiseModel m;
  EXPECT_EQ(m.validation_error(), std::nullopt);
  EXPECT_DOUBLE_EQ(m.min_range_m, 0.5);
  EXPECT_DOUBLE_EQ(m.max_range_m, 30.0);
  // variance = 0.015^2 + (0.001 r)^2.
  EXPECT_NEAR(m.variance(0.0), 0.000225, 1e-18);
  EXPECT_NEAR(m.variance(10.0), 0.000225 + 0.0001, 1e-18);
  EXPECT_NEAR(m.variance(30.0), 0.000225 + 0.0009, 1e-18);
  EXPECT_NEAR(m.sigma(30.0), std::sqrt(0.001125), 1e-15);
}

TEST(LidarNoiseModel, CustomCoefficients) {
  LidarNoiseModel m;
  m.sigma_c_m = 0.03;
  m.k = 0.004;
  for (double r : {0.6, 3.0, 12.5, 29.0}) {
    EXPECT_NEAR(m.variance(r), 0.03 * 0.03 + (0.004 * r) * (0.004 * r), 1e-15) << r;
  }
}

TEST(NoiseModel, DispatchesToEitherModel) {
  const NoiseModel def;
  EXPECT_EQ(def.kind(), NoiseModel::Kind::kRgbd);
  ASSERT_NE(def.rgbd(), nullptr);
  EXPECT_EQ(def.lidar(), nullptr);

  RgbdNoiseModel rgbd;
  rgbd.k_per_m = 0.003;
  rgbd.max_range_m = 8.0;
  const NoiseModel a = rgbd;
  EXPECT_EQ(a.name(), "rgbd");
  EXPECT_DOUBLE_EQ(a.min_range_m(), 0.2);
  EXPECT_DOUBLE_EQ(a.max_range_m(), 8.0);
  EXPECT_DOUBLE_EQ(a.variance(3.0), (0.001 + 0.003 * 9.0) * (0.001 + 0.003 * 9.0));
  EXPECT_DOUBLE_EQ(a.sigma(3.0), 0.001 + 0.003 * 9.0);

  const NoiseModel b = LidarNoiseModel{};
  EXPECT_EQ(b.kind(), NoiseModel::Kind::kLidar);
  EXPECT_EQ(b.name(), "lidar");
  ASSERT_NE(b.lidar(), nullptr);
  EXPECT_EQ(b.rgbd(), nullptr);
  EXPECT_DOUBLE_EQ(b.min_range_m(), 0.5);
  EXPECT_DOUBLE_EQ(b.max_range_m(), 30.0);
  EXPECT_DOUBLE_EQ(b.variance(20.0), 0.000225 + 0.0004);
  EXPECT_TRUE(b.in_range(0.5));
  EXPECT_TRUE(b.in_range(30.0));
  EXPECT_FALSE(b.in_range(0.49));
  EXPECT_FALSE(b.in_range(30.01));
  EXPECT_EQ(b.validation_error(), std::nullopt);
}

TEST(NoiseModel, ValidationRejectsBadParameters) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  auto rgbd = [](auto edit) {
    RgbdNoiseModel m;
    edit(m);
    return NoiseModel(m).validation_error();
  };
  auto lidar = [](auto edit) {
    LidarNoiseModel m;
    edit(m);
    return NoiseModel(m).validation_error();
  };
  EXPECT_TRUE(rgbd([](RgbdNoiseModel& m) { m.sigma0_m = -0.001; }).has_value());
  EXPECT_TRUE(rgbd([&](RgbdNoiseModel& m) { m.k_per_m = nan; }).has_value());
  EXPECT_TRUE(rgbd([](RgbdNoiseModel& m) { m.min_range_m = 0.0; }).has_value());
  EXPECT_TRUE(rgbd([](RgbdNoiseModel& m) { m.min_range_m = 10.0; }).has_value());
  EXPECT_TRUE(rgbd([&](RgbdNoiseModel& m) { m.max_range_m = inf; }).has_value());
  EXPECT_TRUE(rgbd([](RgbdNoiseModel& m) { m.max_range_m = 2e6; }).has_value());
  // No noise at all would give variance 0, which map::is_valid refuses.
  EXPECT_TRUE(rgbd([](RgbdNoiseModel& m) { m.sigma0_m = m.k_per_m = 0.0; }).has_value());
  // So small that the variance underflows a float.
  EXPECT_TRUE(rgbd([](RgbdNoiseModel& m) { m.sigma0_m = m.k_per_m = 1e-30; }).has_value());
  // Without the constant term the quadratic one alone is enough at a positive min range.
  EXPECT_FALSE(rgbd([](RgbdNoiseModel& m) { m.sigma0_m = 0.0; }).has_value());

  EXPECT_TRUE(lidar([](LidarNoiseModel& m) { m.sigma_c_m = -1.0; }).has_value());
  EXPECT_TRUE(lidar([&](LidarNoiseModel& m) { m.k = inf; }).has_value());
  EXPECT_TRUE(lidar([](LidarNoiseModel& m) { m.max_range_m = 0.4; }).has_value());
  EXPECT_TRUE(lidar([&](LidarNoiseModel& m) { m.min_range_m = nan; }).has_value());
  EXPECT_TRUE(lidar([](LidarNoiseModel& m) { m.sigma_c_m = 1e30; }).has_value());
  const auto reason = lidar([](LidarNoiseModel& m) { m.sigma_c_m = -1.0; });
  ASSERT_TRUE(reason.has_value());
  EXPECT_NE(reason->find("sigma_c_m"), std::string::npos) << *reason;
}

}  // namespace
}  // namespace burrow::sensor
