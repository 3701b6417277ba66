// burrow.OccupancyMap3D: map3d::TiledOccupancyMap (OctoMap's sensor model in a tiled tree of
// 8^3 bricks, docs/map3d.md) with numpy in and out, and its file (io::save_map3d, load_map3d).

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "bindings.h"
#include "burrow/io/map3d_file.h"
#include "burrow/io/octomap_export.h"
#include "burrow/map3d/checksum.h"
#include "burrow/map3d/insert.h"
#include "burrow/map3d/surfaces.h"
#include "burrow/map3d/tiled_occupancy_map.h"

namespace py = pybind11;

namespace burrow::python {
namespace {

struct PyOccupancyMap3D {
  map3d::TiledOccupancyMap map;
  map3d::CloudUpdate scratch;  // kept between clouds (its lists' capacity)
  sensor::PointCloud buffer;   // points_of's, kept between clouds too

  py::dict insert(const py::array& cloud, const std::vector<double>& origin) {
    if (origin.size() != 3) throw py::value_error("origin must be (x, y, z)");
    const sensor::PointSpan points = points_of(cloud, buffer);
    const Eigen::Vector3f o(static_cast<float>(origin[0]), static_cast<float>(origin[1]),
                            static_cast<float>(origin[2]));
    // With the GIL held: the map has no lock of its own, so threads sharing one take turns.
    const map3d::InsertStats s = map3d::insert_point_cloud(map, o, points, map.params(), scratch);
    py::dict d;
    d["points"] = s.points;
    d["non_finite"] = s.non_finite;
    d["out_of_range"] = s.out_of_range;
    d["beyond_max_range"] = s.beyond_max_range;
    d["free_voxels"] = s.free_voxels;
    d["occupied_voxels"] = s.occupied_voxels;
    return d;
  }

  std::optional<map3d::VoxelKey> key_at(double x, double y, double z) const {
    const double inv = 1.0 / map.params().resolution;
    return map3d::key_of(
        Eigen::Vector3f(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z)), inv);
  }

  std::optional<float> log_odds(double x, double y, double z) const {
    const auto k = key_at(x, y, z);
    return k ? map.get(*k) : std::nullopt;
  }

  std::optional<bool> occupied(double x, double y, double z) const {
    const auto v = log_odds(x, y, z);
    if (!v) return std::nullopt;
    return map.params().is_occupied(*v);
  }

  py::array_t<std::int32_t> surfaces(const std::vector<double>& lo, const std::vector<double>& hi,
                                     double clearance) const {
    if (lo.size() != 3 || hi.size() != 3) throw py::value_error("lo and hi must be (x, y, z)");
    const auto a = key_at(lo[0], lo[1], lo[2]);
    const auto b = key_at(hi[0], hi[1], hi[2]);
    if (!a || !b) throw py::value_error("lo and hi must be finite and within the key range");
    // std::invalid_argument (a clearance or a box find_surfaces refuses) is a ValueError.
    const map3d::SurfaceColumns s = map3d::find_surfaces(
        map, *a, *b, map3d::clearance_voxels(clearance, map.params().resolution));
    py::array_t<std::int32_t> keys({static_cast<py::ssize_t>(s.size()), py::ssize_t{3}});
    auto k = keys.mutable_unchecked<2>();
    py::ssize_t q = 0;
    for (std::int32_t y = s.min_y(); y - s.min_y() < s.rows(); ++y) {
      for (std::int32_t x = s.min_x(); x - s.min_x() < s.cols(); ++x) {
        for (const std::int32_t z : s.at(x, y)) {
          k(q, 0) = x;
          k(q, 1) = y;
          k(q, 2) = z;
          ++q;
        }
      }
    }
    return keys;
  }

  py::tuple voxels() const {
    const auto n = static_cast<py::ssize_t>(map.known_voxels());
    py::array_t<std::int32_t> keys({n, py::ssize_t{3}});
    py::array_t<float> values(n);
    auto k = keys.mutable_unchecked<2>();
    auto v = values.mutable_unchecked<1>();
    py::ssize_t q = 0;
    map.for_each_known([&](const map3d::VoxelKey& key, float lo) {
      k(q, 0) = key.x;
      k(q, 1) = key.y;
      k(q, 2) = key.z;
      v(q) = lo;
      ++q;
    });
    return py::make_tuple(keys, values);
  }
};

map3d::OccupancyParams params_of(double resolution, double max_range) {
  if (!(std::isfinite(resolution) && resolution > 0.0)) {
    throw py::value_error("resolution must be a positive number of metres");
  }
  if (std::isnan(max_range)) throw py::value_error("max_range must be a number (negative: none)");
  map3d::OccupancyParams p;
  p.resolution = resolution;
  p.max_range = max_range;
  return p;
}

}  // namespace

