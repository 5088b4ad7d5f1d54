"""Every way a run can be stopped, sent for real to real processes: SIGINT,
SIGTERM and SIGHUP to both front ends and to a sweep, a file-size limit set
in the child. Each stop leaves a checkpoint, the summary (outcome
'interrupted' and the signal) and no .part file; a restart continues the
record, so that every file of the folder is byte for byte the file of the
run that was never stopped."""

import csv
import json
import os
import re
import resource
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import sphchannel
from conftest import CASES, ROOT, fortran_executable, run_command
from sphchannel import plots

PAPER = CASES / "poiseuille_re0.1.nml"
# The full lattice of 20 x 40 (one column would be over before a signal):
# 10000 steps, about 1.3 s with the native build on 2 quiet cores (the signal
# comes 0.05 s after the first snapshot, at step 100), three snapshots and a
# VTK file each.
SETTINGS = ["nx=20", "ny=40", "reduction=none", "dt=2e-5", "t_end=0.2",
            "output_times=0.002, 0.01, 0.2"]
STEPS = 10000
RECORD = ["profiles.csv", "particles.pvd", "particles_0000.vtu", "particles_0001.vtu",
          "particles_0002.vtu", "particles_0003.vtu"]
#: Summary fields that time the run, say where it restarted or count this
#: run's own neighbour-list builds (a restart builds its list afresh, with
#: the tuned skin's first value): the only ones a stopped and restarted run
#: may differ in.
TIMINGS = {"wall_seconds", "write_seconds", "particle_steps_per_second", "threads",
           "restarted_from", "build", "neighbour_builds"}


def front(name: str) -> list[str]:
    return ([fortran_executable()] if name == "fortran"
            else [sys.executable, "-m", "sphchannel", "run"])


def sets(settings: list[str]) -> list[str]:
    return [a for entry in settings for a in ("--set", entry)]


def start(args: list[str], cwd: Path, **popen) -> subprocess.Popen:
    env = dict(os.environ, OMP_NUM_THREADS="2")
    return subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env=env, cwd=cwd, **popen)


def finish(child: subprocess.Popen, timeout: float) -> tuple[str, str]:
    """The child's output once it exits; killed if it outlasts the timeout, so
    that a failing test leaves no run behind to slow the rest."""
    try:
        return child.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        child.kill()
        child.communicate()
        raise


def stop_after_first_snapshot(child: subprocess.Popen, number: int) -> tuple[str, str]:
    for line in child.stdout:          # the first output time, then the signal
        if line.startswith("t = "):
            break
    time.sleep(0.05)
    child.send_signal(number)
    return finish(child, 120)


def uninterrupted(tmp_path: Path, name: str) -> Path:
    """The run that is never stopped, into whole/out (relative paths, so that
    the summaries name the same checkpoint path)."""
    folder = tmp_path / "whole"
    folder.mkdir()
    done = run_command(front(name) + [str(PAPER), "--out", "out"] + sets(SETTINGS), cwd=folder)
    assert done.returncode == 0, done.stderr
    return folder / "out"


def assert_same_record(stopped: Path, whole: Path) -> None:
    for name in RECORD:
        assert (stopped / name).read_bytes() == (whole / name).read_bytes(), name
    a = json.loads((stopped / "summary.json").read_text())
    b = json.loads((whole / "summary.json").read_text())
    assert a.keys() == b.keys()
    for key in a.keys() - TIMINGS:
        assert a[key] == b[key], key
    assert not list(stopped.glob("*.part")) and not list(stopped.glob("*.part.png"))


@pytest.mark.parametrize("name", ["fortran", pytest.param("python", marks=pytest.mark.slow)])
@pytest.mark.parametrize(("number", "status"), [(signal.SIGTERM, 143), (signal.SIGINT, 130),
                                                (signal.SIGHUP, 129)])
