#include "burrow/io/octomap_export.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "burrow/io/atomic_file.h"

namespace burrow::io {
namespace {

constexpr int kDepth = 16;  // OctoMap's tree_depth

// A child's 2-bit code in its parent's bytes (OccupancyOcTreeBase::writeBinaryNode).
enum Code : std::uint8_t { kUnknown = 0, kOccupied = 2, kFree = 1, kInner = 3 };

bool in_octomap_range(const map3d::VoxelKey& k) {
  const auto fits = [](std::int32_t c) { return c >= -kOctomapKeyOffset && c < kOctomapKeyOffset; };
  return fits(k.x) && fits(k.y) && fits(k.z);
}

// A known voxel (in_octomap_range) as its path from the root: 3 bits per level, the top level
// first, each x + 2 y + 4 z of the stored key's bits at that level (computeChildIdx), so that
// sorting the codes orders the voxels depth first with the children in index order. The lowest
// bit says whether it is occupied.
std::uint64_t path_code(const map3d::VoxelKey& k, bool occupied) {
  const auto stored = [](std::int32_t c) {
    return static_cast<std::uint64_t>(std::int64_t{c} + kOctomapKeyOffset);
  };
  const std::uint64_t x = stored(k.x), y = stored(k.y), z = stored(k.z);
  std::uint64_t code = 0;
  for (int bit = kDepth - 1; bit >= 0; --bit) {
    code = (code << 3) | ((x >> bit) & 1) | (((y >> bit) & 1) << 1) | (((z >> bit) & 1) << 2);
  }
  return (code << 1) | (occupied ? 1 : 0);
}

int child_at(std::uint64_t code, int depth) {
  return static_cast<int>((code >> (1 + 3 * (kDepth - 1 - depth))) & 7);
}

class TreeWriter {
 public:
  TreeWriter(const std::vector<std::uint64_t>& codes, std::string& out)
      : codes_(codes), out_(out) {}

  // Writes the node at `depth` holding codes [lo, hi) (all of one path prefix, at least one) and
  // returns its code in its parent. A leaf writes nothing; an inner node writes its two bytes and
  // then its inner children. Eight leaf children of one state are pruned into their parent, as
  // OcTree::prune does, except at the root (which OctoMap never prunes).
  Code write(std::size_t lo, std::size_t hi, int depth) {
    if (depth == kDepth) return (codes_[lo] & 1) != 0 ? kOccupied : kFree;
    const std::size_t start = out_.size();
    out_.append(2, '\0');
    std::array<Code, 8> child{};
    std::size_t children = 0;
    for (std::size_t i = lo; i < hi;) {
      const int c = child_at(codes_[i], depth);
      std::size_t j = i + 1;
      while (j < hi && child_at(codes_[j], depth) == c) ++j;
      child[static_cast<std::size_t>(c)] = write(i, j, depth + 1);
      ++children;
      i = j;
    }
    if (depth > 0 && children == 8 && (child[0] == kOccupied || child[0] == kFree) &&
        std::all_of(child.begin(), child.end(), [&](Code c) { return c == child[0]; })) {
      out_.resize(start);  // the leaves wrote nothing
      return child[0];
    }
    std::uint8_t bytes[2] = {0, 0};
    for (int i = 0; i < 8; ++i) {
      const Code c = child[static_cast<std::size_t>(i)];
      bytes[i / 4] = static_cast<std::uint8_t>(bytes[i / 4] | (c << (2 * (i % 4))));
      if (c == kOccupied) ++occupied_;
      if (c == kFree) ++free_;
    }
    out_[start] = static_cast<char>(bytes[0]);
    out_[start + 1] = static_cast<char>(bytes[1]);
    nodes_ += children;
    return kInner;
  }

  std::size_t nodes() const { return nodes_; }
  std::size_t occupied() const { return occupied_; }
  std::size_t free() const { return free_; }

 private:
  const std::vector<std::uint64_t>& codes_;
  std::string& out_;
  std::size_t nodes_ = 0;
  std::size_t occupied_ = 0;
  std::size_t free_ = 0;
};

}  // namespace

OctomapTree octomap_tree(const map3d::TiledOccupancyMap& map) {
  std::vector<std::uint64_t> codes;
  codes.reserve(map.known_voxels());
  std::optional<map3d::VoxelKey> outside;  // the first in key order, whatever the tree's order
  map.for_each_known([&](const map3d::VoxelKey& k, float log_odds) {
    if (!in_octomap_range(k)) {
      if (!outside || k < *outside) outside = k;
      return;
    }
    codes.push_back(path_code(k, map.params().is_occupied(log_odds)));
  });
  if (outside) {
    std::ostringstream what;
    what << "export_octomap_bt: voxel (" << outside->x << ", " << outside->y << ", " << outside->z
         << ") lies outside OctoMap's tree: each coordinate of a key must be within [-32768, "
            "32767]";
    throw std::out_of_range(what.str());
  }
  std::sort(codes.begin(), codes.end());

  OctomapTree tree;
  std::string data;
  if (!codes.empty()) {
    TreeWriter writer(codes, data);
    writer.write(0, codes.size(), 0);
    tree.nodes = 1 + writer.nodes();
    tree.occupied_leaves = writer.occupied();
    tree.free_leaves = writer.free();
  }
  std::ostringstream header;
  header << "# Octomap OcTree binary file\n"
         << "# (feel free to add / change comments, but leave the first line as it is!)\n#\n"
         << "id OcTree\n"
         << "size " << tree.nodes << "\n"
         << "res " << map.params().resolution << "\n"
         << "data\n";
  tree.bytes = header.str() + data;
  return tree;
}

OctomapTree export_octomap_bt(const map3d::TiledOccupancyMap& map,
                              const std::filesystem::path& path) {
  OctomapTree tree = octomap_tree(map);
  write_file_atomically(path, tree.bytes.data(), tree.bytes.size(), "export_octomap_bt");
  return tree;
}

}  // namespace burrow::io
