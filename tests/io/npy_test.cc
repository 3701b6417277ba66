#include "burrow/io/npy.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "temp_dir.h"

namespace burrow::io {
namespace {

using testing::read_bytes;
using testing::TempDir;
using testing::write_bytes;

template <class T>
std::string bytes_of(const std::vector<T>& v) {
  std::string s(v.size() * sizeof(T), '\0');
  if (!v.empty()) std::memcpy(s.data(), v.data(), s.size());
  return s;
}

// A .npy file built by hand, independently of the writer: preamble, `dict` padded with spaces
// and a newline so the data starts at a multiple of `align`, then `data`.
std::string npy_file(int major, const std::string& dict, const std::string& data,
                     std::size_t align = 64) {
  const std::size_t pre = major == 1 ? 10 : 12;
  std::string header = dict;
  while ((pre + header.size() + 1) % align != 0) header += ' ';
  header += '\n';
  std::string out("\x93NUMPY", 6);
  out += static_cast<char>(major);
  out += '\0';
  const std::size_t n = header.size();
  out += static_cast<char>(n & 0xff);
  out += static_cast<char>((n >> 8) & 0xff);
  if (major != 1) {
    out += static_cast<char>((n >> 16) & 0xff);
    out += static_cast<char>((n >> 24) & 0xff);
  }
  return out + header + data;
}

std::string dict(const std::string& descr, const std::string& shape, bool fortran = false) {
  return "{'descr': '" + descr + "', 'fortran_order': " + (fortran ? "True" : "False") +
         ", 'shape': " + shape + ", }";
}

// The FormatError message read_npy gives for `path`, or "" if it reads fine.
std::string read_error(const std::filesystem::path& path) {
  try {
    read_npy(path);
  } catch (const FormatError& e) {
    return e.what();
  }
  return "";
}

std::uint32_t bits(float f) {
  return std::bit_cast<std::uint32_t>(f);
}
std::uint64_t bits(double d) {
  return std::bit_cast<std::uint64_t>(d);
}

// ---------------------------------------------------------------------------------------------
// Round trips

TEST(NpyRoundTrip, Float32OddShapesKeepEveryBit) {
  TempDir dir;
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1e3f, 1e3f);
  const std::pair<std::size_t, std::size_t> shapes[] = {{1, 1}, {3, 5}, {7, 1}, {1, 9},
                                                        {0, 4}, {4, 0}, {0, 0}, {33, 17}};
  for (auto [rows, cols] : shapes) {
    std::vector<float> v(rows * cols);
    for (float& x : v) x = u(rng);
    if (v.size() >= 4) {
      v[0] = std::numeric_limits<float>::quiet_NaN();
      v[1] = -0.0f;
      v[2] = std::numeric_limits<float>::infinity();
      v[3] = std::numeric_limits<float>::denorm_min();
    }
    const auto path = dir / ("f4_" + std::to_string(rows) + "x" + std::to_string(cols) + ".npy");
    write_npy(path, v.data(), rows, cols);
    const NpyArray a = read_npy(path);
    EXPECT_EQ(a.dtype, DType::kFloat32);
    ASSERT_EQ(a.shape, (std::vector<std::size_t>{rows, cols}));
    ASSERT_EQ(a.size(), v.size());
    ASSERT_EQ(a.data.size(), v.size() * 4);
    const Grid2D g = read_npy_grid(path);
    EXPECT_EQ(g.rows, rows);
    EXPECT_EQ(g.cols, cols);
    ASSERT_EQ(g.values.size(), v.size());
    for (std::size_t k = 0; k < v.size(); ++k) {
      float back;
      std::memcpy(&back, a.data.data() + 4 * k, 4);
      EXPECT_EQ(bits(back), bits(v[k])) << k;
      EXPECT_EQ(bits(g.values[k]), bits(static_cast<double>(v[k]))) << k;
      EXPECT_EQ(bits(a.at(k)), bits(static_cast<double>(v[k]))) << k;
    }
  }
}

TEST(NpyRoundTrip, Float64AndUInt8) {
  TempDir dir;
  std::vector<double> d = {1.0 / 3.0, -2.5e300, std::numeric_limits<double>::quiet_NaN(),
                           0.0,       -0.0,     5e-324};
  write_npy(dir / "f8.npy", d.data(), 2, 3);
  const NpyArray a = read_npy(dir / "f8.npy");
  EXPECT_EQ(a.dtype, DType::kFloat64);
  EXPECT_EQ(a.shape, (std::vector<std::size_t>{2, 3}));
  const Grid2D g = read_npy_grid(dir / "f8.npy");
  for (std::size_t k = 0; k < d.size(); ++k) EXPECT_EQ(bits(g.values[k]), bits(d[k])) << k;

  std::vector<std::uint8_t> u(5 * 3);
  for (std::size_t k = 0; k < u.size(); ++k) u[k] = static_cast<std::uint8_t>(k * 37);
  write_npy(dir / "u1.npy", u.data(), 5, 3);
  const NpyArray b = read_npy(dir / "u1.npy");
  EXPECT_EQ(b.dtype, DType::kUInt8);
  EXPECT_EQ(b.shape, (std::vector<std::size_t>{5, 3}));
  for (std::size_t k = 0; k < u.size(); ++k) EXPECT_EQ(b.at(k), u[k]) << k;
  // read_npy_grid is for floating-point grids only.
  EXPECT_THROW(read_npy_grid(dir / "u1.npy"), FormatError);
}

TEST(NpyRoundTrip, EveryDTypeAndRankThroughNpyArray) {
  TempDir dir;
  const DType types[] = {DType::kFloat32, DType::kFloat64, DType::kUInt8,  DType::kInt16,
                         DType::kInt32,   DType::kInt64,   DType::kUInt16, DType::kBool};
  const std::vector<std::vector<std::size_t>> shapes = {{}, {5}, {0}, {2, 3, 4}, {1, 1, 1, 1}};
  std::mt19937 rng(11);
  int n = 0;
  for (DType t : types) {
    for (const auto& shape : shapes) {
      NpyArray a;
      a.dtype = t;
      a.shape = shape;
      a.data.resize(a.size() * dtype_size(t));
      for (auto& byte : a.data)
        byte = static_cast<std::byte>(rng() & (t == DType::kBool ? 1 : 255));
      const auto path = dir / (std::to_string(n++) + "_a.npy");
      write_npy(path, a);
      const NpyArray b = read_npy(path);
      EXPECT_EQ(b.dtype, a.dtype);
      EXPECT_EQ(b.shape, a.shape);
      EXPECT_EQ(b.data, a.data);
    }
  }
}

TEST(NpyRoundTrip, WriterRejectsDataThatDoesNotMatchTheShape) {
  TempDir dir;
  NpyArray a;
  a.shape = {2, 2};
  a.data.resize(12);  // needs 16 for float32
  EXPECT_THROW(write_npy(dir / "bad.npy", a), std::invalid_argument);
  EXPECT_TRUE(dir.entries().empty());
}

// ---------------------------------------------------------------------------------------------
// The writer's bytes, against the format specification

TEST(NpyWriter, WritesVersion1WithNumpysHeaderAlignedTo64) {
  TempDir dir;
  const std::vector<float> v = {1, 2, 3, 4, 5, 6};
  write_npy(dir / "a.npy", v.data(), 2, 3);
  const std::string file = read_bytes(dir / "a.npy");
  const std::string expected = npy_file(1, dict("<f4", "(2, 3)"), bytes_of(v));
  EXPECT_EQ(file, expected);
  EXPECT_EQ((file.size() - 24) % 64, 0u);  // data starts at a multiple of 64

  const std::vector<std::uint8_t> u = {9};
  write_npy(dir / "u.npy", u.data(), 1, 1);
  EXPECT_EQ(read_bytes(dir / "u.npy"), npy_file(1, dict("|u1", "(1, 1)"), bytes_of(u)));
  const std::vector<double> d = {};
  write_npy(dir / "d.npy", d.data(), 0, 7);
  EXPECT_EQ(read_bytes(dir / "d.npy"), npy_file(1, dict("<f8", "(0, 7)"), ""));
}

TEST(NpyWriter, ReplacesAnExistingFileAndLeavesNoTemporaryFile) {
  TempDir dir;
  const std::vector<float> a = {1, 2}, b = {3, 4, 5};
  write_npy(dir / "x.npy", a.data(), 1, 2);
  write_npy(dir / "x.npy", b.data(), 3, 1);
  EXPECT_EQ(read_npy(dir / "x.npy").shape, (std::vector<std::size_t>{3, 1}));
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"x.npy"});
}

