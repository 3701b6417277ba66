"""The recorded-data readers (burrow.read_cloud, read_pcd, read_ply, read_xyz, read_poses,
read_cloud_folder, read_depth_folder) on files written here, and maps of their frames against
`burrow map` on the same files, bit for bit."""

import json
import struct
import zlib

import numpy as np
import pytest

import burrow


def cloud_points(n=200, seed=3):
    """Points of a floor 0.5 m below the sensor with a bump, float32 values, and a NaN one."""
    rng = np.random.default_rng(seed)
    xy = rng.uniform(-1.5, 1.5, (n, 2))
    z = -0.5 + 0.1 * np.exp(-4.0 * (xy ** 2).sum(axis=1))
    pts = np.c_[xy, z].astype(np.float32)
    pts[7] = [np.nan, 0.0, 0.0]
    return pts


def write_pcd_ascii(path, pts):
    n = len(pts)
    lines = ["# .PCD v0.7 - written by the test", "VERSION 0.7", "FIELDS x y z intensity",
             "SIZE 4 4 4 4", "TYPE F F F F", "COUNT 1 1 1 1", f"WIDTH {n}", "HEIGHT 1",
             "VIEWPOINT 0 0 0 1 0 0 0", f"POINTS {n}", "DATA ascii"]
    lines += [" ".join("%.17g" % v for v in p.astype(np.float64)) + " 7" for p in pts]
    path.write_text("\n".join(lines) + "\n")


def write_pcd_binary(path, pts, points=None):
    """Fields in another order and of other sizes: intensity (uint16), x, y, z (float64)."""
    n = len(pts)
    header = (f"VERSION 0.7\nFIELDS intensity x y z\nSIZE 2 8 8 8\nTYPE U F F F\nCOUNT 1 1 1 1\n"
              f"WIDTH {n}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {points or n}\nDATA binary\n")
    rec = np.zeros(n, dtype=[("i", "<u2"), ("x", "<f8"), ("y", "<f8"), ("z", "<f8")])
    rec["i"] = 9
    rec["x"], rec["y"], rec["z"] = pts.astype(np.float64).T
    path.write_bytes(header.encode() + rec.tobytes())


def write_ply_binary(path, pts):
    n = len(pts)
    header = (f"ply\nformat binary_little_endian 1.0\ncomment written by the test\n"
              f"element vertex {n}\nproperty float x\nproperty float y\nproperty float z\n"
              f"property uchar red\nelement face 0\nproperty list uchar int vertex_indices\n"
              f"end_header\n")
    rec = np.zeros(n, dtype=[("x", "<f4"), ("y", "<f4"), ("z", "<f4"), ("r", "u1")])
    rec["x"], rec["y"], rec["z"] = pts.T
    path.write_bytes(header.encode() + rec.tobytes())


def write_ply_ascii(path, pts):
    header = (f"ply\nformat ascii 1.0\nelement vertex {len(pts)}\nproperty double x\n"
              f"property double y\nproperty double z\nend_header\n")
    path.write_text(header + "".join(" ".join("%.17g" % v for v in p.astype(np.float64)) + "\n"
                                     for p in pts))


def write_xyz(path, pts):
    path.write_text("# x y z\n\n" + "".join(" ".join("%.17g" % v for v in p.astype(np.float64))
                                            + "\n" for p in pts))


WRITERS = {"a.pcd": write_pcd_ascii, "b.pcd": write_pcd_binary, "c.ply": write_ply_binary,
           "d.ply": write_ply_ascii, "e.xyz": write_xyz}


def same_points(a, b):
    return a.dtype == np.float32 and a.shape == b.shape and np.array_equal(a, b, equal_nan=True)


def test_every_format_reads_the_points_written(tmp_path):
    pts = cloud_points()
    for name, write in WRITERS.items():
        write(tmp_path / name, pts)
        assert same_points(burrow.read_cloud(tmp_path / name), pts), name
        reader = {"pcd": burrow.read_pcd, "ply": burrow.read_ply, "xyz": burrow.read_xyz}
        assert same_points(reader[name[-3:]](str(tmp_path / name)), pts), name
    # Another extension: by format, or the parser of its own.
    write_xyz(tmp_path / "f.points", pts)
    assert same_points(burrow.read_cloud(tmp_path / "f.points", format="xyz"), pts)
    assert same_points(burrow.read_xyz(tmp_path / "f.points"), pts)
    write_xyz(tmp_path / "empty.txt", pts[:0])
    assert burrow.read_cloud(tmp_path / "empty.txt").shape == (0, 3)


