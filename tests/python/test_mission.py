"""burrow.explore: a simulated mission through the library, against `burrow explore` with the
same options (the same map bit for bit, the same drive, the same report but its wall-clock
timings)."""

import _thread
import json
import threading
import time

import numpy as np
import pytest

import burrow

# What differs from run to run of one mission: wall-clock time, per-step timings and the series
# that sample them (with the map's memory); and the map's memory itself, the heap blocks glibc
# handed out (malloc_usable_size), which depend on what the process allocated before.
WALL_CLOCK = {"wall_time_s", "steps", "series"}
HEAP = {"memory_bytes", "bytes_per_known_cell"}


def deterministic(report):
    out = {k: v for k, v in report.items() if k not in WALL_CLOCK}
    out["map"] = {k: v for k, v in report["map"].items() if k not in HEAP}
    assert out["map"]["checksum"] and out["map"]["known_cells"] > 0
    return out


@pytest.mark.slow
def test_a_mission_is_burrow_explores(tmp_path, cli):
    cli("explore", "--world", "demo_tunnel", "--robot", "wheeled", "--seed", "1",
        "--max-sim-time", "60", "--autosave-period", "0", "--out", tmp_path / "cli")
    expected = json.loads((tmp_path / "cli" / "report.json").read_text())
    seen = []
    report = burrow.explore("demo_tunnel", "wheeled", seed=1, max_sim_time=60,
                            out=tmp_path / "py", progress=seen.append)
    assert report["map"]["checksum"] == expected["map"]["checksum"]
    assert report["distance_m"] == expected["distance_m"] > 5.0
    assert deterministic(report) == deterministic(expected)
    assert report == json.loads((tmp_path / "py" / "report.json").read_text())
    # The outputs are a mission's: the saved map is the report's.
    for name in ("report.html", "map.npy", "map.png", "trajectory.csv"):
        assert (tmp_path / "py" / name).is_file(), name
    saved = burrow.load(tmp_path / "py" / "map.burrow")
    assert f"{saved.checksum:016x}" == report["map"]["checksum"]
    heights, _ = saved.heights()
    assert np.array_equal(heights, np.load(tmp_path / "py" / "map.npy"), equal_nan=True)
    # Progress came every 2 s of simulated time, up to the end.
    times = [p["sim_time_s"] for p in seen]
    assert len(seen) >= 25 and times == sorted(times) and times[-1] == report["sim_time_s"]
    assert seen[-1]["known_cells"] == report["map"]["known_cells"]


@pytest.mark.slow
def test_options_are_burrow_explores_and_no_out_leaves_nothing(tmp_path, cli, monkeypatch):
    cli("explore", "--strategy", "tour", "--seed", "2", "--perfect-localization",
        "--two-way", "--lookahead", "0.6", "--max-sim-time", "20", "--autosave-period", "0",
        "--out", tmp_path / "cli")
    expected = json.loads((tmp_path / "cli" / "report.json").read_text())
    monkeypatch.setenv("TMPDIR", str(tmp_path / "tmp"))
    (tmp_path / "tmp").mkdir()
    # In a thread of its own, the mission leaves the interpreter to the others: without the
    # GIL, this thread counts on while it runs (with it, only between progress calls).
    result = {}
    mission = threading.Thread(target=lambda: result.update(burrow.explore(
        strategy="tour", seed=2, perfect_localization=True, two_way=True, lookahead=0.6,
        max_sim_time=20)))
    counted = 0
    mission.start()
    while mission.is_alive():
        counted += 1
        time.sleep(0.0005)
    mission.join()
    report = result
    assert counted > 100
    assert report["strategy"] == "tour" and report["smooth_paths"]
    assert report["two_way"] and report["follower_lookahead_m"] == 0.6
    assert deterministic(report) == deterministic(expected)
    assert list((tmp_path / "tmp").iterdir()) == []  # the temporary outputs are gone


def test_an_exception_in_progress_stops_the_mission():
    calls = []

    def stop(p):
        calls.append(p)
        raise KeyError("enough")

    with pytest.raises(KeyError, match="enough"):
        burrow.explore(max_sim_time=600, progress=stop)
    assert len(calls) == 1 and calls[0]["sim_time_s"] < 10.0


def test_ctrl_c_stops_the_mission():
    """A SIGINT while the mission runs in C++ is a KeyboardInterrupt at the next progress time."""
    timer = threading.Timer(0.5, _thread.interrupt_main)
    began = time.monotonic()
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            burrow.explore(max_sim_time=3600)
    finally:
        timer.cancel()
    assert time.monotonic() - began < 5.0


def test_the_default_strategy_is_the_tour_and_the_papers_without_memory():
    assert burrow.explore(max_sim_time=5)["strategy"] == "tour"
    assert burrow.explore(max_sim_time=5, local_only=True)["strategy"] == "paper"


def test_bad_options_are_value_errors(tmp_path):
    for kwargs, message in [
        ({"world": "moon"}, "moon"),
        ({"robot": "tracked"}, "tracked"),
        ({"strategy": "random"}, "strategy must be"),
        ({"storage": "octree"}, "storage"),
        ({"max_sim_time": 0.0}, "max sim time"),
        ({"seed": -1}, "seed must be"),
        ({"drift_seed": 2 ** 64}, "drift_seed must be"),
        ({"start": (1.0,)}, "start must be"),
        ({"up": "sideways"}, "up must be"),
        ({"autosave_period": 5.0}, "autosave_period needs an out folder"),
        ({"strategy": "tour", "local_only": True}, "global memory"),
        ({"g_max": -0.1}, "g_max"),
        ({"robot": "hexapod", "two_way": True}, "two_way"),
        ({"lookahead": -1.0}, "lookahead"),
        ({"progress": 3}, "progress must be"),
    ]:
        with pytest.raises(ValueError, match=message):
            burrow.explore(**kwargs)
    with pytest.raises(ValueError, match="is neither a built-in world"):
        burrow.explore(world=str(tmp_path / "missing.obj"))
    (tmp_path / "junk.obj").write_text("junk\n")
    with pytest.raises(ValueError, match="cannot load mesh"):
        burrow.explore(world=str(tmp_path / "junk.obj"))
    (tmp_path / "file").write_text("")
    with pytest.raises(OSError):
        burrow.explore(max_sim_time=1.0, out=tmp_path / "file" / "out")