TEST(NpyWriter, ErrorsNameTheFileAndLeaveNothingBehind) {
  TempDir dir;
  const std::vector<float> v = {1};
  const auto missing_dir = dir / "no_such_dir" / "x.npy";
  try {
    write_npy(missing_dir, v.data(), 1, 1);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(missing_dir.string()), std::string::npos) << e.what();
  }
  // The target is a directory: the rename fails, and the temporary file must be cleaned up.
  std::filesystem::create_directory(dir / "target.npy");
  std::filesystem::create_directory(dir / "target.npy" / "child");
  try {
    write_npy(dir / "target.npy", v.data(), 1, 1);
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find((dir / "target.npy").string()), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"target.npy"});
}

// numpy (if installed) or at least Python's own literal parser must read what we write: an
// oracle that shares no code with this library.
TEST(NpyWriter, PythonReadsOurFiles) {
  if (std::system("python3 -c 'import ast, struct' >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << "python3 not available";
  }
  TempDir dir;
  const std::vector<float> v = {0.5f, -1.25f, 3.0f, 1e-3f, 7.0f, -8.5f};
  const auto path = dir / "py.npy";
  write_npy(path, v.data(), 3, 2);
  const std::string script = R"(
import ast, struct, sys
p = sys.argv[1]
try:
    import numpy as np
    a = np.load(p)
    assert a.dtype == np.float32 and a.shape == (3, 2), (a.dtype, a.shape)
    vals = [float(x) for x in a.ravel()]
except ImportError:
    b = open(p, 'rb').read()
    assert b[:6] == b'\x93NUMPY' and b[6:8] == b'\x01\x00'
    n = struct.unpack('<H', b[8:10])[0]
    h = ast.literal_eval(b[10:10 + n].decode('latin1'))
    assert h == {'descr': '<f4', 'fortran_order': False, 'shape': (3, 2)}, h
    assert (10 + n) % 64 == 0 and b[10 + n - 1:10 + n] == b'\n'
    vals = list(struct.unpack('<6f', b[10 + n:]))
    assert len(b) == 10 + n + 24
assert vals == [0.5, -1.25, 3.0, struct.unpack('<f', struct.pack('<f', 1e-3))[0], 7.0, -8.5], vals
)";
  write_bytes(dir / "check.py", script);
  const std::string cmd = "python3 '" + (dir / "check.py").string() + "' '" + path.string() + "'";
  EXPECT_EQ(std::system(cmd.c_str()), 0);
}

