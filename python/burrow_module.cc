// The `burrow` Python module: mapping::ElevationMapper with numpy arrays in and out, and the
// module itself (docs/python.md); the terrain layers, the recorded-data readers and missions are
// bound in the files bindings.h names. Errors are Python exceptions with the library's message:
// ValueError for bad arrays, poses and options, OSError for files; never a crash
// (tests/python/test_burrow.py).

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <tuple>

#include "bindings.h"
#include "burrow/io/map_export.h"
#include "burrow/io/map_file.h"
#include "burrow/map/checksum.h"
#include "burrow/map/elevation_map.h"
#include "burrow/map/storage_kind.h"
#include "burrow/mapping/elevation_mapper.h"
#include "burrow/robot/explorer_config.h"
#include "burrow/robot/robot_profile.h"

namespace py = pybind11;

namespace burrow::python {
namespace {

// (N, 3) points, float32 or float64, any strides.
template <class T>
void append_points(const py::array_t<T>& a, sensor::PointCloud& cloud) {
  const auto r = a.template unchecked<2>();
  cloud.points.resize(static_cast<std::size_t>(r.shape(0)));
  for (py::ssize_t k = 0; k < r.shape(0); ++k) {
    cloud.points[static_cast<std::size_t>(k)] = {
        static_cast<float>(r(k, 0)), static_cast<float>(r(k, 1)), static_cast<float>(r(k, 2))};
  }
}

}  // namespace

// The points of `points` as the mapper reads them: a float32 array in C order is read in place
// (its rows are Vector3f's layout); any other layout or float64 is converted into `buffer`, kept
// from call to call (a fresh one costs a page fault per 4 KiB).
sensor::PointSpan points_of(const py::array& points, sensor::PointCloud& buffer) {
  if (points.ndim() != 2 || points.shape(1) != 3) {
    throw py::value_error("points must be an (N, 3) array, got shape " +
                          std::string(py::str(points.attr("shape"))));
  }
  const auto n = static_cast<std::size_t>(points.shape(0));
  if (py::isinstance<py::array_t<float>>(points) && (points.flags() & py::array::c_style) != 0) {
    static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float) &&
                  alignof(Eigen::Vector3f) == alignof(float));
    return {static_cast<const Eigen::Vector3f*>(points.data()), n};
  }
  if (py::isinstance<py::array_t<float>>(points)) {
    append_points(points.cast<py::array_t<float>>(), buffer);
  } else if (py::isinstance<py::array_t<double>>(points)) {
    append_points(points.cast<py::array_t<double>>(), buffer);
  } else {
    throw py::value_error("points must be float32 or float64, got " +
                          std::string(py::str(points.dtype())));
  }
  return sensor::PointSpan(buffer.points);
}

}  // namespace burrow::python

namespace {

using burrow::map::CellBox;
using burrow::map::ElevationMap;
using burrow::mapping::ElevationMapper;
using burrow::mapping::MapperConfig;

burrow::sensor::Pose to_pose(const py::array& m) {
  if (m.ndim() != 2 || m.shape(0) != 4 || m.shape(1) != 4) {
    throw py::value_error("sensor_pose must be a 4x4 matrix (map <- sensor)");
  }
  const auto a = py::array_t<double, py::array::forcecast>(m);
  const auto r = a.unchecked<2>();
  burrow::sensor::Pose p = burrow::sensor::Pose::Identity();
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) {
      if (!std::isfinite(r(i, j))) throw py::value_error("sensor_pose holds a non-finite value");
    }
  }
  if (r(3, 0) != 0.0 || r(3, 1) != 0.0 || r(3, 2) != 0.0 || r(3, 3) != 1.0) {
    throw py::value_error("sensor_pose's last row must be 0 0 0 1");
  }
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 4; ++j) p.matrix()(i, j) = r(i, j);
  }
  return p;
}

// A float32 array of `layers`' values (rows along x, NaN unknown).
py::array_t<float> layer_array(const burrow::io::MapLayers& layers, bool variances) {
  py::array_t<float> out(
      {static_cast<py::ssize_t>(layers.rows), static_cast<py::ssize_t>(layers.cols)});
  const std::vector<float>& v = variances ? layers.variance : layers.height;
  std::copy(v.begin(), v.end(), out.mutable_data());
  return out;
}

