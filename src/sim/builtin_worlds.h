#pragma once

// Procedural worlds built into burrow, so that missions need no files. Each is a triangle mesh:
// the floor a height field on a 0.2-0.25 m grid inside the footprint (cells cut by the boundary
// keep their inside part, marching squares), vertical walls along the boundary, and an arched
// ceiling where there is one; shared vertices make tunnels watertight. Deterministic from the
// seed on a given platform (hashed noise and splitmix64, no std:: distributions).
//   entrance     a 130 m mine entrance (the paper's section 4.2): open ground (26 m x 26 m, berms)
//                before a portal in a cliff, a tunnel 4.2-5 m wide and ~3 m high descending at 3 %,
//                rubble piles, a side niche. ~100k triangles.
//   network      a tunnel network on a ~550 m square, ~2.8 km of centreline (a pruned random
//                spanning tree of a jittered 5 x 5 grid, three loops closed, eight side
//                galleries): junctions, loops, dead ends, uneven floor, 30 rubble piles, raised
//                stretches (8-14 cm steps), ramps up to ~8 %, ceiling 2.3-4 m above the floor.
//                ~900k triangles, built in under a second (plus the BVH, about as long).
//   outdoor      a 40 m x 40 m field of rough grassy ground (the paper's section 4.1) with rocks
//                and trees, fenced by a 2 m wall. ~80k triangles.
//   demo_tunnel  ~85 m of tunnel with one T junction: small and quick, for `make demo` and tests.
// Rubble, rocks and trees are part of the height field (steep mounds and columns), so a probe
// from above never starts inside a solid.

#include <cstdint>
#include <string>
#include <vector>

#include "burrow/sim/world.h"

namespace burrow::sim {

std::vector<std::string> builtin_world_names();

bool is_builtin_world(const std::string& name);

/// Throws std::invalid_argument naming the choices for an unknown name.
World make_builtin_world(const std::string& name, std::uint64_t seed);

/// The mesh and start pose alone (what make_builtin_world wraps into a World).
struct BuiltinMesh {
  TriangleMesh mesh;
  StartPose start;
  double centreline_length_m = 0.0;  ///< tunnels' total (0 for outdoor)
};
BuiltinMesh make_builtin_mesh(const std::string& name, std::uint64_t seed);

}  // namespace burrow::sim
