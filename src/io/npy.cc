#include "burrow/io/npy.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <bit>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>
#include <string_view>

#include "burrow/io/atomic_file.h"

namespace burrow::io {

// The data is copied byte for byte between file and memory; .npy data here is little-endian.
static_assert(std::endian::native == std::endian::little,
              "burrow::io reads and writes .npy data without byte swapping");

namespace {

constexpr char kMagic[] = "\x93NUMPY";
constexpr std::size_t kMagicSize = 6;
constexpr std::size_t kAlignment = 64;

[[noreturn]] void fail(const std::filesystem::path& path, const std::string& what) {
  throw FormatError("read_npy: '" + path.string() + "': " + what);
}

// For messages: the header text with control characters escaped and long headers shortened.
std::string printable(std::string_view s) {
  constexpr std::size_t kMax = 160;
  std::string out;
  for (std::size_t k = 0; k < s.size() && k < kMax; ++k) {
    const auto c = static_cast<unsigned char>(s[k]);
    if (c == '\n') {
      out += "\\n";
    } else if (c < 0x20 || c >= 0x7f) {
      static constexpr char kHex[] = "0123456789abcdef";
      out += "\\x";
      out += kHex[c >> 4];
      out += kHex[c & 15];
    } else {
      out += static_cast<char>(c);
    }
  }
  if (s.size() > kMax) out += "...";
  return out;
}

std::string shape_string(const std::vector<std::size_t>& shape) {
  std::string s = "(";
  for (std::size_t k = 0; k < shape.size(); ++k) {
    if (k > 0) s += ", ";
    s += std::to_string(shape[k]);
  }
  if (shape.size() == 1) s += ",";
  return s + ")";
}

// Product of the dimensions, or nothing when it does not fit in size_t. A zero dimension makes
// the product zero whatever the others are (as numpy computes it).
std::optional<std::size_t> checked_product(const std::vector<std::size_t>& shape,
                                           std::size_t factor) {
  for (std::size_t d : shape) {
    if (d == 0) return 0;
  }
  std::size_t n = factor;
  for (std::size_t d : shape) {
    if (__builtin_mul_overflow(n, d, &n)) return std::nullopt;
  }
  return n;
}

struct DTypeCode {
  const char* code;  // numpy's kind and size, without the byte order
  DType type;
};
constexpr DTypeCode kDTypes[] = {
    {"f4", DType::kFloat32}, {"f8", DType::kFloat64}, {"u1", DType::kUInt8},  {"i2", DType::kInt16},
    {"i4", DType::kInt32},   {"i8", DType::kInt64},   {"u2", DType::kUInt16}, {"b1", DType::kBool},
};

DType parse_descr(const std::filesystem::path& path, std::string_view descr) {
  char order = 0;
  std::string_view code = descr;
  if (!code.empty() && (code[0] == '<' || code[0] == '>' || code[0] == '|' || code[0] == '=')) {
    order = code[0];
    code.remove_prefix(1);
  }
  for (const auto& d : kDTypes) {
    if (code != d.code) continue;
    if (dtype_size(d.type) == 1) return d.type;  // byte order is meaningless for one byte
    if (order == '<') return d.type;
    if (order == '>') {
      fail(path, "big-endian data ('" + std::string(descr) +
                     "') is not supported; save it little-endian (e.g. a.astype('<" +
                     std::string(code) + "'))");
    }
    fail(path, "dtype '" + std::string(descr) +
                   "' does not state little-endian byte order (expected '<" + std::string(code) +
                   "')");
  }
  fail(path, "unsupported dtype '" + printable(descr) +
                 "' (supported: <f4, <f8, |u1, <i2, <i4, <i8, <u2, |b1)");
}

// The header is a Python dict literal as numpy writes it, e.g.
//   {'descr': '<f4', 'fortran_order': False, 'shape': (3, 4), }
// Parsed by hand (only the literals numpy uses), strictly: exactly the three keys, each once.
class HeaderParser {
 public:
  HeaderParser(const std::filesystem::path& path, std::string_view text)
      : path_(path), text_(text) {}