// The map and its mapper, used from one thread at a time: every method takes the map's lock
// (without the GIL, see locked()), so two threads sharing a map take turns, a call at a time.
class PyElevationMap {
  // f() under the map's lock, without the GIL: a thread never waits for the lock while it holds
  // the GIL, so a thread holding the lock can always take the GIL back.
  template <class F>
  auto locked(F&& f) const {
    py::gil_scoped_release unlocked;
    const std::lock_guard<std::mutex> lock(mutex_);
    return f();
  }

 public:
  PyElevationMap(double resolution, const std::string& storage,
                 std::optional<double> window_half_extent, double conflict_sigmas,
                 const std::string& timing_clock, std::optional<std::string> robot)
      : mapper_(config(resolution, storage, window_half_extent, conflict_sigmas, timing_clock,
                       robot)) {}
  PyElevationMap(const MapperConfig& c, ElevationMap map) : mapper_(c, std::move(map)) {}

  // With a robot, the configuration `burrow map --robot R` maps with (robot::mapper_config:
  // its noise model, surface filter, window); without, the library's defaults.
  static MapperConfig config(double resolution, const std::string& storage,
                             std::optional<double> window_half_extent, double conflict_sigmas,
                             const std::string& timing_clock = "wall",
                             const std::optional<std::string>& robot = std::nullopt) {
    MapperConfig c;
    if (robot) {
      burrow::robot::ExplorerOptions o;
      o.resolution = resolution;
      o.window_half_extent_m = window_half_extent;
      o.fusion_conflict_sigmas = conflict_sigmas;
      c = burrow::robot::mapper_config(burrow::robot::robot_profile(*robot), o,
                                       burrow::map::parse_storage_kind(storage));
    } else {
      c.resolution_m = resolution;
      c.storage = burrow::map::parse_storage_kind(storage);
      if (window_half_extent) c.window.half_extent_m = *window_half_extent;
      c.fusion.conflict_sigmas = conflict_sigmas;
    }
    if (timing_clock == "wall") {
      c.timing_clock = burrow::mapping::TimingClock::kWall;
    } else if (timing_clock == "thread_cpu") {
      c.timing_clock = burrow::mapping::TimingClock::kThreadCpu;
    } else {
      throw std::invalid_argument("timing_clock must be 'wall' or 'thread_cpu', got '" +
                                  timing_clock + "'");
    }
    return c;
  }

  void integrate(const py::array& points, const py::array& sensor_pose,
                 std::optional<std::tuple<double, double>> robot_xy, std::optional<double> time) {
    const burrow::sensor::Pose pose = to_pose(sensor_pose);
    std::optional<burrow::map::Point2> centre;
    if (robot_xy) centre = burrow::map::Point2{std::get<0>(*robot_xy), std::get<1>(*robot_xy)};
    burrow::sensor::PoseCheck check;
    std::unique_lock<std::mutex> lock(mutex_, std::defer_lock);
    {
      py::gil_scoped_release unlocked;
      lock.lock();  // without the GIL: another thread may hold the lock while it maps
    }
    // With the GIL (numpy's array) and the lock (the buffer). `points` keeps the array alive.
    const burrow::sensor::PointSpan span = burrow::python::points_of(points, buffer_);
    {
      py::gil_scoped_release unlocked;
      check = mapper_.integrate(span, pose, centre, time.value_or(static_cast<double>(clouds_)));
      if (check.accepted()) ++clouds_;
    }
    if (!check.accepted()) throw py::value_error("cloud refused: " + check.reason);
  }

  py::tuple layer(std::optional<std::tuple<double, double, double, double>> region,
                  bool variances) const {
    const burrow::io::MapLayers layers = locked([&] {
      const ElevationMap& m = mapper_.map();
      if (region) {
        const auto [x0, y0, x1, y1] = *region;
        if (!(std::isfinite(x0) && std::isfinite(y0) && std::isfinite(x1) && std::isfinite(y1)) ||
            x1 <= x0 || y1 <= y0) {
          throw std::invalid_argument(
              "region must be finite (x0, y0, x1, y1) with x0 < x1, y0 < y1");
        }
        const auto& g = m.geometry();
        const CellBox box{g.index_of(x0, y0), {g.index_of(x1, y1).i + 1, g.index_of(x1, y1).j + 1}};
        return burrow::io::extract_layers(m, box);
      }
      return burrow::io::extract_layers(m);
    });
    const double r = layers.resolution;
    return py::make_tuple(layer_array(layers, variances),
                          py::make_tuple(layers.box.min.i * r, layers.box.min.j * r));
  }