def test_bad_files_raise_the_readers_message(tmp_path):
    pts = cloud_points()
    write_pcd_binary(tmp_path / "short.pcd", pts, points=len(pts) + 1)
    (tmp_path / "words.xyz").write_text("1 2 3\n1 2\n")
    (tmp_path / "big.ply").write_bytes(b"ply\nformat binary_big_endian 1.0\nelement vertex 1\n"
                                       b"property float x\nend_header\n")
    for path, message in [
        (tmp_path / "short.pcd", "short.pcd: .*POINTS"),
        (tmp_path / "words.xyz", "words.xyz: line 2"),
        (tmp_path / "big.ply", "big.ply: .*big"),
        (tmp_path / "missing.pcd", "missing.pcd: cannot open"),
        (tmp_path, "is a directory"),
    ]:
        with pytest.raises(OSError, match=message):
            burrow.read_cloud(path, format=path.suffix[1:] if path.suffix else "xyz")
    with pytest.raises(ValueError, match="unknown cloud file extension"):
        burrow.read_cloud(tmp_path / "scan.las")
    with pytest.raises(ValueError, match="format must be"):
        burrow.read_cloud(tmp_path / "short.pcd", format="las")
    with pytest.raises(OSError, match="cannot open"):
        burrow.read_pcd(tmp_path / "missing.pcd")


POSES = ("# file x y z qx qy qz qw\n"
         "a.pcd 1 2 0.5 0 0 0 1\n"
         "\n"
         "b.pcd 1.5 2 0.5 0 0 0.7071068 0.7071068\n"
         "c.ply 2 2 0.5 0 0 0 2\n"
         "d.ply 2.5 2 0.5 0 0 0 1\n"
         "e.xyz 3 2 0.5 0 0 0 1\n")


def test_a_poses_file_is_names_and_matrices(tmp_path):
    (tmp_path / "poses.txt").write_text(POSES)
    files, poses = burrow.read_poses(tmp_path / "poses.txt")
    assert files == ["a.pcd", "b.pcd", "c.ply", "d.ply", "e.xyz"]
    assert poses.dtype == np.float64 and poses.shape == (5, 4, 4)
    assert np.array_equal(poses[:, 3], np.tile([0.0, 0.0, 0.0, 1.0], (5, 1)))
    assert np.allclose(poses[:, :3, 3], [[1, 2, 0.5], [1.5, 2, 0.5], [2, 2, 0.5], [2.5, 2, 0.5],
                                         [3, 2, 0.5]])
    assert np.array_equal(poses[0, :3, :3], np.eye(3))
    assert np.allclose(poses[1, :3, :3], [[0, -1, 0], [1, 0, 0], [0, 0, 1]], atol=1e-7)
    assert np.array_equal(poses[2, :3, :3], np.eye(3))  # (0 0 0 2) normalised
    (tmp_path / "bad.txt").write_text("a.pcd 1 2 0.5 0 0 0 1\nb.pcd 1 2 0.5 0 0 0\n")
    with pytest.raises(OSError, match="bad.txt: line 2: 7 words"):
        burrow.read_poses(tmp_path / "bad.txt")
    (tmp_path / "zero.txt").write_text("a.pcd 1 2 0.5 0 0 0 0\n")
    with pytest.raises(OSError, match="zero.txt: line 1"):
        burrow.read_poses(tmp_path / "zero.txt")


def cloud_folder(tmp_path):
    (tmp_path / "clouds").mkdir()
    for k, (name, write) in enumerate(WRITERS.items()):
        write(tmp_path / "clouds" / name, cloud_points(seed=k))
    (tmp_path / "poses.txt").write_text(POSES)
    return tmp_path / "clouds", tmp_path / "poses.txt"


def test_a_cloud_folder_is_its_files_in_the_poses_order(tmp_path):
    folder, poses_file = cloud_folder(tmp_path)
    rec = burrow.read_cloud_folder(folder, poses_file)
    assert len(rec) == rec.frames == 5
    assert "5 clouds" in rec.description and rec.intrinsics is None
    files, poses = burrow.read_poses(poses_file)
    frames = list(rec)
    assert len(frames) == 5
    for k, (points, pose, t) in enumerate(frames):
        assert same_points(points, burrow.read_cloud(folder / files[k]))
        assert np.array_equal(pose, poses[k])
        assert t == float(k)
    with pytest.raises(StopIteration):
        next(rec)
    # Another up axis turns every pose: map <- recording first.
    turned = list(burrow.read_cloud_folder(folder, poses_file, up="+y"))
    up_y = np.array([[1, 0, 0, 0], [0, 0, -1, 0], [0, 1, 0, 0], [0, 0, 0, 1]], dtype=float)
    assert np.array_equal(turned[1][1], up_y @ poses[1])


