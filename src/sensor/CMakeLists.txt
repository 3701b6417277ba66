#burrow::sensor : point clouds, poses, sensor noise models and cloud->per - cell measurements.
burrow_module(sensor PUBLIC burrow::map Eigen3::Eigen)
