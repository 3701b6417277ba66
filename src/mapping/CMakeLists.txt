# burrow::mapping: clouds and poses in, the elevation map out (window, measurements, fusion),
# with nothing of terrain or exploration; the map as one type whatever its storage.
burrow_module(mapping PUBLIC burrow::map burrow::sensor)
