#burrow::control : path following(waypoints->forward and angular velocity), the paper's
#"path following" module between exploration and the robot controller.
burrow_module(control PUBLIC burrow::map)
