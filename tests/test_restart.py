"""Checkpoint and restart: a run from rest to t2 and a run to t1 continued
to t2 give bit-identical particle data (every particle's x, y, u, v, rho, p,
compared as arrays), for both integrators, both wall rules, 1 and 2
threads, and across front ends (signals and the byte-for-byte record:
test_stops.py). Settings that may not change, and bad checkpoints, are
refused with one line."""

import json
import os
import struct
import subprocess
import sys

import numpy as np
import pytest
import sphchannel
from conftest import CASES, ROOT, fortran_executable, run_command
from sphchannel.case import load_restart_with_entries
from sphchannel.output import read_checkpoint

CASE = ROOT / "tests" / "reference" / "small_mixed.nml"   # t_end 0.012 s, 300 steps
PARTICLES = ("x", "y", "u", "v", "rho", "p")


def front(name):
    return ([fortran_executable()] if name == "fortran"
            else [sys.executable, "-m", "sphchannel", "run"])


def cli(name, out, *settings, restart=None, threads=2):
    args = front(name) + [str(CASE), "--out", str(out)]
    for entry in settings:
        args += ["--set", entry]
    if restart is not None:
        args += ["--restart", str(restart)]
    return run_command(args, threads=threads)


def assert_same_particles(a, b):
    assert a["step"] == b["step"]
    for name in PARTICLES + ("drho", "ax", "ay", "owner", "n_fluid"):
        np.testing.assert_array_equal(a[name], b[name], err_msg=name)


@pytest.mark.parametrize("integrator", ["euler", "kdk"])
@pytest.mark.parametrize("wall_rule", ["shepard", "mirror"])
@pytest.mark.parametrize("threads", [1, 2])
@pytest.mark.parametrize("reduction", ["auto", "none"])
def test_restart_continues_bit_for_bit(tmp_path, integrator, wall_rule, threads, reduction):
    options = [f"integrator={integrator}", f"wall_rule={wall_rule}", f"reduction={reduction}"]
    if reduction == "none":
        # The full lattice, with enough particles (1280) for two threads.
        options += ["nx=20", "ny=40", "dt=0"]
    done = cli("fortran", tmp_path / "whole", *options, "t_end=0.02", threads=threads)
    assert done.returncode == 0, done.stderr
    done = cli("fortran", tmp_path / "first", *options, "t_end=0.01", threads=threads)
    assert done.returncode == 0, done.stderr
    done = cli("fortran", tmp_path / "second", *options, "t_end=0.02", threads=threads,
               restart=tmp_path / "first" / "checkpoint.sphc")
    assert done.returncode == 0, done.stderr
    assert_same_particles(read_checkpoint(tmp_path / "whole" / "checkpoint.sphc"),
                          read_checkpoint(tmp_path / "second" / "checkpoint.sphc"))
    # The restarted run's profiles continue the record of the first: the
    # file of the run from rest, byte for byte.
    assert (tmp_path / "second" / "profiles.csv").read_bytes() == \
        (tmp_path / "whole" / "profiles.csv").read_bytes()
    summary = json.loads((tmp_path / "second" / "summary.json").read_text())
    first = tmp_path / "first" / "checkpoint.sphc"
    assert summary["restarted_from"] == {"checkpoint": str(first),
                                         "step": read_checkpoint(first)["step"]}


@pytest.mark.slow
@pytest.mark.parametrize(("writer", "reader"), [("python", "fortran"), ("fortran", "python")])
def test_a_checkpoint_of_one_front_end_restarts_in_the_other(tmp_path, writer, reader):
    assert cli("fortran", tmp_path / "whole", "t_end=0.02").returncode == 0
    assert cli(writer, tmp_path / "first", "t_end=0.01").returncode == 0
    done = cli(reader, tmp_path / "second", "t_end=0.02",
               restart=tmp_path / "first" / "checkpoint.sphc")
    assert done.returncode == 0, done.stderr
    assert_same_particles(read_checkpoint(tmp_path / "whole" / "checkpoint.sphc"),
                          read_checkpoint(tmp_path / "second" / "checkpoint.sphc"))


