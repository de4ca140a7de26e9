"""The tangent Lyapunov exponent of a train with beam shafts: the variational equations take
the train's closed-form tangent everywhere (`Model::jvp_everywhere`), because the stiff beam
elements of a shaft turning nearly rigidly cancel and a directional difference of the forces
loses digits at any state size. Checked: its step count stays near the two-trajectory run's (a
directional difference took 31 times as many steps: 251371 against 8159 over two periods of the
steady state),
and its exponent does not move with the tolerance."""

from __future__ import annotations

import numpy as np

import geardyn
from geardyn.model import compiled


def test_the_tangent_exponent_of_a_beam_train_costs_what_the_two_trajectory_one_does():
    s = geardyn.load_system("examples/geared_beam_rotor.toml")
    from geardyn.analysis.simulate import _start_state

    c = compiled(s)
    # from the static equilibrium (the transient's decay is what the two periods measure)
    x, t, T = np.ascontiguousarray(_start_state(s, None, c.info()["dim"])), 0.0, 0.02
    run = {(kind, rtol): c.lyapunov_exponents(x, t, T, 2, kind=kind, n_exponents=1, saltation=True, d0=1e-7,
                                              rtol=rtol)
           for kind in ("tangent", "two_trajectory") for rtol in (1e-8, 1e-10)}
    tangent, two = run["tangent", 1e-10], run["two_trajectory", 1e-10]
    # measured 8071 against 8434 steps (the difference quotient: 251371 from the steady state)
    assert tangent["stats"]["steps"] < 1.2 * two["stats"]["steps"]
    # the exponent against the tolerance: measured 4e-10 relative between rtol 1e-8 and 1e-10
    a, b = run["tangent", 1e-8]["exponents"][0], tangent["exponents"][0]
    assert abs(a / b - 1) < 2e-9
    # and against the independent two-trajectory estimate over the same two periods (-26.9 against
    # -27.9 1/s, within their standard errors 5.7 and 1.4 1/s)
    assert abs(b - two["exponents"][0]) < 2 * (tangent["stderr"] + two["stderr"])
