# burrow::mission: a whole simulated exploration mission (the paper's Figure 2): simulator,
# mapping, exploration, path following, the soak, and what a mission writes.
burrow_module(mission PUBLIC burrow::sim burrow::robot burrow::explore burrow::io burrow::report
              nlohmann_json::nlohmann_json)
# Every file here instantiates the same nlohmann::json code: one translation unit generates it
# once (see apps/burrow/CMakeLists.txt).
set_target_properties(burrow_mission PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 0)
