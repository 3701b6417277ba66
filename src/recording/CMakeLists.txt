# burrow::recording: recorded sensor data read from files (PCD, PLY and x y z clouds with a poses
# file, depth images with pinhole intrinsics and per-frame poses) as sensor::CloudSource streams.
burrow_module(recording PUBLIC burrow::sensor burrow::io)