def test_periodic_checkpoints_restart_bit_for_bit_through_the_api(tmp_path):
    whole = sphchannel.run(sphchannel.load_case(CASE, t_end=0.02))
    case = sphchannel.load_case(CASE, t_end=0.02, checkpoint_interval=0.005)
    path = tmp_path / "run" / "checkpoint.sphc"
    kept = {}

    def keep(step, n_steps, result):
        # Each periodic checkpoint replaces the last: keep a copy of each.
        if path.exists():
            data = path.read_bytes()
            kept.setdefault(read_checkpoint(path)["step"], data)

    sphchannel.run(case, out=tmp_path / "run", progress=keep, chunk_seconds=1e-5)
    assert sorted(kept)[:3] == [125, 250, 375]     # every 0.005 s of 4e-5 s steps
    middle = tmp_path / "at_250.sphc"
    middle.write_bytes(kept[250])
    again = sphchannel.run(case, restart=middle)
    assert [s.step for s in again.snapshots] == [500]   # snapshots at 100, 200 came before
    for name in PARTICLES:
        np.testing.assert_array_equal(getattr(again.snapshots[-1], name),
                                      getattr(whole.snapshots[-1], name))


def test_the_case_of_a_checkpoint_runs_on_from_it(tmp_path):
    """sphchannel.run(load_restart(FILE)) continues the checkpoint's run (it
    once ran from rest, silently): the steps start at the checkpoint's and
    the end state is the uninterrupted run's, bit for bit."""
    whole = sphchannel.run(sphchannel.load_case(CASE, t_end=0.02))
    sphchannel.run(sphchannel.load_case(CASE, t_end=0.01), out=tmp_path / "first")
    path = tmp_path / "first" / "checkpoint.sphc"
    case = sphchannel.load_restart(path, t_end=0.02)
    assert case.checkpoint == str(path)
    assert case.replace(output_times=[0.02]).checkpoint == str(path)
    again = sphchannel.run(case)
    assert again.start_step == read_checkpoint(path)["step"] == 250
    assert again.restarted_from == path
    for name in PARTICLES:
        np.testing.assert_array_equal(getattr(again.snapshots[-1], name),
                                      getattr(whole.snapshots[-1], name))


def test_an_interrupt_through_the_api_resumes_bit_for_bit(tmp_path):
    case = sphchannel.load_case(CASE, t_end=0.02)
    whole = sphchannel.run(case)

    def interrupt(step, n_steps, result):
        if step >= 220:
            raise KeyboardInterrupt

    with pytest.raises(sphchannel.RunInterrupted) as caught:
        sphchannel.run(case, out=tmp_path, progress=interrupt, chunk_seconds=1e-5)
    assert caught.value.checkpoint == tmp_path / "checkpoint.sphc"
    step = read_checkpoint(caught.value.checkpoint)["step"]
    assert 220 <= step < 500
    assert json.loads((tmp_path / "summary.json").read_text())["outcome"] == "interrupted"
    again = sphchannel.run(case, restart=caught.value.checkpoint)
    for name in PARTICLES:
        np.testing.assert_array_equal(getattr(again.snapshots[-1], name),
                                      getattr(whole.snapshots[-1], name))


def test_chunking_changes_no_number():
    case = sphchannel.load_case(CASE)
    whole = sphchannel.run(case, chunk_seconds=0.0)
    chunked = sphchannel.run(case, chunk_seconds=1e-6)
    for a, b in zip(whole.snapshots, chunked.snapshots, strict=True):
        for name in PARTICLES:
            np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    assert whole.measures == chunked.measures


@pytest.fixture(scope="module")
def checkpoint(tmp_path_factory):
    out = tmp_path_factory.mktemp("checkpoint")
    assert cli("fortran", out, "t_end=0.008").returncode == 0
    return out / "checkpoint.sphc"


@pytest.mark.parametrize("setting", ["t_end=0.02", "output_interval=0.002",
                                     "output_times=0.01", "write_profiles=.false.",
                                     "write_vtk=.false.", "checkpoint_interval=0.004",
                                     "steady_tol=1e-9", "max_density_deviation=0.05",
                                     "max_speed_factor=80", "check_interval=5"])
def test_settings_a_restart_may_change(tmp_path, checkpoint, setting):
    done = cli("fortran", tmp_path, "t_end=0.02", setting, restart=checkpoint)
    assert done.returncode == 0, done.stderr


@pytest.mark.parametrize("name", ["python", "fortran"])
@pytest.mark.parametrize(("setting", "now", "then"), [
    ("nu=2e-6", "2e-06", "1e-06"), ("integrator=kdk", "'kdk'", "'euler'"),
    ("body_force=2e-3", "0.002", "0.001"), ("dt=2e-5", "2e-05", "4e-05")])
