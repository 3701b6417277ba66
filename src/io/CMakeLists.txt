# burrow::io: .npy arrays and PNG pictures of maps.
burrow_module(io PUBLIC burrow::map PRIVATE PNG::PNG)
