"""Shared fixtures of the Python tests (run by ctest with PYTHONPATH=build/python
from the repository root; MRSIM_BINARY is the built `mrsim`)."""
import os
import subprocess

import pytest

REPO = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))


def repo(*parts):
    return os.path.join(REPO, *parts)


@pytest.fixture(scope="session")
def mrsim_binary():
    path = os.environ.get("MRSIM_BINARY", repo("build", "mrsim"))
    if not os.path.exists(path):
        pytest.fail(f"the mrsim binary is not at {path} (set MRSIM_BINARY)")
    return path


def run_cli(binary, *args, check=True):
    return subprocess.run([binary, *args], capture_output=True, text=True, check=check, cwd=REPO)
