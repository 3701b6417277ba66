#!/usr/bin/env python3
"""ElevationMap.integrate from numpy against the C++ mapper's own time for the same calls.

Usage: PYTHONPATH=build/release/python /usr/bin/python3 bench/python_integrate.py [--write-doc]

A depth camera's cloud of about 87 000 points (424 x 240 pixels, 87 x 58 degrees, as `burrow
bench paper`'s RGB-D clouds) in a tunnel 4 m wide and 3 m high, 40 clouds along its axis. Per
call: the time of the Python call (array and pose checks, the GIL, the lock) and what
the C++ mapper measured for the same call inside (ElevationMap.last_timings: the window update
and the insert), both as the thread's CPU time, so that other work on the machine does not count. Each run maps the 40 clouds into a fresh map; the ratio is of the sums
over a run, and the median of the runs' ratios is reported. With --write-doc the table goes
into docs/python.md between its bench markers.
"""

import argparse
import math
import pathlib
import platform
import statistics
import time

import numpy as np

import burrow

DOC = pathlib.Path(__file__).resolve().parent.parent / "docs" / "python.md"
BEGIN = "<!-- bench/python_integrate.py: begin -->"
END = "<!-- bench/python_integrate.py: end -->"


def camera_cloud(columns=424, rows=240, hfov=87.0, vfov=58.0, height=0.3, half_width=2.0,
                 ceiling=3.0, rng=None):
    """Points (sensor frame: x forward, y left, z up) where the pixels' rays meet the floor, the
    walls and the ceiling of a straight tunnel along x, within 10 m, with 1 mm of range noise."""
    u = (np.arange(columns) + 0.5) / columns * 2.0 - 1.0
    v = (np.arange(rows) + 0.5) / rows * 2.0 - 1.0
    du, dv = np.meshgrid(u * math.tan(math.radians(hfov / 2)), -v * math.tan(math.radians(vfov / 2)))
    d = np.stack([np.ones_like(du), du, dv], axis=-1).reshape(-1, 3)
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.full(len(d), np.inf)
        for plane, coord, axis in ((-height, 2, -1), (ceiling - height, 2, 1),
                                   (half_width, 1, 1), (-half_width, 1, -1)):
            s = plane / d[:, coord]
            t = np.where((s > 0) & (s < t), s, t)
    t += rng.normal(0.0, 0.001, len(t))
    keep = t < 10.0
    return (d[keep] * t[keep, None]).astype(np.float32)


def run_once(clouds):
    m = burrow.ElevationMap(timing_clock="thread_cpu")
    py_ms, cpp_ms = [], []
    for k, pts in enumerate(clouds):
        pose = np.eye(4)
        pose[:3, 3] = [0.1 * k, 0.0, 0.3]
        t0 = time.thread_time_ns()
        m.integrate(pts, pose)
        py_ms.append((time.thread_time_ns() - t0) * 1e-6)
        t = m.last_timings
        cpp_ms.append(t["window_ms"] + t["insert_ms"])
    return py_ms, cpp_ms, m


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=7)
    ap.add_argument("--write-doc", action="store_true")
    args = ap.parse_args()
    rng = np.random.default_rng(1)
    clouds = [camera_cloud(rng=rng) for _ in range(40)]
    points = statistics.mean(len(c) for c in clouds)
    ratios, py_means, cpp_means = [], [], []
    for r in range(args.runs):
        py_ms, cpp_ms, m = run_once(clouds)
        ratios.append(sum(py_ms) / sum(cpp_ms))
        py_means.append(statistics.mean(py_ms))
        cpp_means.append(statistics.mean(cpp_ms))
        print(f"run {r + 1}/{args.runs}: python {py_means[-1]:.3f} ms, C++ {cpp_means[-1]:.3f} ms "
              f"per cloud, ratio {ratios[-1]:.3f}", flush=True)
    ratio = statistics.median(ratios)
    verdict = "met" if ratio <= 1.1 else "missed"
    table = "\n".join([
        BEGIN,
        "",
        f"`PYTHONPATH=build/release/python python3 bench/python_integrate.py --write-doc` on "
        f"{platform.machine()}, {args.runs} runs of 40 clouds of {points:.0f} points "
        f"(float32, C order), {m.known_cells} known cells at the end:",
        "",
        "| | per cloud, median of the runs' means |",
        "|---|---:|",
        f"| `ElevationMap.integrate`, the Python call | {statistics.median(py_means):.3f} ms |",
        f"| the C++ mapper inside it (window + insert) | {statistics.median(cpp_means):.3f} ms |",
        f"| ratio (median over the runs) | {ratio:.3f} |",
        "",
        f"Target: the Python call within 1.1 x the C++ mapper's time: **{verdict}**.",
        "",
        END,
    ])
    print(table)
    if args.write_doc:
        text = DOC.read_text()
        a, b = text.index(BEGIN), text.index(END) + len(END)
        DOC.write_text(text[:a] + table + text[b:])
        print(f"wrote {DOC}")


if __name__ == "__main__":
    main()
