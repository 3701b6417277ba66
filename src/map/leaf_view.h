#pragma once

// The MapView of the storages whose cells are quadtree leaves (Quadtree, CachedQuadtree): one
// class, since both answer a cell from its leaf (Storage::find_leaf) and a row from their own
// read_row (a descent per cell for Quadtree; the reference grid inside the window, descents
// outside, for CachedQuadtree).

#include <cstdint>

#include "burrow/map/cell_index.h"
#include "burrow/map/storage.h"

namespace burrow::map {

template <class Storage>
class LeafView {
 public:
  LeafView(const Storage& storage, const CellBox& box) : storage_(&storage), box_(box) {}
  CellBox box() const { return box_; }
  CellSample sample(CellIndex c) const {
    const auto* n = storage_->find_leaf(c);
    if (n == nullptr) return {};
    return {n->height, n->variance, true};
  }
  void read_row(std::int32_t i, std::int32_t j0, std::int32_t n, float* h,
                std::uint8_t* known) const {
    storage_->read_row(i, j0, n, h, known);
  }

 private:
  const Storage* storage_;
  CellBox box_;
};

}  // namespace burrow::map
