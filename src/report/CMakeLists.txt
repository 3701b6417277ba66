# burrow::report: the self-contained HTML page of a mission's report.json.
burrow_module(report PUBLIC burrow::io nlohmann_json::nlohmann_json)
