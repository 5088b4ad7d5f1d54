"""Sweeps: tiny points (10 x 20 particles, a few dozen steps) on the local
pool, on a Dask LocalCluster and on a scheduler and workers started as
processes of their own; the same numbers, to the bit, as a run alone;
resuming; invalid and unstable points."""

from __future__ import annotations

import csv
import json
import shutil
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest
import sphchannel
from conftest import CASES, run_command
from sphchannel.sweep import point_id

TINY = f"""\
case = "{CASES / 'poiseuille_re0.1.nml'}"
workers = 2
[set]
nx = 10
ny = 20
t_end = 0.004
output_times = [0.002, 0.004]
dt = 0.0
write_vtk = false
[grid]
kernel = ["quintic", "wendland"]
h_factor = [1.0, 1.3]
[quick]
t_end = 0.002
output_times = [0.002]
"""


def write(folder: Path, text: str, name: str = "tiny.toml") -> Path:
    path = folder / name
    path.write_text(text)
    return path


def sphchannel_command() -> str:
    return str(Path(sys.executable).parent / "sphchannel")


def read_csv(path: Path) -> list[dict]:
    with open(path, newline="") as stream:
        return list(csv.DictReader(stream))


@pytest.fixture(scope="module")
def local(tmp_path_factory):
    folder = tmp_path_factory.mktemp("local")
    result = sphchannel.sweep(write(folder, TINY), out=folder / "out", workers=2)
    return folder, result


def test_a_grid_runs_every_point_and_writes_the_results(local):
    folder, result = local
    assert len(result.rows) == 4
    assert {(r["kernel"], r["h_factor"]) for r in result.rows} == {
        (k, h) for k in ("quintic", "wendland") for h in (1.0, 1.3)}
    assert all(r["outcome"] == "completed" for r in result.rows)
    rows = read_csv(folder / "out" / "sweep.csv")
    assert list(rows[0])[:3] == ["id", "kernel", "h_factor"]
    for column in ("outcome", "message", "steps", "wall_seconds", "particle_steps_per_second",
                   "l2_max", "linf_max", "l2_final", "linf_final", "l2_at_0.002",
                   "linf_at_0.004"):
        assert column in rows[0]
    document = json.loads((folder / "out" / "sweep.json").read_text())
    assert document["sweep_text"] == TINY and document["machine"]["version"]
    assert (folder / "out" / "pareto.png").stat().st_size > 10_000
    for row in result.rows:
        summary = json.loads((folder / "out" / "points" / row["id"] / "summary.json").read_text())
        assert summary["settings"]["kernel"] == row["kernel"] == row["kernel_used"]
        assert row["h_factor_used"] == row["h_factor"]
        assert row["l2_final"] == summary["snapshots"][-1]["l2"] > 0


def test_the_rows_say_what_auto_chose(tmp_path):
    """kernel = 'auto' and h_factor = 0 leave the kernel to the core: the
    quintic at 1.1 dx at Re 0.1, the Wendland C2 at 2 dx at Re 100 (above
    Re 30). sweep.csv says which, beside the settings' 'auto'."""
    text = TINY.replace('[grid]\nkernel = ["quintic", "wendland"]\nh_factor = [1.0, 1.3]',
                        'kernel = "auto"\nh_factor = 0.0\n[grid]\nbody_force = [0.0008, 0.8]')
    result = sphchannel.sweep(write(tmp_path, text), out=tmp_path / "out", workers=1,
                              quick=True)
    chosen = {r["body_force"]: (r["kernel_used"], r["h_factor_used"]) for r in result.rows}
    assert chosen == {0.0008: ("quintic", 1.1), 0.8: ("wendland", 2.0)}
    rows = read_csv(tmp_path / "out" / "sweep.csv")      # kernel is set, not swept: no column
    assert {(r["body_force"], r["kernel_used"], r["h_factor_used"]) for r in rows} == {
        ("0.0008", "quintic", "1.1"), ("0.8", "wendland", "2.0")}
    assert {r["columns"] for r in rows} == {"1", "10"}


