#include "burrow/io/ply_header.h"

#include <algorithm>

#include "burrow/io/text_lines.h"

namespace burrow::io {

namespace {

// A count of at most 19 digits (fits 64 bits), nothing else.
std::optional<std::uint64_t> count_of(std::string_view s) {
  if (s.empty() || s.size() > 19) return std::nullopt;
  std::uint64_t v = 0;
  for (const char c : s) {
    if (c < '0' || c > '9') return std::nullopt;
    v = v * 10 + static_cast<std::uint64_t>(c - '0');
  }
  return v;
}

}  // namespace

std::optional<PlyScalar> ply_scalar(std::string_view s) {
  if (s == "char" || s == "int8") return PlyScalar::kInt8;
  if (s == "uchar" || s == "uint8") return PlyScalar::kUInt8;
  if (s == "short" || s == "int16") return PlyScalar::kInt16;
  if (s == "ushort" || s == "uint16") return PlyScalar::kUInt16;
  if (s == "int" || s == "int32") return PlyScalar::kInt32;
  if (s == "uint" || s == "uint32") return PlyScalar::kUInt32;
  if (s == "float" || s == "float32") return PlyScalar::kFloat32;
  if (s == "double" || s == "float64") return PlyScalar::kFloat64;
  return std::nullopt;
}

std::size_t ply_size(PlyScalar type) {
  switch (type) {
    case PlyScalar::kInt8:
    case PlyScalar::kUInt8:
      return 1;
    case PlyScalar::kInt16:
    case PlyScalar::kUInt16:
      return 2;
    case PlyScalar::kInt32:
    case PlyScalar::kUInt32:
    case PlyScalar::kFloat32:
      return 4;
    case PlyScalar::kFloat64:
      return 8;
  }
  return 0;
}

bool ply_is_integer(PlyScalar type) {
  return type != PlyScalar::kFloat32 && type != PlyScalar::kFloat64;
}

std::uint64_t PlyElement::least_binary_bytes() const {
  std::uint64_t bytes = 0;
  for (const PlyProperty& p : properties) bytes += ply_size(p.is_list ? p.count_type : p.type);
  return bytes;
}

PlyHeader parse_ply_header(std::string_view text) {
  PlyHeader header;
  bool format_seen = false;
  LineReader lines(text);
  std::vector<std::string_view> w;
  while (true) {
    const std::optional<std::string_view> next = lines.next();
    // A header of at most kMaxPlyHeaderBytes, its last line's end included.
    if (lines.offset() > kMaxPlyHeaderBytes) {
      throw PlyHeaderError("no 'end_header' in the first " + std::to_string(kMaxPlyHeaderBytes) +
                           " bytes");
    }
    if (!next) {
      if (lines.line_number() == 0) throw PlyHeaderError("not a PLY file (it is empty)");
      throw PlyHeaderError("the header ends without 'end_header'");
    }
    const std::string_view line = *next;
    const std::size_t n = lines.line_number();
    const std::string shown(line.substr(0, 40));
    const std::string where = "header line " + std::to_string(n) + " ('" + shown + "')";
    auto bad = [&where](const std::string& what) { throw PlyHeaderError(where + ": " + what); };
    if (n == 1) {
      if (line != "ply") throw PlyHeaderError("not a PLY file: " + where + " is not 'ply'");
      continue;
    }
    split_words(line, w);
    if (w.empty()) {
      ++header.blank_lines;
      continue;
    }
    if (w[0] == "comment" || w[0] == "obj_info") continue;
    if (w[0] == "end_header") {
      if (w.size() != 1) bad("text after end_header");
      break;
    }
    if (w[0] == "format") {
      if (w.size() != 3) bad("expected 'format <type> 1.0'");
      if (w[1] == "ascii") {
        header.format = PlyFormat::kAscii;
      } else if (w[1] == "binary_little_endian") {
        header.format = PlyFormat::kBinaryLittleEndian;
      } else if (w[1] == "binary_big_endian") {
        header.format = PlyFormat::kBinaryBigEndian;
      } else {
        bad("unknown format '" + std::string(w[1]) + "'");
      }
      if (w[2] != "1.0") bad("version '" + std::string(w[2]) + "' is not 1.0");
      if (format_seen) bad("a second format line");
      format_seen = true;
      header.format_line = n;
    } else if (w[0] == "element") {
      if (w.size() != 3) bad("expected 'element <name> <count>'");
      const auto count = count_of(w[2]);
      if (!count) {
        bad("element count '" + std::string(w[2]) + "' is not a non-negative integer");
      }
      header.elements.push_back({std::string(w[1]), *count, {}});
    } else if (w[0] == "property") {
      if (header.elements.empty()) bad("a property before any element");
      PlyProperty p;
      if (w.size() == 5 && w[1] == "list") {
        const auto count_type = ply_scalar(w[2]);
        const auto item_type = ply_scalar(w[3]);
        if (!count_type || !item_type) bad("unknown list types");
        if (!ply_is_integer(*count_type)) bad("a list count must be an integer type");
        p = {std::string(w[4]), *item_type, true, *count_type};
      } else if (w.size() == 3) {
        const auto type = ply_scalar(w[1]);
        if (!type) bad("unknown property type '" + std::string(w[1]) + "'");
        p = {std::string(w[2]), *type};
      } else {
        bad("expected 'property <type> <name>' or 'property list <count> <type> <name>'");
      }
      std::vector<PlyProperty>& properties = header.elements.back().properties;
      if (std::any_of(properties.begin(), properties.end(),
                      [&p](const PlyProperty& q) { return q.name == p.name; })) {
        bad("property '" + p.name + "' appears twice");
      }
      properties.push_back(std::move(p));
    } else {
      throw PlyHeaderError(where + " is not a PLY header line (unknown keyword '" +
                           std::string(w[0]) + "')");
    }
  }
  if (!format_seen) throw PlyHeaderError("the header has no 'format' line");
  header.data_offset = lines.offset();
  header.lines = lines.line_number();
  return header;
}

}  // namespace burrow::io