  std::size_t known_cells() const {
    return locked([&] { return mapper_.map().known_cells(); });
  }
  std::size_t memory_bytes() const {
    return locked([&] { return mapper_.map().memory().bytes; });
  }
  std::uint64_t checksum() const {
    return locked([&] { return burrow::map::content_checksum(mapper_.map()); });
  }
  py::dict last_timings() const {
    const burrow::mapping::MappingTimings t = locked([&] { return mapper_.last_timings(); });
    py::dict d;
    d["window_ms"] = t.window_ms;
    d["insert_ms"] = t.insert_ms;
    return d;
  }
  std::string storage() const {
    return std::string(burrow::map::storage_name(mapper_.map().kind()));
  }
  double resolution() const { return mapper_.config().resolution_m; }
  std::int64_t clouds() const { return clouds_; }

  std::uint64_t save(const std::filesystem::path& path) const {
    return locked([&] { return burrow::io::save_map(path, mapper_.map()); });
  }

 private:
  ElevationMapper mapper_;
  burrow::sensor::PointCloud buffer_;  // converted points, the buffer reused
  std::int64_t clouds_ = 0;
  mutable std::mutex mutex_;
};

std::unique_ptr<PyElevationMap> load(const std::filesystem::path& path, const std::string& storage,
                                     std::optional<double> window_half_extent,
                                     double conflict_sigmas, std::optional<std::string> robot) {
  // The options are checked before the file is read; the resolution is the file's.
  MapperConfig c = PyElevationMap::config(burrow::map::kDefaultResolution, storage,
                                          window_half_extent, conflict_sigmas, "wall", robot);
  burrow::mapping::validate(c);
  ElevationMap m = [&] {
    py::gil_scoped_release unlocked;
    return burrow::io::load_map(path, c.storage, c.window);
  }();
  c.resolution_m = m.geometry().resolution();
  return std::make_unique<PyElevationMap>(c, std::move(m));
}

}  // namespace

