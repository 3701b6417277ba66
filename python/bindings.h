#pragma once

// The parts of the `burrow` Python module, each bound by a file of its own: burrow_module.cc the
// map and the module itself, terrain.cc the terrain layers and A*, recording.cc the
// recorded-data readers, mission.cc simulated missions, map3d.cc the 3D occupancy map.

#include <pybind11/pybind11.h>

namespace burrow::python {

void bind_terrain(pybind11::module_& m);
void bind_recording(pybind11::module_& m);
void bind_mission(pybind11::module_& m);
void bind_map3d(pybind11::module_& m);

}  // namespace burrow::python
