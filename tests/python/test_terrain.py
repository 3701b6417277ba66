"""burrow.costmap and burrow.plan against the CLI's `burrow costmap` and `burrow plan` on the same
grids: every layer bit for bit, the same clusters, the same paths and numbers."""

import json

import numpy as np
import pytest

import burrow

RESOLUTION = 0.1


def terrain_grid(wall_rows=40, dtype=np.float64):
    """50 x 70 cells: a bumpy floor, a wall across columns 30-31 over the first `wall_rows` rows,
    a block on its own, a field of noise too rough to cross, and unknown patches (frontiers)."""
    rng = np.random.default_rng(7)
    i, j = np.meshgrid(np.arange(50), np.arange(70), indexing="ij")
    h = 0.02 * np.sin(i / 5.0) * np.cos(j / 7.0) + rng.normal(0.0, 0.004, i.shape)
    h[:wall_rows, 30:32] = 1.0
    h[5:9, 10:14] = 0.5
    h[40:48, 5:15] += rng.normal(0.0, 0.2, (8, 10))
    h[10:21, 50:61] = np.nan
    h[:, 66:] = np.nan
    h[0:3, 0:3] = np.nan
    return h.astype(dtype)


def same_bits(a, b):
    return a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes()


@pytest.mark.parametrize("dtype", [np.float64, np.float32])
@pytest.mark.parametrize("options", [
    {},
    {"g_max": 0.05, "robot_radius": 0.25, "cost_weight": 2.0, "influence": 0.7, "cluster_size": 7},
])
def test_every_layer_is_burrow_costmaps(tmp_path, cli, dtype, options):
    heights = terrain_grid(dtype=dtype)
    np.save(tmp_path / "h.npy", heights)
    flags = {"g_max": "--gmax", "robot_radius": "--robot-radius", "cost_weight": "--cost-weight",
             "influence": "--influence", "cluster_size": "--cluster-size"}
    args = [a for k, v in options.items() for a in (flags[k], v)]
    cli("costmap", "--elevation", tmp_path / "h.npy", "--resolution", RESOLUTION,
        "--out", tmp_path / "out", *args)
    layers = burrow.costmap(heights, RESOLUTION, **options)
    for name in ("traversable", "grown", "distance", "cost", "frontiers"):
        expected = np.load(tmp_path / "out" / f"{name}.npy")
        assert same_bits(layers[name], expected), name
    # Every class is there: the comparison covers them all.
    assert set(np.unique(layers["traversable"])) == {0, 1, 2}
    assert set(np.unique(layers["grown"])) == {0, 1, 2}
    assert layers["frontiers"].sum() > 0
    clusters = json.loads((tmp_path / "out" / "clusters.json").read_text())
    assert len(clusters) == len(layers["clusters"]) > 1
    for c, d in zip(clusters, layers["clusters"]):
        assert d["id"] == c["id"] and d["size"] == c["size"] == len(d["cells"])
        assert d["representative"] == tuple(c["representative"])
        assert d["cells"].dtype == np.int32
        assert d["cells"].tolist() == c["cells"]


def test_a_robot_gives_its_missions_terrain_configuration():
    heights = terrain_grid()
    heights[20, 20:22] = np.nan  # a gap of two unknown cells in the floor
    plain = burrow.costmap(heights, RESOLUTION)
    wheeled = burrow.costmap(heights, RESOLUTION, robot="wheeled")
    # The wheeled robot's g_max (0.08 m) and radius (0.5 m), and its planning bridges the gap.
    explicit = burrow.costmap(heights, RESOLUTION, g_max=0.08, robot_radius=0.5)
    assert plain["traversable"][20, 20] == 2
    assert wheeled["traversable"][20, 20] == 3
    bridged = wheeled["traversable"] == 3
    assert np.array_equal(wheeled["traversable"][~bridged], explicit["traversable"][~bridged])
    assert not np.array_equal(wheeled["grown"], plain["grown"])
    with pytest.raises(ValueError, match="tracked"):
        burrow.costmap(heights, RESOLUTION, robot="tracked")


def run_plan(cli, tmp_path, heights, start, goal, *args):
    np.save(tmp_path / "h.npy", heights)
    return json.loads(cli("plan", "--elevation", tmp_path / "h.npy", "--resolution", RESOLUTION,
                          "--from", f"{start[0]},{start[1]}", "--to", f"{goal[0]},{goal[1]}",
                          *args))


def same_result(python, cli_result):
    assert python["found"] == cli_result["found"]
    assert python["cost"] == cli_result["cost"]  # None when not found, as the CLI's null
    assert python["length_m"] == cli_result["length_m"]
    assert python["expansions"] == cli_result["expansions"]
    assert python["path"].dtype == np.int64 and python["path"].shape[1] == 2
    assert python["path"].tolist() == cli_result["path"]


