"""The burrow Python module against independent references: the cells of a hand-made floor, the
C++ library's own program on the same clouds (examples/map_clouds.cc), and the type stub."""

import ast
import json
import os
import pathlib
import re
import subprocess
import sys
import threading
import types

import numpy as np
import pytest

import burrow

RESOLUTION = 0.075
STUB = pathlib.Path(burrow.__file__).with_name("burrow.pyi")


def floor_points(step=1.0 / 16.0, half=1.5, dtype=np.float32):
    """A flat floor 0.5 m below a level sensor, points every `step` within `half` metres."""
    n = int(round(half / step))
    a = np.arange(-n, n + 1) * step
    x, y = np.meshgrid(a, a, indexing="ij")
    return np.c_[x.ravel(), y.ravel(), np.full(x.size, -0.5)].astype(dtype)


def pose_at(x, y, z=0.5):
    p = np.eye(4)
    p[:3, 3] = [x, y, z]
    return p


def floor_map(storage="tiled", **kwargs):
    m = burrow.ElevationMap(storage=storage, **kwargs)
    m.integrate(floor_points(), pose_at(1.0, 2.0))
    m.integrate(floor_points(), pose_at(1.5, 2.0))
    return m


def test_the_floors_cells_are_the_points_cells():
    pts = floor_points()
    cells = set()
    for sx in (1.0, 1.5):
        for px, py, _ in pts.astype(np.float64):
            cells.add((int(np.floor((sx + px) / RESOLUTION)), int(np.floor((2.0 + py) / RESOLUTION))))
    m = floor_map()
    assert m.known_cells == len(cells)
    assert m.clouds == 2
    heights, (x0, y0) = m.heights()
    assert heights.dtype == np.float32
    i0 = min(c[0] for c in cells)
    j0 = min(c[1] for c in cells)
    assert (x0, y0) == pytest.approx((i0 * RESOLUTION, j0 * RESOLUTION))
    known = {(i0 + i, j0 + j) for i, j in zip(*np.nonzero(~np.isnan(heights)))}
    assert known == cells
    assert np.nanmax(np.abs(heights)) < 1e-6
    variances, origin = m.variances()
    assert origin == (x0, y0)
    assert np.array_equal(np.isnan(variances), np.isnan(heights))
    assert np.nanmin(variances) > 0


def test_every_storage_holds_the_same_map():
    sums = {s: floor_map(s).checksum for s in ("tiled", "grid", "quadtree", "cached_quadtree")}
    assert len(set(sums.values())) == 1, sums
    assert floor_map("tiled_quantised").known_cells == floor_map().known_cells


def test_float64_and_any_layout_give_the_same_map():
    ref = floor_map().checksum
    for pts in (
        floor_points(dtype=np.float64),
        np.asfortranarray(floor_points()),
        floor_points(dtype=np.float64)[::-1][::-1],
        np.ascontiguousarray(floor_points().T).T,
    ):
        m = burrow.ElevationMap()
        m.integrate(pts, pose_at(1.0, 2.0))
        m.integrate(pts, pose_at(1.5, 2.0))
        assert m.checksum == ref


def test_the_map_is_the_cpp_librarys(tmp_path):
    example = os.environ.get("BURROW_EXAMPLE_MAP_CLOUDS")
    if not example:
        pytest.skip("BURROW_EXAMPLE_MAP_CLOUDS not set (ctest sets it)")
    (tmp_path / "clouds").mkdir()
    pts = floor_points()
    for k in range(2):
        np.savetxt(tmp_path / "clouds" / f"scan{k}.xyz", pts.astype(np.float64), fmt="%.17g")
    (tmp_path / "poses.txt").write_text("scan0.xyz 1 2 0.5 0 0 0 1\nscan1.xyz 1.5 2 0.5 0 0 0 1\n")
    out = subprocess.run(
        [example, str(tmp_path / "clouds"), str(tmp_path / "poses.txt"), str(tmp_path / "c.burrow")],
        capture_output=True, text=True, check=True).stdout
    m = floor_map()
    assert f"{m.known_cells} known cells, checksum {m.checksum:016x}" in out
    loaded = burrow.load(tmp_path / "c.burrow")
    assert loaded.checksum == m.checksum
    a, oa = loaded.heights()
    b, ob = m.heights()
    assert oa == ob and np.array_equal(a, b, equal_nan=True)