// ---------------------------------------------------------------------------------------------
// Hand-made files the reader must accept

TEST(NpyReader, ReadsVersion2And3Headers) {
  TempDir dir;
  const std::vector<double> d = {1.5, -2.25, 1e100};
  write_bytes(dir / "v2.npy", npy_file(2, dict("<f8", "(3,)"), bytes_of(d)));
  const NpyArray a = read_npy(dir / "v2.npy");
  EXPECT_EQ(a.dtype, DType::kFloat64);
  EXPECT_EQ(a.shape, std::vector<std::size_t>{3});
  for (std::size_t k = 0; k < d.size(); ++k) EXPECT_EQ(a.at(k), d[k]);

  const std::vector<float> f = {1, 2, 3, 4};
  write_bytes(dir / "v3.npy", npy_file(3, dict("<f4", "(2, 2)"), bytes_of(f)));
  const Grid2D g = read_npy_grid(dir / "v3.npy");
  EXPECT_EQ(g.rows, 2u);
  EXPECT_EQ(g.cols, 2u);
  EXPECT_EQ(g.values, (std::vector<double>{1, 2, 3, 4}));
}

TEST(NpyReader, ReadsUInt8AndIntegerTypes) {
  TempDir dir;
  const std::vector<std::uint8_t> u = {0, 1, 254, 255};
  write_bytes(dir / "u1.npy", npy_file(1, dict("|u1", "(2, 2)"), bytes_of(u)));
  write_bytes(dir / "u1_le.npy", npy_file(1, dict("<u1", "(4,)"), bytes_of(u)));
  for (const char* name : {"u1.npy", "u1_le.npy"}) {
    const NpyArray a = read_npy(dir / name);
    EXPECT_EQ(a.dtype, DType::kUInt8);
    for (std::size_t k = 0; k < u.size(); ++k) EXPECT_EQ(a.at(k), u[k]);
  }
  const std::vector<std::int16_t> s = {-32768, -1, 0, 32767};
  write_bytes(dir / "i2.npy", npy_file(1, dict("<i2", "(4,)"), bytes_of(s)));
  const NpyArray b = read_npy(dir / "i2.npy");
  EXPECT_EQ(b.dtype, DType::kInt16);
  for (std::size_t k = 0; k < s.size(); ++k) EXPECT_EQ(b.at(k), s[k]);
  const std::vector<std::int64_t> l = {-(std::int64_t{1} << 40), 3};
  write_bytes(dir / "i8.npy", npy_file(1, dict("<i8", "(2,)"), bytes_of(l)));
  EXPECT_EQ(read_npy(dir / "i8.npy").at(0), -std::ldexp(1.0, 40));
  const std::vector<std::uint8_t> bools = {0, 1, 1};
  write_bytes(dir / "b1.npy", npy_file(1, dict("|b1", "(3,)"), bytes_of(bools)));
  const NpyArray c = read_npy(dir / "b1.npy");
  EXPECT_EQ(c.dtype, DType::kBool);
  EXPECT_EQ(c.at(0), 0.0);
  EXPECT_EQ(c.at(2), 1.0);
  EXPECT_THROW(c.at(3), std::out_of_range);
}

