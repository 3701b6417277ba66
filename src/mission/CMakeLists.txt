# burrow::mission: a whole simulated exploration mission (the paper's Figure 2): simulator,
# mapping, exploration, path following, and what a mission writes; also the offline mapping of a
# recorded stream (`burrow map`), which writes the same outputs.
burrow_module(mission PUBLIC burrow::sim burrow::explore burrow::io burrow::report
              nlohmann_json::nlohmann_json)
