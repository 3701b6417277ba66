// PLY reader: the strict subset described in cloud_files.h.
#include <bit>
#include <cstring>
#include <optional>

#include "burrow/io/npy.h"
#include "burrow/io/ply_header.h"
#include "burrow/recording/cloud_files.h"
#include "burrow/recording/text_scan.h"

namespace burrow::recording {
namespace {

using detail::checked_mul;
using detail::parse_number;

using io::ply_size;
using io::PlyElement;
using io::PlyProperty;
using io::PlyScalar;

[[noreturn]] void fail(const std::string& name, const std::string& what) {
  throw io::FormatError(name + ": " + what);
}

std::uint64_t load_uint(const std::uint8_t* p, std::size_t size) {
  std::uint64_t u = 0;
  for (std::size_t k = 0; k < size; ++k) u |= static_cast<std::uint64_t>(p[k]) << (8 * k);
  return u;
}

// A list's count: negative counts are errors.
std::optional<std::uint64_t> load_list_count(const std::uint8_t* p, PlyScalar t) {
  const std::uint64_t u = load_uint(p, ply_size(t));
  switch (t) {
    case PlyScalar::kInt8:
      if (u & 0x80u) return std::nullopt;
      break;
    case PlyScalar::kInt16:
      if (u & 0x8000u) return std::nullopt;
      break;
    case PlyScalar::kInt32:
      if (u & 0x80000000u) return std::nullopt;
      break;
    case PlyScalar::kFloat32:
    case PlyScalar::kFloat64:
      return std::nullopt;
    default:
      break;
  }
  return u;
}

float load_coordinate(const std::uint8_t* p, PlyScalar t) {
  if (t == PlyScalar::kFloat32)
    return std::bit_cast<float>(static_cast<std::uint32_t>(load_uint(p, 4)));
  return static_cast<float>(std::bit_cast<double>(load_uint(p, 8)));
}

}  // namespace

sensor::PointCloud parse_ply(std::span<const std::uint8_t> bytes, const std::string& name) {
  const std::string_view text = detail::as_text(bytes);
  io::PlyHeader header;
  try {
    header = io::parse_ply_header(text);
  } catch (const io::PlyHeaderError& e) {
    fail(name, e.what());
  }
  if (header.format == io::PlyFormat::kBinaryBigEndian) {
    fail(name, "header line " + std::to_string(header.format_line) +
                   ": binary_big_endian is not supported (only ascii and binary_little_endian)");
  }
  const bool binary = header.format == io::PlyFormat::kBinaryLittleEndian;
  const std::vector<PlyElement>& elements = header.elements;
  std::vector<std::string_view> w;
  std::size_t vertex = elements.size();
  for (std::size_t e = 0; e < elements.size(); ++e) {
    if (elements[e].name == "vertex") {
      vertex = e;
      break;
    }
  }
  if (vertex == elements.size()) fail(name, "no 'vertex' element");
  const PlyElement& ve = elements[vertex];
  int axis_property[3] = {-1, -1, -1};
  for (std::size_t k = 0; k < ve.properties.size(); ++k) {
    const PlyProperty& p = ve.properties[k];
    const int a = p.name == "x" ? 0 : p.name == "y" ? 1 : p.name == "z" ? 2 : -1;
    if (p.is_list) fail(name, "vertex property '" + p.name + "' is a list (not supported)");
    if (a >= 0) {
      if (io::ply_is_integer(p.type)) {
        fail(name, "vertex property '" + p.name + "' must be float or double");
      }
      axis_property[a] = static_cast<int>(k);
    }
  }
  for (int a = 0; a < 3; ++a) {
    if (axis_property[a] < 0) {
      fail(name, std::string("vertex element has no property '") + "xyz"[a] + "'");
    }
  }

  const std::size_t data_offset = header.data_offset;
  sensor::PointCloud cloud;
  if (binary) {
    std::size_t pos = data_offset;
    const std::size_t end = bytes.size();
    auto truncated = [&](const std::string& element) {
      fail(name,
           "truncated in element '" + element + "' (file is " + std::to_string(end) + " bytes)");
    };
    // Elements before the vertices, skipped (each instance consumes at least one byte, so the
    // walk ends within the file whatever the counts say).
    for (std::size_t e = 0; e < vertex; ++e) {
      const PlyElement& el = elements[e];
      if (el.properties.empty()) continue;
      for (std::uint64_t k = 0; k < el.count; ++k) {
        for (const PlyProperty& p : el.properties) {
          if (!p.is_list) {
            if (end - pos < ply_size(p.type)) truncated(el.name);
            pos += ply_size(p.type);
            continue;
          }
          const std::size_t cs = ply_size(p.count_type);
          if (end - pos < cs) truncated(el.name);
          const auto count = load_list_count(bytes.data() + pos, p.count_type);
          if (!count) fail(name, "negative list count in element '" + el.name + "'");
          pos += cs;
          const auto len = checked_mul(*count, ply_size(p.type));
          if (!len || *len > end - pos) truncated(el.name);
          pos += static_cast<std::size_t>(*len);
        }
      }
    }
    std::size_t record = 0;
    std::size_t offset[3] = {0, 0, 0};
    for (std::size_t k = 0; k < ve.properties.size(); ++k) {
      for (int a = 0; a < 3; ++a) {
        if (axis_property[a] == static_cast<int>(k)) offset[a] = record;
      }
      record += ply_size(ve.properties[k].type);
    }
    const auto need = checked_mul(ve.count, record);
    if (!need || *need > end - pos) {
      fail(name, "truncated: " + std::to_string(ve.count) + " vertices of " +
                     std::to_string(record) + " bytes need more than the " +
                     std::to_string(end - pos) + " bytes left in the file");
    }
    cloud.points.resize(static_cast<std::size_t>(ve.count));
    for (std::size_t k = 0; k < cloud.points.size(); ++k) {
      const std::uint8_t* r = bytes.data() + pos + k * record;
      for (int a = 0; a < 3; ++a) {
        cloud.points[k][a] = load_coordinate(
            r + offset[a], ve.properties[static_cast<std::size_t>(axis_property[a])].type);
      }
    }
    return cloud;
  }

  // ASCII: one element instance a line.
  detail::LineReader data(text.substr(data_offset));
  const std::size_t header_lines = header.lines;
  auto next_line = [&](const std::string& element) {
    while (true) {
      const auto line = data.next();
      if (!line) fail(name, "truncated in element '" + element + "'");
      if (!detail::is_blank(*line)) return *line;
    }
  };
  for (std::size_t e = 0; e < vertex; ++e) {
    for (std::uint64_t k = 0; k < elements[e].count; ++k) next_line(elements[e].name);
  }
  // Each vertex line holds at least one character a property (a digit or a separator).
  const auto least = checked_mul(ve.count, ve.properties.size());
  if (!least || *least > bytes.size() - data_offset + 1) {
    fail(name, "truncated: " + std::to_string(ve.count) + " vertices cannot fit in the file");
  }
  cloud.points.reserve(static_cast<std::size_t>(ve.count));
  for (std::uint64_t k = 0; k < ve.count; ++k) {
    const std::string_view line = next_line("vertex");
    const std::size_t n = header_lines + data.line_number();
    detail::split_words(line, w);
    if (w.size() != ve.properties.size()) {
      fail(name, "line " + std::to_string(n) + ": " + std::to_string(w.size()) +
                     " values, the vertex element has " + std::to_string(ve.properties.size()) +
                     " properties");
    }
    Eigen::Vector3f p;
    for (int a = 0; a < 3; ++a) {
      const auto word = w[static_cast<std::size_t>(axis_property[a])];
      const auto v = parse_number<float>(word);
      if (!v) {
        fail(name, "line " + std::to_string(n) + ": '" + std::string(word) + "' is not a number");
      }
      p[a] = *v;
    }
    cloud.points.push_back(p);
  }
  return cloud;
}

}  // namespace burrow::recording
