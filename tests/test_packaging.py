"""Built and installed as users do (slow: `pytest -m slow`, run by CI).

`python -m build` makes the sdist and, from it, the wheel; `auditwheel
repair` bundles libgfortran and libgomp into a manylinux wheel, as SciPy's
wheels are made; that wheel installs into a fresh environment, which runs a
shipped case by its name from an empty folder, with no compiler and no
clone of the repository."""

import json
import os
import re
import subprocess
import sys
import tarfile
import zipfile
from pathlib import Path

import pytest
from conftest import ROOT

pytestmark = pytest.mark.slow


def sh(args, **kwargs):
    env = dict(os.environ, PATH=f"{Path(sys.executable).parent}:{os.environ['PATH']}",
               OMP_NUM_THREADS="2")
    done = subprocess.run([str(a) for a in args], capture_output=True, text=True, env=env,
                          check=False, timeout=1200, **kwargs)
    assert done.returncode == 0, (args, done.stdout[-3000:], done.stderr[-3000:])
    return done


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    work = tmp_path_factory.mktemp("packaging")
    # From the work folder: a build/ folder in the clone would shadow the build module.
    sh([sys.executable, "-m", "build", "--outdir", work / "dist", ROOT], cwd=work)
    sdist = next((work / "dist").glob("*.tar.gz"))
    wheel = next((work / "dist").glob("*.whl"))
    sh([sys.executable, "-m", "auditwheel", "repair", "--wheel-dir", work / "repaired", wheel])
    repaired = next((work / "repaired").glob("*.whl"))
    venv = work / "venv"
    sh([sys.executable, "-m", "venv", venv])
    sh([venv / "bin" / "python", "-m", "pip", "install", "-q", repaired])
    return {"work": work, "sdist": sdist, "wheel": wheel, "repaired": repaired, "venv": venv}


def meson_version():
    return re.search(r"version: '([^']+)'", (ROOT / "meson.build").read_text()).group(1)


def test_sdist_and_wheel_carry_the_licence_and_the_cases(installed):
    with tarfile.open(installed["sdist"]) as sdist:
        names = sdist.getnames()
    assert any(n.endswith("/LICENSE") for n in names)
    assert any(n.endswith("/CITATION.cff") for n in names)
    with zipfile.ZipFile(installed["repaired"]) as wheel:
        names = wheel.namelist()
        metadata = wheel.read(next(n for n in names if n.endswith("METADATA"))).decode()
    assert any(n.endswith(".dist-info/licenses/LICENSE") for n in names)
    for case in ("poiseuille_re0.1", "poiseuille_re0.05", "couette_re0.1", "shear_re0.1"):
        assert f"sphchannel/cases/{case}.nml" in names
    assert f"Version: {meson_version()}" in metadata
    assert "License-Expression: MIT" in metadata


def test_the_repaired_wheel_is_manylinux_and_bundles_the_runtime(installed):
    shown = sh([sys.executable, "-m", "auditwheel", "show", installed["repaired"]]).stdout
    assert re.search(r'consistent\s+with the following platform tag:\s+"manylinux_', shown), shown
    site = next((installed["venv"] / "lib").glob("python*/site-packages"))
    extension = next((site / "sphchannel").glob("_core*.so"))
    executable = site / "sphchannel.scripts" / "sphchannel-fortran"
    for binary in (extension, executable):
        linked = sh(["ldd", binary]).stdout
        for library in ("libgfortran", "libgomp"):
            line = next(line for line in linked.splitlines() if library in line)
            assert "sphchannel.libs" in line and "not found" not in line, (binary, line)


def test_the_installed_wheel_runs_a_shipped_case_from_an_empty_folder(installed, tmp_path):
    bin_dir = installed["venv"] / "bin"
    sh([bin_dir / "sphchannel", "run", "poiseuille_re0.1", "--set", "nx=10", "--set", "ny=20",
        "--set", "t_end=0.005"], cwd=tmp_path)
    summary = json.loads((tmp_path / "output" / "poiseuille_re0.1" / "summary.json").read_text())
    version = sh([bin_dir / "python", "-c", ("import importlib.metadata as m, sphchannel; "
                  "print(m.version('sphchannel'), sphchannel.__version__)")]).stdout.split()
    assert version == [summary["build"]["version"]] * 2 == [meson_version()] * 2
    assert summary["outcome"] == "completed"
    assert sh([bin_dir / "sphchannel", "--version"]).stdout.split()[-1] == meson_version()
    assert sh([bin_dir / "sphchannel-fortran", "--version"]).stdout.split()[-1] == \
        meson_version()
    # The executable runs a shipped case too, found by its path.
    path = sh([bin_dir / "sphchannel", "cases", "--path", "couette_re0.1"]).stdout.strip()
    sh([bin_dir / "sphchannel-fortran", path, "--set", "nx=10", "--set", "ny=20", "--set",
        "t_end=0.005", "--out", tmp_path / "fortran"])
    assert json.loads((tmp_path / "fortran" / "summary.json").read_text())["build"][
        "version"] == meson_version()
