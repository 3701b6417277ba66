#pragma once

// What the explorer's goals were over a mission, for report.json's "goals_by_kind": how many
// local goals, approaches and travels it chose, and when it last chose a local goal
// (GoalCounts.CountsEachKindAndTheLastLocalGoal, tests/mission/goal_counts_test.cc). A mission
// that ends long after its last local goal spent its end approaching and travelling to what
// its window could not reach.

#include <nlohmann/json.hpp>
#include <vector>

#include "burrow/explore/exploration_core.h"

namespace burrow::mission {

/// {"local_goal": n, "approach": n, "travel": n, "last_local_goal_s": t} over `goals` (the
/// explorer's goals(): every decision that chose a goal or ended the mission);
/// last_local_goal_s is null when there was none.
nlohmann::json goal_counts_json(const std::vector<explore::Decision>& goals);

}  // namespace burrow::mission
