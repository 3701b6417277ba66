# burrow::sim: procedural scenes (and the simulator), deterministic from a seed.
burrow_module(sim PUBLIC burrow::map burrow::sensor)
