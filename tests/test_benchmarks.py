"""Every benchmark script runs in its quick mode (seconds), so none can rot:
it writes the table the committed results have (benchmarks/results, the
same columns), with numbers that are numbers (errors in [0, 1) of V_ref,
positive wall times), figures that are PNG images, and says where it ran:
version, commit, native or portable build, compiler, CPU model and
threads."""

import csv
import math
import struct
import subprocess
import sys

import pytest
import sphchannel
from conftest import ROOT

SCRIPTS = {
    "accuracy.py": ["accuracy.csv", "accuracy.md"],
    "convergence.py": ["convergence.csv", "convergence.md", "convergence.png"],
    "long_runs.py": ["long_runs.csv", "long_runs.md", "long_runs.png"],
    "speed.py": ["speed.csv", "speed.md", "speed.png", "reynolds.csv", "reynolds.md"],
    "stress.py": ["stress.csv", "stress.md", "stability_map.png"],
    "stability.py": ["stability.csv", "stability.md", "growth_rates.png"],
    "bodies.py": ["bodies.csv", "bodies.md", "bodies.png", "bodies_channel.csv",
                  "bodies_channel.md", "bodies_channel.png", "bodies_channel_lines.png"],
    "speed_builds.py": ["speed_builds.csv", "speed_builds.md"],
    "stop_latency.py": ["stop_latency.csv", "stop_latency.md"],
    "moving.py": ["moving.csv", "moving.md", "moving.png"],
    "fitted.py": ["fitted.csv", "fitted.md", "fitted.png", "fitted_particles.png"],
}
#: Arguments a script needs beyond --quick: the build to compare with (here
#: the installed one itself: the quick run only checks that the script runs).
ARGUMENTS = {"speed_builds.py": ["--baseline", str(sphchannel.__file__).rsplit("/", 2)[0]]}
#: Scripts with no l2 or linf columns: scenes without an exact solution,
#: and timing alone.
NO_EXACT = {"bodies.py", "speed_builds.py", "stop_latency.py", "moving.py", "fitted.py"}


@pytest.mark.slow
@pytest.mark.parametrize("script", SCRIPTS)
def test_benchmark_runs_quickly_and_records_its_provenance(script, tmp_path):
    done = subprocess.run([sys.executable, str(ROOT / "benchmarks" / script), "--quick",
                           "--out", str(tmp_path), *ARGUMENTS.get(script, [])], check=False,
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    for name in SCRIPTS[script]:
        if name.endswith(".png"):
            head = (tmp_path / name).read_bytes()[:24]
            assert head[:8] == b"\x89PNG\r\n\x1a\n", name
            width, height = struct.unpack(">2I", head[16:24])
            assert width >= 400 and height >= 300, (name, width, height)
    version = sphchannel.__version__
    for name in SCRIPTS[script]:
        if name.endswith(".md"):
            text = (tmp_path / name).read_text()
            assert f"sphchannel {version} (commit " in text and " threads" in text
            assert "native build" in text or "portable build" in text
        if name.endswith(".csv"):
            with open(tmp_path / name) as stream:
                rows = list(csv.DictReader(stream))
            assert rows
            # Every column of the committed table (a quick run may add
            # columns a newer script writes).
            committed = (ROOT / "benchmarks" / "results" / name).read_text().splitlines()[0]
            assert set(committed.split(",")) <= set(rows[0]), name
            # Errors are fractions of V_ref: at least one finite, none
            # negative; below 6 % of V_ref where the script runs stable
            # schemes only (the quick runs are coarse and short: the
            # largest seen, 3.0 %, is Linf of shear flow under the mirror
            # rule with beta_max 1.5 at t = 0.01 s, the start-up's steep
            # profile; a sign error or a missing term gives tens of %). The
            # stress and stability studies go past the limits on purpose,
            # and a quick run may not reach a time: nan.
            bounded = script not in ("stress.py", "stability.py")
            errors = [float(value) for row in rows for key, value in row.items()
                      if value and (key in ("l2", "linf") or key.startswith(("l2_", "linf_")))]
            finite = [e for e in errors if math.isfinite(e)]
            if script in NO_EXACT:
                assert not errors, name
            else:
                assert finite and min(finite) >= 0, name
                assert not bounded or max(finite) < 0.06, (name, max(finite))
            for row in rows:
                for key, value in row.items():
                    if value and key in ("wall_seconds", "seconds"):
                        assert 0 < float(value) < math.inf, (name, key, value)
            for key in ("run_version", "run_commit", "run_build", "run_compiler", "run_cpu",
                        "run_threads"):
                assert rows[0][key], key
            assert rows[0]["run_version"] == version
