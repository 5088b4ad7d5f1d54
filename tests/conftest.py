"""Shared helpers. Tests import the installed package (no __init__.py here),
so they check what `pip install .` built."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
CASES = ROOT / "cases"


@pytest.fixture(autouse=True, scope="session")
def packing_store(tmp_path_factory):
    """The store of packings of fitted bodies (sph_packing_store) in a
    folder of the test session's own, not the user's cache: the tests see
    only the packings they made, in any build."""
    folder = tmp_path_factory.mktemp("packings")
    os.environ["SPHCHANNEL_PACKINGS"] = str(folder)
    return folder


def fortran_executable() -> str:
    """sphchannel-fortran, from the environment that runs the tests."""
    beside_python = Path(sys.executable).parent / "sphchannel-fortran"
    if beside_python.exists():
        return str(beside_python)
    found = shutil.which("sphchannel-fortran")
    if found is None:
        pytest.fail("sphchannel-fortran is not installed (pip install . installs it)")
    return found


def run_command(args: list[str], threads: int = 2, cwd: Path | None = None,
                **environment: str):
    env = dict(os.environ, OMP_NUM_THREADS=str(threads), **environment)
    return subprocess.run(args, check=False, capture_output=True, text=True, env=env, cwd=cwd,
                          timeout=600)


@pytest.fixture
def fortran() -> str:
    return fortran_executable()
