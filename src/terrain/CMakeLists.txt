# burrow::terrain: processes that run on the map through a MapView (traversability, growing,
# distance transform, cost map, frontiers, clustering, planning).
burrow_module(terrain PUBLIC burrow::map)
# The row kernels never read errno; without it GCC vectorises their sqrt.
target_compile_options(burrow_terrain PRIVATE -fno-math-errno)
