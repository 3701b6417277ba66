# burrow::offline: a map built from a recorded stream of clouds and poses (`burrow map`), with a
# robot profile's mapping configuration, written as a mission writes its outputs. Needs nothing
# of the simulator.
burrow_module(offline PUBLIC burrow::robot burrow::report burrow::sensor nlohmann_json::nlohmann_json)
