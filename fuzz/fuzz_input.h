#pragma once

// Shared by the fuzz targets: the readers under test take paths (they stat, open and read the
// file as a user's file is read), so each input is written to a scratch file first. The file
// lives in the system's temporary directory and is named after the process, so parallel fuzzers
// (-jobs=N) do not collide.

#include <unistd.h>
#include <xxhash.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <string>
#include <system_error>

namespace burrow::fuzz {

// Writes `size` bytes to the scratch file `<tmp>/burrow-fuzz-<pid>-<name>` and returns its path.
// Aborts (a fuzzer bug, not a finding) when the file cannot be written.
// The file is removed when the process exits normally (libFuzzer's end of a time-limited run),
// so that fuzzing leaves nothing behind; a crash leaves it for the user to look at.
inline std::filesystem::path write_input(const char* name, const std::uint8_t* data,
                                         std::size_t size, const void* tail = nullptr,
                                         std::size_t tail_size = 0) {
  struct RemovedAtExit {
    std::set<std::filesystem::path> paths;
    ~RemovedAtExit() {
      for (const auto& p : paths) {
        std::error_code ec;
        std::filesystem::remove(p, ec);
      }
    }
  };
  static RemovedAtExit scratch;
  const std::filesystem::path path = std::filesystem::temp_directory_path() /
                                     ("burrow-fuzz-" + std::to_string(::getpid()) + "-" + name);
  scratch.paths.insert(path);
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) std::abort();
  if ((size > 0 && std::fwrite(data, 1, size, f) != size) ||
      (tail_size > 0 && std::fwrite(tail, 1, tail_size, f) != tail_size)) {
    std::abort();
  }
  if (std::fclose(f) != 0) std::abort();
  return path;
}

// For the map file readers, whose files end in the XXH3-64 of what comes before: read(path) of
// the input with its checksum appended, so that mutations get past the checksum to the header
// and the content's validation, then of the raw input (the checksum-mismatch path).
template <class Read>
void read_with_checksum_and_raw(const char* name, const std::uint8_t* data, std::size_t size,
                                Read&& read) {
  const std::uint64_t checksum = XXH3_64bits(data, size);
  std::uint8_t tail[8];
  for (int k = 0; k < 8; ++k) tail[k] = static_cast<std::uint8_t>(checksum >> (8 * k));
  read(write_input(name, data, size, tail, sizeof tail));
  read(write_input(name, data, size));
}

}  // namespace burrow::fuzz