def test_a_point_gives_the_numbers_of_a_run_alone(local, tmp_path):
    folder, result = local
    row = result.rows[0]
    case = sphchannel.load_case(CASES / "poiseuille_re0.1.nml", nx=10, ny=20, t_end=0.004,
                                output_times=[0.002, 0.004], dt=0.0, write_vtk=False,
                                kernel=row["kernel"], h_factor=row["h_factor"])
    assert point_id(case) == row["id"]
    sphchannel.run(case, out=tmp_path / "alone")
    assert (tmp_path / "alone" / "profiles.csv").read_bytes() == (
        folder / "out" / "points" / row["id"] / "profiles.csv").read_bytes()


def test_a_sweep_started_again_runs_only_what_is_missing(local, tmp_path):
    folder, result = local
    out = tmp_path / "again"
    shutil.copytree(folder / "out", out)
    gone = result.rows[1]["id"]
    shutil.rmtree(out / "points" / gone)
    # An interrupted point is run again too.
    interrupted = result.rows[2]["id"]
    summary_path = out / "points" / interrupted / "summary.json"
    summary = json.loads(summary_path.read_text())
    summary_path.write_text(json.dumps(summary | {"outcome": "interrupted"}))
    kept = {r["id"]: (out / "points" / r["id"] / "summary.json").stat().st_mtime_ns
            for r in result.rows if r["id"] not in (gone, interrupted)}
    again = sphchannel.sweep(folder / "tiny.toml", out=out, workers=2)
    assert [r["id"] for r in again.rows] == [r["id"] for r in result.rows]
    for kept_id, mtime in kept.items():
        assert (out / "points" / kept_id / "summary.json").stat().st_mtime_ns == mtime
    assert json.loads(summary_path.read_text())["outcome"] == "completed"
    assert (out / "points" / gone / "summary.json").exists()
    assert [r["l2_final"] for r in again.rows] == [r["l2_final"] for r in result.rows]


@pytest.mark.slow
def test_invalid_points_stop_the_sweep_unless_skipped_and_unstable_ones_are_results(tmp_path):
    text = TINY.split("[grid]")[0] + """\
[[points]]
h_factor = 1.1
[[points]]
nx = 7             # dx along x no longer equals dx across: the core refuses it
[[points]]
dt = 2e-3          # 5.3 times the viscous limit: blows up at step 40
t_end = 0.2
output_times = [0.2]
allow_unstable = true
"""
    path = write(tmp_path, text, "mixed.toml")
    done = run_command([sphchannel_command(), "sweep", str(path), "--out", str(tmp_path / "o")])
    assert done.returncode == 2
    assert "nx = 7" in done.stderr and "--skip-invalid" in done.stderr
    assert len(done.stderr.strip().splitlines()) == 1 and "Traceback" not in done.stderr
    assert not (tmp_path / "o" / "sweep.csv").exists()
    done = run_command([sphchannel_command(), "sweep", str(path), "--out", str(tmp_path / "o"),
                        "--skip-invalid"])
    assert done.returncode == 0, done.stderr
    assert "skipped invalid point {'nx': 7}" in done.stderr
    rows = read_csv(tmp_path / "o" / "sweep.csv")
    assert [r["outcome"] for r in rows] == ["completed", "unstable"]
    assert "unstable run" in rows[1]["message"] and rows[1]["dt"] == "0.002"


def test_a_resolution_axis_keeps_the_particles_square(tmp_path):
    text = TINY.split("[grid]")[0].replace("nx = 10\nny = 20\n", "") \
        + "[grid]\nresolution = [0.25, 0.5]\n"
    plan = sphchannel.load_sweep(write(tmp_path, text, "res.toml"))
    assert [(p.case.nx, p.case.ny) for p in plan.points] == [(10, 20), (20, 40)]
    bad = sphchannel.load_sweep(write(tmp_path, text.replace("0.25, 0.5", "0.33"), "bad.toml"))
    assert not bad.points and "nx = 40 x 0.33" in bad.invalid[0][1]


def test_a_label_names_a_point_and_is_not_a_setting(tmp_path):
    text = TINY.split("[grid]")[0] + """\
[[points]]
label = "narrow"
h_factor = 1.0
[[points]]
label = "wide"
h_factor = 1.3
"""
    plan = sphchannel.load_sweep(write(tmp_path, text, "labels.toml"))
    assert [(p.swept["label"], p.case.settings["h_factor"]) for p in plan.points] \
        == [("narrow", 1.0), ("wide", 1.3)]
    assert "label" in plan.columns and "label" not in plan.points[0].case.text
    renamed = sphchannel.load_sweep(write(tmp_path, text.replace("wide", "broad"), "b.toml"))
    assert renamed.points[1].id == plan.points[1].id   # the id is the settings' alone