def test_a_signal_stops_the_run_with_its_files(tmp_path, name, number, status):
    child = start(front(name) + [str(PAPER), "--out", "out"] + sets(SETTINGS), tmp_path)
    _, stderr = stop_after_first_snapshot(child, number)
    assert child.returncode == status, stderr
    lines = stderr.strip().splitlines()
    signame = signal.Signals(number).name
    assert len(lines) == 1 and f"interrupted by {signame} at t = " in lines[0], stderr
    assert "continue with --restart out/checkpoint.sphc" in lines[0]
    out = tmp_path / "out"
    summary = json.loads((out / "summary.json").read_text())
    assert summary["outcome"] == "interrupted" and summary["signal"] == signame
    assert (out / "checkpoint.sphc").exists() and (out / "profiles.csv").exists()
    assert not list(out.glob("*.part")) and not list(out.glob("*.part.png"))


@pytest.mark.slow
@pytest.mark.parametrize("delay", [0.0, 0.013, 0.029, 0.047, 0.071])
def test_every_snapshot_the_summary_holds_was_printed(tmp_path, delay):
    """A stop between the core's snapshot and its line on the console must
    not leave a snapshot in summary.json that the console never showed:
    the signal is taken once the reply in hand is recorded. Snapshots every
    20 steps (a few ms apart) and stops at delays spread over that window."""
    settings = ["nx=20", "ny=40", "reduction=none", "dt=2e-5", "t_end=0.2",
                "output_times=", "output_interval=4e-4", "write_vtk=.false."]
    child = start(front("python") + [str(PAPER), "--out", "out"] + sets(settings), tmp_path)
    printed = 0
    for line in child.stdout:
        if line.startswith("t = "):
            printed += 1
            if printed == 3:
                break
    time.sleep(delay)
    child.send_signal(signal.SIGINT)
    stdout, stderr = finish(child, 120)
    assert child.returncode == 130, stderr
    printed += sum(line.startswith("t = ") for line in stdout.splitlines())
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert len(summary["snapshots"]) == printed, (len(summary["snapshots"]), printed)


@pytest.mark.parametrize(("stopper", "resumer"), [
    ("fortran", "fortran"),
    pytest.param("python", "python", marks=pytest.mark.slow),
    pytest.param("python", "fortran", marks=pytest.mark.slow)])
