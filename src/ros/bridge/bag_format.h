#pragma once

// Checks of a rosbag's bytes made before librosbag sees them. librosbag (1.15) trusts the lengths
// and offsets in the file: a record header length is allocated as read (4 GiB from four bytes),
// an index offset is read at without a bound, a field is parsed past its header's end, and ROS's
// deserialisation resizes a vector to the element count a message claims before it checks that
// the bytes are there. A malformed bag must be refused, not crash or exhaust the reader, so
// BagCloudSource checks the layout these reads rely on first. (No ROS header: plain C++17.)

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>

namespace burrow::ros {

// Largest uncompressed size accepted for a compressed chunk: librosbag allocates what the chunk
// header claims before it decompresses. A chunk holds whole messages (rosbag's default chunk is
// 768 KiB); no sensor message comes near this.
inline constexpr std::uint32_t kMaxChunkBytes = 256u << 20;

// Walks every record of a version 2.0 bag and checks what librosbag's reader relies on: each
// record's header and data lie inside the file (inside its chunk for a chunk's records), every
// header field inside its header, the file header's index position and counts point at as many
// connection and chunk info records, each chunk info at a chunk followed by its index records,
// each index entry at a message record of that chunk (for an uncompressed chunk; inside the
// chunk's claimed size for a compressed one, whose contents librosbag decompresses itself), no
// encryption. Returns an empty string for a bag that passes, otherwise what is wrong and where.
std::string check_bag_layout(const std::filesystem::path& path);

// The serialised messages the reader deserialises: every length and element count in them fits
// the bytes that follow, so deserialising allocates no more than the message's size. Return an
// empty string when the bytes hold one such message, otherwise what is wrong.
std::string check_point_cloud2_bytes(const std::uint8_t* data, std::size_t size);
std::string check_tf_message_bytes(const std::uint8_t* data, std::size_t size);

}  // namespace burrow::ros
