# burrow::map: the elevation map, its cells, fusion and the four storages. Knows nothing of
# files, ROS or the simulator.
burrow_module(map)
