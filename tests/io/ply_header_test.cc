#include "burrow/io/ply_header.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

namespace burrow::io {
namespace {

using ::testing::HasSubstr;

std::string error_of(const std::string& text) {
  try {
    parse_ply_header(text);
  } catch (const PlyHeaderError& e) {
    return e.what();
  }
  return "";
}

TEST(PlyHeader, ReadsElementsPropertiesFormatAndWhereTheDataStarts) {
  const std::string header =
      "ply\r\nformat binary_little_endian 1.0\r\ncomment made by hand\r\n"
      "element vertex 3\r\nproperty float x\r\nproperty double y\r\nproperty uint8 flags\r\n"
      "obj_info anything\r\n\r\nelement face 1\r\nproperty list uchar int vertex_indices\r\n"
      "end_header\r\n";
  const PlyHeader h = parse_ply_header(header + "DATA");
  EXPECT_EQ(h.format, PlyFormat::kBinaryLittleEndian);
  EXPECT_EQ(h.format_line, 2u);
  EXPECT_EQ(h.blank_lines, 1u);
  EXPECT_EQ(h.lines, 12u);
  EXPECT_EQ(h.data_offset, header.size());
  ASSERT_EQ(h.elements.size(), 2u);
  EXPECT_EQ(h.elements[0].name, "vertex");
  EXPECT_EQ(h.elements[0].count, 3u);
  ASSERT_EQ(h.elements[0].properties.size(), 3u);
  EXPECT_EQ(h.elements[0].properties[1].name, "y");
  EXPECT_EQ(h.elements[0].properties[1].type, PlyScalar::kFloat64);
  EXPECT_FALSE(h.elements[0].properties[1].is_list);
  EXPECT_EQ(h.elements[0].least_binary_bytes(), 4u + 8u + 1u);
  const PlyProperty& list = h.elements[1].properties[0];
  EXPECT_TRUE(list.is_list);
  EXPECT_EQ(list.count_type, PlyScalar::kUInt8);
  EXPECT_EQ(list.type, PlyScalar::kInt32);
  EXPECT_EQ(h.elements[1].least_binary_bytes(), 1u);  // the count; the items may be none
}

TEST(PlyHeader, EveryTypeNameHasItsSize) {
  const struct {
    const char* name;
    std::size_t size;
    bool integer;
  } types[] = {
      {"char", 1, true},   {"int8", 1, true},     {"uchar", 1, true},   {"uint8", 1, true},
      {"short", 2, true},  {"int16", 2, true},    {"ushort", 2, true},  {"uint16", 2, true},
      {"int", 4, true},    {"int32", 4, true},    {"uint", 4, true},    {"uint32", 4, true},
      {"float", 4, false}, {"float32", 4, false}, {"double", 8, false}, {"float64", 8, false}};
  for (const auto& t : types) {
    const auto s = ply_scalar(t.name);
    ASSERT_TRUE(s.has_value()) << t.name;
    EXPECT_EQ(ply_size(*s), t.size) << t.name;
    EXPECT_EQ(ply_is_integer(*s), t.integer) << t.name;
  }
  EXPECT_FALSE(ply_scalar("half").has_value());
  EXPECT_FALSE(ply_scalar("Float").has_value());
}

TEST(PlyHeader, RefusesWhatTheGrammarHasNoPlaceForSayingWhere) {
  const std::string good =
      "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n0\n";
  ASSERT_EQ(parse_ply_header(good).elements.size(), 1u);
  const struct {
    std::string from, to, message;
  } cases[] = {
      {"ply\n", "Ply\n", "not a PLY file: header line 1 ('Ply') is not 'ply'"},
      {"format ascii 1.0", "format ascii", "header line 2 ('format ascii'): expected 'format"},
      {"format ascii 1.0", "format ascii 1.1", "version '1.1' is not 1.0"},
      {"format ascii 1.0", "format text 1.0", "unknown format 'text'"},
      {"format ascii 1.0\n", "", "the header has no 'format' line"},
      {"format ascii 1.0\n", "format ascii 1.0\nformat ascii 1.0\n", "a second format line"},
      {"element vertex 1", "element vertex -1", "element count '-1' is not a non-negative integer"},
      {"element vertex 1", "element vertex 99999999999999999999",
       "element count '99999999999999999999' is not"},
      {"element vertex 1", "element vertex", "expected 'element <name> <count>'"},
      {"element vertex 1\n", "", "header line 3 ('property float x'): a property before any"},
      {"property float x", "property fleat x", "unknown property type 'fleat'"},
      {"property float x", "property float", "expected 'property <type> <name>'"},
      {"property float x", "property list float int x", "a list count must be an integer type"},
      {"property float x", "property list uchar half x", "unknown list types"},
      {"property float x", "property float x\nproperty int x", "property 'x' appears twice"},
      {"end_header", "end_headep", "header line 5 ('end_headep') is not a PLY header line"},
      {"end_header", "end_header now", "text after end_header"},
      {"end_header\n0\n", "", "the header ends without 'end_header'"},
  };
  for (const auto& c : cases) {
    std::string text = good;
    text.replace(text.find(c.from), c.from.size(), c.to);
    EXPECT_THAT(error_of(text), HasSubstr(c.message)) << c.to;
  }
  EXPECT_THAT(error_of(""), HasSubstr("not a PLY file"));
}

TEST(PlyHeader, AHeaderLongerThanTheLimitIsRefusedWithoutReadingOn) {
  // A comment line running past the limit, and a file of comments that never ends its header.
  const std::string start = "ply\nformat ascii 1.0\n";
  const std::string long_line = start + "comment " + std::string(kMaxPlyHeaderBytes, 'a') + "\n";
  EXPECT_THAT(error_of(long_line), HasSubstr("no 'end_header' in the first 1048576 bytes"));
  std::string many = start;
  while (many.size() <= kMaxPlyHeaderBytes) many += "comment more\n";
  EXPECT_THAT(error_of(many + "end_header\n"), HasSubstr("no 'end_header' in the first"));
}

}  // namespace
}  // namespace burrow::io