TEST(NpyReader, AcceptsHeaderVariantsOtherWritersProduce) {
  TempDir dir;
  const std::vector<float> f = {1, 2, 3, 4, 5, 6};
  const std::string data = bytes_of(f);
  const std::string variants[] = {
      // key order, double quotes, no trailing comma, no spaces
      R"({"shape": (2, 3), "fortran_order": False, "descr": "<f4"})",
      "{'descr':'<f4','fortran_order':False,'shape':(2,3)}",
      // Python 2 numpy wrote long integers
      "{'descr': '<f4', 'fortran_order': False, 'shape': (2L, 3L), }",
      // trailing comma inside the tuple
      "{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3,), }",
  };
  int n = 0;
  for (const auto& d : variants) {
    // snprintf, not "v" + std::to_string(n): GCC 12 warns falsely (-Wrestrict) on that at -O3.
    char name[32];
    std::snprintf(name, sizeof name, "v%d.npy", n++);
    const auto path = dir / name;
    write_bytes(path, npy_file(1, d, data));
    EXPECT_EQ(read_error(path), "") << d;
    EXPECT_EQ(read_npy_grid(path).values, (std::vector<double>{1, 2, 3, 4, 5, 6})) << d;
  }
  // Older numpy aligned the data to 16 bytes only.
  write_bytes(dir / "a16.npy", npy_file(1, dict("<f4", "(2, 3)"), data, 16));
  EXPECT_EQ(read_npy_grid(dir / "a16.npy").values.size(), 6u);
  // A 0-d array (a scalar) has one element.
  write_bytes(dir / "scalar.npy", npy_file(1, dict("<f4", "()"), bytes_of(std::vector<float>{42})));
  const NpyArray s = read_npy(dir / "scalar.npy");
  EXPECT_TRUE(s.shape.empty());
  EXPECT_EQ(s.size(), 1u);
  EXPECT_EQ(s.at(0), 42.0);
}

