#include "burrow/ros/bridge/bag_format.h"

#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <system_error>
#include <vector>

namespace burrow::ros {
namespace {

// The bag format 2.0 (http://wiki.ros.org/Bags/Format/2.0): a version line, then records, each a
// 4-byte header length, the header (fields: a 4-byte length, then name=value), a 4-byte data
// length and the data. All integers little-endian.
constexpr char kMagic[] = "#ROSBAG V2.0\n";
constexpr std::size_t kMagicSize = sizeof(kMagic) - 1;
// A record header holds a few short fields (op, conn, time, topic, compression, ...).
constexpr std::uint32_t kMaxHeaderBytes = 1u << 20;

enum Op : unsigned char {
  kMessageDefinition = 0x01,
  kMessageData = 0x02,
  kFileHeader = 0x03,
  kIndexData = 0x04,
  kChunk = 0x05,
  kChunkInfo = 0x06,
  kConnection = 0x07,
};

using Fields = std::map<std::string, std::string>;

std::uint32_t load_u32(const void* p) {
  std::uint32_t v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

std::uint64_t load_u64(const void* p) {
  std::uint64_t v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

// False when a field's length runs past the header (ros::Header::parse does not check that).
bool parse_fields(const std::uint8_t* p, std::size_t size, Fields& out) {
  out.clear();
  std::size_t at = 0;
  while (at < size) {
    if (size - at < 4) return false;
    const std::uint32_t len = load_u32(p + at);
    at += 4;
    if (len > size - at) return false;
    const char* f = reinterpret_cast<const char*>(p + at);
    const char* eq = static_cast<const char*>(std::memchr(f, '=', len));
    if (eq == nullptr) return false;
    out[std::string(f, eq)] = std::string(eq + 1, f + len);
    at += len;
  }
  return true;
}

bool field_u32(const Fields& f, const char* name, std::uint32_t& v) {
  const auto it = f.find(name);
  if (it == f.end() || it->second.size() != 4) return false;
  v = load_u32(it->second.data());
  return true;
}

bool field_u64(const Fields& f, const char* name, std::uint64_t& v) {
  const auto it = f.find(name);
  if (it == f.end() || it->second.size() != 8) return false;
  v = load_u64(it->second.data());
  return true;
}

// The file, or a chunk's contents in memory: both read as records the same way.
class FileBytes {
 public:
  explicit FileBytes(const std::filesystem::path& path) : in_(path, std::ios::binary) {}
  bool is_open() const { return in_.is_open(); }
  bool read(std::uint64_t pos, std::size_t n, void* out) {
    in_.clear();
    in_.seekg(static_cast<std::streamoff>(pos));
    in_.read(static_cast<char*>(out), static_cast<std::streamsize>(n));
    return static_cast<std::size_t>(in_.gcount()) == n;
  }

 private:
  std::ifstream in_;
};

class MemoryBytes {
 public:
  explicit MemoryBytes(const std::vector<std::uint8_t>& bytes) : bytes_(bytes) {}
  bool read(std::uint64_t pos, std::size_t n, void* out) const {
    if (pos > bytes_.size() || n > bytes_.size() - pos) return false;
    if (n > 0) std::memcpy(out, bytes_.data() + pos, n);
    return true;
  }

 private:
  const std::vector<std::uint8_t>& bytes_;
};

struct Record {
  std::uint64_t pos = 0;  // of its header length
  unsigned char op = 0;
  Fields fields;
  std::uint64_t data_pos = 0;
  std::uint32_t data_len = 0;
  std::uint64_t end() const { return data_pos + data_len; }
};

std::string at_byte(const char* what, std::uint64_t pos) {
  return std::string(what) + " at byte " + std::to_string(pos);
}

// Reads the record at `pos` of bytes [0, end): its header and data must lie inside.
template <class Bytes>
std::string read_record(Bytes& bytes, std::uint64_t pos, std::uint64_t end, const char* what,
                        Record& r) {
  r.pos = pos;
  std::uint8_t len[4];
  if (end - pos < 4 || !bytes.read(pos, 4, len)) return at_byte(what, pos) + " is truncated";
  const std::uint32_t header_len = load_u32(len);
  if (header_len > kMaxHeaderBytes || header_len > end - pos - 4) {
    return at_byte(what, pos) + ": header length " + std::to_string(header_len) +
           " runs past the end";
  }
  std::vector<std::uint8_t> header(header_len);
  if (!bytes.read(pos + 4, header_len, header.data()) ||
      !parse_fields(header.data(), header.size(), r.fields)) {
    return at_byte(what, pos) + ": a header field runs past the header";
  }
  const auto op = r.fields.find("op");
  if (op == r.fields.end() || op->second.size() != 1) return at_byte(what, pos) + " has no op";
  r.op = static_cast<unsigned char>(op->second[0]);
  const std::uint64_t data_len_pos = pos + 4 + header_len;
  if (end - data_len_pos < 4 || !bytes.read(data_len_pos, 4, len)) {
    return at_byte(what, pos) + " is truncated";
  }
  r.data_len = load_u32(len);
  r.data_pos = data_len_pos + 4;
  if (r.data_len > end - r.data_pos) {
    return at_byte(what, pos) + ": data length " + std::to_string(r.data_len) +
           " runs past the end";
  }
  return {};
}

struct Chunk {
  bool compressed = false;
  std::uint32_t size = 0;            // uncompressed
  std::set<std::uint32_t> messages;  // offsets librosbag reads a message at (uncompressed)
};

// An uncompressed chunk's records, and the offsets a message can be read at: librosbag skips
// connection and definition records there until a message record.
std::string check_chunk_records(const std::vector<std::uint8_t>& data, std::uint64_t chunk_pos,
                                Chunk& chunk) {
  MemoryBytes bytes(data);
  std::vector<Record> records;
  for (std::uint64_t pos = 0; pos < data.size();) {
    Record r;
    if (std::string why = read_record(bytes, pos, data.size(), "chunk record", r); !why.empty()) {
      return "chunk at byte " + std::to_string(chunk_pos) + ": " + why;
    }
    pos = r.end();
    records.push_back(std::move(r));
  }
  bool reaches_message = false;
  for (auto r = records.rbegin(); r != records.rend(); ++r) {
    if (r->op == kMessageData) {
      reaches_message = true;
    } else if (r->op != kConnection && r->op != kMessageDefinition) {
      reaches_message = false;
    }
    if (reaches_message) chunk.messages.insert(static_cast<std::uint32_t>(r->pos));
  }
  return {};
}

}  // namespace

std::string check_bag_layout(const std::filesystem::path& path) {
  std::error_code ec;
  const std::uint64_t size = std::filesystem::file_size(path, ec);
  FileBytes bytes(path);
  // Not there or not readable: librosbag says so itself.
  if (ec || !bytes.is_open()) return {};
  char magic[kMagicSize];
  if (size < kMagicSize || !bytes.read(0, kMagicSize, magic)) return "not a rosbag (too short)";
  if (std::memcmp(magic, kMagic, kMagicSize) != 0) {
    if (std::memcmp(magic, kMagic, 9) == 0) return "not a version 2.0 bag (only 2.0 is read)";
    return "not a rosbag (no #ROSBAG V2.0 line)";
  }

  std::vector<Record> records;
  std::map<std::uint64_t, std::size_t> record_at;
  std::map<std::uint64_t, Chunk> chunks;
  for (std::uint64_t pos = kMagicSize; pos < size;) {
    Record r;
    if (std::string why = read_record(bytes, pos, size, "record", r); !why.empty()) return why;
    if (r.op == kChunk) {
      Chunk c;
      const auto compression = r.fields.find("compression");
      if (compression == r.fields.end() || !field_u32(r.fields, "size", c.size)) {
        return at_byte("chunk", pos) + " has no compression or size";
      }
      if (compression->second == "none") {
        if (c.size != r.data_len) {
          return at_byte("chunk", pos) + ": uncompressed, but size " + std::to_string(c.size) +
                 " is not its data length " + std::to_string(r.data_len);
        }
        std::vector<std::uint8_t> data(r.data_len);
        if (!bytes.read(r.data_pos, data.size(), data.data())) {
          return at_byte("chunk", pos) + " cannot be read";
        }
        if (std::string why = check_chunk_records(data, pos, c); !why.empty()) return why;
      } else if (compression->second == "bz2" || compression->second == "lz4") {
        c.compressed = true;
        if (c.size > kMaxChunkBytes) {
          return at_byte("chunk", pos) + " claims " + std::to_string(c.size) +
                 " bytes uncompressed (more than " + std::to_string(kMaxChunkBytes) + ")";
        }
      } else {
        return at_byte("chunk", pos) + ": unknown compression '" + compression->second + "'";
      }
      chunks[pos] = std::move(c);
    } else if (r.op == kConnection) {
      // The data is the connection's own header (topic, type, md5sum, definition).
      std::vector<std::uint8_t> data(r.data_len);
      Fields f;
      if (!bytes.read(r.data_pos, data.size(), data.data()) ||
          !parse_fields(data.data(), data.size(), f)) {
        return at_byte("connection", pos) + ": a header field runs past the header";
      }
    }
    pos = r.end();
    record_at[r.pos] = records.size();
    records.push_back(std::move(r));
  }

  if (records.empty() || records.front().op != kFileHeader) {
    return at_byte("file header", kMagicSize) + " missing";
  }
  const Fields& header = records.front().fields;
  std::uint64_t index_pos = 0;
  std::uint32_t connection_count = 0;
  std::uint32_t chunk_count = 0;
  if (!field_u64(header, "index_pos", index_pos) ||
      !field_u32(header, "conn_count", connection_count) ||
      !field_u32(header, "chunk_count", chunk_count)) {
    return "file header lacks index_pos, conn_count or chunk_count";
  }
  // An encrypted bag makes librosbag load the plugin the file names.
  if (const auto e = header.find("encryptor");
      e != header.end() && !e->second.empty() && e->second != "rosbag/NoEncryptor") {
    return "encrypted bags (" + e->second + ") are not read";
  }
  if (index_pos == 0) return {};  // unindexed: librosbag refuses it and says so
  const auto first = record_at.find(index_pos);
  if (first == record_at.end()) {
    return "index position " + std::to_string(index_pos) + " is not at a record";
  }
  // librosbag reads conn_count connection records from there, then chunk_count chunk infos.
  const std::size_t i0 = first->second;
  if (static_cast<std::uint64_t>(connection_count) + chunk_count > records.size() - i0) {
    return "file header claims " + std::to_string(connection_count) + " connections and " +
           std::to_string(chunk_count) + " chunks, the index holds fewer records";
  }
  for (std::size_t k = 0; k < connection_count; ++k) {
    if (records[i0 + k].op != kConnection) {
      return at_byte("index record", records[i0 + k].pos) + " is not a connection";
    }
  }
  for (std::size_t k = 0; k < chunk_count; ++k) {
    const Record& info = records[i0 + connection_count + k];
    std::uint32_t version = 0;
    std::uint32_t counts = 0;
    std::uint64_t chunk_pos = 0;
    if (info.op != kChunkInfo || !field_u32(info.fields, "ver", version) || version != 1 ||
        !field_u64(info.fields, "chunk_pos", chunk_pos) ||
        !field_u32(info.fields, "count", counts) ||
        static_cast<std::uint64_t>(counts) * 8 != info.data_len) {
      return at_byte("chunk info", info.pos) + " is malformed";
    }
    // One index record follows the chunk per connection the info lists (librosbag keeps them
    // in a map: a connection listed twice is read once).
    std::vector<std::uint8_t> data(info.data_len);
    if (!bytes.read(info.data_pos, data.size(), data.data())) {
      return at_byte("chunk info", info.pos) + " cannot be read";
    }
    std::set<std::uint32_t> connections;
    for (std::size_t j = 0; j < counts; ++j) connections.insert(load_u32(data.data() + 8 * j));
    const auto chunk_record = record_at.find(chunk_pos);
    const auto chunk = chunks.find(chunk_pos);
    if (chunk_record == record_at.end() || chunk == chunks.end()) {
      return at_byte("chunk info", info.pos) + ": chunk position " + std::to_string(chunk_pos) +
             " is not at a chunk";
    }
    const std::size_t c0 = chunk_record->second;
    if (connections.size() > records.size() - c0 - 1) {
      return at_byte("chunk", chunk_pos) + " is followed by fewer index records than listed";
    }
    for (std::size_t j = 1; j <= connections.size(); ++j) {
      const Record& index = records[c0 + j];
      std::uint32_t entries = 0;
      if (index.op != kIndexData || !field_u32(index.fields, "ver", version) || version != 1 ||
          !field_u32(index.fields, "count", entries) ||
          static_cast<std::uint64_t>(entries) * 12 != index.data_len) {
        return at_byte("index record", index.pos) + " is malformed";
      }
      std::vector<std::uint8_t> entry_bytes(index.data_len);
      if (!bytes.read(index.data_pos, entry_bytes.size(), entry_bytes.data())) {
        return at_byte("index record", index.pos) + " cannot be read";
      }
      for (std::size_t e = 0; e < entries; ++e) {
        // Each entry: time (8 bytes), offset into the uncompressed chunk (4 bytes).
        const std::uint32_t offset = load_u32(entry_bytes.data() + 12 * e + 8);
        const bool ok = chunk->second.compressed ? offset < chunk->second.size
                                                 : chunk->second.messages.count(offset) > 0;
        if (!ok) {
          return at_byte("index record", index.pos) + ": offset " + std::to_string(offset) +
                 " is not at a message of chunk " + std::to_string(chunk_pos);
        }
      }
    }
  }
  return {};
}

namespace {

// Walks serialised ROS fields: every length checked against the bytes left.
class Cursor {
 public:
  Cursor(const std::uint8_t* data, std::size_t size) : p_(data), left_(size) {}
  std::size_t left() const { return left_; }
  bool skip(std::size_t n) {
    if (n > left_) return false;
    p_ += n;
    left_ -= n;
    return true;
  }
  bool u32(std::uint32_t& v) {
    if (left_ < 4) return false;
    v = load_u32(p_);
    return skip(4);
  }
  bool string() {
    std::uint32_t len = 0;
    return u32(len) && skip(len);
  }
  // std_msgs/Header: seq, stamp (sec, nsec), frame_id.
  bool header() { return skip(12) && string(); }

 private:
  const std::uint8_t* p_;
  std::size_t left_;
};

}  // namespace

std::string check_point_cloud2_bytes(const std::uint8_t* data, std::size_t size) {
  Cursor c(data, size);
  std::uint32_t fields = 0;
  if (!c.header() || !c.skip(8) || !c.u32(fields)) return "truncated before its fields";
  // A PointField is at least name length, offset, datatype and count: 13 bytes.
  if (fields > c.left() / 13) {
    return "claims " + std::to_string(fields) + " fields in " + std::to_string(c.left()) + " bytes";
  }
  for (std::uint32_t k = 0; k < fields; ++k) {
    if (!c.string() || !c.skip(9)) return "field " + std::to_string(k) + " is truncated";
  }
  std::uint32_t bytes = 0;
  if (!c.skip(9) || !c.u32(bytes)) return "truncated before its data";
  if (bytes > c.left()) {
    return "claims " + std::to_string(bytes) + " data bytes, " + std::to_string(c.left()) +
           " follow";
  }
  if (!c.skip(bytes) || !c.skip(1)) return "truncated after its data";
  return {};
}

std::string check_tf_message_bytes(const std::uint8_t* data, std::size_t size) {
  Cursor c(data, size);
  std::uint32_t transforms = 0;
  if (!c.u32(transforms)) return "truncated";
  // A TransformStamped is at least a header (16), a child frame (4) and 7 doubles (56).
  if (transforms > c.left() / 76) {
    return "claims " + std::to_string(transforms) + " transforms in " + std::to_string(c.left()) +
           " bytes";
  }
  for (std::uint32_t k = 0; k < transforms; ++k) {
    if (!c.header() || !c.string() || !c.skip(56)) {
      return "transform " + std::to_string(k) + " is truncated";
    }
  }
  return {};
}

}  // namespace burrow::ros
