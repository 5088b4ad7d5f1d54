"""Solids as objects: each body and wall owns its particles and takes its
own force; the particle counts belong to the run's state, and a run whose
fluid gains particles between its steps grows its scratch with them."""

import json

import numpy as np
import pytest
import sphchannel
from conftest import CASES
from sphchannel import _native
from sphchannel.output import read_checkpoint
from sphchannel.runner import _Run

CHANNEL = CASES / "cylinder_channel.nml"
#: 30 x 20 (dx = 5e-5 m), Stokes flow, short: a few hundred steps.
SMALL = {"nx": 30, "ny": 20, "t_end": 0.1, "output_times": [0.05, 0.1], "steady_tol": 0.0,
         "write_vtk": False, "write_profiles": False}


def mirrored_pair(**overrides):
    """Two cylinders of radius 3.8 dx, mirror images of each other about the
    channel's centre line, each 1.1 dx of fluid from its wall (within one
    kernel support of it: 3.3 dx)."""
    return sphchannel.load_case(CHANNEL, **(SMALL | {"body_x": [7.5e-4, 7.5e-4],
                                                     "body_y": [2.45e-4, 7.55e-4],
                                                     "body_radius": [1.9e-4, 1.9e-4]}
                                            | overrides))


def test_two_mirrored_bodies_near_the_walls_take_mirrored_forces():
    """The lattice, the walls and the bodies are mirror-symmetric about the
    centre line and so is the flow: the two drags equal, the lifts opposite,
    the walls' friction equal. Tolerance 1e-9 of the drag: the particles are
    summed in orders that differ, so the sums round differently (2e-15
    seen), far below it; a force taken by the wrong solid moves them by
    the force itself, far above."""
    result = sphchannel.run(mirrored_pair())
    assert [s["name"] for s in result.case.solids] == ["bottom wall", "top wall", "body 1",
                                                       "body 2"]
    for errors in result.measures:
        (drag_1, lift_1), (drag_2, lift_2) = errors["body_forces"]
        assert drag_1 > 0 and abs(lift_1) > 1e-6 * drag_1   # pulled toward its wall
        assert drag_2 == pytest.approx(drag_1, rel=1e-9)
        assert abs(lift_1 + lift_2) < 1e-9 * drag_1
        assert errors["wall_friction_top"] == pytest.approx(errors["wall_friction_bottom"],
                                                            rel=1e-9)


def test_a_body_across_the_x_boundary_between_walls_feels_what_it_feels_inside():
    """The channel's cylinder moved by half the period, its centre on x = 0
    so that it straddles the periodic boundary between the walls: the same
    flow, the pairs across the boundary taken to their nearest images.
    Tolerance 1e-12 of the drag: the lists' orders differ (1e-15 seen)."""
    inside = sphchannel.run(sphchannel.load_case(CHANNEL, **SMALL))
    across = sphchannel.run(sphchannel.load_case(CHANNEL, body_x=[0.0], **SMALL))
    for a, b in zip(inside.measures, across.measures, strict=True):
        drag = abs(a["body_forces"][0][0])
        np.testing.assert_allclose(b["body_forces"], a["body_forces"], rtol=0,
                                   atol=1e-12 * drag)
        for wall in ("wall_friction_bottom", "wall_friction_top"):
            assert b[wall] == pytest.approx(a[wall], rel=1e-12)


#: Fluid particles that enter: between lattice points, far from the body.
ENTERING = {"x": np.array([1.0e-4, 2.0e-4, 1.3e-3]), "y": np.array([9.0e-4, 9.0e-4, 1.0e-4]),
            "u": np.array([1.0e-6, 0.0, -1.0e-6]), "v": np.zeros(3)}


def step_to_first_snapshot(case, out):
    core = _Run(case, out, None, "python")
    while core.step(0)["event"] != "snapshot":
        pass
    return core


def add_fluid(core, **moved):
    entering = ENTERING | moved
    return _native.api.run_add_fluid(core.handle, entering["x"], entering["y"],
                                     entering["u"], entering["v"])


def run_out(core):
    while (reply := core.step(0))["event"] not in ("finished", "unstable", "failed"):
        pass
    assert reply["event"] == "finished", reply
    return reply


@pytest.mark.parametrize("integrator", ["euler", "kdk"])
def test_fluid_entering_between_steps_runs_on_as_a_run_started_with_it(tmp_path, integrator):
    """Three fluid particles enter at the first snapshot (the counts are the
    state's: the neighbour list, the pair passes' scratch and the time
    stepping's grow with them). The run continues as one started afresh
    from that state does (its checkpoint, restarted: scratch made for the
    new count), bit for bit; a scratch left at the old size, or a list not
    rebuilt, would read out of its arrays or miss the new pairs. kdk carries
    the rates of the last step (zero for the new particles) and its
    half-step scratch."""
    case = sphchannel.load_case(CHANNEL, **(SMALL | {"nx": 24, "ny": 16,
                                                     "integrator": integrator}))
    grown = step_to_first_snapshot(case, None)
    # Refused beyond a wall; taken a period along, x brought into it.
    assert add_fluid(grown, y=ENTERING["y"] + 1e-3) not in (_native.STATUS_OK, _native.STATUS_UNSTABLE)
    assert add_fluid(grown, x=ENTERING["x"] + case.settings["length"]) == _native.STATUS_OK
    reply = run_out(grown)
    n = reply["n_fluid"]
    assert n == case.derived["n_fluid"] + 3
    assert reply["n_stepped"] == case.derived["n_stepped"] + 3
    *fluid, status = _native.api.run_fluid(grown.handle, n)
    assert status == _native.STATUS_OK
    grown.close()

    first = step_to_first_snapshot(case, tmp_path)
    assert add_fluid(first, x=ENTERING["x"] + case.settings["length"]) == _native.STATUS_OK
    stopped = first.interrupt()
    assert stopped["event"] == "interrupted", stopped
    first.close()
    checkpoint = read_checkpoint(tmp_path / "checkpoint.sphc")
    assert checkpoint["n_fluid"] == n and np.all(checkpoint["owner"][:n] == 0)
    continued = _Run(sphchannel.load_restart(tmp_path / "checkpoint.sphc"), tmp_path,
                     tmp_path / "checkpoint.sphc", "python")
    run_out(continued)
    *again, status = _native.api.run_fluid(continued.handle, n)
    assert status == _native.STATUS_OK
    continued.close()
    for name, a, b in zip(("x", "y", "u", "v", "rho", "p"), fluid, again, strict=True):
        np.testing.assert_array_equal(a, b, err_msg=name)
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["stepped_particles"] == case.derived["n_stepped"] + 3
