# burrow::sim: procedural scenes (and the simulator), deterministic from a seed.
# Worlds are triangle meshes ray-cast with Embree 3; mesh files are read with assimp.
find_package(embree 3 REQUIRED)
find_package(assimp REQUIRED)
burrow_module(sim PUBLIC burrow::map burrow::sensor burrow::robot PRIVATE burrow::io burrow::terrain embree assimp::assimp)
