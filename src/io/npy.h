#pragma once

// NumPy .npy arrays (format versions 1.0-3.0, little-endian, C order), the format the CLI
// reads elevation grids from and writes layers to.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace burrow::io {

/// A file that cannot be read as what it claims to be. The message names the file and what is
/// wrong with it.
struct FormatError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

enum class DType { kFloat32, kFloat64, kUInt8, kInt16, kInt32, kInt64, kUInt16, kBool };

const char* dtype_name(DType t);  // numpy's descr, e.g. "<f4"
std::size_t dtype_size(DType t);

struct NpyArray {
  std::vector<std::size_t> shape;  ///< e.g. {rows, cols}
  DType dtype = DType::kFloat32;
  std::vector<std::byte> data;  ///< shape product * dtype_size bytes, C order, little-endian

  std::size_t size() const;  ///< number of elements
  /// Element k converted to double (NaN stays NaN).
  double at(std::size_t k) const;
};

/// Reads a whole .npy file. Throws FormatError for anything that is not a well-formed
/// little-endian C-order array of a supported dtype (Fortran order, big-endian, object arrays,
/// truncated data, a header that lies about the size).
/// Also rejected: bytes after the data. numpy itself ignores them, but a file longer than its
/// header says is far more often a wrong shape or a corrupt write than a deliberate append, and
/// silently reading the first part would hide that. Accepted: padding that is not a multiple of
/// 64 (older numpy used 16), and Python 2 "3L" shape integers. Never allocates more than the
/// file's size, whatever the header claims.
NpyArray read_npy(const std::filesystem::path& path);

/// A 2-D array of doubles, row-major, as the terrain CLI wants it. Requires a 2-D float32 or
/// float64 array; throws FormatError otherwise.
struct Grid2D {
  std::size_t rows = 0;
  std::size_t cols = 0;
  std::vector<double> values;  ///< rows * cols, element [i][j] at i * cols + j
};
Grid2D read_npy_grid(const std::filesystem::path& path);

/// Writers: 2-D C-order arrays (rows, cols). Throw std::runtime_error naming the file on I/O
/// failure.
void write_npy(const std::filesystem::path& path, const float* data, std::size_t rows,
               std::size_t cols);
void write_npy(const std::filesystem::path& path, const double* data, std::size_t rows,
               std::size_t cols);
void write_npy(const std::filesystem::path& path, const std::uint8_t* data, std::size_t rows,
               std::size_t cols);
/// Any shape and dtype (version 1.0, or 2.0 if the header needs more than 64 KiB). Throws
/// std::invalid_argument when data.size() does not match the shape.
void write_npy(const std::filesystem::path& path, const NpyArray& array);

// All writers go through a temporary file in the same directory that is renamed into place, so
// the path holds either the old file or the complete new one, never a partial write.

}  // namespace burrow::io
