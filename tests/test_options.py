"""Every numerical option runs against the exact solution, in the transient
and later (t = 0.01, 0.05, 0.1 s), on Poiseuille and Couette flow at
20 x 40 particles, dt = 4e-5 s (0.42 of the viscous limit).

Each bound is the worst error measured here over the three times, times
about 1.3 and rounded up (measured values in the comments, L2 / Linf in % of
V_ref). They are tight enough that a wrong sign, a missing factor of the
option or the option not being applied at all fails them: each option's
particles must also differ from the defaults'.
"""

import numpy as np
import pytest
import sphchannel

BASE = {"nx": 20, "ny": 40, "dt": 4e-5, "t_end": 0.1, "output_times": [0.01, 0.05, 0.1]}
SCENES = {"poiseuille": "cases/poiseuille_re0.1.nml", "couette": "cases/couette_re0.1.nml"}

#: option: (overrides, {scene: (max L2, max Linf)}) in % of V_ref
OPTIONS = {
    # measured: Poiseuille 0.071 / 0.140, Couette 0.105 / 0.288
    "defaults": ({}, {"poiseuille": (0.09, 0.18), "couette": (0.14, 0.37)}),
    # 0.840 / 1.465 and 1.030 / 2.958: Morris's cap beta <= 1.5 errs by 1-3 %
    "mirror walls, capped": ({"wall_rule": "mirror"},
                             {"poiseuille": (1.1, 1.9), "couette": (1.4, 3.9)}),
    # 0.061 / 0.089 and 0.096 / 0.272
    "mirror walls, uncapped": ({"wall_rule": "mirror", "mirror_beta_max": 1000.0},
                               {"poiseuille": (0.08, 0.12), "couette": (0.13, 0.36)}),
    # 0.071 / 0.140 and 0.105 / 0.288 (differs from 'mass' at 1e-5 of V_ref)
    "volume continuity": ({"continuity_form": "volume"},
                          {"poiseuille": (0.09, 0.18), "couette": (0.14, 0.37)}),
    # 0.110 / 0.117 and 0.103 / 0.270 (support 2.2 dx)
    "cubic kernel": ({"kernel": "cubic"}, {"poiseuille": (0.15, 0.16), "couette": (0.14, 0.35)}),
    # 0.507 / 0.603 and 0.427 / 0.760: Wendland C2 at h = 1.1 dx is far less accurate
    "wendland kernel": ({"kernel": "wendland"},
                        {"poiseuille": (0.66, 0.79), "couette": (0.56, 0.99)}),
    # 0.063 / 0.139 and 0.100 / 0.274
    "viscosity correction": ({"viscosity_correction": True},
                             {"poiseuille": (0.08, 0.18), "couette": (0.13, 0.36)}),
    # 0.161 / 0.406 and 0.221 / 1.068: 5 % of dx of disorder
    "jitter": ({"jitter": 0.05}, {"poiseuille": (0.21, 0.53), "couette": (0.29, 1.39)}),
    # 0.057 / 0.088 and 0.115 / 0.327
    "kdk with mirror walls": ({"integrator": "kdk", "wall_rule": "mirror",
                               "mirror_beta_max": 1000.0},
                              {"poiseuille": (0.075, 0.12), "couette": (0.15, 0.43)}),
    # 0.068 / 0.140 and 0.124 / 0.344
    "kdk": ({"integrator": "kdk"}, {"poiseuille": (0.09, 0.18), "couette": (0.17, 0.45)}),
}


@pytest.fixture(scope="module")
def defaults():
    return {scene: sphchannel.run(sphchannel.load_case(path, **BASE))
            for scene, path in SCENES.items()}


@pytest.mark.parametrize("scene", SCENES)
@pytest.mark.parametrize("option", OPTIONS)
def test_option_matches_the_exact_solution_at_every_time(option, scene, defaults):
    overrides, bounds = OPTIONS[option]
    case = sphchannel.load_case(SCENES[scene], **(BASE | overrides))
    for key, value in overrides.items():
        assert case.settings[key] == value
    result = sphchannel.run(case)
    max_l2, max_linf = bounds[scene]
    assert [e["t"] for e in result.measures] == pytest.approx(BASE["output_times"])
    for errors in result.measures:
        assert 100 * errors["l2"] <= max_l2, errors
        assert 100 * errors["linf"] <= max_linf, errors
    if overrides:
        # The option took effect: the particles are not the defaults'.
        assert not np.array_equal(result.snapshots[-1].rho, defaults[scene].snapshots[-1].rho)