void bind_map3d(py::module_& m) {
  py::class_<PyOccupancyMap3D>(
      m, "OccupancyMap3D",
      "A 3D occupancy map with OctoMap's sensor model (log-odds, hit 0.7, miss 0.4, clamped to "
      "0.1192 .. 0.971), held in burrow's tiled tree of 8^3 bricks (docs/map3d.md). A cloud "
      "inserted from its sensor origin frees the voxels its rays pass and occupies the voxels "
      "they end in, each voxel once per cloud, as octomap.OcTree.insertPointCloud does; the "
      "log-odds are OctoMap's bit for bit.")
      .def(py::init([](double resolution, double max_range) {
             return PyOccupancyMap3D{
                 map3d::TiledOccupancyMap(params_of(resolution, max_range)), {}, {}};
           }),
           py::arg("resolution") = 0.1, py::arg("max_range") = -1.0,
           "resolution: the voxel edge, metres. max_range: rays longer than it free the voxels "
           "up to it and occupy none (negative: no limit).")
      .def("insert", &PyOccupancyMap3D::insert, py::arg("points"), py::arg("origin"),
           "Inserts an (N, 3) float32 or float64 cloud of map-frame points seen from origin "
           "(x, y, z). Returns a dict: points, non_finite and out_of_range (skipped), "
           "beyond_max_range, free_voxels, occupied_voxels.")
      .def("log_odds", &PyOccupancyMap3D::log_odds, py::arg("x"), py::arg("y"), py::arg("z"),
           "The log-odds of the voxel holding (x, y, z); None while unknown.")
      .def("occupied", &PyOccupancyMap3D::occupied, py::arg("x"), py::arg("y"), py::arg("z"),
           "Whether the voxel holding (x, y, z) is occupied (log-odds at or above 0); None while "
           "unknown.")
      .def("surfaces", &PyOccupancyMap3D::surfaces, py::arg("lo"), py::arg("hi"),
           py::arg("clearance"),
           "The ground a robot can stand on in the columns of the box from lo to hi (x, y, z, "
           "metres): an (N, 3) int32 array of the keys of every occupied voxel with at least "
           "`clearance` metres (rounded up to whole voxels) of known free voxels right above it, "
           "column by column (y, then x) and upwards in each. The robot's feet are at the "
           "voxel's top face, (z + 1) * resolution.")
      .def("voxels", &PyOccupancyMap3D::voxels,
           "Every known voxel: (keys, log_odds), an (N, 3) int32 array of voxel coordinates "
           "(voxel (i, j, k) is the cube from (i, j, k) * resolution) and N float32 log-odds.")
      .def_property_readonly("resolution",
                             [](const PyOccupancyMap3D& s) { return s.map.params().resolution; })
      .def_property_readonly("known_voxels",
                             [](const PyOccupancyMap3D& s) { return s.map.known_voxels(); })
      .def_property_readonly("memory_bytes",
                             [](const PyOccupancyMap3D& s) { return s.map.memory_bytes(); })
      .def_property_readonly(
          "checksum", [](const PyOccupancyMap3D& s) { return map3d::content_checksum(s.map); },
          "An order-independent digest of every known voxel's key and log-odds bits.")
      .def(
          "save",
          [](const PyOccupancyMap3D& s, const std::filesystem::path& path) {
            return io::save_map3d(s.map, path);
          },
          py::arg("path"),
          "Writes the map to a .burrow3d file (docs/file-formats.md) atomically; returns the "
          "file's checksum.")
      .def(
          "export_octomap",
          [](const PyOccupancyMap3D& s, const std::filesystem::path& path) {
            io::OctomapTree tree;
            try {
              tree = io::export_octomap_bt(s.map, path);
            } catch (const std::out_of_range& e) {
              throw py::value_error(e.what());
            }
            py::dict d;
            d["nodes"] = tree.nodes;
            d["occupied_leaves"] = tree.occupied_leaves;
            d["free_leaves"] = tree.free_leaves;
            return d;
          },
          py::arg("path"),
          "Writes OctoMap's .bt file of the map (occupied or free per voxel, pruned, as "
          "OcTree::writeBinary writes it: octovis and MoveIt open it) atomically; returns the "
          "tree's node and leaf counts. Raises ValueError for a voxel beyond OctoMap's 16-level "
          "tree (a key coordinate outside [-32768, 32767]).");
  m.def(
      "load_map3d",
      [](const std::filesystem::path& path) {
        return PyOccupancyMap3D{io::load_map3d(path), {}, {}};
      },
      py::arg("path"),
      "The OccupancyMap3D a .burrow3d file holds, its sensor model included. Raises OSError "
      "naming the file and what is wrong with it.");
}

}  // namespace burrow::python