def test_other_settings_are_refused_naming_both_values(tmp_path, checkpoint, name, setting,
                                                       now, then):
    done = cli(name, tmp_path / "out", "t_end=0.02", setting, restart=checkpoint)
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1, done.stderr
    key = setting.split("=")[0]
    assert f"setting {key} = {now} differs from the checkpoint's {then}" in lines[0]
    assert not (tmp_path / "out").exists()
    case = load_restart_with_entries(checkpoint, ["t_end=0.02", setting])
    with pytest.raises(sphchannel.CaseError) as error:
        sphchannel.run(case)
    assert (error.value.kind, error.value.setting) == ("restart", key)


def test_a_restart_before_the_checkpoint_time_is_refused(tmp_path, checkpoint):
    done = cli("fortran", tmp_path, "t_end=0.004", restart=checkpoint)
    assert done.returncode == 2 and "t_end = 0.004" in done.stderr
    assert "checkpoint's time 0.008" in done.stderr
    with pytest.raises(sphchannel.CaseError) as error:
        sphchannel.run(sphchannel.load_restart(checkpoint, t_end=0.004))
    assert (error.value.kind, error.value.setting) == ("restart", "t_end")


def damaged(tmp_path, checkpoint, how):
    raw = bytearray(checkpoint.read_bytes())
    if how == "truncated":
        raw = raw[: len(raw) // 2]
    elif how == "corrupted":
        raw[len(raw) // 2] ^= 0x40
    elif how == "foreign":
        raw = bytearray(b"PK\x03\x04 not a checkpoint at all" * 10)
    elif how == "future version":
        raw[8:12] = struct.pack("<i", 99)
    elif how == "empty":
        raw = bytearray()
    path = tmp_path / f"{how.replace(' ', '_')}.sphc"
    if how != "missing":
        path.write_bytes(bytes(raw))
    return path


@pytest.mark.parametrize("name", ["python", "fortran"])
@pytest.mark.parametrize(("how", "kind", "words"), [
    ("truncated", "restart", "truncated"), ("corrupted", "restart", "corrupted"),
    ("foreign", "restart", "not a sphchannel checkpoint"),
    ("future version", "restart", "format version 99"),
    ("empty", "restart", "not a sphchannel checkpoint"), ("missing", "file", "cannot be read")])
def test_bad_checkpoints_are_refused_with_one_line(tmp_path, checkpoint, name, how, kind,
                                                   words):
    path = damaged(tmp_path, checkpoint, how)
    done = cli(name, tmp_path / "out", "t_end=0.02", restart=path)
    assert done.returncode == 2, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and words in lines[0] and str(path) in lines[0], done.stderr
    assert "Traceback" not in done.stderr and not (tmp_path / "out").exists()
    with pytest.raises(sphchannel.CaseError) as error:
        sphchannel.run(sphchannel.load_case(CASE, t_end=0.02), restart=path)
    assert error.value.kind == kind and str(error.value) in done.stderr


@pytest.mark.slow
def test_progress_bar_only_on_a_terminal_and_quiet_prints_nothing(tmp_path):
    import pty

    paper = CASES / "poiseuille_re0.1.nml"
    args = front("python") + [str(paper), "--set", "nx=20", "--set", "ny=40", "--set",
                              "t_end=0.3", "--set", "dt=4e-5", "--out", str(tmp_path)]
    plain = run_command(args)
    assert plain.returncode == 0 and "\r" not in plain.stderr and "%" not in plain.stderr
    assert any(line.startswith("t = ") for line in plain.stdout.splitlines())
    quiet = run_command(args + ["--quiet"])
    assert quiet.returncode == 0 and quiet.stdout == "" and quiet.stderr == ""
    leader, follower = pty.openpty()
    child = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=follower,
                             env=dict(os.environ, OMP_NUM_THREADS="2"))
    os.close(follower)
    seen = b""
    while True:
        try:
            chunk = os.read(leader, 4096)
        except OSError:
            break
        if not chunk:
            break
        seen += chunk
    child.wait(timeout=120)
    assert child.returncode == 0
    assert b"\r" in seen and b"%" in seen and b"t = " in seen, seen[-500:]
