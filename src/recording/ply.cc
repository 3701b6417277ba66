// PLY reader: the strict subset described in cloud_files.h.
#include <bit>
#include <cstring>
#include <optional>

#include "io/npy.h"
#include "recording/cloud_files.h"
#include "recording/text_scan.h"

namespace burrow::recording {
namespace {

using detail::checked_mul;
using detail::parse_number;

constexpr std::size_t kMaxHeaderLines = 256;

enum class Scalar { kInt8, kUInt8, kInt16, kUInt16, kInt32, kUInt32, kFloat32, kFloat64 };

std::optional<Scalar> scalar_of(std::string_view s) {
  if (s == "char" || s == "int8") return Scalar::kInt8;
  if (s == "uchar" || s == "uint8") return Scalar::kUInt8;
  if (s == "short" || s == "int16") return Scalar::kInt16;
  if (s == "ushort" || s == "uint16") return Scalar::kUInt16;
  if (s == "int" || s == "int32") return Scalar::kInt32;
  if (s == "uint" || s == "uint32") return Scalar::kUInt32;
  if (s == "float" || s == "float32") return Scalar::kFloat32;
  if (s == "double" || s == "float64") return Scalar::kFloat64;
  return std::nullopt;
}

std::size_t size_of(Scalar s) {
  switch (s) {
    case Scalar::kInt8:
    case Scalar::kUInt8:
      return 1;
    case Scalar::kInt16:
    case Scalar::kUInt16:
      return 2;
    case Scalar::kInt32:
    case Scalar::kUInt32:
    case Scalar::kFloat32:
      return 4;
    case Scalar::kFloat64:
      return 8;
  }
  return 0;
}

struct Property {
  std::string name;
  Scalar type = Scalar::kFloat32;
  bool is_list = false;
  Scalar count_type = Scalar::kUInt8;  // lists only
};

struct Element {
  std::string name;
  std::uint64_t count = 0;
  std::vector<Property> properties;
};

[[noreturn]] void fail(const std::string& name, const std::string& what) {
  throw io::FormatError(name + ": " + what);
}

std::uint64_t load_uint(const std::uint8_t* p, std::size_t size) {
  std::uint64_t u = 0;
  for (std::size_t k = 0; k < size; ++k) u |= static_cast<std::uint64_t>(p[k]) << (8 * k);
  return u;
}

// A list's count: negative counts are errors.
std::optional<std::uint64_t> load_list_count(const std::uint8_t* p, Scalar t) {
  const std::uint64_t u = load_uint(p, size_of(t));
  switch (t) {
    case Scalar::kInt8:
      if (u & 0x80u) return std::nullopt;
      break;
    case Scalar::kInt16:
      if (u & 0x8000u) return std::nullopt;
      break;
    case Scalar::kInt32:
      if (u & 0x80000000u) return std::nullopt;
      break;
    case Scalar::kFloat32:
    case Scalar::kFloat64:
      return std::nullopt;
    default:
      break;
  }
  return u;
}

float load_coordinate(const std::uint8_t* p, Scalar t) {
  if (t == Scalar::kFloat32)
    return std::bit_cast<float>(static_cast<std::uint32_t>(load_uint(p, 4)));
  return static_cast<float>(std::bit_cast<double>(load_uint(p, 8)));
}

}  // namespace

sensor::PointCloud parse_ply(std::span<const std::uint8_t> bytes, const std::string& name) {
  const std::string_view text = detail::as_text(bytes);
  detail::LineReader lines(text);
  std::vector<std::string_view> w;
  const auto magic = lines.next();
  if (!magic || *magic != "ply") fail(name, "not a PLY file (it does not start with 'ply')");
  std::vector<Element> elements;
  std::optional<bool> binary;
  while (true) {
    const auto line = lines.next();
    if (!line) fail(name, "the header ends without 'end_header'");
    const std::size_t n = lines.line_number();
    if (n > kMaxHeaderLines) {
      fail(name, "no 'end_header' in the first " + std::to_string(kMaxHeaderLines) + " lines");
    }
    detail::split_words(*line, w);
    if (w.empty()) continue;
    auto line_error = [&](const std::string& what) {
      fail(name, "header line " + std::to_string(n) + ": " + what);
    };
    if (w[0] == "comment" || w[0] == "obj_info") continue;
    if (w[0] == "end_header") break;
    if (w[0] == "format") {
      if (w.size() != 3) line_error("expected 'format <type> 1.0'");
      if (w[2] != "1.0") line_error("version '" + std::string(w[2]) + "' is not 1.0");
      if (w[1] == "ascii") {
        binary = false;
      } else if (w[1] == "binary_little_endian") {
        binary = true;
      } else if (w[1] == "binary_big_endian") {
        line_error("binary_big_endian is not supported (only ascii and binary_little_endian)");
      } else {
        line_error("unknown format '" + std::string(w[1]) + "'");
      }
    } else if (w[0] == "element") {
      if (w.size() != 3) line_error("expected 'element <name> <count>'");
      const auto count = parse_number<std::uint64_t>(w[2]);
      if (!count) line_error("element count '" + std::string(w[2]) + "' is not an integer");
      elements.push_back({std::string(w[1]), *count, {}});
    } else if (w[0] == "property") {
      if (elements.empty()) line_error("property before any element");
      Property p;
      if (w.size() == 5 && w[1] == "list") {
        const auto ct = scalar_of(w[2]);
        const auto it = scalar_of(w[3]);
        if (!ct || !it) line_error("unknown list types");
        if (*ct == Scalar::kFloat32 || *ct == Scalar::kFloat64) {
          line_error("a list count must be an integer type");
        }
        p = {std::string(w[4]), *it, true, *ct};
      } else if (w.size() == 3) {
        const auto t = scalar_of(w[1]);
        if (!t) line_error("unknown property type '" + std::string(w[1]) + "'");
        p = {std::string(w[2]), *t};
      } else {
        line_error("expected 'property <type> <name>' or 'property list <count> <type> <name>'");
      }
      for (const auto& q : elements.back().properties) {
        if (q.name == p.name) line_error("property '" + p.name + "' appears twice");
      }
      elements.back().properties.push_back(p);
    } else {
      line_error("unknown keyword '" + std::string(w[0]) + "'");
    }
  }
  if (!binary) fail(name, "the header has no 'format' line");
  std::size_t vertex = elements.size();
  for (std::size_t e = 0; e < elements.size(); ++e) {
    if (elements[e].name == "vertex") {
      vertex = e;
      break;
    }
  }
  if (vertex == elements.size()) fail(name, "no 'vertex' element");
  const Element& ve = elements[vertex];
  int axis_property[3] = {-1, -1, -1};
  for (std::size_t k = 0; k < ve.properties.size(); ++k) {
    const Property& p = ve.properties[k];
    const int a = p.name == "x" ? 0 : p.name == "y" ? 1 : p.name == "z" ? 2 : -1;
    if (p.is_list) fail(name, "vertex property '" + p.name + "' is a list (not supported)");
    if (a >= 0) {
      if (p.type != Scalar::kFloat32 && p.type != Scalar::kFloat64) {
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

  const std::size_t data_offset = lines.offset();
  sensor::PointCloud cloud;
  if (*binary) {
    std::size_t pos = data_offset;
    const std::size_t end = bytes.size();
    auto truncated = [&](const std::string& element) {
      fail(name,
           "truncated in element '" + element + "' (file is " + std::to_string(end) + " bytes)");
    };
    // Elements before the vertices, skipped (each instance consumes at least one byte, so the
    // walk ends within the file whatever the counts say).
    for (std::size_t e = 0; e < vertex; ++e) {
      const Element& el = elements[e];
      if (el.properties.empty()) continue;
      for (std::uint64_t k = 0; k < el.count; ++k) {
        for (const Property& p : el.properties) {
          if (!p.is_list) {
            if (end - pos < size_of(p.type)) truncated(el.name);
            pos += size_of(p.type);
            continue;
          }
          const std::size_t cs = size_of(p.count_type);
          if (end - pos < cs) truncated(el.name);
          const auto count = load_list_count(bytes.data() + pos, p.count_type);
          if (!count) fail(name, "negative list count in element '" + el.name + "'");
          pos += cs;
          const auto len = checked_mul(*count, size_of(p.type));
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
      record += size_of(ve.properties[k].type);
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
  const std::size_t header_lines = lines.line_number();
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
