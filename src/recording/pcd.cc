// PCD reader: the strict subset described in cloud_files.h.
#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <optional>
#include <span>
#include <vector>

#include "burrow/io/npy.h"
#include "burrow/recording/cloud_files.h"
#include "burrow/recording/text_scan.h"

namespace burrow::recording {
namespace {

using detail::checked_mul;
using detail::parse_number;

// Header lines come before any data; a header longer than this is not a PCD header.
constexpr std::size_t kMaxHeaderLines = 64;
// More values than this in one field (COUNT) is not a point cloud (PCL's largest descriptors,
// e.g. FPFH-style histograms, have a few hundred).
constexpr std::uint64_t kMaxFieldCount = 1u << 16;

struct Field {
  std::string name;
  std::uint64_t size = 0;
  char type = 0;  // F, I or U
  std::uint64_t count = 1;
  std::uint64_t offset = 0;  // in a binary record, bytes
  std::uint64_t column = 0;  // in an ASCII line, words
};

struct Header {
  std::vector<Field> fields;
  std::optional<std::uint64_t> width, height, points;
  std::string data;
  std::uint64_t record_bytes = 0;  // binary record size
  std::uint64_t record_words = 0;  // ASCII words per line
  std::array<int, 3> xyz{-1, -1, -1};
};

[[noreturn]] void fail(const std::string& name, const std::string& what) {
  throw io::FormatError(name + ": " + what);
}

std::uint64_t parse_count(const std::string& name, std::size_t line, std::string_view key,
                          std::string_view word) {
  const auto v = parse_number<std::uint64_t>(word);
  if (!v) {
    fail(name, "header line " + std::to_string(line) + ": " + std::string(key) + " value '" +
                   std::string(word) + "' is not a non-negative integer");
  }
  return *v;
}

Header parse_header(std::string_view text, const std::string& name, std::size_t& data_offset) {
  Header h;
  detail::LineReader lines(text);
  std::vector<std::string_view> w;
  std::vector<std::uint64_t> sizes, counts;
  std::vector<char> types;
  bool have_fields = false, have_size = false, have_type = false, have_count = false;
  std::vector<std::string_view> keys;  // seen so far: each keyword once
  while (true) {
    const auto line = lines.next();
    if (!line) fail(name, "not a PCD file: the header ends without a DATA line");
    if (lines.line_number() > kMaxHeaderLines) {
      fail(name, "not a PCD file: no DATA line in the first " + std::to_string(kMaxHeaderLines) +
                     " lines");
    }
    const std::size_t n = lines.line_number();
    if (detail::is_blank(*line) || line->front() == '#') continue;
    detail::split_words(*line, w);
    const std::string_view key = w[0];
    const std::size_t values = w.size() - 1;
    auto line_error = [&](const std::string& what) {
      fail(name, "header line " + std::to_string(n) + " (" + std::string(key) + "): " + what);
    };
    for (const auto& seen : keys) {
      if (seen == key) line_error("appears twice in the header");
    }
    keys.push_back(key);
    if (key == "VERSION") {
      if (values != 1) line_error("expected one value");
    } else if (key == "FIELDS") {
      if (values == 0) line_error("no fields");
      for (std::size_t k = 1; k < w.size(); ++k) {
        for (const auto& f : h.fields) {
          if (f.name == w[k]) line_error("field '" + std::string(w[k]) + "' appears twice");
        }
        h.fields.push_back({std::string(w[k])});
      }
      have_fields = true;
    } else if (key == "SIZE") {
      for (std::size_t k = 1; k < w.size(); ++k) {
        const std::uint64_t s = parse_count(name, n, key, w[k]);
        if (s != 1 && s != 2 && s != 4 && s != 8) {
          line_error("size " + std::string(w[k]) + " is not 1, 2, 4 or 8");
        }
        sizes.push_back(s);
      }
      have_size = true;
    } else if (key == "TYPE") {
      for (std::size_t k = 1; k < w.size(); ++k) {
        if (w[k] != "F" && w[k] != "I" && w[k] != "U") {
          line_error("type '" + std::string(w[k]) + "' is not F, I or U");
        }
        types.push_back(w[k][0]);
      }
      have_type = true;
    } else if (key == "COUNT") {
      for (std::size_t k = 1; k < w.size(); ++k) {
        const std::uint64_t c = parse_count(name, n, key, w[k]);
        if (c == 0 || c > kMaxFieldCount) {
          line_error("count " + std::string(w[k]) + " is not in [1, " +
                     std::to_string(kMaxFieldCount) + "]");
        }
        counts.push_back(c);
      }
      have_count = true;
    } else if (key == "WIDTH" || key == "HEIGHT" || key == "POINTS") {
      if (values != 1) line_error("expected one value");
      const std::uint64_t v = parse_count(name, n, key, w[1]);
      (key == "WIDTH" ? h.width : key == "HEIGHT" ? h.height : h.points) = v;
    } else if (key == "VIEWPOINT") {
      if (values != 7) line_error("expected 7 values (tx ty tz qw qx qy qz)");
      static constexpr std::array<double, 7> kIdentity{0, 0, 0, 1, 0, 0, 0};
      for (std::size_t k = 0; k < 7; ++k) {
        const auto v = parse_number<double>(w[k + 1]);
        if (!v) line_error("'" + std::string(w[k + 1]) + "' is not a number");
        if (*v != kIdentity[k]) {
          line_error(
              "only the identity viewpoint (0 0 0 1 0 0 0) is supported; give the sensor pose "
              "in the poses file instead");
        }
      }
    } else if (key == "DATA") {
      if (values != 1) line_error("expected one value");
      h.data = std::string(w[1]);
      data_offset = lines.offset();
      break;
    } else {
      line_error("unknown header keyword");
    }
  }
  if (!have_fields) fail(name, "header has no FIELDS line");
  if (!have_size) fail(name, "header has no SIZE line");
  if (!have_type) fail(name, "header has no TYPE line");
  const std::size_t nf = h.fields.size();
  if (sizes.size() != nf || types.size() != nf || (have_count && counts.size() != nf)) {
    fail(name, "header: FIELDS has " + std::to_string(nf) + " entries but SIZE has " +
                   std::to_string(sizes.size()) + ", TYPE " + std::to_string(types.size()) +
                   (have_count ? ", COUNT " + std::to_string(counts.size()) : std::string()));
  }
  if (!h.width || !h.height) fail(name, "header needs WIDTH and HEIGHT");
  const auto wh = checked_mul(*h.width, *h.height);
  if (!wh) fail(name, "header: WIDTH x HEIGHT overflows");
  if (!h.points) h.points = *wh;  // version 0.6 files have no POINTS line
  if (*wh != *h.points) {
    fail(name, "header: WIDTH x HEIGHT = " + std::to_string(*wh) +
                   " but POINTS = " + std::to_string(*h.points));
  }
  for (std::size_t k = 0; k < nf; ++k) {
    Field& f = h.fields[k];
    f.size = sizes[k];
    f.type = types[k];
    f.count = have_count ? counts[k] : 1;
    if (f.type == 'F' && f.size != 4 && f.size != 8) {
      fail(name, "header: field '" + f.name + "' is TYPE F with SIZE " + std::to_string(f.size) +
                     " (floats are 4 or 8 bytes)");
    }
    f.offset = h.record_bytes;
    f.column = h.record_words;
    h.record_bytes += f.size * f.count;  // each term < 2^19, at most 64 lines of fields
    h.record_words += f.count;
    const int axis = f.name == "x" ? 0 : f.name == "y" ? 1 : f.name == "z" ? 2 : -1;
    if (axis >= 0) {
      if (f.type != 'F' || f.count != 1) {
        fail(name, "header: field '" + f.name + "' must be TYPE F (float) with COUNT 1");
      }
      h.xyz[static_cast<std::size_t>(axis)] = static_cast<int>(k);
    }
  }
  for (int a = 0; a < 3; ++a) {
    if (h.xyz[static_cast<std::size_t>(a)] < 0) {
      fail(name, std::string("header: no field '") + "xyz"[a] + "' (x, y and z are required)");
    }
  }
  return h;
}

float load_float(const std::uint8_t* p, std::uint64_t size) {
  if (size == 4) {
    std::uint32_t u = 0;
    for (int k = 0; k < 4; ++k) u |= static_cast<std::uint32_t>(p[k]) << (8 * k);
    return std::bit_cast<float>(u);
  }
  std::uint64_t u = 0;
  for (int k = 0; k < 8; ++k) u |= static_cast<std::uint64_t>(p[k]) << (8 * k);
  return static_cast<float>(std::bit_cast<double>(u));
}

// LZF (liblzf's format, what PCL compresses binary_compressed data with): a stream of
// literal runs (control byte < 32: the next control + 1 bytes are copied) and back references
// (control >> 5 = length - 2, 7 meaning "plus the next byte"; offset - 1 = (control & 31) << 8
// plus the byte after). Decodes exactly into `out`; false when the stream is malformed, refers
// before the start, or does not fill `out` exactly.
bool lzf_decompress(std::span<const std::uint8_t> in, std::span<std::uint8_t> out) {
  std::size_t ip = 0, op = 0;
  while (ip < in.size()) {
    const unsigned ctrl = in[ip++];
    if (ctrl < 32) {
      const std::size_t len = ctrl + 1;
      if (in.size() - ip < len || out.size() - op < len) return false;
      std::memcpy(out.data() + op, in.data() + ip, len);
      ip += len;
      op += len;
      continue;
    }
    std::size_t len = ctrl >> 5;
    if (len == 7) {
      if (ip >= in.size()) return false;
      len += in[ip++];
    }
    len += 2;
    if (ip >= in.size()) return false;
    const std::size_t back = ((static_cast<std::size_t>(ctrl & 0x1f) << 8) | in[ip++]) + 1;
    if (back > op || out.size() - op < len) return false;
    // Byte by byte: the reference may overlap what it writes (a run).
    for (std::size_t k = 0; k < len; ++k, ++op) out[op] = out[op - back];
  }
  return op == out.size();
}

// The largest expansion LZF can encode: 264 bytes from a 3-byte back reference.
constexpr std::uint64_t kLzfMaxRatio = 88;

std::uint32_t load_u32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | static_cast<std::uint32_t>(p[1]) << 8 |
         static_cast<std::uint32_t>(p[2]) << 16 | static_cast<std::uint32_t>(p[3]) << 24;
}
}  // namespace

