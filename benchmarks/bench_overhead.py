"""Fixed cost of a call from Python: `simulate()` over a very short span, and
`model_info()` of a parameter set seen for the first time (the model built and
its facts read). Best of N, in microseconds.

Run: .venv/bin/python benchmarks/bench_overhead.py  (prints a markdown table)
"""

from __future__ import annotations

import dataclasses
import time

import geardyn

TITLE = "Fixed cost of a call"


def _best_us(fn, repeats: int) -> float:
    fn()  # warm up (imports, caches of the parameter set)
    best = float("inf")
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return best * 1e6


def _unseen(p):
    """A copy of `p` with none of its derived values cached (as if seen for the first time)."""
    q = object.__new__(type(p))
    for f in dataclasses.fields(p):
        object.__setattr__(q, f.name, getattr(p, f.name))
    return q


def measure(repeats: int = 2000) -> list[tuple[str, float]]:
    p = geardyn.presets.zhou2015()
    info = geardyn.model_info(p)
    tm, t_rev = info["mesh_period"], info["revolution_period"]
    # a span of 1/100 mesh period: one or two steps, so the call's fixed cost dominates
    rows = [
        ("simulate(), DOP853, T_m / 100, 8-DOF preset", _best_us(lambda: geardyn.simulate(p, t_end=tm / 100), repeats)),
        ("simulate() after a transient, DOP853, T_m / 100 + T_m / 100, 8-DOF preset",
         _best_us(lambda: geardyn.simulate(p, transient_revolutions=tm / 100 / t_rev, t_end=2 * tm / 100), repeats)),
        ("simulate(), RK4, 2 steps, 8-DOF preset",
         _best_us(lambda: geardyn.simulate(p, t_end=2 * tm / 200, method="rk4"), repeats)),
        ("model_info() of an unseen parameter set, 8-DOF preset", _best_us(lambda: geardyn.model_info(_unseen(p)), repeats)),
        ("model_info() of an unseen parameter set, SDOF preset",
         _best_us(lambda: geardyn.model_info(_unseen(geardyn.presets.kahraman_singh1991())), repeats)),
    ]
    return rows


#: Key numbers of the last report() (see benchmarks/run.py).
SUMMARY: list[str] = []


def report() -> str:
    rows = measure()
    SUMMARY[:] = [f"Fixed cost of a very short simulate() (DOP853): {rows[0][1]:.1f} us; model_info() of a new "
                  f"parameter set: {rows[3][1]:.1f} us."]
    lines = ["| call | best of 2000 (us) |", "|---|---|"]
    lines += [f"| {name} | {us:.1f} |" for name, us in rows]
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    print(report())
