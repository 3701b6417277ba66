#pragma once

// Building blocks of TiledTree: a chunked object pool with stable addresses and 32-bit handles,
// an open-addressing table from 64-bit keys to such handles, and the heap accounting both use.

#include <malloc.h>

#include <algorithm>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <memory>
#include <type_traits>
#include <utility>
#include <vector>

#include "burrow/map/checksum.h"

namespace burrow::map {

/// Bytes glibc really spends on a heap block: its usable size plus the 8-byte chunk header (the
/// same rule as Quadtree's accounting, so the storages' memory() figures compare).
inline std::size_t heap_block_bytes(const void* p) {
  constexpr std::size_t kChunkHeader = 8;
  return p == nullptr ? 0 : malloc_usable_size(const_cast<void*>(p)) + kChunkHeader;
}

/// Objects of a trivially copyable T, addressed by a dense 32-bit index (0, 1, 2, ... in order of
/// allocation), stored in chunks that never move, so a T* stays valid until clear().
///
/// Chunk sizes grow geometrically and then stay fixed: chunk 0 and chunk 1 hold 2^kFirstShift
/// objects, chunk k (k <= kFullShift - kFirstShift) holds 2^(kFirstShift + k - 1), every later
/// chunk 2^kFullShift. A small map therefore does not pay for a big chunk, and a big one wastes at
/// most one partly used chunk of 2^kFullShift objects. Index -> (chunk, offset) is a few integer
/// operations, no search. Objects are never freed one by one (cells are never erased).
template <class T, unsigned kFirstShift, unsigned kFullShift>
class ChunkedPool {
  static_assert(std::is_trivially_copyable_v<T>);
  static_assert(kFirstShift <= kFullShift && kFullShift < 31);

 public:
  ChunkedPool() = default;
  ChunkedPool(ChunkedPool&& o) noexcept
      : chunks_(std::move(o.chunks_)), size_(std::exchange(o.size_, 0)) {
    o.chunks_.clear();
  }
  ChunkedPool& operator=(ChunkedPool&& o) noexcept {
    if (this != &o) {
      chunks_ = std::move(o.chunks_);
      o.chunks_.clear();
      size_ = std::exchange(o.size_, 0);
    }
    return *this;
  }
  /// Deep copy (same chunk layout, so indices keep their meaning).
  ChunkedPool(const ChunkedPool& o) : size_(o.size_) {
    chunks_.reserve(o.chunks_.size());
    for (std::size_t c = 0; c < o.chunks_.size(); ++c) {
      chunks_.push_back(std::make_unique_for_overwrite<T[]>(chunk_capacity(c)));
      const std::size_t used = std::min<std::size_t>(chunk_capacity(c), size_ - first_index(c));
      std::memcpy(static_cast<void*>(chunks_.back().get()), o.chunks_[c].get(), used * sizeof(T));
    }
  }
  ChunkedPool& operator=(const ChunkedPool& o) {
    if (this != &o) *this = ChunkedPool(o);
    return *this;
  }

  std::uint32_t size() const { return size_; }

  /// A new value-initialised (all zero) object; its index is size() before the call.
  std::uint32_t allocate() {
    const std::uint32_t index = size_;
    const Location at = locate(index);
    if (at.chunk == chunks_.size()) {
      chunks_.push_back(std::make_unique_for_overwrite<T[]>(chunk_capacity(at.chunk)));
    }
    chunks_[at.chunk][at.offset] = T{};
    ++size_;
    return index;
  }

  T* get(std::uint32_t index) {
    const Location at = locate(index);
    return &chunks_[at.chunk][at.offset];
  }
  const T* get(std::uint32_t index) const {
    const Location at = locate(index);
    return &chunks_[at.chunk][at.offset];
  }

  void clear() {
    std::vector<std::unique_ptr<T[]>>().swap(chunks_);
    size_ = 0;
  }

  /// Chunk blocks plus the chunk pointer array, as glibc hands them out.
  std::size_t heap_bytes() const {
    std::size_t bytes = chunks_.capacity() == 0 ? 0 : heap_block_bytes(chunks_.data());
    for (const auto& c : chunks_) bytes += heap_block_bytes(c.get());
    return bytes;
  }