  struct Result {
    DType dtype = DType::kFloat32;
    bool fortran_order = false;
    std::vector<std::size_t> shape;
  };

  Result parse() {
    Result r;
    bool have_descr = false, have_order = false, have_shape = false;
    skip_space();
    expect('{');
    skip_space();
    while (peek() != '}') {
      const std::string key = parse_string("a key");
      skip_space();
      expect(':');
      skip_space();
      if (key == "descr") {
        if (have_descr) malformed("key 'descr' appears twice");
        have_descr = true;
        if (peek() == '[') fail(path_, "structured dtypes (a list as 'descr') are not supported");
        r.dtype = parse_descr(path_, parse_string("the 'descr' string"));
      } else if (key == "fortran_order") {
        if (have_order) malformed("key 'fortran_order' appears twice");
        have_order = true;
        r.fortran_order = parse_bool();
      } else if (key == "shape") {
        if (have_shape) malformed("key 'shape' appears twice");
        have_shape = true;
        r.shape = parse_shape();
      } else {
        malformed("unexpected key '" + printable(key) + "'");
      }
      skip_space();
      if (peek() == ',') {
        ++pos_;
        skip_space();
      } else if (peek() != '}') {
        malformed("expected ',' or '}'");
      }
    }
    ++pos_;  // '}'
    skip_space();
    if (pos_ != text_.size()) malformed("unexpected text after the closing '}'");
    if (!have_descr) malformed("key 'descr' is missing");
    if (!have_order) malformed("key 'fortran_order' is missing");
    if (!have_shape) malformed("key 'shape' is missing");
    return r;
  }

 private:
  [[noreturn]] void malformed(const std::string& what) const {
    std::string_view shown = text_;  // without the padding
    while (!shown.empty() && (shown.back() == ' ' || shown.back() == '\n')) shown.remove_suffix(1);
    fail(path_, "malformed header: " + what + " at offset " + std::to_string(pos_) +
                    " of header \"" + printable(shown) + "\"");
  }

  char peek() const { return pos_ < text_.size() ? text_[pos_] : '\0'; }
  void skip_space() {
    while (pos_ < text_.size() && (text_[pos_] == ' ' || text_[pos_] == '\t' ||
                                   text_[pos_] == '\n' || text_[pos_] == '\r')) {
      ++pos_;
    }
  }
  void expect(char c) {
    if (peek() != c) malformed(std::string("expected '") + c + "'");
    ++pos_;
  }

  // 'text' or "text"; numpy's keys and dtype strings never need escapes, so a backslash is an
  // error rather than something to interpret.
  std::string parse_string(const char* what) {
    const char quote = peek();
    if (quote != '\'' && quote != '"') malformed(std::string("expected ") + what + " in quotes");
    const std::size_t start = ++pos_;
    while (pos_ < text_.size() && text_[pos_] != quote) {
      if (text_[pos_] == '\\') malformed("escape sequences in strings are not supported");
      ++pos_;
    }
    if (pos_ >= text_.size()) malformed("unterminated string");
    std::string s(text_.substr(start, pos_ - start));
    ++pos_;
    return s;
  }

  bool parse_bool() {
    if (text_.substr(pos_, 4) == "True") {
      pos_ += 4;
      return true;
    }
    if (text_.substr(pos_, 5) == "False") {
      pos_ += 5;
      return false;
    }
    malformed("'fortran_order' must be True or False");
  }

