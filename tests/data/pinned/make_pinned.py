"""Regenerates the pinned results that tests/test_pinned.py compares bit for bit.

Run `python tests/data/pinned/make_pinned.py` ONLY when a change is meant to
alter the numbers of the existing presets (a model or integrator change), and
say so in the commit message. Any other change must leave these files valid.

Each case is a function returning a dict of numpy arrays; the test recomputes
the same dict with the current code and compares every array with
`np.array_equal` (exact floats, NaN never expected).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent


def _traj(tr) -> dict:
    st = tr.stats
    out = {"t": tr.t, "x": tr.x, "final": tr.x[-1]}
    for k in sorted(st):
        out["stats_" + k] = np.asarray(st[k])
    return out


def zhou_simulate_small() -> dict:
    """zhou2015 at e_r = 1e-5 (period-1), 800 r/min: 4 revolutions, 200 outputs."""
    import geardyn

    p = geardyn.presets.zhou2015().replace(er=1e-5, speed_rpm=800.0)
    te = np.linspace(0.0, 4 * p.revolution_period, 201)[1:]
    return _traj(geardyn.simulate(p, te[-1], t_eval=te[:-1]))


def zhou_simulate_chaos() -> dict:
    """zhou2015 at e_r = 4.8e-5 (chaotic), 800 r/min: 4 revolutions, 200 outputs."""
    import geardyn

    p = geardyn.presets.zhou2015().replace(er=4.8e-5, speed_rpm=800.0)
    te = np.linspace(0.0, 4 * p.revolution_period, 201)[1:]
    return _traj(geardyn.simulate(p, te[-1], t_eval=te[:-1]))


def zhou_simulate_rk4() -> dict:
    """zhou2015 at e_r = 4.8e-5 with the fixed-step RK4, 1 revolution."""
    import geardyn

    p = geardyn.presets.zhou2015().replace(er=4.8e-5)
    return _traj(geardyn.simulate(p, revolutions=1.0, method="rk4", save_every=40))


def _analysis(er: float) -> dict:
    import geardyn

    p = geardyn.presets.zhou2015().replace(er=er, speed_rpm=800.0)
    an = geardyn.analyze(p, transient_revolutions=10, samples=20, lyapunov_periods=10)
    st = an.steady
    out = {
        "poincare": st.poincare,
        "series_head": st.series[:200],
        "final_state": st.final_state,
        "final_time": np.asarray(st.final_time),
        "lyap_tangent": an.lyapunov_tangent.exponents,
        "lyap_tangent_stderr": np.asarray(an.lyapunov_tangent.stderr),
        "lyap_two": an.lyapunov_two_trajectory.exponents,
        "K": np.asarray(np.nan if an.K is None else an.K),
        "peaks": np.array([[pk.frequency, pk.amplitude] for pk in an.peaks]),
    }
    for k in sorted(st.stats):
        out["stats_" + k] = np.asarray(st.stats[k])
    return out


def zhou_analyze_small() -> dict:
    return _analysis(1e-5)


def zhou_analyze_chaos() -> dict:
    return _analysis(4.8e-5)


def zhou_sweep_er() -> dict:
    """A tiny Fig. 5 sweep: 5 values of e_r, short transient, Poincare points of y1."""
    import geardyn

    p = geardyn.presets.zhou2015()
    ds = geardyn.sweep(p, "er", np.linspace(0.0, 4.8e-5, 5), transient_revolutions=8, samples=12,
                       coords=("y1",), lyapunov=True, lyapunov_periods=10, workers=2)
    return {k: ds[k].values for k in ("poincare", "amplitude", "lyapunov", "final_state", "steps", "contact_losses")}


def shen2dof_simulate() -> dict:
    import geardyn

    p = geardyn.presets.shen2dof()
    te = np.linspace(0.0, 4 * p.revolution_period, 201)[1:]
    return _traj(geardyn.simulate(p, te[-1], t_eval=te[:-1]))


def shen2dof_steady() -> dict:
    import geardyn

    st = geardyn.steady_state(geardyn.presets.shen2dof(), transient_revolutions=10, samples=10)
    return {"poincare": st.poincare, "series_head": st.series[:200], "final_state": st.final_state}


def sdof_simulate() -> dict:
    import geardyn

    p = geardyn.presets.kahraman_singh1991()
    te = np.linspace(0.0, 8 * p.excitation_period, 201)[1:]
    out = _traj(geardyn.simulate(p, te[-1], t_eval=te[:-1]))
    st = geardyn.steady_state(p, transient_revolutions=20, samples=10)
    out["poincare"] = st.poincare
    return out


CASES = {f.__name__: f for f in (zhou_simulate_small, zhou_simulate_chaos, zhou_simulate_rk4, zhou_analyze_small,
                                 zhou_analyze_chaos, zhou_sweep_er, shen2dof_simulate, shen2dof_steady, sdof_simulate)}


def main(names: list[str]) -> None:
    for name in names or list(CASES):
        data = CASES[name]()
        np.savez_compressed(HERE / f"{name}.npz", **data)
        print(name, sum(np.asarray(v).size for v in data.values()), "values")


if __name__ == "__main__":
    main(sys.argv[1:])