@pytest.mark.parametrize("options,args", [
    ({}, []),
    ({"g_max": 0.06, "robot_radius": 0.2, "cost_weight": 3.0, "influence": 0.5},
     ["--gmax", "0.06", "--robot-radius", "0.2", "--cost-weight", "3", "--influence", "0.5"]),
])
def test_the_path_is_burrow_plans(tmp_path, cli, options, args):
    heights = terrain_grid()
    start, goal = (10, 20), (15, 40)  # on either side of the wall: round its end
    expected = run_plan(cli, tmp_path, heights, start, goal, *args)
    result = burrow.plan(heights, RESOLUTION, start, goal, **options)
    same_result(result, expected)
    assert result["found"] and len(result["path"]) > 20
    assert result["path"][:, 0].max() >= 40  # round the wall's end
    assert tuple(result["path"][0]) == start and tuple(result["path"][-1]) == goal
    # path_xy: the cells' centres, shifted by the origin.
    shifted = burrow.plan(heights, RESOLUTION, start, goal, origin=(-2.0, 3.0), **options)
    assert np.allclose(shifted["path_xy"], (result["path"] + 0.5) * RESOLUTION + [-2.0, 3.0])


def test_no_path_is_found_as_by_burrow_plan(tmp_path, cli):
    heights = terrain_grid(wall_rows=50)  # the wall across the whole grid
    start, goal = (10, 20), (15, 40)
    expected = run_plan(cli, tmp_path, heights, start, goal)
    result = burrow.plan(heights, RESOLUTION, start, goal)
    same_result(result, expected)
    assert not result["found"] and result["cost"] is None
    assert result["path"].shape == (0, 2) and result["path_xy"].shape == (0, 2)
    # Out of budget: not found either, after the budget's expansions.
    budget = run_plan(cli, tmp_path, terrain_grid(), start, goal, "--max-expansions", "50")
    result = burrow.plan(terrain_grid(), RESOLUTION, start, goal, max_expansions=50)
    same_result(result, budget)
    assert not result["found"] and result["expansions"] == 50


def test_bad_input_is_a_value_error():
    heights = terrain_grid()
    for bad, message in [
        (heights[0], "2-D"),
        (np.zeros((5, 5), dtype=np.int32), "float"),
        (np.where(np.arange(70) == 3, np.inf, heights), r"cell \(0, 3\) is not finite"),
    ]:
        with pytest.raises(ValueError, match=message):
            burrow.costmap(bad, RESOLUTION)
    with pytest.raises(ValueError, match="resolution"):
        burrow.costmap(heights, 0.0)
    with pytest.raises(ValueError, match="g_max"):
        burrow.costmap(heights, RESOLUTION, g_max=-1.0)
    with pytest.raises(ValueError, match="cluster max size"):
        burrow.costmap(heights, RESOLUTION, cluster_size=0)
    for start, message in [
        ((50, 0), r"start \(50, 0\) is outside the grid of 50 x 70 cells"),
        ((-1, 0), "outside the grid"),
        ((15, 55), "is unknown"),
        ((10, 30), r"not traversable \(height step above g_max\)"),
        ((10, 28), r"within robot_radius"),
    ]:
        with pytest.raises(ValueError, match=message):
            burrow.plan(heights, RESOLUTION, start, (15, 40))
    with pytest.raises(ValueError, match=r"goal \(15, 55\) is unknown"):
        burrow.plan(heights, RESOLUTION, (10, 20), (15, 55))
    with pytest.raises(ValueError, match="max expansions"):
        burrow.plan(heights, RESOLUTION, (10, 20), (15, 40), max_expansions=-1)


def test_a_maps_heights_go_through_as_they_are():
    """The layers of an ElevationMap's heights() are the cells of the map's own grid."""
    m = burrow.ElevationMap()
    a = np.arange(-1.5, 1.5, 1.0 / 16.0)
    x, y = np.meshgrid(a, a, indexing="ij")
    pts = np.c_[x.ravel(), y.ravel(), np.full(x.size, -0.5)].astype(np.float32)
    pose = np.eye(4)
    pose[:3, 3] = [1.0, 2.0, 0.5]
    m.integrate(pts, pose)
    heights, origin = m.heights()
    layers = burrow.costmap(heights, m.resolution)
    known = ~np.isnan(heights)
    assert np.array_equal(layers["traversable"] != 2, known)
    n = heights.shape
    r = burrow.plan(heights, m.resolution, (n[0] // 2, 5), (n[0] // 2, n[1] - 6), origin=origin)
    assert r["found"]
    assert np.allclose(r["path_xy"][0], [origin[0] + (n[0] // 2 + 0.5) * m.resolution,
                                         origin[1] + 5.5 * m.resolution])
