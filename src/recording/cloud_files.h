#pragma once

// Point-cloud files as recorded by robots and tools: a strict subset of PCD and PLY, and plain
// "x y z" text. Each parser reads a whole file held in memory (so a fuzzer can call it on any
// bytes) and throws io::FormatError, the message starting with `name`, for anything it does not
// support or that is inconsistent: it never reads past the buffer and never allocates more than
// the buffer's size justifies, whatever a header claims.
//
// Points are returned as stored (the sensor frame); NaN or infinite coordinates are kept, as
// drivers mark missing returns with them (the measurement builder skips and counts them).
//
// PCD (Point Cloud Library, versions 0.5-0.7): DATA ascii or binary; FIELDS in any order with
// SIZE, TYPE (F, I, U) and COUNT (default 1) honoured; x, y and z required, each TYPE F, SIZE 4
// or 8, COUNT 1; other fields skipped; WIDTH x HEIGHT must equal POINTS; VIEWPOINT must be the
// identity (give the sensor pose in the poses file instead). Binary data is little-endian and
// must be exactly POINTS records long. DATA binary_compressed (PCL's LZF-compressed, field by
// field layout) is decompressed, its sizes checked against the file before any allocation.
// PLY: format ascii 1.0 or binary_little_endian 1.0 (big-endian rejected); an element "vertex"
// with scalar properties x, y and z of type float or double (float32/float64); every other
// property and element skipped (list properties included, except in the vertex element). What
// follows the vertex element is not read.
// XYZ: one point a line, three numbers separated by blanks; blank lines and lines starting with
// '#' ignored; anything else (fewer or more columns, a word that is not a number) rejected with
// its line number.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "burrow/sensor/point_cloud.h"

namespace burrow::recording {

sensor::PointCloud parse_pcd(std::span<const std::uint8_t> bytes, const std::string& name);
sensor::PointCloud parse_ply(std::span<const std::uint8_t> bytes, const std::string& name);
sensor::PointCloud parse_xyz(std::span<const std::uint8_t> bytes, const std::string& name);

enum class CloudFormat { kPcd, kPly, kXyz };

/// By extension (case-insensitive): .pcd, .ply, and .xyz, .txt or .dat for plain text. Nothing
/// for any other extension.
std::optional<CloudFormat> cloud_format_of(const std::filesystem::path& path);

/// The whole file. Throws io::FormatError naming the file when it cannot be opened or read.
std::vector<std::uint8_t> read_file_bytes(const std::filesystem::path& path);

/// Reads the file with the parser its extension names. Throws io::FormatError naming the file
/// (an unknown extension included).
sensor::PointCloud read_cloud_file(const std::filesystem::path& path);

}  // namespace burrow::recording