def test_quick_overrides_win(tmp_path):
    plan = sphchannel.load_sweep(write(tmp_path, TINY), quick=True)
    assert {p.case.t_end for p in plan.points} == {0.002}


def test_bad_sweep_files_are_refused_in_one_line(tmp_path):
    for text, expected in (("case = 'x.nml'\nwrokers = 2\n", "key wrokers"),
                           ("case = \n", "not valid TOML"),
                           ("[grid]\nnx = 3\n", "grid.nx = 3"),
                           ("workers = 0\ncase = 'a'\n", "workers = 0")):
        path = write(tmp_path, text, "bad.toml")
        done = run_command([sphchannel_command(), "sweep", str(path)], cwd=tmp_path)
        assert done.returncode == 2 and expected in done.stderr, done.stderr
        assert len(done.stderr.strip().splitlines()) == 1


@pytest.fixture(scope="module")
def dask_distributed():
    # The dask extra (scripts/setup.sh installs it for the tests).
    return pytest.importorskip("dask.distributed")


def same_numbers(result, local_result, local_folder: Path, out: Path) -> None:
    assert [r["id"] for r in result.rows] == [r["id"] for r in local_result.rows]
    for row, local_row in zip(result.rows, local_result.rows):
        assert row["outcome"] == "completed"
        assert row["l2_final"] == local_row["l2_final"]
        assert (out / "points" / row["id"] / "profiles.csv").read_bytes() == (
            local_folder / "out" / "points" / row["id"] / "profiles.csv").read_bytes()


@pytest.mark.slow
def test_on_a_dask_local_cluster_the_numbers_are_the_same(local, tmp_path, dask_distributed):
    folder, result = local
    cluster = dask_distributed.LocalCluster(n_workers=2, threads_per_worker=1,
                                            host="127.0.0.1", dashboard_address=None,
                                            processes=True)
    try:
        on_dask = sphchannel.sweep(folder / "tiny.toml", out=tmp_path / "dask",
                                   scheduler=cluster.scheduler_address)
    finally:
        cluster.close()
    same_numbers(on_dask, result, folder, tmp_path / "dask")


def free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


@pytest.mark.slow
def test_through_a_scheduler_and_workers_of_their_own(local, tmp_path, dask_distributed):
    folder, result = local
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    dask = str(Path(sys.executable).parent / "dask")
    scheduler = subprocess.Popen([dask, "scheduler", "--host", "127.0.0.1", "--port",
                                  str(port), "--no-dashboard"], stdout=subprocess.DEVNULL,
                                 stderr=subprocess.DEVNULL)
    workers = subprocess.Popen([dask, "worker", address, "--nworkers", "2", "--nthreads", "1",
                                "--no-dashboard"], stdout=subprocess.DEVNULL,
                               stderr=subprocess.DEVNULL)
    try:
        client = dask_distributed.Client(address, timeout="30s")
        client.wait_for_workers(2, timeout=60)
        client.close()
        done = run_command([sphchannel_command(), "sweep", str(folder / "tiny.toml"), "--out",
                            str(tmp_path / "remote"), "--scheduler", address])
        assert done.returncode == 0, done.stderr
        assert "4 points: 4 completed" in done.stdout
        on_dask = sphchannel.sweep(folder / "tiny.toml", out=tmp_path / "remote",
                                   scheduler=address)  # all four found done: none rerun
        same_numbers(on_dask, result, folder, tmp_path / "remote")
    finally:
        for process in (workers, scheduler):
            process.terminate()
        for process in (workers, scheduler):
            try:
                process.wait(timeout=20)
            except subprocess.TimeoutExpired:
                process.kill()
        time.sleep(0.1)


@pytest.mark.slow
def test_an_unreachable_scheduler_is_one_line(local, tmp_path, dask_distributed):
    folder, _ = local
    done = run_command([sphchannel_command(), "sweep", str(folder / "tiny.toml"), "--out",
                        str(tmp_path / "x"), "--scheduler", f"tcp://127.0.0.1:{free_port()}",
                        "--force"])
    assert done.returncode == 2 and "cannot be reached" in done.stderr
    assert "Traceback" not in done.stderr