def test_a_bad_cloud_folder_is_refused_before_any_frame(tmp_path):
    folder, poses_file = cloud_folder(tmp_path)
    (tmp_path / "more.txt").write_text(POSES + "f.pcd 0 0 0 0 0 0 1\n")
    with pytest.raises(OSError, match="line 8: no cloud file"):
        burrow.read_cloud_folder(folder, tmp_path / "more.txt")
    (tmp_path / "ext.txt").write_text("a.las 0 0 0 0 0 0 1\n")
    with pytest.raises(OSError, match="unknown cloud file extension"):
        burrow.read_cloud_folder(folder, tmp_path / "ext.txt")
    with pytest.raises(OSError, match="not a folder"):
        burrow.read_cloud_folder(tmp_path / "nothing", poses_file)
    with pytest.raises(ValueError, match="up must be"):
        burrow.read_cloud_folder(folder, poses_file, up="sideways")
    # A malformed cloud is an OSError at its frame; the frames after it still come.
    (folder / "b.pcd").write_text("not a pcd\n")
    rec = burrow.read_cloud_folder(folder, poses_file)
    next(rec)
    with pytest.raises(OSError, match="b.pcd"):
        next(rec)
    assert len(list(rec)) == 3


@pytest.mark.parametrize("up", ["+z", "-x"])
def test_the_folders_map_is_burrow_maps(tmp_path, cli, up):
    """Item by item what `burrow map --clouds` does: the same frames, the same map."""
    folder, poses_file = cloud_folder(tmp_path)
    cli("map", "--clouds", folder, "--poses", poses_file, "--up", up, "--out", tmp_path / "out")
    report = json.loads((tmp_path / "out" / "report.json").read_text())
    m = burrow.ElevationMap(robot="wheeled")  # burrow map's robot for clouds
    for points, pose, t in burrow.read_cloud_folder(folder, poses_file, up=up):
        m.integrate(points, pose, time=t)
    assert f"{m.checksum:016x}" == report["map"]["checksum"]
    assert m.known_cells == report["map"]["known_cells"]
    if up == "+z":
        assert m.known_cells > 500


def png16(path, image):
    """A 16-bit greyscale PNG of a uint16 array (rows = image rows), written by hand."""
    h, w = image.shape
    raw = b"".join(b"\x00" + row.astype(">u2").tobytes() for row in image)

    def chunk(tag, data):
        return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data))

    path.write_bytes(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 16, 0, 0,
                                                                        0, 0))
                     + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))


FX, CX, CY = 50.0, 32.0, 24.0


def depth_folder(path, scale=1000.0, frames=3):
    """A camera 0.25 m above a floor, looking along +x pitched 30 degrees down, moving 0.2 m a
    frame: 64 x 48 depth images of the floor (0 where the ray misses it within 6 m)."""
    path.mkdir()
    (path / "camera-intrinsics.txt").write_text(f"{FX} 0 {CX}\n0 {FX} {CY}\n0 0 1\n")
    level = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])  # optical -> world
    c, s = np.cos(np.radians(-30.0)), np.sin(np.radians(-30.0))
    rotation = level @ np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])
    v, u = np.mgrid[0:48, 0:64]
    rays = np.stack([(u - CX) / FX, (v - CY) / FX, np.ones(u.shape)], axis=-1)
    down = (rays @ rotation.T)[..., 2]
    depth = np.where(down < 0.0, -0.25 / np.where(down < 0.0, down, -1.0), 0.0)
    samples = np.where(depth < 6.0, np.round(depth * scale), 0).astype(np.uint16)
    for k in range(frames):
        pose = np.eye(4)
        pose[:3, :3] = rotation
        pose[:3, 3] = [0.2 * k, 0.0, 0.25]
        png16(path / f"frame-{k:06d}.depth.png", samples)
        np.savetxt(path / f"frame-{k:06d}.pose.txt", pose, fmt="%.17g")
    return samples