sensor::PointCloud parse_pcd(std::span<const std::uint8_t> bytes, const std::string& name) {
  const std::string_view text = detail::as_text(bytes);
  std::size_t data_offset = 0;
  const Header h = parse_header(text, name, data_offset);
  const std::uint64_t points = *h.points;
  const std::uint64_t available = bytes.size() - data_offset;
  sensor::PointCloud cloud;
  const Field& fx = h.fields[static_cast<std::size_t>(h.xyz[0])];
  const Field& fy = h.fields[static_cast<std::size_t>(h.xyz[1])];
  const Field& fz = h.fields[static_cast<std::size_t>(h.xyz[2])];

  if (h.data == "binary") {
    const auto need = checked_mul(points, h.record_bytes);
    if (!need || *need > available) {
      fail(name, "truncated: POINTS " + std::to_string(points) + " x " +
                     std::to_string(h.record_bytes) + " bytes a point need more than the " +
                     std::to_string(available) + " bytes of data in the file");
    }
    if (*need < available) {
      fail(name, std::to_string(available - *need) + " bytes after the last of the " +
                     std::to_string(points) + " points");
    }
    cloud.points.resize(static_cast<std::size_t>(points));
    const std::uint8_t* base = bytes.data() + data_offset;
    for (std::size_t k = 0; k < cloud.points.size(); ++k) {
      const std::uint8_t* r = base + k * h.record_bytes;
      cloud.points[k] = {load_float(r + fx.offset, fx.size), load_float(r + fy.offset, fy.size),
                         load_float(r + fz.offset, fz.size)};
    }
    return cloud;
  }
  if (h.data == "ascii") {
    // Every value of a point takes at least one character (a digit or a separator).
    const auto least = checked_mul(points, h.record_words);
    if (!least || *least > available + 1) {
      fail(name, "truncated: POINTS " + std::to_string(points) +
                     " cannot fit in the file's ascii data (" + std::to_string(available) +
                     " bytes)");
    }
    cloud.points.reserve(static_cast<std::size_t>(points));
    detail::LineReader lines(text.substr(data_offset));
    std::vector<std::string_view> w;
    // Line numbers in messages count from the top of the file.
    const std::size_t header_lines =
        static_cast<std::size_t>(std::count(text.begin(), text.begin() + data_offset, '\n'));
    while (const auto line = lines.next()) {
      if (detail::is_blank(*line)) continue;
      const std::size_t n = header_lines + lines.line_number();
      if (cloud.points.size() == points) {
        fail(name,
             "line " + std::to_string(n) + ": more points than POINTS " + std::to_string(points));
      }
      detail::split_words(*line, w);
      if (w.size() != h.record_words) {
        fail(name, "line " + std::to_string(n) + ": " + std::to_string(w.size()) +
                       " values, the header's fields need " + std::to_string(h.record_words));
      }
      Eigen::Vector3f p;
      const Field* axes[3] = {&fx, &fy, &fz};
      for (int a = 0; a < 3; ++a) {
        const std::string_view word = w[static_cast<std::size_t>(axes[a]->column)];
        const auto v = parse_number<float>(word);
        if (!v) {
          fail(name, "line " + std::to_string(n) + ": " + axes[a]->name + " value '" +
                         std::string(word) + "' is not a number");
        }
        p[a] = *v;
      }
      cloud.points.push_back(p);
    }
    if (cloud.points.size() != points) {
      fail(name, "truncated: " + std::to_string(cloud.points.size()) + " points of the " +
                     std::to_string(points) + " the header announces");
    }
    return cloud;
  }
  if (h.data == "binary_compressed") {
    // uint32 compressed size, uint32 decompressed size, the LZF stream; decompressed, the data
    // is field by field (all points' x, then all y, ...), not point by point.
    if (available < 8) fail(name, "truncated: no binary_compressed sizes after DATA");
    const std::uint8_t* base = bytes.data() + data_offset;
    const std::uint64_t packed = load_u32(base);
    const std::uint64_t unpacked = load_u32(base + 4);
    if (packed > available - 8) {
      fail(name, "truncated: compressed data of " + std::to_string(packed) + " bytes announced, " +
                     std::to_string(available - 8) + " in the file");
    }
    if (packed < available - 8) {
      fail(name, std::to_string(available - 8 - packed) + " bytes after the compressed data");
    }
    const auto need = checked_mul(points, h.record_bytes);
    if (!need || *need != unpacked) {
      fail(name, "binary_compressed: decompressed size " + std::to_string(unpacked) +
                     " is not POINTS " + std::to_string(points) + " x " +
                     std::to_string(h.record_bytes) + " bytes");
    }
    if (unpacked > packed * kLzfMaxRatio) {
      fail(name, "binary_compressed: " + std::to_string(packed) + " compressed bytes cannot hold " +
                     std::to_string(unpacked));
    }
    std::vector<std::uint8_t> data(static_cast<std::size_t>(unpacked));
    if (!lzf_decompress({base + 8, static_cast<std::size_t>(packed)}, data)) {
      fail(name, "binary_compressed: the LZF data is corrupt");
    }
    cloud.points.resize(static_cast<std::size_t>(points));
    // Field f starts at points x (its offset in a record): the fields' blocks in order.
    auto block = [&](const Field& f) { return data.data() + points * f.offset; };
    const std::uint8_t* bx = block(fx);
    const std::uint8_t* by = block(fy);
    const std::uint8_t* bz = block(fz);
    for (std::size_t k = 0; k < cloud.points.size(); ++k) {
      cloud.points[k] = {load_float(bx + k * fx.size, fx.size),
                         load_float(by + k * fy.size, fy.size),
                         load_float(bz + k * fz.size, fz.size)};
    }
    return cloud;
  }
  fail(name, "DATA '" + h.data + "' is not ascii or binary");
}

}  // namespace burrow::recording