@pytest.mark.parametrize("robot", ["wheeled", "hexapod"])
def test_a_robots_map_is_burrow_maps(tmp_path, robot):
    cli = os.environ.get("BURROW_CLI")
    if not cli:
        pytest.skip("BURROW_CLI not set (ctest sets it)")
    (tmp_path / "clouds").mkdir()
    pts = floor_points()
    for k in range(2):
        np.savetxt(tmp_path / "clouds" / f"scan{k}.xyz", pts.astype(np.float64), fmt="%.17g")
    (tmp_path / "poses.txt").write_text("scan0.xyz 1 2 0.5 0 0 0 1\nscan1.xyz 1.5 2 0.5 0 0 0 1\n")
    subprocess.run([cli, "map", "--clouds", str(tmp_path / "clouds"), "--poses",
                    str(tmp_path / "poses.txt"), "--robot", robot, "--out", str(tmp_path / "out")],
                   capture_output=True, text=True, check=True)
    report = json.loads((tmp_path / "out" / "report.json").read_text())
    m = floor_map(robot=robot)
    assert f"{m.checksum:016x}" == report["map"]["checksum"]
    assert m.known_cells == report["map"]["known_cells"]
    with pytest.raises(ValueError, match="tracked"):
        burrow.ElevationMap(robot="tracked")


def test_save_and_load_round_trip(tmp_path):
    m = floor_map()
    file_checksum = m.save(tmp_path / "m.burrow")
    assert isinstance(file_checksum, int)
    for storage in ("tiled", "grid"):
        loaded = burrow.load(str(tmp_path / "m.burrow"), storage=storage)
        assert loaded.storage == storage
        assert loaded.checksum == m.checksum
        assert loaded.resolution == m.resolution
    # Mapping goes on into a loaded map as into the one saved.
    loaded = burrow.load(tmp_path / "m.burrow")
    loaded.integrate(floor_points(), pose_at(2.0, 2.0), time=2.0)
    m.integrate(floor_points(), pose_at(2.0, 2.0))
    assert loaded.checksum == m.checksum


def test_a_region_is_a_slice_of_the_whole():
    m = floor_map()
    whole, (x0, y0) = m.heights()
    part, (px, py) = m.heights(region=(0.0, 1.0, 1.0, 2.5))
    i = int(round((px - x0) / RESOLUTION))
    j = int(round((py - y0) / RESOLUTION))
    assert np.array_equal(part, whole[i:i + part.shape[0], j:j + part.shape[1]], equal_nan=True)
    assert part.shape == (14, 21)  # cells 0..13 along x, 13..33 along y
    # Beyond the known cells: unknown, not an error.
    far, _ = m.heights(region=(100.0, 100.0, 101.0, 101.0))
    assert np.isnan(far).all()


