# burrow::robot: robot and sensor profiles (size, terrain limits, speeds, sensor, localization
# quality), their sensors' noise models, and the one derivation of an explorer / mapper
# configuration from them. Below the simulator: real-data mapping and the ROS node use it too.
burrow_module(robot PUBLIC burrow::explore)
