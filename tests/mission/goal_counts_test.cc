// report.json's goals_by_kind: the explorer's goals counted by kind, and the last local goal.

#include "burrow/mission/goal_counts.h"

#include <gtest/gtest.h>

#include <random>

namespace burrow::mission {
namespace {

using explore::Decision;
using explore::DecisionKind;

TEST(GoalCounts, CountsEachKindAndTheLastLocalGoal) {
  EXPECT_EQ(
      goal_counts_json({}),
      (nlohmann::json{
          {"local_goal", 0}, {"approach", 0}, {"travel", 0}, {"last_local_goal_s", nullptr}}));
  // Random sequences against counts kept by hand as they are drawn.
  std::mt19937 rng(7);
  const DecisionKind kinds[] = {DecisionKind::kLocalGoal, DecisionKind::kApproach,
                                DecisionKind::kTravel, DecisionKind::kNoReachableGoal};
  for (int round = 0; round < 50; ++round) {
    std::vector<Decision> goals;
    int counts[4] = {0, 0, 0, 0};
    double last_local = -1.0;
    const int n = static_cast<int>(rng() % 40);
    for (int k = 0; k < n; ++k) {
      Decision d;
      const int kind = static_cast<int>(rng() % 4);
      d.kind = kinds[kind];
      d.time_s = 0.5 * k;
      ++counts[kind];
      if (kind == 0) last_local = d.time_s;
      goals.push_back(d);
    }
    const nlohmann::json j = goal_counts_json(goals);
    EXPECT_EQ(j["local_goal"].get<int>(), counts[0]);
    EXPECT_EQ(j["approach"].get<int>(), counts[1]);
    EXPECT_EQ(j["travel"].get<int>(), counts[2]);
    if (last_local < 0.0) {
      EXPECT_TRUE(j["last_local_goal_s"].is_null());
    } else {
      EXPECT_EQ(j["last_local_goal_s"].get<double>(), last_local);
    }
  }
}

}  // namespace
}  // namespace burrow::mission