def test_bad_input_is_a_python_exception_and_changes_nothing(tmp_path):
    m = floor_map()
    before = m.checksum
    pts = floor_points()
    pose = pose_at(1.0, 2.0)
    bad_pose = pose.copy()
    bad_pose[0, 0] = np.nan
    not_rigid = pose.copy()
    not_rigid[0, 0] = 2.0
    cases = [
        (pts[:, :2], pose, "(N, 3)"),
        (pts[None], pose, "(N, 3)"),
        (pts.astype(np.int32), pose, "float32 or float64"),
        (pts, np.eye(3), "4x4"),
        (pts, bad_pose, "non-finite"),
        (pts, not_rigid, "orthonormal"),
    ]
    for p, q, message in cases:
        with pytest.raises(ValueError, match=message):
            m.integrate(p, q)
    with pytest.raises(ValueError, match="before the previous"):
        m.integrate(pts, pose, time=-5.0)
    with pytest.raises(ValueError):
        m.integrate(pts, pose, robot_xy=(np.nan, 0.0))
    assert m.checksum == before and m.clouds == 2
    with pytest.raises(ValueError, match="storage"):
        burrow.ElevationMap(storage="octree")
    with pytest.raises(ValueError, match="resolution"):
        burrow.ElevationMap(resolution=-1.0)
    with pytest.raises(ValueError, match="conflict_sigmas"):
        burrow.ElevationMap(conflict_sigmas=-1.0)
    with pytest.raises(ValueError, match="region"):
        m.heights(region=(1.0, 1.0, 0.0, 2.0))
    with pytest.raises(OSError, match="cannot open"):
        burrow.load(tmp_path / "missing.burrow")
    (tmp_path / "junk.burrow").write_bytes(b"not a map")
    with pytest.raises(OSError):
        burrow.load(tmp_path / "junk.burrow")
    with pytest.raises(OSError):
        m.save(tmp_path / "no" / "such" / "dir.burrow")
    # Points the sensor could not measure are skipped, not an error.
    nan_points = np.vstack([pts, [[np.nan, 0.0, 0.0], [np.inf, 1.0, 0.0]]]).astype(np.float32)
    a = burrow.ElevationMap()
    a.integrate(nan_points, pose)
    b = burrow.ElevationMap()
    b.integrate(pts, pose)
    assert a.checksum == b.checksum