// ---------------------------------------------------------------------------------------------
// Rejections: each names the file and says what is wrong

struct BadFile {
  const char* name;
  std::string bytes;
  const char* expected;  // substring of the message
};

TEST(NpyReader, RejectsMalformedFilesWithMessagesNamingTheFile) {
  TempDir dir;
  const std::string f6 = bytes_of(std::vector<float>{1, 2, 3, 4, 5, 6});
  auto with_length = [](int major, std::uint32_t len, const std::string& rest) {
    std::string s("\x93NUMPY", 6);
    s += static_cast<char>(major);
    s += '\0';
    for (int k = 0; k < (major == 1 ? 2 : 4); ++k) s += static_cast<char>((len >> (8 * k)) & 0xff);
    return s + rest;
  };
  const std::vector<BadFile> cases = {
      {"empty", "", "bad magic"},
      {"magic", "\x93NUMPZ\x01\x00\x10\x00" + std::string(16, ' '), "bad magic"},
      {"text", "hello, this is not an array at all", "bad magic"},
      {"v4", npy_file(1, dict("<f4", "(2, 3)"), f6).replace(6, 1, "\x04"), "version 4.0"},
      {"v1_1", npy_file(1, dict("<f4", "(2, 3)"), f6).replace(7, 1, "\x01"), "version 1.1"},
      {"short_preamble", std::string("\x93NUMPY\x01\x00\x10", 9), "preamble"},
      {"short_preamble_v2", std::string("\x93NUMPY\x02\x00\x10\x00\x00", 11), "preamble"},
      {"header_too_long", with_length(1, 60000, "{'descr': '<f4'"), "exceeds the file size"},
      {"header_4gb", with_length(2, 0xfffffff0u, "{}"), "exceeds the file size"},
      {"no_brace", npy_file(1, "'descr': '<f4', 'fortran_order': False, 'shape': (2, 3)", f6),
       "expected '{'"},
      {"missing_shape", npy_file(1, "{'descr': '<f4', 'fortran_order': False}", f6),
       "'shape' is missing"},
      {"missing_descr", npy_file(1, "{'fortran_order': False, 'shape': (2, 3)}", f6),
       "'descr' is missing"},
      {"missing_order", npy_file(1, "{'descr': '<f4', 'shape': (2, 3)}", f6),
       "'fortran_order' is missing"},
      {"duplicate",
       npy_file(1,
                "{'descr': '<f4', 'descr': '<f4', 'fortran_order': False, "
                "'shape': (2, 3)}",
                f6),
       "appears twice"},
      {"extra_key",
       npy_file(1,
                "{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), "
                "'extra': 1}",
                f6),
       "unexpected key 'extra'"},
      {"bad_bool", npy_file(1, "{'descr': '<f4', 'fortran_order': 0, 'shape': (2, 3)}", f6),
       "True or False"},
      {"shape_not_tuple", npy_file(1, dict("<f4", "(6)"), f6), "not a tuple"},
      {"shape_list", npy_file(1, dict("<f4", "[2, 3]"), f6), "expected '('"},
      {"shape_float", npy_file(1, dict("<f4", "(2.0, 3)"), f6), "expected ',' or ')'"},
      {"negative_dim", npy_file(1, dict("<f4", "(-2, 3)"), f6), "negative dimension"},
      {"after_brace", npy_file(1, dict("<f4", "(2, 3)") + " x", f6), "after the closing"},
      {"unterminated", npy_file(1, "{'descr': '<f4", f6), "unterminated string"},
      {"nul_padding", npy_file(1, dict("<f4", "(2, 3)") + std::string(3, '\0'), f6),
       "after the closing"},
      {"big_endian", npy_file(1, dict(">f4", "(2, 3)"), f6), "big-endian"},
      {"native_order", npy_file(1, dict("=f4", "(2, 3)"), f6), "little-endian byte order"},
      {"no_order", npy_file(1, dict("f8", "(3,)"), f6), "little-endian byte order"},
      {"fortran", npy_file(1, dict("<f4", "(2, 3)", true), f6), "Fortran"},
      {"complex", npy_file(1, dict("<c8", "(3,)"), f6), "unsupported dtype '<c8'"},
      {"object", npy_file(1, dict("|O", "(3,)"), f6), "unsupported dtype '|O'"},
      {"unicode", npy_file(1, dict("<U3", "(2,)"), f6), "unsupported dtype '<U3'"},
      {"structured",
       npy_file(1,
                "{'descr': [('x', '<f4')], 'fortran_order': False, "
                "'shape': (6,)}",
                f6),
       "structured"},
      {"overflow", npy_file(1, dict("<f4", "(4294967296, 4294967296)"), f6), "overflow"},
      {"overflow_bytes", npy_file(1, dict("<f8", "(2305843009213693952,)"), f6), "overflow"},
      {"huge_dim", npy_file(1, dict("<f4", "(99999999999999999999999,)"), f6), "64 bits"},
      {"truncated", npy_file(1, dict("<f4", "(2, 3)"), f6.substr(0, 23)), "truncated"},
      {"truncated_big", npy_file(1, dict("<f4", "(100000, 100000)"), f6), "truncated"},
      {"trailing", npy_file(1, dict("<f4", "(2, 3)"), f6 + "xx"), "2 unexpected bytes"},
  };
  for (const auto& c : cases) {
    const auto path = dir / (std::string(c.name) + ".npy");
    write_bytes(path, c.bytes);
    const std::string msg = read_error(path);
    EXPECT_NE(msg.find(path.string()), std::string::npos) << c.name << ": " << msg;
    EXPECT_NE(msg.find(c.expected), std::string::npos) << c.name << ": " << msg;
  }
}