  static constexpr std::size_t chunk_capacity(std::size_t chunk) {
    if (chunk == 0) return std::size_t{1} << kFirstShift;
    if (chunk <= kFullShift - kFirstShift) return std::size_t{1} << (kFirstShift + chunk - 1);
    return std::size_t{1} << kFullShift;
  }
  /// Index of the first object of a chunk.
  static constexpr std::size_t first_index(std::size_t chunk) {
    if (chunk == 0) return 0;
    if (chunk <= kFullShift - kFirstShift) return std::size_t{1} << (kFirstShift + chunk - 1);
    return (chunk - (kFullShift - kFirstShift)) << kFullShift;
  }

 private:
  struct Location {
    std::size_t chunk;
    std::uint32_t offset;
  };
  static Location locate(std::uint32_t i) {
    if (i >= (1u << kFullShift)) {
      return {(kFullShift - kFirstShift) + (i >> kFullShift), i & ((1u << kFullShift) - 1)};
    }
    if (i < (1u << kFirstShift)) return {0, i};
    const unsigned width = static_cast<unsigned>(std::bit_width(i));  // i in [2^(w-1), 2^w)
    return {width - kFirstShift, i - (1u << (width - 1))};
  }

  std::vector<std::unique_ptr<T[]>> chunks_;
  std::uint32_t size_ = 0;
};

/// Map from 64-bit keys to 32-bit values with open addressing (linear probing, load <= 1/2,
/// power-of-two capacity, no erase). Small and flat: one 16-byte slot per entry of capacity.
class IndexTable {
 public:
  static constexpr std::uint32_t kAbsent = UINT32_MAX;

  IndexTable() = default;
  IndexTable(const IndexTable&) = default;
  IndexTable& operator=(const IndexTable&) = default;
  IndexTable(IndexTable&& o) noexcept
      : slots_(std::exchange(o.slots_, {})), size_(std::exchange(o.size_, 0)) {}
  IndexTable& operator=(IndexTable&& o) noexcept {
    slots_ = std::exchange(o.slots_, {});
    size_ = std::exchange(o.size_, 0);
    return *this;
  }

  std::uint32_t find(std::uint64_t key) const {
    if (slots_.empty()) return kAbsent;
    const std::size_t mask = slots_.size() - 1;
    for (std::size_t s = mix64(key) & mask;; s = (s + 1) & mask) {
      if (slots_[s].value == kAbsent) return kAbsent;
      if (slots_[s].key == key) return slots_[s].value;
    }
  }

  /// Inserts a key that is not in the table.
  void insert(std::uint64_t key, std::uint32_t value) {
    if (2 * (size_ + 1) > slots_.size()) grow();
    place(key, value);
    ++size_;
  }

  std::size_t size() const { return size_; }
  void clear() {
    slots_ = {};
    size_ = 0;
  }
  std::size_t heap_bytes() const { return slots_.empty() ? 0 : heap_block_bytes(slots_.data()); }

  /// f(key, value) for every entry, in table order.
  template <class F>
  void for_each(F&& f) const {
    for (const Slot& s : slots_) {
      if (s.value != kAbsent) f(s.key, s.value);
    }
  }

 private:
  struct Slot {
    std::uint64_t key = 0;
    std::uint32_t value = kAbsent;
  };
  void place(std::uint64_t key, std::uint32_t value) {
    const std::size_t mask = slots_.size() - 1;
    std::size_t s = mix64(key) & mask;
    while (slots_[s].value != kAbsent) s = (s + 1) & mask;
    slots_[s] = {key, value};
  }
  void grow() {
    std::vector<Slot> old = std::move(slots_);
    slots_.assign(old.empty() ? 8 : 2 * old.size(), Slot{});
    for (const Slot& s : old) {
      if (s.value != kAbsent) place(s.key, s.value);
    }
  }

  std::vector<Slot> slots_;
  std::size_t size_ = 0;
};

}  // namespace burrow::map