def test_a_depth_folder_is_its_pixels_points(tmp_path):
    samples = depth_folder(tmp_path / "depth")
    rec = burrow.read_depth_folder(tmp_path / "depth")
    assert len(rec) == 3 and "3 frames" in rec.description
    assert rec.intrinsics == {"fx": FX, "fy": FX, "cx": CX, "cy": CY, "skew": 0.0}
    frames = list(rec)
    assert [t for _, _, t in frames] == [0.0, 1.0, 2.0]
    points, pose, _ = frames[1]
    v, u = np.nonzero(samples)  # row by row, as the reader goes
    z = samples[v, u] / 1000.0
    expected = np.c_[(u - CX) * z / FX, (v - CY) * z / FX, z]
    assert points.dtype == np.float32 and points.shape == expected.shape
    assert np.allclose(points, expected, atol=1e-6)
    assert np.allclose(pose[:3, 3], [0.2, 0.0, 0.25])
    # The options: every other pixel of every other row, nothing beyond 1 m.
    sparse = next(burrow.read_depth_folder(tmp_path / "depth", pixel_stride=2, max_depth=1.0))[0]
    keep = samples[::2, ::2]
    assert len(sparse) == np.count_nonzero((keep > 0) & (keep <= 1000))


def test_a_bad_depth_folder_raises_the_readers_message(tmp_path):
    depth_folder(tmp_path / "depth")
    with pytest.raises(ValueError):
        burrow.read_depth_folder(tmp_path / "depth", depth_scale=0.0)
    with pytest.raises(ValueError, match="up must be"):
        burrow.read_depth_folder(tmp_path / "depth", up="z+")
    (tmp_path / "empty").mkdir()
    with pytest.raises(OSError, match="no camera-intrinsics.txt"):
        burrow.read_depth_folder(tmp_path / "empty")
    (tmp_path / "empty" / "camera-intrinsics.txt").write_text("1 2 3\n")
    with pytest.raises(OSError, match="camera-intrinsics.txt"):
        burrow.read_depth_folder(tmp_path / "empty")
    (tmp_path / "depth" / "frame-000001.pose.txt").write_text("1 0 0 0\n")
    rec = burrow.read_depth_folder(tmp_path / "depth")
    next(rec)
    with pytest.raises(OSError, match="frame-000001.pose.txt"):
        next(rec)
    assert len(list(rec)) == 1
    (tmp_path / "depth" / "frame-000001.pose.txt").unlink()
    with pytest.raises(OSError, match="no pose file"):
        burrow.read_depth_folder(tmp_path / "depth")


@pytest.mark.parametrize("options,args", [
    ({}, []),
    ({"depth_scale": 5000.0, "max_depth": 3.0, "pixel_stride": 2},
     ["--depth-scale", "5000", "--max-depth", "3", "--pixel-stride", "2"]),
])
def test_the_depth_folders_map_is_burrow_maps(tmp_path, cli, options, args):
    depth_folder(tmp_path / "depth", scale=options.get("depth_scale", 1000.0))
    cli("map", "--depth", tmp_path / "depth", *args, "--out", tmp_path / "out")
    report = json.loads((tmp_path / "out" / "report.json").read_text())
    assert report["robot"] == "hexapod"
    m = burrow.ElevationMap(robot="hexapod")  # burrow map's robot for depth images
    for points, pose, t in burrow.read_depth_folder(tmp_path / "depth", **options):
        m.integrate(points, pose, time=t)
    assert f"{m.checksum:016x}" == report["map"]["checksum"]
    assert m.known_cells == report["map"]["known_cells"] > 100


@pytest.mark.slow
def test_the_shared_3dmatch_frames_map_as_burrow_maps(tmp_path, cli, shared_data):
    folder = shared_data / "rgbd-3dmatch"
    if not (folder / "camera-intrinsics.txt").exists():
        pytest.skip(f"{folder} absent (the shared RGB-D frames)")
    cli("map", "--depth", folder, "--up", "+y", "--out", tmp_path / "out")
    report = json.loads((tmp_path / "out" / "report.json").read_text())
    rec = burrow.read_depth_folder(folder, up="+y")
    assert len(rec) == report["clouds_read"] == 5
    m = burrow.ElevationMap(robot="hexapod")
    points_read = 0
    for points, pose, t in rec:
        assert points.shape[0] > 200000
        points_read += len(points)
        m.integrate(points, pose, time=t)
    assert points_read == report["points"]["read"]
    assert f"{m.checksum:016x}" == report["map"]["checksum"]
    assert m.known_cells == report["map"]["known_cells"] > 1000
