# burrow::io: .npy arrays, PNG pictures of maps, saved map files and 3D map files (checksummed
# with xxhash).
burrow_module(io PUBLIC burrow::map burrow::map3d PRIVATE PNG::PNG xxhash)
