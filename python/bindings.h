#pragma once

// The parts of the `burrow` Python module, each bound by a file of its own: burrow_module.cc the
// map and the module itself, terrain.cc the terrain layers and A*, recording.cc the
// recorded-data readers, mission.cc simulated missions, map3d.cc the 3D occupancy map.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "burrow/sensor/cloud_to_measurements.h"
#include "burrow/sensor/point_cloud.h"

namespace burrow::python {

void bind_terrain(pybind11::module_& m);
void bind_recording(pybind11::module_& m);
void bind_mission(pybind11::module_& m);
void bind_map3d(pybind11::module_& m);

/// The points of an (N, 3) float32 or float64 array: a float32 array in C order is read in place
/// (its rows are Vector3f's layout); any other layout or float64 is converted into `buffer`, which
/// a caller keeps from call to call. ValueError for another shape or dtype (burrow_module.cc).
sensor::PointSpan points_of(const pybind11::array& points, sensor::PointCloud& buffer);

}  // namespace burrow::python