PYBIND11_MODULE(burrow, m) {
  m.doc() =
      "burrow: a 2.5D elevation map built from depth point clouds and their poses, its "
      "terrain layers and paths, the recorded-data readers and simulated missions.\n\n"
      "    import numpy as np, burrow\n"
      "    m = burrow.ElevationMap()                 # TiledTree, 7.5 cm cells\n"
      "    m.integrate(points, sensor_pose)         # (N, 3) sensor-frame points, 4x4 pose\n"
      "    heights, origin = m.heights()            # float32, NaN where unknown\n"
      "    layers = burrow.costmap(heights, m.resolution)  # traversable, cost, frontiers ...\n"
      "    for points, pose, t in burrow.read_depth_folder(folder):  # recorded frames\n"
      "        m.integrate(points, pose, time=t)\n"
      "    report = burrow.explore(max_sim_time=60)  # a simulated mission's report.json\n";
  // The library's own errors: std::invalid_argument is ValueError already; a file's format is
  // an OSError, as for any unreadable file.
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const py::builtin_exception&) {
      throw;  // the module's own ValueErrors: pybind11 translates them
    } catch (const py::error_already_set&) {
      throw;
    } catch (const burrow::io::FormatError& e) {
      PyErr_SetString(PyExc_OSError, e.what());
    } catch (const std::runtime_error& e) {
      PyErr_SetString(PyExc_OSError, e.what());
    }
  });

  const MapperConfig defaults;
  py::class_<PyElevationMap>(
      m, "ElevationMap",
      "The elevation map and its mapper (C++: burrow::ElevationMapper).\n\n"
      "Per cloud: the pose is checked, the robot-centric window follows the\n"
      "robot, the points become one height measurement per cell (the noise\n"
      "model, the surface filter) and are Kalman-fused into the map.")
      .def(py::init<double, const std::string&, std::optional<double>, double, const std::string&,
                    std::optional<std::string>>(),
           py::arg("resolution") = defaults.resolution_m, py::arg("storage") = "tiled",
           py::arg("window_half_extent") = py::none(),
           py::arg("conflict_sigmas") = defaults.fusion.conflict_sigmas,
           py::arg("timing_clock") = "wall", py::arg("robot") = py::none(),
           "An empty map. resolution: cell size in metres. storage: tiled, tiled_quantised, "
           "grid, quadtree or cached_quadtree (every one holds the same map but "
           "tiled_quantised). window_half_extent: the robot-centric window's half side, metres. "
           "(default: the library's 12 m, or with a robot its rule: the sensor's range up to "
           "10 m, plus 2 m). conflict_sigmas: the fusion's conflict rule, 0 for the paper's "
           "update alone. robot: 'wheeled' or 'hexapod' maps with that robot profile's noise "
           "model, surface filter and window, as `burrow map --robot` does (default: none, the "
           "library's defaults). "
           "timing_clock: what last_timings measures, 'wall' or 'thread_cpu' (the calling "
           "thread's CPU time, for benchmarks on a shared machine). Raises ValueError for a "
           "bad value.")
      .def("integrate", &PyElevationMap::integrate, py::arg("points"), py::arg("sensor_pose"),
           py::arg("robot_xy") = py::none(), py::arg("time") = py::none(),
           "Fuses one cloud. points: (N, 3) float32 or float64 in the sensor frame (NaN or inf "
           "points are skipped). sensor_pose: 4x4 rigid transform map <- sensor. robot_xy: the "
           "window's centre in the map frame (default: under the sensor). time: the cloud's "
           "time in seconds (default: the number of clouds integrated before, as `burrow map` "
           "stamps recorded frames). Raises ValueError for a bad array or a refused pose (not "
           "rigid, too far, a jump, going back in time); the map is then unchanged.")
      .def(
          "heights",
          [](const PyElevationMap& self,
             std::optional<std::tuple<double, double, double, double>> region) {
            return self.layer(region, false);
          },
          py::arg("region") = py::none(),
          "(heights, (x0, y0)): a float32 array of the cells' fused heights, rows along x, NaN "
          "where unknown, and the map coordinates of its first cell's corner. region: (x0, y0, "
          "x1, y1) in metres, default the bounding box of the known cells.")
      .def(
          "variances",
          [](const PyElevationMap& self,
             std::optional<std::tuple<double, double, double, double>> region) {
            return self.layer(region, true);
          },
          py::arg("region") = py::none(), "As heights(), the variances (m^2).")
      .def_property_readonly("known_cells", &PyElevationMap::known_cells,
                             "How many cells hold a height.")
      .def_property_readonly("memory_bytes", &PyElevationMap::memory_bytes,
                             "The storage's memory, bytes.")
      .def_property_readonly("checksum", &PyElevationMap::checksum,
                             "The content checksum (burrow map and burrow info print it in hex).")
      .def_property_readonly("storage", &PyElevationMap::storage, "The storage's name.")
      .def_property_readonly("resolution", &PyElevationMap::resolution, "Cell size, metres.")
      .def_property_readonly("clouds", &PyElevationMap::clouds, "Clouds integrated so far.")
      .def_property_readonly("last_timings", &PyElevationMap::last_timings,
                             "What the last integrate() took inside the C++ mapper, milliseconds "
                             "on the map's timing_clock: {'window_ms': ..., 'insert_ms': ...} "
                             "(measurements built and fused).")
      .def("save", &PyElevationMap::save, py::arg("path"),
           "Writes the map to a .burrow file (docs/file-formats.md), atomically; returns the "
           "file's checksum. Raises OSError when it cannot be written.");

  m.def("load", &load, py::arg("path"), py::arg("storage") = "tiled",
        py::arg("window_half_extent") = py::none(),
        py::arg("conflict_sigmas") = defaults.fusion.conflict_sigmas, py::arg("robot") = py::none(),
        "An ElevationMap holding the .burrow file at path (its resolution), to map on into or to "
        "read. Raises OSError when the file is missing or damaged.");
  m.attr("default_resolution") = defaults.resolution_m;
  burrow::python::bind_terrain(m);
  burrow::python::bind_map3d(m);
  burrow::python::bind_recording(m);
  burrow::python::bind_mission(m);
}
