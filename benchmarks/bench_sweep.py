"""The Fig. 5 sweep: 201 values of e_r in [0, 5e-5] m at 800 r/min, 200 transient +
100 sampled revolutions per value, y1 Poincare points and spectrum, DOP853
(rtol 1e-9, events). Wall time with 1 and 2 threads, with a local Dask cluster
of 1 and 2 workers, and the SciPy script's estimated time for the same sweep.

Run: .venv/bin/python benchmarks/bench_sweep.py
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

import geardyn

TITLE = "Fig. 5 sweep (201 values, 300 revolutions each)"
HERE = Path(__file__).resolve().parent


def _sweep(**kw):
    p = geardyn.presets.zhou2015()
    t = time.perf_counter()
    ds = geardyn.sweep(p, "er", np.linspace(0, 5e-5, 201), transient_revolutions=200, samples=100, coords=("y1",), **kw)
    return time.perf_counter() - t, ds


def _scipy_per_point(revs: float = 2.0) -> tuple[float, int]:
    sys.path.insert(0, str(HERE))
    import scipy_script

    p = geardyn.presets.zhou2015().replace(er=3e-5)
    x0 = geardyn.static_equilibrium(p)
    t = time.perf_counter()
    _, nfev = scipy_script.run(p, x0, 0.0, revs * p.revolution_period, method="DOP853", rtol=1e-9)
    return (time.perf_counter() - t) * 300.0 / revs, nfev


#: Key numbers of the last report() (see benchmarks/run.py).
SUMMARY: list[str] = []


def report() -> str:
    t1, ds = _sweep(workers=1)
    t2, ds2 = _sweep(workers=2)
    same = all(np.array_equal(ds[v].values, ds2[v].values, equal_nan=True) for v in ("poincare", "amplitude", "final_state"))
    rows = [("threads: 1", t1), ("threads: 2", t2)]
    try:
        td1, _ = _sweep(dask="local:1", chunk_size=8)
        td2, _ = _sweep(dask="local:2", chunk_size=8)
        rows += [("Dask LocalCluster, 1 worker", td1), ("Dask LocalCluster, 2 workers", td2)]
    except Exception as e:  # pragma: no cover - dask missing
        td1 = td2 = float("nan")
        rows.append((f"Dask unavailable ({e})", float("nan")))
    sp, nfev = _scipy_per_point()
    steps = ds["steps"].values
    evals = ds["rhs_evals"].values
    meshes = 300 * 20
    out = ["| run | wall time (s) | points / s |", "|---|---|---|"]
    out += [f"| {name} | {t:.1f} | {201 / t:.2f} |" for name, t in rows]
    out.append(f"| SciPy script (solve_ivp DOP853, rtol 1e-9, Python RHS), estimated from 2 revolutions | {201 * sp:.0f} | {1 / sp:.4f} |")
    out += [
        "",
        f"Speed-up 1 -> 2 threads: {t1 / t2:.2f}x; Dask 1 -> 2 workers: {td1 / td2:.2f}x; results bit-identical across thread counts: {same}.",
        f"geardyn (2 threads) vs the SciPy script: {201 * sp / t2:.0f}x.",
        f"Per point: {np.mean(steps):.0f} steps ({np.mean(steps) / meshes:.1f} per mesh period, range {steps.min() / meshes:.1f}-{steps.max() / meshes:.1f}), "
        f"{np.mean(evals):.0f} RHS evaluations ({np.mean(evals) / np.mean(steps):.1f} per step, stages of rejected steps and dense output included); "
        f"{t1 / 201 * 1e3:.0f} ms per point on one thread = {t1 / np.sum(evals) * 1e9:.0f} ns per RHS evaluation.",
        f"Motion classes over the sweep: {int((ds['motion'] == 0).sum())} periodic, {int((ds['motion'] == 1).sum())} quasi-periodic, "
        f"{int((ds['motion'] == 2).sum())} chaotic.",
    ]
    SUMMARY[:] = [f"Fig. 5 sweep (201 values, 300 revolutions each): {t1:.1f} s on 1 thread, {t2:.1f} s on 2 "
                  f"({t1 / t2:.2f}x), bit-identical: {same}; {201 * sp / t2:.0f}x faster than the SciPy script."]
    return "\n".join(out) + "\n"


if __name__ == "__main__":
    print(report())
