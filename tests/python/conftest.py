"""What the burrow module's tests share: the CLI they compare with, the shared data folder, and
the `slow` marker (tests of more than a second, run by ctest as python.pytest_slow)."""

import os
import pathlib
import subprocess

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]


def pytest_configure(config):
    config.addinivalue_line("markers", "slow: takes more than a second (a mission, real data)")


@pytest.fixture
def cli():
    """A function running `burrow ARGS...` (the CLI ctest passes in BURROW_CLI) that returns its
    standard output and fails the test, with the CLI's error, when it does not exit 0."""
    path = os.environ.get("BURROW_CLI")
    if not path:
        pytest.skip("BURROW_CLI not set (ctest sets it)")

    def run(*args):
        r = subprocess.run([path, *map(str, args)], capture_output=True, text=True)
        assert r.returncode == 0, f"burrow {' '.join(map(str, args))}: {r.stderr}"
        return r.stdout

    run.path = path
    return run


@pytest.fixture
def shared_data():
    """The shared data folder (BURROW_SHARED_DIR/data, or ../shared/data beside the repository)."""
    root = pathlib.Path(os.environ.get("BURROW_SHARED_DIR", REPO.parent / "shared"))
    return root / "data"
