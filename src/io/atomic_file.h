#pragma once

// Writing a file so that a crash never leaves a half-written one at its path: the bytes go to a
// hidden temporary file in the same directory, which is flushed to disk and then renamed over the
// target (rename within one file system is atomic on POSIX). Readers see the old file or the new
// one, never a mixture.

#include <cstddef>
#include <filesystem>
#include <string>

namespace burrow::io {

class AtomicFileWriter {
 public:
  /// Creates the temporary file next to `path`. `what` names the caller in error messages
  /// (e.g. "write_npy"). Throws std::runtime_error naming `path` when it cannot.
  AtomicFileWriter(std::filesystem::path path, std::string what);
  /// Removes the temporary file unless commit() succeeded.
  ~AtomicFileWriter();
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;

  /// Appends bytes; throws std::runtime_error naming the file on failure (disk full, ...).
  void write(const void* data, std::size_t size);
  /// Flushes to disk and renames into place. After it the writer is spent.
  void commit();

 private:
  [[noreturn]] void fail(const std::string& action, int err) const;

  std::filesystem::path path_;
  std::filesystem::path temp_path_;
  std::string what_;
  int fd_ = -1;
  bool committed_ = false;
};

/// Convenience: the whole file from one buffer.
void write_file_atomically(const std::filesystem::path& path, const void* data, std::size_t size,
                           const std::string& what);

}  // namespace burrow::io
