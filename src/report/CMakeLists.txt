# burrow::report: what a run writes: the map outputs (map.burrow, .npy, map.png), report.json and
# its self-contained HTML page, and the explorer memory as JSON (resume.json, the node's save).
burrow_module(report PUBLIC burrow::io burrow::explore nlohmann_json::nlohmann_json)
