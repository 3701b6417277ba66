# burrow::map3d: a 3D occupancy map (OctoMap's sensor model) in a shallow tiled tree of 8^3
# bricks, a robot-centric window of brick references, the dense reference grid and point-cloud
# insertion shared by the three. Knows nothing of files, ROS or the simulator; from burrow::map it
# takes only the small pool, hash-table and checksum helpers (tile_pool.h, checksum.h).
burrow_module(map3d PUBLIC Eigen3::Eigen burrow::map)
