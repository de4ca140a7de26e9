"""RK4 cost per step of the 8-DOF model (the preset at 800 r/min).

Run: .venv/bin/python benchmarks/bench_rk4.py  (prints a markdown table)
"""

from __future__ import annotations

import time

import geardyn


def measure(revolutions: float = 300, repeats: int = 5) -> dict:
    p = geardyn.presets.zhou2015()
    steps_per_mesh = 200
    best = float("inf")
    for _ in range(repeats):
        t = time.perf_counter()
        tr = geardyn.simulate(p, revolutions=revolutions, steps_per_mesh=steps_per_mesh, save_every=1000, method="rk4")
        best = min(best, time.perf_counter() - t)
    steps = tr.stats["steps"]
    return {"revolutions": revolutions, "steps": steps, "wall_s": best, "ns_per_step": best / steps * 1e9,
            "ns_per_rhs": best / tr.stats["rhs_evals"] * 1e9}


#: Key numbers of the last report() (see benchmarks/run.py).
SUMMARY: list[str] = []


def report() -> str:
    r = measure()
    SUMMARY[:] = [f"RK4, 8-DOF model, 300 revolutions at 200 steps per mesh period: {r['ns_per_step']:.0f} ns per step "
                  f"({r['ns_per_rhs']:.0f} ns per RHS evaluation)."]
    return (
        "| case | steps | best wall time (s) | ns / step | ns / RHS |\n|---|---|---|---|---|\n"
        f"| zhou2015, 800 r/min, {r['revolutions']:g} revolutions, RK4 200 steps/mesh | {r['steps']} | "
        f"{r['wall_s']:.3f} | {r['ns_per_step']:.0f} | {r['ns_per_rhs']:.0f} |\n"
    )


if __name__ == "__main__":
    print(report())