TEST(NpyReader, RejectsMissingFilesDirectoriesAndWrongRanks) {
  TempDir dir;
  const auto missing = dir / "missing.npy";
  std::string msg = read_error(missing);
  EXPECT_NE(msg.find(missing.string()), std::string::npos) << msg;
  EXPECT_NE(msg.find("not found"), std::string::npos) << msg;

  std::filesystem::create_directory(dir / "d.npy");
  msg = read_error(dir / "d.npy");
  EXPECT_NE(msg.find("directory"), std::string::npos) << msg;

  write_bytes(dir / "1d.npy", npy_file(1, dict("<f4", "(2,)"), bytes_of(std::vector<float>{1, 2})));
  try {
    read_npy_grid(dir / "1d.npy");
    FAIL() << "expected FormatError";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find((dir / "1d.npy").string()), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("2-D"), std::string::npos) << e.what();
  }
}

TEST(NpyReader, DTypeNamesAndSizes) {
  EXPECT_STREQ(dtype_name(DType::kFloat32), "<f4");
  EXPECT_STREQ(dtype_name(DType::kUInt8), "|u1");
  EXPECT_STREQ(dtype_name(DType::kBool), "|b1");
  EXPECT_EQ(dtype_size(DType::kFloat64), 8u);
  EXPECT_EQ(dtype_size(DType::kUInt16), 2u);
  EXPECT_EQ(dtype_size(DType::kInt64), 8u);
}

}  // namespace
}  // namespace burrow::io