def test_maps_in_two_threads_are_the_maps_one_at_a_time():
    def build(out, k):
        out[k] = floor_map().checksum

    results = {}
    threads = [threading.Thread(target=build, args=(results, k)) for k in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert results[0] == results[1] == floor_map().checksum
    # One map shared by two threads: the calls take turns, every cloud is fused once.
    shared = burrow.ElevationMap()
    errors = []

    def feed(x):
        try:
            shared.integrate(floor_points(), pose_at(x, 2.0), time=x)
        except ValueError as e:  # a later time may arrive first: the guard refuses going back
            errors.append(e)

    threads = [threading.Thread(target=feed, args=(x,)) for x in (1.0, 1.5)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert shared.clouds + len(errors) == 2


def split_top_level(text):
    """text split at the commas outside brackets."""
    parts, depth, word = [], 0, ""
    for ch in text:
        if ch in "[(":
            depth += 1
        elif ch in "])":
            depth -= 1
        if ch == "," and depth == 0:
            parts.append(word.strip())
            word = ""
        else:
            word += ch
    return parts + ([word.strip()] if word.strip() else [])


def runtime_parameters(function, name):
    """The parameter names of a pybind11 function, from the signature its docstring opens with
    ('*' where keyword-only ones begin)."""
    first = function.__doc__.lstrip().splitlines()[0]
    assert first.startswith(name + "("), first
    inside = first[len(name) + 1:first.rindex(") ->")]
    return [p.split(":")[0].split("=")[0].strip() for p in split_top_level(inside)]


def stub_parameters(node):
    a = node.args
    names = [x.arg for x in a.posonlyargs + a.args]
    if a.kwonlyargs:
        names += ["*"] + [x.arg for x in a.kwonlyargs]
    return names


def test_the_stub_names_what_the_module_has():
    tree = ast.parse(STUB.read_text())
    top = set()
    for node in tree.body:
        if isinstance(node, ast.ClassDef):
            top.add(node.name)
            cls = getattr(burrow, node.name)
            methods = {n.name: n for n in node.body if isinstance(n, ast.FunctionDef)}
            # Every public member, and the constructor where the class has one (Recording's
            # come from functions); dunder methods are checked for existence below.
            public = {n for n in methods if not n.startswith("_") or n == "__init__"}
            expected = {n for n in dir(cls) if not n.startswith("_")}
            if "__init__" in methods:
                expected.add("__init__")
            assert public == expected, node.name
            for name, method in methods.items():
                assert hasattr(cls, name), f"{node.name}.{name}"
                if any(isinstance(d, ast.Name) and d.id == "property"
                       for d in method.decorator_list):
                    assert isinstance(getattr(cls, name), property), f"{node.name}.{name}"
                else:
                    assert runtime_parameters(getattr(cls, name), name) == \
                        stub_parameters(method), f"{node.name}.{name}"
        elif isinstance(node, ast.FunctionDef):
            top.add(node.name)
            assert runtime_parameters(getattr(burrow, node.name), node.name) == \
                stub_parameters(node), node.name
        elif isinstance(node, ast.AnnAssign):
            top.add(node.target.id)
    assert top == {n for n in dir(burrow) if not n.startswith("_")}


def test_everything_has_a_docstring():
    assert burrow.__doc__ and "integrate" in burrow.__doc__
    for name in ("integrate", "heights", "variances", "save", "__init__"):
        assert getattr(burrow.ElevationMap, name).__doc__.strip()
    for name in ("known_cells", "memory_bytes", "checksum", "storage", "resolution", "clouds",
                 "last_timings"):
        assert getattr(burrow.ElevationMap, name).__doc__.strip()
    assert burrow.load.__doc__.strip()
    for name in ("costmap", "plan", "read_cloud", "read_pcd", "read_ply", "read_xyz",
                 "read_poses", "read_cloud_folder", "read_depth_folder", "explore"):
        doc = getattr(burrow, name).__doc__
        assert len(doc.split("\n", 1)[1].strip()) > 100, name  # beyond the signature
    assert burrow.Recording.__doc__.strip()
    for name in ("__next__", "__len__", "frames", "description", "intrinsics"):
        assert getattr(burrow.Recording, name).__doc__.strip(), name


def docs_examples():
    """The ```python blocks of docs/python.md, in order."""
    text = (pathlib.Path(__file__).resolve().parents[2] / "docs" / "python.md").read_text()
    return re.findall(r"```python\n(.*?)```", text, re.S)


def test_the_docs_first_example_runs(monkeypatch):
    # It draws with matplotlib, which the tests do without: a stand-in that draws nothing.
    drawn = []
    pyplot = types.ModuleType("matplotlib.pyplot")
    for name in ("imshow", "colorbar", "show"):
        setattr(pyplot, name, lambda *a, _name=name, **k: drawn.append(_name))
    matplotlib = types.ModuleType("matplotlib")
    matplotlib.pyplot = pyplot
    monkeypatch.setitem(sys.modules, "matplotlib", matplotlib)
    monkeypatch.setitem(sys.modules, "matplotlib.pyplot", pyplot)
    namespace = {}
    exec(docs_examples()[0], namespace)
    assert drawn == ["imshow", "colorbar", "show"]
    heights = namespace["heights"]
    assert heights.shape[0] > 50 and (~np.isnan(heights)).sum() == namespace["m"].known_cells


@pytest.mark.slow
def test_the_docs_second_example_prints_burrow_maps_map(tmp_path, monkeypatch, capsys, cli):
    """It reads the shared 3DMatch frames from ../shared beside the repository."""
    repo = pathlib.Path(__file__).resolve().parents[2]
    if not (repo.parent / "shared" / "data" / "rgbd-3dmatch" / "camera-intrinsics.txt").exists():
        pytest.skip("the shared RGB-D frames are absent from ../shared/data/rgbd-3dmatch")
    example = docs_examples()[1]
    monkeypatch.chdir(repo)
    exec(example, {})
    printed = capsys.readouterr().out
    cells, checksum = re.search(r"# (\d+) \.\.\. ([0-9a-f]{16})", example).groups()
    line = f"{cells} known cells, checksum {checksum}"
    assert line in printed
    assert line in cli("map", "--depth", repo.parent / "shared" / "data" / "rgbd-3dmatch",
                       "--up", "+y", "--out", tmp_path / "out")
    assert "frontier clusters" in printed and "time_limit" in printed
