#pragma once

// The header of a PLY file (the Stanford polygon format): its grammar, shared by the point-cloud
// reader (recording/) and the mesh loader's pre-check (sim/). What each does with the elements
// (which it needs, which formats it takes, what the counts must fit) is its own policy.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace burrow::io {

enum class PlyScalar { kInt8, kUInt8, kInt16, kUInt16, kInt32, kUInt32, kFloat32, kFloat64 };

/// The type of a name in a property line (both spellings: "uchar" and "uint8", ...), or nothing.
std::optional<PlyScalar> ply_scalar(std::string_view name);
std::size_t ply_size(PlyScalar type);  ///< bytes in a binary file
bool ply_is_integer(PlyScalar type);

enum class PlyFormat { kAscii, kBinaryLittleEndian, kBinaryBigEndian };

struct PlyProperty {
  std::string name;
  PlyScalar type = PlyScalar::kFloat32;  ///< of a list: its items'
  bool is_list = false;
  PlyScalar count_type = PlyScalar::kUInt8;  ///< lists only (an integer type)
};

struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> properties;

  /// Least bytes an instance takes in a binary file: its scalars and its lists' counts.
  std::uint64_t least_binary_bytes() const;
};

struct PlyHeader {
  PlyFormat format = PlyFormat::kAscii;
  std::size_t format_line = 0;  ///< 1-based, for the callers' messages
  std::vector<PlyElement> elements;
  std::size_t blank_lines = 0;  ///< skipped; the spec has none
  std::size_t data_offset = 0;  ///< first byte after the end_header line
  std::size_t lines = 0;        ///< header lines, end_header included
};

/// A header that is not one. The message says what and where ("header line 5 ('...'): ..."),
/// without the file's name, which the caller adds.
struct PlyHeaderError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Headers longer than this are refused (real ones are a few hundred bytes).
inline constexpr std::size_t kMaxPlyHeaderBytes = std::size_t{1} << 20;

/// Parses the header at the start of `text` (the file, or at least its first kMaxPlyHeaderBytes
/// bytes): "ply", then "format <ascii|binary_little_endian|binary_big_endian> 1.0", "element
/// <name> <count>", "property <type> <name>", "property list <count type> <type> <name>",
/// "comment ..." and "obj_info ..." lines, ending with "end_header". Lines end in `\n` or `\r\n`;
/// blank lines are skipped and counted. Refused, with PlyHeaderError: any other line, unknown
/// types, a list counted by a float, a property before any element or twice in one element,
/// an element count that is not a non-negative 64-bit integer, no format line, no end_header
/// within kMaxPlyHeaderBytes.
PlyHeader parse_ply_header(std::string_view text);

}  // namespace burrow::io
