#pragma once

// An elevation grid given on the command line (`costmap`, `plan`): a .npy file of heights, NaN
// where unknown.

#include <filesystem>
#include <stdexcept>
#include <string>

#include "burrow/io/npy.h"
#include "commands.h"

namespace burrow::cli {

// Throws UserError naming the file when it is missing, malformed or unreadable.
inline io::Grid2D read_elevation(const std::string& path) {
  if (!std::filesystem::exists(path)) throw UserError("no such file: " + path);
  try {
    return io::read_npy_grid(path);
  } catch (const io::FormatError& e) {
    throw UserError(e.what());
  } catch (const std::runtime_error& e) {  // unreadable: the user's file, not our bug
    throw UserError(path + ": " + e.what());
  }
}

}  // namespace burrow::cli
