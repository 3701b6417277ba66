#include "burrow/io/map_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <xxhash.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <limits>
#include <memory>

#include "burrow/io/atomic_file.h"
#include "burrow/map/checksum.h"

namespace burrow::io {
namespace map_file_detail {
namespace {

constexpr unsigned char kMagic[8] = {0x89, 'B', 'U', 'R', 'R', 'O', 'W', '\n'};
constexpr std::uint32_t kEndianMarker = 0x01020304;
constexpr std::uint32_t kEndianMarkerSwapped = 0x04030201;
constexpr std::size_t kMinFileBytes = kHeaderBytes + kChecksumBytes;
// Tile coordinates of 32-bit cell indices: [-2^28, 2^28).
constexpr std::int64_t kTileMin = -(std::int64_t{1} << 28);
constexpr std::int64_t kTileMax = (std::int64_t{1} << 28) - 1;

std::string hex(std::uint64_t v) {
  char buf[24];
  std::snprintf(buf, sizeof buf, "0x%016llx", static_cast<unsigned long long>(v));
  return buf;
}

std::string number(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string cell_text(std::int64_t i, std::int64_t j) {
  // Built by appending: GCC 12 warns falsely (-Wrestrict) about "(" + std::string.
  std::string s(1, '(');
  s += std::to_string(i);
  s += ", ";
  s += std::to_string(j);
  s += ')';
  return s;
}

[[noreturn]] void fail(const std::filesystem::path& path, const std::string& what) {
  throw FormatError("map file '" + path.string() + "': " + what);
}

// Rows and columns of a tile that hold known cells: row r (i = 8 ti + r) is byte r of the mask,
// column c (j = 8 tj + c) is bit c of each byte.
struct TileSpan {
  int first_row = 0, last_row = 0, first_col = 0, last_col = 0;
};
TileSpan span_of(std::uint64_t known) {
  std::uint8_t columns = 0;
  TileSpan s{kTileSide, -1, 0, 0};
  for (int r = 0; r < kTileSide; ++r) {
    const auto row = static_cast<std::uint8_t>(known >> (kTileSide * r));
    if (row == 0) continue;
    s.first_row = std::min(s.first_row, r);
    s.last_row = r;
    columns = static_cast<std::uint8_t>(columns | row);
  }
  s.first_col = std::countr_zero(columns);
  s.last_col = kTileSide - 1 - std::countl_zero(columns);
  return s;
}

// Grows an inclusive box [min, max] by a tile's known cells.
struct InclusiveBounds {
  std::int64_t min_i = std::numeric_limits<std::int64_t>::max();
  std::int64_t min_j = std::numeric_limits<std::int64_t>::max();
  std::int64_t max_i = std::numeric_limits<std::int64_t>::min();
  std::int64_t max_j = std::numeric_limits<std::int64_t>::min();

  void add_tile(std::int64_t ti, std::int64_t tj, std::uint64_t known) {
    const TileSpan s = span_of(known);
    min_i = std::min(min_i, ti * kTileSide + s.first_row);
    max_i = std::max(max_i, ti * kTileSide + s.last_row);
    min_j = std::min(min_j, tj * kTileSide + s.first_col);
    max_j = std::max(max_j, tj * kTileSide + s.last_col);
  }
};

// The fields of the fixed header, as read (validated by parse_header).
struct Header {
  std::uint32_t version = 0;
  double resolution = 0.0;
  std::uint64_t known_cells = 0;
  std::uint64_t tiles = 0;
  std::int32_t min_i = 0, min_j = 0, max_i = 0, max_j = 0;  // inclusive
};

// Validates everything the first 64 bytes and the file size can tell; on return the counts are
// consistent with the size, so 72 + 16 T + 8 N == file_size.
Header parse_header(const std::byte* h, std::uint64_t file_size,
                    const std::filesystem::path& path) {
  const std::size_t have = static_cast<std::size_t>(std::min<std::uint64_t>(file_size, 8));
  if (std::memcmp(h, kMagic, have) != 0) {
    fail(path, "not a burrow map file (wrong magic bytes; a map file starts with \\x89BURROW\\n)");
  }
  if (file_size < kMinFileBytes) {
    fail(path, "truncated: " + std::to_string(file_size) + " bytes, shorter than the " +
                   std::to_string(kMinFileBytes) + "-byte header and checksum");
  }
  const std::uint32_t marker = load_u32(h + 8);
  if (marker == kEndianMarkerSwapped) {
    fail(path, "big-endian file (endianness marker reads 0x04030201); map files are little-endian");
  }
  if (marker != kEndianMarker) {
    fail(path, "bad endianness marker " + hex(marker) + " (expected 0x01020304)");
  }
  Header r;
  r.version = load_u32(h + 12);
  if (r.version != kMapFileVersion) {
    fail(path, "unsupported format version " + std::to_string(r.version) +
                   " (this build reads version " + std::to_string(kMapFileVersion) + ")");
  }
  r.resolution = std::bit_cast<double>(load_u64(h + 16));
  r.known_cells = load_u64(h + 24);
  r.tiles = load_u64(h + 32);
  r.min_i = static_cast<std::int32_t>(load_u32(h + 40));
  r.min_j = static_cast<std::int32_t>(load_u32(h + 44));
  r.max_i = static_cast<std::int32_t>(load_u32(h + 48));
  r.max_j = static_cast<std::int32_t>(load_u32(h + 52));
  const std::uint32_t tile_side = load_u32(h + 56);
  const std::uint32_t flags = load_u32(h + 60);
  if (tile_side != kTileSide) {
    fail(path, "unsupported tile side " + std::to_string(tile_side) + " (version 1 uses " +
                   std::to_string(kTileSide) + ")");
  }
  if (flags != 0) fail(path, "unknown flags " + hex(flags) + " (version 1 defines none)");
  if (!std::isfinite(r.resolution) || r.resolution <= 0.0 || r.resolution > 1e3) {
    fail(path, "invalid resolution " + number(r.resolution) + " m");
  }
  // Each count is first bounded by what the file could hold, so the size below cannot overflow.
  const std::uint64_t payload = file_size - kMinFileBytes;
  if (r.tiles > payload / (kTileHeaderBytes + kCellBytes) || r.known_cells > payload / kCellBytes) {
    fail(path, "truncated or corrupted header: it claims " + std::to_string(r.tiles) +
                   " tiles and " + std::to_string(r.known_cells) + " cells, more than " +
                   std::to_string(file_size) + " bytes can hold");
  }
  if (r.tiles > r.known_cells || r.known_cells > r.tiles * kTileSide * kTileSide) {
    fail(path, "impossible counts: " + std::to_string(r.known_cells) + " cells in " +
                   std::to_string(r.tiles) + " tiles (each tile holds 1 to 64)");
  }
  const std::uint64_t expected =
      kMinFileBytes + kTileHeaderBytes * r.tiles + kCellBytes * r.known_cells;
  if (file_size < expected) {
    fail(path, "truncated: the header promises " + std::to_string(expected) + " bytes (" +
                   std::to_string(r.tiles) + " tiles, " + std::to_string(r.known_cells) +
                   " cells) but the file has " + std::to_string(file_size));
  }
  if (file_size > expected) {
    fail(path, std::to_string(file_size - expected) + " bytes too long: the header promises " +
                   std::to_string(expected) + " bytes but the file has " +
                   std::to_string(file_size) + " (trailing data or a corrupted header)");
  }
  if (r.known_cells == 0) {
    if (r.min_i != 0 || r.min_j != 0 || r.max_i != 0 || r.max_j != 0) {
      fail(path, "an empty map must have zero bounds");
    }
  } else if (r.min_i > r.max_i || r.min_j > r.max_j) {
    fail(path, "invalid bounds: min " + cell_text(r.min_i, r.min_j) + " above max " +
                   cell_text(r.max_i, r.max_j));
  }
  return r;
}

std::int32_t saturating_next(std::int32_t v) {
  return v == std::numeric_limits<std::int32_t>::max() ? v : v + 1;
}

MapFileInfo info_from(const Header& h, const std::filesystem::path& path, std::uint64_t file_size) {
  MapFileInfo info;
  info.path = path;
  info.version = h.version;
  info.resolution = h.resolution;
  info.known_cells = h.known_cells;
  info.tiles = h.tiles;
  if (h.known_cells > 0) {
    info.bounds =
        map::CellBox{{h.min_i, h.min_j}, {saturating_next(h.max_i), saturating_next(h.max_j)}};
  }
  info.file_size = file_size;
  return info;
}

// An open file descriptor, closed on scope exit.
class InputFile {
 public:
  explicit InputFile(const std::filesystem::path& path) : path_(path) {
    fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd_ < 0) fail(path_, std::string("cannot open: ") + std::strerror(errno));
    struct stat st {};
    if (::fstat(fd_, &st) != 0) fail(path_, std::string("cannot stat: ") + std::strerror(errno));
    if (!S_ISREG(st.st_mode)) fail(path_, "not a regular file");
    size_ = static_cast<std::uint64_t>(st.st_size);
  }
  ~InputFile() { ::close(fd_); }
  InputFile(const InputFile&) = delete;
  InputFile& operator=(const InputFile&) = delete;

  std::uint64_t size() const { return size_; }

  // Exactly `n` bytes at `offset`; a short read (the file shrank under us) is truncation.
  void read_at(std::uint64_t offset, std::byte* out, std::size_t n) const {
    while (n > 0) {
      const ssize_t got = ::pread(fd_, out, n, static_cast<off_t>(offset));
      if (got < 0) {
        if (errno == EINTR) continue;
        fail(path_, std::string("read failed: ") + std::strerror(errno));
      }
      if (got == 0) fail(path_, "truncated while reading (the file changed size)");
      out += got;
      offset += static_cast<std::uint64_t>(got);
      n -= static_cast<std::size_t>(got);
    }
  }

 private:
  std::filesystem::path path_;
  int fd_ = -1;
  std::uint64_t size_ = 0;
};

// The header bytes (64, or fewer when the file is shorter: then zero-padded).
void read_header_bytes(const InputFile& in, std::byte* h) {
  std::memset(h, 0, kHeaderBytes);
  in.read_at(0, h, static_cast<std::size_t>(std::min<std::uint64_t>(in.size(), kHeaderBytes)));
}

}  // namespace

// --- writing -------------------------------------------------------------------------------

MapFileWriter::MapFileWriter(double resolution) : resolution_(resolution) {
  slot_key_.assign(1024, kNoKey);
  slot_tile_.assign(1024, 0);
}

std::uint32_t MapFileWriter::find_or_insert(std::uint64_t key) {
  const std::size_t mask = slot_key_.size() - 1;
  for (std::size_t s = map::mix64(key) & mask;; s = (s + 1) & mask) {
    if (slot_key_[s] == key) return slot_tile_[s];
    if (slot_key_[s] == kNoKey) {
      if (tiles_.size() >= std::numeric_limits<std::uint32_t>::max()) {
        throw std::length_error("save_map: more than 2^32 tiles");
      }
      const auto index = static_cast<std::uint32_t>(tiles_.size());
      tiles_.push_back(
          Tile{static_cast<std::int32_t>(key >> 32), static_cast<std::int32_t>(key), 0, 0});
      slot_key_[s] = key;
      slot_tile_[s] = index;
      if (2 * tiles_.size() > slot_key_.size()) rebuild_index();
      return index;
    }
  }
}

std::uint32_t MapFileWriter::find(std::uint64_t key, map::CellIndex c) const {
  const std::size_t mask = slot_key_.size() - 1;
  for (std::size_t s = map::mix64(key) & mask;; s = (s + 1) & mask) {
    if (slot_key_[s] == key) return slot_tile_[s];
    if (slot_key_[s] == kNoKey) reject(c, map::Cell{});
  }
}

void MapFileWriter::rebuild_index() {
  std::size_t capacity = slot_key_.size();
  while (2 * tiles_.size() > capacity) capacity *= 2;
  slot_key_.assign(capacity, kNoKey);
  slot_tile_.assign(capacity, 0);
  const std::size_t mask = capacity - 1;
  for (std::size_t t = 0; t < tiles_.size(); ++t) {
    const std::uint64_t key = tile_key(tiles_[t].ti, tiles_[t].tj);
    std::size_t s = map::mix64(key) & mask;
    while (slot_key_[s] != kNoKey) s = (s + 1) & mask;
    slot_key_[s] = key;
    slot_tile_[s] = static_cast<std::uint32_t>(t);
  }
}

void MapFileWriter::reject(map::CellIndex c, const map::Cell& v) const {
  const std::string where = "save_map: cell " + cell_text(c.i, c.j);
  if (!is_storable(v)) {
    throw std::invalid_argument(where + " holds height " + number(v.height) + " and variance " +
                                number(v.variance) +
                                "; a map file holds finite heights and finite variances >= 0");
  }
  throw std::invalid_argument(where +
                              " was not visited by the first pass over the storage (a storage "
                              "whose for_each_known is not stable)");
}

void MapFileWriter::layout() {
  std::sort(tiles_.begin(), tiles_.end(),
            [](const Tile& a, const Tile& b) { return a.ti != b.ti ? a.ti < b.ti : a.tj < b.tj; });
  rebuild_index();
  last_key_ = kNoKey;
  std::size_t offset = kHeaderBytes;
  known_cells_ = 0;
  InclusiveBounds bounds;
  for (Tile& t : tiles_) {
    t.offset = offset;
    const auto n = static_cast<std::size_t>(std::popcount(t.known));
    offset += kTileHeaderBytes + kCellBytes * n;
    known_cells_ += n;
    bounds.add_tile(t.ti, t.tj, t.known);
  }
  buffer_ = ByteBuffer(offset + kChecksumBytes);
  written_ = 0;
  std::byte* h = buffer_.data();
  std::memcpy(h, kMagic, sizeof kMagic);
  store_u32(h + 8, kEndianMarker);
  store_u32(h + 12, kMapFileVersion);
  store_u64(h + 16, std::bit_cast<std::uint64_t>(resolution_));
  store_u64(h + 24, known_cells_);
  store_u64(h + 32, tiles_.size());
  const bool any = known_cells_ > 0;
  store_u32(h + 40, any ? static_cast<std::uint32_t>(bounds.min_i) : 0);
  store_u32(h + 44, any ? static_cast<std::uint32_t>(bounds.min_j) : 0);
  store_u32(h + 48, any ? static_cast<std::uint32_t>(bounds.max_i) : 0);
  store_u32(h + 52, any ? static_cast<std::uint32_t>(bounds.max_j) : 0);
  store_u32(h + 56, kTileSide);
  store_u32(h + 60, 0);
  for (const Tile& t : tiles_) {
    std::byte* p = h + t.offset;
    store_u32(p, static_cast<std::uint32_t>(t.ti));
    store_u32(p + 4, static_cast<std::uint32_t>(t.tj));
    store_u64(p + 8, t.known);
  }
}

std::uint64_t MapFileWriter::commit(const std::filesystem::path& path) {
  // Every cell position was written exactly once only if pass 2 saw what pass 1 counted (put()
  // already refused cells pass 1 did not see); otherwise part of the buffer is unwritten.
  if (written_ != known_cells_) {
    throw std::logic_error("save_map: the storage listed " + std::to_string(known_cells_) +
                           " known cells, then " + std::to_string(written_) +
                           " (its for_each_known is not stable)");
  }
  const std::size_t body = buffer_.size() - kChecksumBytes;
  const std::uint64_t checksum = XXH3_64bits(buffer_.data(), body);
  store_u64(buffer_.data() + body, checksum);
  write_file_atomically(path, buffer_.data(), buffer_.size(), "save_map");
  return checksum;
}

// --- reading -------------------------------------------------------------------------------

LoadedMapFile read_map_file(const std::filesystem::path& path) {
  const InputFile in(path);
  std::byte h[kHeaderBytes];
  read_header_bytes(in, h);
  const Header header = parse_header(h, in.size(), path);

  LoadedMapFile out;
  out.info_ = info_from(header, path, in.size());
  // parse_header checked the size against the counts, so this is the file and nothing more.
  out.bytes_ = ByteBuffer(static_cast<std::size_t>(in.size()));
  in.read_at(0, out.bytes_.data(), out.bytes_.size());
  const std::byte* data = out.bytes_.data();
  const std::size_t body = out.bytes_.size() - kChecksumBytes;
  out.info_.stored_checksum = load_u64(data + body);
  out.info_.computed_checksum = XXH3_64bits(data, body);
  out.info_.checksum_ok = out.info_.stored_checksum == out.info_.computed_checksum;
  if (!out.info_.checksum_ok) {
    fail(path, "checksum mismatch (stored " + hex(out.info_.stored_checksum) + ", computed " +
                   hex(out.info_.computed_checksum) + "): the file is corrupted");
  }

  // The checksum only says the bytes are as written; a hand-made file can still lie, so every
  // tile is checked before anything trusts it.
  std::size_t pos = kHeaderBytes;
  std::uint64_t cells = 0;
  std::int64_t prev_ti = std::numeric_limits<std::int64_t>::min(), prev_tj = 0;
  InclusiveBounds bounds;
  for (std::uint64_t t = 0; t < header.tiles; ++t) {
    const std::string which = "tile " + std::to_string(t);
    if (body - pos < kTileHeaderBytes) fail(path, which + " runs past the end of the tiles");
    const std::int64_t ti = static_cast<std::int32_t>(load_u32(data + pos));
    const std::int64_t tj = static_cast<std::int32_t>(load_u32(data + pos + 4));
    const std::uint64_t known = load_u64(data + pos + 8);
    const auto n = static_cast<std::size_t>(std::popcount(known));
    if (known == 0) fail(path, which + " at " + cell_text(ti, tj) + " has no known cell");
    if (ti < kTileMin || ti > kTileMax || tj < kTileMin || tj > kTileMax) {
      fail(path, which + " coordinate " + cell_text(ti, tj) + " is outside the 32-bit cell range");
    }
    if (ti < prev_ti || (ti == prev_ti && tj <= prev_tj)) {
      fail(path, which + " at " + cell_text(ti, tj) + " is out of order or repeated (after " +
                     cell_text(prev_ti, prev_tj) + ")");
    }
    if ((body - pos - kTileHeaderBytes) / kCellBytes < n) {
      fail(path, which + " runs past the end of the tiles");
    }
    const std::byte* heights = data + pos + kTileHeaderBytes;
    const std::byte* variances = heights + 4 * n;
    std::size_t r = 0;
    for (std::uint64_t m = known; m != 0; m &= m - 1, ++r) {
      const map::Cell v{std::bit_cast<float>(load_u32(heights + 4 * r)),
                        std::bit_cast<float>(load_u32(variances + 4 * r))};
      if (!is_storable(v)) {
        const auto k = std::countr_zero(m);
        fail(path, "cell " +
                       cell_text(ti * kTileSide + (k >> kTileShift),
                                 tj * kTileSide + (k & (kTileSide - 1))) +
                       " holds height " + number(v.height) + " and variance " + number(v.variance) +
                       " (heights must be finite, variances finite >= 0)");
      }
    }
    bounds.add_tile(ti, tj, known);
    prev_ti = ti;
    prev_tj = tj;
    cells += n;
    pos += kTileHeaderBytes + kCellBytes * n;
  }
  if (pos != body || cells != header.known_cells) {
    fail(path, "the tiles hold " + std::to_string(cells) + " cells in " +
                   std::to_string(pos - kHeaderBytes) + " bytes, the header promises " +
                   std::to_string(header.known_cells) + " cells in " +
                   std::to_string(body - kHeaderBytes));
  }
  if (cells > 0 && (bounds.min_i != header.min_i || bounds.min_j != header.min_j ||
                    bounds.max_i != header.max_i || bounds.max_j != header.max_j)) {
    fail(path, "the header's bounds " + cell_text(header.min_i, header.min_j) + " .. " +
                   cell_text(header.max_i, header.max_j) + " are not the tiles' " +
                   cell_text(bounds.min_i, bounds.min_j) + " .. " +
                   cell_text(bounds.max_i, bounds.max_j));
  }
  return out;
}

void check_resolution(const MapFileInfo& info, double storage_resolution) {
  if (info.resolution != storage_resolution) {
    throw std::invalid_argument("load_map_into: '" + info.path.string() + "' has resolution " +
                                number(info.resolution) + " m but the storage has " +
                                number(storage_resolution) + " m");
  }
}

}  // namespace map_file_detail

MapFileInfo read_map_info(const std::filesystem::path& path) {
  using namespace map_file_detail;
  const InputFile in(path);
  std::byte h[kHeaderBytes];
  read_header_bytes(in, h);
  const Header header = parse_header(h, in.size(), path);
  MapFileInfo info = info_from(header, path, in.size());

  // Streamed, so that asking what a large file holds costs no memory.
  std::unique_ptr<XXH3_state_t, decltype(&XXH3_freeState)> state(XXH3_createState(),
                                                                 &XXH3_freeState);
  if (!state || XXH3_64bits_reset(state.get()) != XXH_OK) throw std::bad_alloc();
  constexpr std::size_t kChunk = std::size_t{1} << 20;
  std::vector<std::byte> chunk(
      static_cast<std::size_t>(std::min<std::uint64_t>(kChunk, in.size() - kChecksumBytes)));
  const std::uint64_t body = in.size() - kChecksumBytes;
  for (std::uint64_t at = 0; at < body;) {
    const auto n = static_cast<std::size_t>(std::min<std::uint64_t>(chunk.size(), body - at));
    in.read_at(at, chunk.data(), n);
    XXH3_64bits_update(state.get(), chunk.data(), n);
    at += n;
  }
  std::byte stored[kChecksumBytes];
  in.read_at(body, stored, kChecksumBytes);
  info.stored_checksum = load_u64(stored);
  info.computed_checksum = XXH3_64bits_digest(state.get());
  info.checksum_ok = info.stored_checksum == info.computed_checksum;
  return info;
}

}  // namespace burrow::io
