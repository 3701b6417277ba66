#pragma once

// explore::ExplorerMemory as JSON, for the autosave's resume.json: exact (doubles keep every
// bit through nlohmann's shortest round-trip printing), and a reader that names what is wrong.

#include <nlohmann/json.hpp>

#include "burrow/explore/exploration_core.h"

namespace burrow::report {

nlohmann::json explorer_memory_to_json(const explore::ExplorerMemory& memory);

/// Throws std::invalid_argument naming the field for missing fields, wrong types, unknown
/// decision kinds or sizes that do not match; the values' consistency is checked by
/// explore::ExplorationCore::restore_memory.
explore::ExplorerMemory explorer_memory_from_json(const nlohmann::json& j);

}  // namespace burrow::report