  // A tuple of non-negative integers: (), (5,), (3, 4), (3, 4,). Python 2 numpy wrote "3L".
  std::vector<std::size_t> parse_shape() {
    expect('(');
    std::vector<std::size_t> shape;
    bool trailing_comma = false;
    skip_space();
    while (peek() != ')') {
      if (peek() == '-') fail(path_, "negative dimension in shape");
      if (peek() < '0' || peek() > '9') malformed("expected a dimension (non-negative integer)");
      std::size_t v = 0;
      while (peek() >= '0' && peek() <= '9') {
        const auto digit = static_cast<std::size_t>(peek() - '0');
        if (__builtin_mul_overflow(v, std::size_t{10}, &v) ||
            __builtin_add_overflow(v, digit, &v)) {
          fail(path_, "shape dimension does not fit in 64 bits (shape product overflow)");
        }
        ++pos_;
      }
      if (peek() == 'L' || peek() == 'l') ++pos_;
      shape.push_back(v);
      skip_space();
      trailing_comma = false;
      if (peek() == ',') {
        ++pos_;
        trailing_comma = true;
        skip_space();
      } else if (peek() != ')') {
        malformed("expected ',' or ')' in shape");
      }
    }
    // In Python "(5)" is the integer 5, not a tuple; numpy rejects it and so do we.
    if (shape.size() == 1 && !trailing_comma) malformed("shape (n) is not a tuple, write (n,)");
    ++pos_;  // ')'
    return shape;
  }

  const std::filesystem::path& path_;
  std::string_view text_;
  std::size_t pos_ = 0;
};

// A file opened for reading, closed on scope exit.
class InputFile {
 public:
  explicit InputFile(const std::filesystem::path& path) : path_(path) {
    std::error_code ec;
    const auto status = std::filesystem::status(path, ec);
    if (status.type() == std::filesystem::file_type::not_found) fail(path, "file not found");
    if (status.type() == std::filesystem::file_type::directory) fail(path, "is a directory");
    fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd_ < 0) fail(path, std::string("cannot open: ") + std::strerror(errno));
    struct stat st {};
    const bool stat_ok = ::fstat(fd_, &st) == 0;
    const int err = errno;
    // The size checks below need the real size, which only a regular file has.
    if (!stat_ok || !S_ISREG(st.st_mode)) {
      ::close(fd_);  // the destructor does not run when the constructor throws
      fail(path, stat_ok ? std::string("not a regular file")
                         : std::string("cannot stat: ") + std::strerror(err));
    }
    size_ = static_cast<std::size_t>(st.st_size);
  }
  ~InputFile() { ::close(fd_); }
  InputFile(const InputFile&) = delete;
  InputFile& operator=(const InputFile&) = delete;

  std::size_t size() const { return size_; }

  // Reads up to `n` bytes; returns how many were there before the end of the file.
  std::size_t read(void* dst, std::size_t n) {
    char* p = static_cast<char*>(dst);
    std::size_t got = 0;
    while (got < n) {
      const ssize_t r = ::read(fd_, p + got, n - got);
      if (r < 0) {
        if (errno == EINTR) continue;
        fail(path_, std::string("read error: ") + std::strerror(errno));
      }
      if (r == 0) break;
      got += static_cast<std::size_t>(r);
    }
    return got;
  }

