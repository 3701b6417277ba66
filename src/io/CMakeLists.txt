# burrow::io: .npy arrays, PNG pictures of maps, saved map files (checksummed with xxhash).
burrow_module(io PUBLIC burrow::map PRIVATE PNG::PNG xxhash)
