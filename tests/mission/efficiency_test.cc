// EfficiencyTracker: the first sample at or above each threshold, its JSON and its resume form.

#include "burrow/mission/efficiency.h"

#include <gtest/gtest.h>

#include <limits>
#include <stdexcept>

namespace burrow::mission {
namespace {

TEST(EfficiencyTracker, EachThresholdAtTheFirstSampleThatReachesIt) {
  EfficiencyTracker e;
  // Coverage 0.2, 0.5, 0.89, 0.95, 0.99 at t = 0, 2, 4, 6, 8 s; distance 3 m per sample.
  const double coverage[] = {0.2, 0.5, 0.89, 0.95, 0.99};
  const double observed[] = {0.3, 0.6, 0.9, 0.989, 0.995};
  for (int k = 0; k < 5; ++k) e.add(2.0 * k, 3.0 * k, coverage[k], observed[k]);
  ASSERT_TRUE(e.coverage().at[0] && e.coverage().at[1] && e.coverage().at[2]);
  EXPECT_EQ(e.coverage().at[0]->t_s, 2.0);  // 0.5 is reached at exactly 0.5
  EXPECT_EQ(e.coverage().at[1]->t_s, 6.0);
  EXPECT_EQ(e.coverage().at[2]->t_s, 8.0);
  EXPECT_EQ(e.coverage().at[2]->distance_m, 12.0);
  EXPECT_EQ(e.observed().at[0]->t_s, 2.0);
  EXPECT_EQ(e.observed().at[1]->t_s, 4.0);
  EXPECT_EQ(e.observed().at[2]->t_s, 8.0);
  // A later dip does not move a crossing.
  e.add(10.0, 13.0, 0.5, 0.5);
  EXPECT_EQ(e.coverage().at[2]->t_s, 8.0);

  const nlohmann::json j = e.report_json(20.0, 30.0);
  EXPECT_EQ(j["coverage"]["t90_s"].get<double>(), 6.0);
  EXPECT_EQ(j["observed_coverage"]["distance_t90_m"].get<double>(), 6.0);
  EXPECT_EQ(j["end_s"].get<double>(), 20.0);
  EXPECT_EQ(j["end_distance_m"].get<double>(), 30.0);
  EXPECT_DOUBLE_EQ(j["end_over_t99_observed"].get<double>(), 20.0 / 8.0);
}

TEST(EfficiencyTracker, ThresholdsNeverReachedAreNull) {
  EfficiencyTracker e;
  e.add(0.0, 0.0, 0.1, 0.6);
  const nlohmann::json j = e.report_json(5.0, 1.0);
  EXPECT_TRUE(j["coverage"]["t50_s"].is_null());
  EXPECT_TRUE(j["coverage"]["distance_t99_m"].is_null());
  EXPECT_EQ(j["observed_coverage"]["t50_s"].get<double>(), 0.0);
  EXPECT_TRUE(j["observed_coverage"]["t90_s"].is_null());
  EXPECT_TRUE(j["end_over_t99_observed"].is_null());
}

TEST(EfficiencyTracker, ResumeFormRoundTripsAndBadOnesAreRefused) {
  EfficiencyTracker e;
  e.add(0.0, 0.0, 0.4, 0.5);
  e.add(2.0, 1.5, 0.92, 0.95);
  const EfficiencyTracker back = EfficiencyTracker::from_json(e.to_json());
  EXPECT_EQ(back, e);
  // Samples go on after the resume as they would have.
  EfficiencyTracker a = e, b = back;
  a.add(4.0, 3.0, 0.99, 0.99);
  b.add(4.0, 3.0, 0.99, 0.99);
  EXPECT_EQ(a, b);

  nlohmann::json bad = e.to_json();
  bad["coverage"]["t99_s"] = 1.0;  // a time without a distance
  EXPECT_THROW(EfficiencyTracker::from_json(bad), std::invalid_argument);
  bad = e.to_json();
  bad["coverage"]["t90_s"] = 0.5;  // T90 before T50
  EXPECT_THROW(EfficiencyTracker::from_json(bad), std::invalid_argument);
  bad = e.to_json();
  bad["last_t_s"] = 1.0;  // a crossing after the last sample
  EXPECT_THROW(EfficiencyTracker::from_json(bad), std::invalid_argument);
  bad = e.to_json();
  bad.erase("observed_coverage");
  EXPECT_THROW(EfficiencyTracker::from_json(bad), std::invalid_argument);
}

TEST(EfficiencyTracker, SamplesOutOfOrderOrNotFiniteAreRefused) {
  EfficiencyTracker e;
  e.add(2.0, 1.0, 0.1, 0.1);
  EXPECT_THROW(e.add(1.0, 1.0, 0.1, 0.1), std::invalid_argument);
  EXPECT_THROW(e.add(3.0, 0.5, 0.1, 0.1), std::invalid_argument);
  EXPECT_THROW(e.add(3.0, 2.0, std::numeric_limits<double>::quiet_NaN(), 0.1),
               std::invalid_argument);
}

}  // namespace
}  // namespace burrow::mission
