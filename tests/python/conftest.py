"""What the burrow module's tests share: the CLI they compare with."""

import os
import subprocess

import pytest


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