def test_the_printed_restart_continues_the_record_byte_for_byte(tmp_path, stopper, resumer):
    whole = uninterrupted(tmp_path, resumer)   # the summary names the front end
    child = start(front(stopper) + [str(PAPER), "--out", "out"] + sets(SETTINGS), tmp_path)
    _, stderr = stop_after_first_snapshot(child, signal.SIGTERM)
    assert child.returncode == 143, stderr
    # The hint as printed: --restart and the checkpoint, no case, no --set.
    hint = stderr.split("continue with ")[1].split()
    assert hint == ["--restart", "out/checkpoint.sphc"], stderr
    done = run_command(front(resumer) + hint, cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    assert_same_record(tmp_path / "out", whole)
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert summary["restarted_from"]["checkpoint"] == "out/checkpoint.sphc"
    step = summary["restarted_from"]["step"]
    assert 0 < step < STEPS
    # The speed of the restart counts its own steps only.
    n_stepped = summary["derived"]["n_stepped"]
    assert summary["particle_steps_per_second"] == pytest.approx(
        (STEPS - step) * n_stepped / summary["wall_seconds"], rel=1e-9)


@pytest.mark.slow
def test_a_restart_into_another_folder_copies_the_earlier_record(tmp_path):
    whole = uninterrupted(tmp_path, "fortran")
    child = start(front("fortran") + [str(PAPER), "--out", "first"] + sets(SETTINGS), tmp_path)
    stop_after_first_snapshot(child, signal.SIGINT)
    assert child.returncode == 130
    done = run_command(front("python") + ["--restart", "first/checkpoint.sphc", "--out", "out"],
                       cwd=tmp_path)
    assert done.returncode == 0, done.stderr
    for name in RECORD:
        assert (tmp_path / "out" / name).read_bytes() == (whole / name).read_bytes(), name
    for figure in ("profiles.png", "errors.png", "history.png", "particles.png"):
        assert (tmp_path / "out" / figure).exists()
    # Whole record: every output time in the summary and in the error figure's data.
    result = sphchannel.load_output(tmp_path / "out")
    assert [e["t_output"] for e in result.measures] == [0.002, 0.01, 0.2]
    assert len(result.snapshots) == 3


def test_a_restart_says_when_the_earlier_record_is_missing(tmp_path):
    child = start(front("fortran") + [str(PAPER), "--out", "first"] + sets(SETTINGS), tmp_path)
    stop_after_first_snapshot(child, signal.SIGTERM)
    moved = tmp_path / "elsewhere"
    moved.mkdir()
    (tmp_path / "first" / "checkpoint.sphc").rename(moved / "checkpoint.sphc")
    done = run_command(front("fortran") + ["--restart", str(moved / "checkpoint.sphc"),
                                           "--out", str(tmp_path / "out")])
    assert done.returncode == 0, done.stderr
    summary = json.loads((tmp_path / "out" / "summary.json").read_text())
    assert any("are not all in" in w and "this record starts at the restart" in w
               for w in summary["warnings"]), summary["warnings"]
    assert "are not all in" in done.stderr
    # The summary still holds every snapshot (the checkpoint carries them);
    # profiles.csv starts at the restart.
    assert [s["t_output"] for s in summary["snapshots"]] == [0.002, 0.01, 0.2]
    with open(tmp_path / "out" / "profiles.csv") as stream:
        times = {row["t"] for row in csv.DictReader(stream)}
    assert min(float(t) for t in times) > 0.002


def test_a_restart_may_change_only_what_the_table_allows(tmp_path):
    first = tmp_path / "first"
    assert run_command(front("fortran") + [str(PAPER), "--out", str(first)] + sets(
        SETTINGS[:-2] + ["t_end=0.004", "output_times=0.004"])).returncode == 0
    refused = run_command(front("python") + ["--restart", str(first / "checkpoint.sphc"),
                                             "--set", "nu=2e-6"])
    assert refused.returncode == 2
    assert "setting nu = 2e-06 differs from the checkpoint's 1e-06" in refused.stderr
    assert "a restart may change only t_end, " in refused.stderr
    assert refused.stdout == ""          # refused before the case's report
    again = run_command(front("fortran") + ["--restart", str(first / "checkpoint.sphc"),
                                            "--set", "nu=2e-6"])
    assert again.returncode == 2 and again.stdout == "", again.stdout
    longer = run_command(front("fortran") + ["--restart", str(first / "checkpoint.sphc"),
                                             "--set", "t_end=0.006",
                                             "--set", "output_times=0.004, 0.006"])
    assert longer.returncode == 0, longer.stderr
    summary = json.loads((first / "summary.json").read_text())
    assert [s["t_output"] for s in summary["snapshots"]] == [0.004, 0.006]
    assert "wall time" in longer.stdout and " from step 200," in longer.stdout


@pytest.mark.slow
def test_a_restart_at_its_end_takes_no_step_and_reports_no_speed(tmp_path):
    first = tmp_path / "first"
    settings = SETTINGS[:-2] + ["t_end=0.002", "output_times=0.002"]
    assert run_command(front("fortran") + [str(PAPER), "--out", str(first)]
                       + sets(settings)).returncode == 0
    again = run_command(front("python") + ["--restart", str(first / "checkpoint.sphc")])
    assert again.returncode == 0, again.stderr
    assert "0 steps from step 100" in again.stdout and "particle-steps/s" not in again.stdout
    assert json.loads((first / "summary.json").read_text())["particle_steps_per_second"] == 0


def limit_file_size(limit: int):
    def set_limit() -> None:
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
    return set_limit


@pytest.mark.parametrize("name", ["fortran", "python"])
def test_a_file_size_limit_is_one_line_and_exit_2(tmp_path, name):
    child = start(front(name) + [str(PAPER), "--out", "out"] + sets(SETTINGS), tmp_path,
                  preexec_fn=limit_file_size(200_000))
    _, stderr = finish(child, 120)
    assert child.returncode == 2, stderr
    lines = stderr.strip().splitlines()
    assert len(lines) == 1 and "cannot be written" in lines[0], stderr
    assert "File too large" in lines[0] or "file size limit" in lines[0], stderr
    assert not list((tmp_path / "out").glob("*.part")), list((tmp_path / "out").iterdir())


@pytest.mark.slow
def test_the_next_run_removes_stale_part_files_and_figures(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    stale = ["profiles.csv.part", "summary.json.part", "checkpoint.sphc.part",
             "particles.pvd.part", "particles_0000.vtu", "particles_0001.vtu",
             "particles_0002.vtu.part", "history.png", "particles.png", "history.part.png",
             "forces.png", "forces.csv.part"]
    for name in stale:
        (out / name).write_text("stale")
    settings = ["nx=4", "ny=8", "t_end=0.01", "output_times=0.01", "write_vtk=.false."]
    done = run_command(front("python") + [str(PAPER), "--out", str(out)] + sets(settings))
    assert done.returncode == 0, done.stderr
    left = {p.name for p in out.iterdir()}
    assert not left & set(stale), left & set(stale)   # one output time: no history.png
    assert left == {"summary.json", "profiles.csv", "forces.csv", "checkpoint.sphc",
                    "profiles.png", "errors.png"}


def test_the_core_removes_every_figure_python_draws():
    """A run removes the figures an earlier run of its folder drew: the
    core's list (figure_names) must be the one plots.py draws from."""
    source = (ROOT / "fortran" / "run" / "sph_run_files.f90").read_text()
    declared = re.search(r"figure_names\(\d+\) = \[character\(len=\d+\) :: (.*?)\]",
                         source, flags=re.DOTALL).group(1)
    names = set(re.findall(r"'(\w+)'", declared))
    assert {f"{name}.png" for name in names} == set(plots.FIGURES)


#: The points of the sweeps below: the paper case on a 20 x 40 full lattice,
#: one point at a time.
POINT = """case = "{case}"
workers = 1
[set]
nx = 20
ny = 40
reduction = "none"
dt = 2e-5
"""

#: Four points of 10000 steps (about 0.8 s each on one core): the stop must
#: find the second one running (at 1500 steps it had sometimes finished).
SWEEP = POINT + """t_end = 0.2
output_times = [0.002, 0.2]
[grid]
nu = [1.0e-6, 1.1e-6, 1.2e-6, 1.3e-6]
"""


@pytest.mark.slow
def test_one_ctrl_c_stops_a_sweep_and_the_rerun_continues_it(tmp_path):
    sweep_file = tmp_path / "stop.toml"
    sweep_file.write_text(SWEEP.format(case=PAPER))
    args = [sys.executable, "-m", "sphchannel", "sweep", str(sweep_file), "--quiet"]
    whole = run_command(args + ["--out", str(tmp_path / "whole")])
    assert whole.returncode == 0, whole.stderr
    # A terminal's Ctrl-C: SIGINT to the whole process group, once the
    # second point has run a while.
    child = start(args + ["--out", str(tmp_path / "stopped")], tmp_path,
                  start_new_session=True)
    points = tmp_path / "stopped" / "points"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline:
        summaries = list(points.glob("*/summary.json")) if points.exists() else []
        if len(summaries) == 1 and list(points.glob("*/profiles.csv.part")):
            break
        time.sleep(0.02)
    time.sleep(0.1)
    sent = time.monotonic()
    os.killpg(child.pid, signal.SIGINT)
    _, stderr = finish(child, 60)
    assert time.monotonic() - sent < 2.0
    assert child.returncode == 130, stderr
    assert len(stderr.strip().splitlines()) == 1 and "interrupted by SIGINT" in stderr, stderr
    with open(tmp_path / "stopped" / "sweep.csv") as stream:
        rows = list(csv.DictReader(stream))
    assert [r["outcome"] for r in rows] == ["completed", "interrupted"], rows
    again = run_command(args + ["--out", str(tmp_path / "stopped")])
    assert again.returncode == 0, again.stderr
    with open(tmp_path / "stopped" / "sweep.csv") as stream:
        stopped = list(csv.DictReader(stream))
    with open(tmp_path / "whole" / "sweep.csv") as stream:
        reference = list(csv.DictReader(stream))
    timing = {"wall_seconds", "particle_steps_per_second"}
    assert [{k: v for k, v in r.items() if k not in timing} for r in stopped] == \
        [{k: v for k, v in r.items() if k not in timing} for r in reference]
    for row in reference:
        a = tmp_path / "stopped" / "points" / row["id"]
        b = tmp_path / "whole" / "points" / row["id"]
        assert (a / "profiles.csv").read_bytes() == (b / "profiles.csv").read_bytes()
    resumed = json.loads((tmp_path / "stopped" / "points" / rows[1]["id"] /
                          "summary.json").read_text())
    assert resumed["restarted_from"] is not None


#: One point of 30000 steps (about 2.4 s on one quiet core), long enough to
#: be stopped while it runs: a point of 10000 steps finished in 0.8 s, before
#: the parent watch (PARENT_POLL_SECONDS) saw its sweep killed.
ONE_POINT_STEPS = 30000
ONE_POINT = POINT + """t_end = 0.6
output_times = [0.002, 0.01, 0.6]
write_vtk = false
"""


def running_point(folder: Path, child: subprocess.Popen) -> Path:
    """The folder of the sweep's point once its run is under way."""
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and child.poll() is None:
        running = list(folder.glob("points/*/profiles.csv.part"))
        if running:
            return running[0].parent
        time.sleep(0.02)
    raise AssertionError(f"the point did not start: {finish(child, 60)}")


def wait_for_summary(point: Path, seconds: float) -> dict:
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        with_summary = (point / "summary.json").exists() and not list(point.glob("*.part"))
        if with_summary:
            return json.loads((point / "summary.json").read_text())
        time.sleep(0.05)
    raise AssertionError(f"no summary in {point} after {seconds} s: {list(point.iterdir())}")


def test_a_point_whose_sweep_is_killed_stops_with_its_checkpoint(tmp_path):
    """SIGKILL to a script running a sweep (nothing can catch it): its point
    sees its parent gone, stops as on SIGTERM, and the sweep run again
    continues it from the checkpoint."""
    sweep_file = tmp_path / "one.toml"
    sweep_file.write_text(ONE_POINT.format(case=PAPER))
    script = ("import sys, sphchannel\n"
              "sphchannel.sweep(sys.argv[1], out=sys.argv[2], quiet=True)\n")
    child = start([sys.executable, "-c", script, str(sweep_file), str(tmp_path / "out")],
                  tmp_path, start_new_session=True)
    point = running_point(tmp_path / "out", child)
    child.kill()
    finish(child, 60)
    summary = wait_for_summary(point, 10)
    assert summary["outcome"] == "interrupted" and summary["signal"] == "SIGTERM", summary
    assert (point / "checkpoint.sphc").exists()
    again = run_command([sys.executable, "-m", "sphchannel", "sweep", str(sweep_file),
                         "--quiet", "--out", str(tmp_path / "out")])
    assert again.returncode == 0, again.stderr
    resumed = json.loads((point / "summary.json").read_text())
    assert resumed["outcome"] == "completed" and resumed["restarted_from"] is not None
    assert resumed["steps"] == ONE_POINT_STEPS


def test_a_sweep_started_with_ctrl_c_ignored_still_stops_its_points(tmp_path):
    """A sweep started in the background of a shell script inherits SIGINT
    ignored; SIGTERM to it must still stop its running point (the sweep
    stops points with SIGINT), not wait for the point to finish."""
    sweep_file = tmp_path / "one.toml"
    sweep_file.write_text(ONE_POINT.format(case=PAPER))
    child = start([sys.executable, "-m", "sphchannel", "sweep", str(sweep_file), "--quiet",
                   "--out", str(tmp_path / "out")], tmp_path, start_new_session=True,
                  preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_IGN))
    point = running_point(tmp_path / "out", child)
    child.send_signal(signal.SIGTERM)
    _, stderr = finish(child, 60)
    assert child.returncode == 143, stderr
    summary = json.loads((point / "summary.json").read_text())
    assert summary["outcome"] == "interrupted", summary
