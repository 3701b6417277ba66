"""burrow.OccupancyMap3D against OctoMap's sensor model in closed form: a ray frees the voxels it
passes and occupies its end voxel, each by one log-odds step per cloud, clamped."""

import pathlib
import re

import numpy as np
import pytest

import burrow


def logodds(p):
    return float(np.float32(np.log(p / (1.0 - p))))


HIT, MISS = logodds(0.7), logodds(0.4)
CLAMP_MIN, CLAMP_MAX = logodds(0.1192), logodds(0.971)


def ray_cloud(n=1, length=1.0):
    """n points at `length` metres along x from the origin voxel's centre (0.05, 0.05, 0.05)."""
    return np.tile(np.array([[0.05 + length, 0.05, 0.05]], dtype=np.float32), (n, 1))


def test_a_ray_frees_what_it_passes_and_occupies_its_end():
    m = burrow.OccupancyMap3D(resolution=0.1)
    stats = m.insert(ray_cloud(n=3), (0.05, 0.05, 0.05))  # three rays, the same voxels
    assert stats == {"points": 3, "non_finite": 0, "out_of_range": 0, "beyond_max_range": 0,
                     "free_voxels": 10, "occupied_voxels": 1}
    assert m.known_voxels == 11
    for i in range(10):
        assert m.log_odds(0.05 + 0.1 * i, 0.05, 0.05) == MISS  # once per cloud, not per ray
        assert m.occupied(0.05 + 0.1 * i, 0.05, 0.05) is False
    assert m.log_odds(1.05, 0.05, 0.05) == HIT and m.occupied(1.05, 0.05, 0.05) is True
    assert m.log_odds(1.15, 0.05, 0.05) is None and m.occupied(0.05, 1.0, 0.05) is None
    keys, values = m.voxels()
    assert keys.dtype == np.int32 and keys.shape == (11, 3) and values.dtype == np.float32
    got = {tuple(k): v for k, v in zip(keys.tolist(), values.tolist())}
    assert got == {**{(i, 0, 0): MISS for i in range(10)}, (10, 0, 0): HIT}


def test_log_odds_are_clamped_and_max_range_cuts_rays():
    m = burrow.OccupancyMap3D(resolution=0.1)
    for _ in range(30):
        m.insert(ray_cloud(), (0.05, 0.05, 0.05))
    assert m.log_odds(1.05, 0.05, 0.05) == CLAMP_MAX
    assert m.log_odds(0.55, 0.05, 0.05) == CLAMP_MIN
    short = burrow.OccupancyMap3D(resolution=0.1, max_range=0.5)
    stats = short.insert(ray_cloud(), (0.05, 0.05, 0.05))
    assert stats["beyond_max_range"] == 1 and stats["occupied_voxels"] == 0
    assert short.log_odds(1.05, 0.05, 0.05) is None and short.log_odds(0.25, 0.05, 0.05) == MISS
    bad = np.array([[np.nan, 0.0, 0.0], [1.05, 0.05, 0.05]])  # float64 too
    assert m.insert(bad, (0.05, 0.05, 0.05))["non_finite"] == 1


def test_saves_and_loads_every_voxel(tmp_path):
    m = burrow.OccupancyMap3D(resolution=0.05)
    rng = np.random.default_rng(3)
    m.insert(rng.uniform(-2.0, 2.0, (500, 3)).astype(np.float32), (0.0, 0.0, 0.5))
    checksum = m.save(tmp_path / "m.burrow3d")
    back = burrow.load_map3d(tmp_path / "m.burrow3d")
    assert back.checksum == m.checksum and back.known_voxels == m.known_voxels > 1000
    assert back.resolution == 0.05 and back.save(tmp_path / "again.burrow3d") == checksum
    data = bytearray((tmp_path / "m.burrow3d").read_bytes())
    data[100] ^= 1
    (tmp_path / "bad.burrow3d").write_bytes(bytes(data))
    with pytest.raises(OSError, match="bad.burrow3d"):
        burrow.load_map3d(tmp_path / "bad.burrow3d")


def test_exports_octomaps_binary_tree(tmp_path):
    m = burrow.OccupancyMap3D(resolution=0.1)
    m.insert(ray_cloud(), (0.05, 0.05, 0.05))
    counts = m.export_octomap(tmp_path / "m.bt")
    # Ten free voxels and one occupied along x: leaves 1 + 10 (no octant is full), inner nodes
    # down to the voxels' parents.
    assert counts["occupied_leaves"] == 1 and counts["free_leaves"] == 10
    data = (tmp_path / "m.bt").read_bytes()
    header, _, tree = data.partition(b"data\n")
    lines = header.decode().splitlines()
    assert lines[0] == "# Octomap OcTree binary file" and "id OcTree" in lines
    assert f"size {counts['nodes']}" in lines and "res 0.1" in lines
    assert len(tree) == 2 * (counts["nodes"] - 11)  # two bytes per inner node
    far = burrow.OccupancyMap3D(resolution=0.05)
    far.insert(np.array([[2000.0, 0.0, 0.0]], np.float32), (1999.0, 0.0, 0.0))
    with pytest.raises(ValueError, match="outside OctoMap's tree"):
        far.export_octomap(tmp_path / "far.bt")
    assert not (tmp_path / "far.bt").exists()


def test_surfaces_are_the_voxels_with_room_above():
    m = burrow.OccupancyMap3D(resolution=0.1)
    # A sensor 1 m above a floor point: the ray frees the 10 voxels from the one over the floor
    # voxel (z 0) to the sensor's own (z 10).
    m.insert(np.array([[0.05, 0.05, 0.05]], np.float32), (0.05, 0.05, 1.05))
    keys = m.surfaces((0.0, 0.0, -0.5), (0.5, 0.5, 0.5), clearance=1.0)
    assert keys.dtype == np.int32 and keys.tolist() == [[0, 0, 0]]
    assert m.surfaces((0.0, 0.0, -0.5), (0.5, 0.5, 0.5), clearance=1.05).shape == (0, 3)
    with pytest.raises(ValueError, match="clearance"):
        m.surfaces((0.0, 0.0, 0.0), (1.0, 1.0, 1.0), clearance=0.0)
    with pytest.raises(ValueError, match="lower corner"):
        m.surfaces((1.0, 0.0, 0.0), (0.0, 1.0, 1.0), clearance=0.5)


def test_bad_input_is_a_value_error():
    m = burrow.OccupancyMap3D()
    for points, origin, message in [
        (np.zeros((4, 2), np.float32), (0, 0, 0), "shape"),
        (np.zeros((4, 3), np.int32), (0, 0, 0), "float32 or float64"),
        (np.zeros((4, 3), np.float32), (0, 0), "origin"),
    ]:
        with pytest.raises(ValueError, match=message):
            m.insert(points, origin)
    for kwargs in ({"resolution": 0.0}, {"resolution": float("nan")}, {"max_range": float("nan")}):
        with pytest.raises(ValueError):
            burrow.OccupancyMap3D(**kwargs)
    assert m.known_voxels == 0


def test_the_docs_example_prints_what_it_says(capsys):
    text = (pathlib.Path(__file__).resolve().parents[2] / "docs" / "python.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    example = next(b for b in blocks if "OccupancyMap3D" in b)
    exec(compile(example, "docs/python.md", "exec"), {})
    lines = capsys.readouterr().out.splitlines()
    assert "'free_voxels': 29" in lines[0] and "'occupied_voxels': 2" in lines[0]
    assert lines[1] == "True False None"