 private:
  const std::filesystem::path& path_;
  int fd_ = -1;
  std::size_t size_ = 0;
};

std::uint32_t read_le(const unsigned char* p, std::size_t n) {
  std::uint32_t v = 0;
  for (std::size_t k = n; k-- > 0;) v = (v << 8) | p[k];
  return v;
}

// The header as numpy writes it: the dict, padded with spaces and ending in '\n' so that the
// data starts at a multiple of 64 bytes. Version 1.0 when the length fits in 16 bits.
std::string make_header(DType dtype, const std::vector<std::size_t>& shape) {
  std::string dict = std::string("{'descr': '") + dtype_name(dtype) +
                     "', 'fortran_order': False, 'shape': " + shape_string(shape) + ", }";
  for (int version = 1; version <= 2; ++version) {
    const std::size_t preamble = kMagicSize + 2 + (version == 1 ? 2 : 4);
    const std::size_t unpadded = preamble + dict.size() + 1;  // + '\n'
    const std::size_t total = (unpadded + kAlignment - 1) / kAlignment * kAlignment;
    const std::size_t header_len = total - preamble;
    if (version == 1 && header_len > 0xffff) continue;
    std::string out(kMagic, kMagicSize);
    out += static_cast<char>(version);
    out += '\0';
    const int len_bytes = version == 1 ? 2 : 4;
    for (int k = 0; k < len_bytes; ++k) out += static_cast<char>((header_len >> (8 * k)) & 0xff);
    out += dict;
    out.append(header_len - dict.size() - 1, ' ');
    out += '\n';
    return out;
  }
  throw std::length_error("write_npy: header too long");
}

void write_npy_raw(const std::filesystem::path& path, DType dtype,
                   const std::vector<std::size_t>& shape, const void* data) {
  const auto bytes = checked_product(shape, dtype_size(dtype));
  if (!bytes) {
    throw std::invalid_argument("write_npy: '" + path.string() + "': shape " + shape_string(shape) +
                                " is too large");
  }
  if (*bytes > 0 && data == nullptr) {
    throw std::invalid_argument("write_npy: '" + path.string() + "': null data");
  }
  const std::string header = make_header(dtype, shape);
  AtomicFileWriter w(path, "write_npy");
  w.write(header.data(), header.size());
  if (*bytes > 0) w.write(data, *bytes);
  w.commit();
}

template <class T>
T load(const std::byte* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

}  // namespace

const char* dtype_name(DType t) {
  switch (t) {
    case DType::kFloat32:
      return "<f4";
    case DType::kFloat64:
      return "<f8";
    case DType::kUInt8:
      return "|u1";
    case DType::kInt16:
      return "<i2";
    case DType::kInt32:
      return "<i4";
    case DType::kInt64:
      return "<i8";
    case DType::kUInt16:
      return "<u2";
    case DType::kBool:
      return "|b1";
  }
  return "?";
}

std::size_t dtype_size(DType t) {
  switch (t) {
    case DType::kFloat32:
      return 4;
    case DType::kFloat64:
      return 8;
    case DType::kUInt8:
      return 1;
    case DType::kInt16:
      return 2;
    case DType::kInt32:
      return 4;
    case DType::kInt64:
      return 8;
    case DType::kUInt16:
      return 2;
    case DType::kBool:
      return 1;
  }
  return 0;
}

std::size_t NpyArray::size() const {
  std::size_t n = 1;
  for (std::size_t d : shape) n *= d;
  return n;
}

double NpyArray::at(std::size_t k) const {
  const std::size_t s = dtype_size(dtype);
  if (k >= data.size() / s) {
    throw std::out_of_range("NpyArray::at: element " + std::to_string(k) + " of " +
                            std::to_string(data.size() / s));
  }
  const std::byte* p = data.data() + k * s;
  switch (dtype) {
    case DType::kFloat32:
      return static_cast<double>(load<float>(p));
    case DType::kFloat64:
      return load<double>(p);
    case DType::kUInt8:
      return static_cast<double>(load<std::uint8_t>(p));
    case DType::kInt16:
      return static_cast<double>(load<std::int16_t>(p));
    case DType::kInt32:
      return static_cast<double>(load<std::int32_t>(p));
    case DType::kInt64:
      return static_cast<double>(load<std::int64_t>(p));
    case DType::kUInt16:
      return static_cast<double>(load<std::uint16_t>(p));
    case DType::kBool:
      return load<std::uint8_t>(p) != 0 ? 1.0 : 0.0;
  }
  return std::nan("");
}

NpyArray read_npy(const std::filesystem::path& path) {
  InputFile file(path);
  const std::size_t file_size = file.size();

  // Magic (6), version (2), then a little-endian header length: 2 bytes in 1.0, 4 in 2.0/3.0.
  unsigned char pre[12];
  const std::size_t got = file.read(pre, 10);
  if (got < kMagicSize || std::memcmp(pre, kMagic, kMagicSize) != 0) {
    fail(path, "not a .npy file (bad magic, expected \\x93NUMPY; the file has " +
                   std::to_string(file_size) + " bytes)");
  }
  if (got < 10) fail(path, "file ends inside the preamble");
  const int major = pre[6];
  const int minor = pre[7];
  if ((major != 1 && major != 2 && major != 3) || minor != 0) {
    fail(path, "unsupported format version " + std::to_string(major) + "." + std::to_string(minor) +
                   " (supported: 1.0, 2.0, 3.0)");
  }
  std::size_t preamble = 10;
  std::size_t header_len = read_le(pre + 8, 2);
  if (major >= 2) {
    if (file.read(pre + 10, 2) < 2) fail(path, "file ends inside the preamble");
    preamble = 12;
    header_len = read_le(pre + 8, 4);
  }
  // Checked before allocating: a lying length must not make us allocate gigabytes.
  if (header_len > file_size - preamble) {
    fail(path, "header length " + std::to_string(header_len) + " exceeds the file size (" +
                   std::to_string(file_size) + " bytes)");
  }
  std::string header(header_len, '\0');
  if (file.read(header.data(), header_len) < header_len) fail(path, "file ends inside the header");

  const HeaderParser::Result h = HeaderParser(path, header).parse();
  if (h.fortran_order) {
    fail(path, "Fortran-order arrays are not supported; save np.ascontiguousarray(a)");
  }
  const auto bytes = checked_product(h.shape, dtype_size(h.dtype));
  if (!bytes) fail(path, "shape " + shape_string(h.shape) + " overflows (product too large)");
  const std::size_t available = file_size - preamble - header_len;
  if (*bytes > available) {
    fail(path, "data is truncated: shape " + shape_string(h.shape) + " of " + dtype_name(h.dtype) +
                   " needs " + std::to_string(*bytes) + " bytes, the file has " +
                   std::to_string(available));
  }
  if (*bytes < available) {
    fail(path, std::to_string(available - *bytes) + " unexpected bytes after the data (shape " +
                   shape_string(h.shape) + " of " + dtype_name(h.dtype) + " needs " +
                   std::to_string(*bytes) + ")");
  }

  NpyArray a;
  a.shape = h.shape;
  a.dtype = h.dtype;
  a.data.resize(*bytes);
  // The size can change under us (a file being written): re-check what we really got.
  if (file.read(a.data.data(), *bytes) < *bytes) fail(path, "data is truncated (file shrank)");
  std::byte extra;
  if (file.read(&extra, 1) != 0) fail(path, "unexpected bytes after the data (file grew)");
  return a;
}

Grid2D read_npy_grid(const std::filesystem::path& path) {
  NpyArray a = read_npy(path);
  if (a.shape.size() != 2) {
    throw FormatError("read_npy_grid: '" + path.string() + "': expected a 2-D array, got shape " +
                      shape_string(a.shape));
  }
  if (a.dtype != DType::kFloat32 && a.dtype != DType::kFloat64) {
    throw FormatError("read_npy_grid: '" + path.string() + "': expected float32 or float64, got " +
                      dtype_name(a.dtype));
  }
  Grid2D g;
  g.rows = a.shape[0];
  g.cols = a.shape[1];
  const std::size_t n = a.size();
  g.values.resize(n);
  const std::byte* p = a.data.data();
  if (a.dtype == DType::kFloat64) {
    if (n > 0) std::memcpy(g.values.data(), p, n * sizeof(double));
  } else {
    for (std::size_t k = 0; k < n; ++k) g.values[k] = static_cast<double>(load<float>(p + 4 * k));
  }
  return g;
}

void write_npy(const std::filesystem::path& path, const float* data, std::size_t rows,
               std::size_t cols) {
  write_npy_raw(path, DType::kFloat32, {rows, cols}, data);
}

void write_npy(const std::filesystem::path& path, const double* data, std::size_t rows,
               std::size_t cols) {
  write_npy_raw(path, DType::kFloat64, {rows, cols}, data);
}

void write_npy(const std::filesystem::path& path, const std::uint8_t* data, std::size_t rows,
               std::size_t cols) {
  write_npy_raw(path, DType::kUInt8, {rows, cols}, data);
}

void write_npy(const std::filesystem::path& path, const NpyArray& array) {
  const auto bytes = checked_product(array.shape, dtype_size(array.dtype));
  if (!bytes || *bytes != array.data.size()) {
    throw std::invalid_argument(
        "write_npy: '" + path.string() + "': " + std::to_string(array.data.size()) +
        " bytes of data for shape " + shape_string(array.shape) + " of " + dtype_name(array.dtype));
  }
  write_npy_raw(path, array.dtype, array.shape, array.data.data());
}

}  // namespace burrow::io
