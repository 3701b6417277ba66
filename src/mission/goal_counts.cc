#include "burrow/mission/goal_counts.h"

#include <cstdint>

namespace burrow::mission {

nlohmann::json goal_counts_json(const std::vector<explore::Decision>& goals) {
  std::int64_t local = 0, approach = 0, travel = 0;
  nlohmann::json last_local = nullptr;
  for (const explore::Decision& d : goals) {
    switch (d.kind) {
      case explore::DecisionKind::kLocalGoal:
        ++local;
        last_local = d.time_s;
        break;
      case explore::DecisionKind::kApproach:
        ++approach;
        break;
      case explore::DecisionKind::kTravel:
        ++travel;
        break;
      default:
        break;
    }
  }
  return {{"local_goal", local},
          {"approach", approach},
          {"travel", travel},
          {"last_local_goal_s", last_local}};
}

}  // namespace burrow::mission
