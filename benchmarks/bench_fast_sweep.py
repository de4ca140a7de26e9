"""The Fig. 5 sweep by its three finishes side by side in one run: 201 values of e_r in
[0, 5e-5] m at 800 r/min, 200 transient + 100 sampled revolutions, y1, DOP853 rtol 1e-9,
2 threads: "brute_force" (the default), "shoot" and "fast". Wall and CPU time of each,
their ratios, the integration work (RHS evaluations, which do not depend on the machine's
load), how each point was finished, and the rule of `geardyn.sweep.agreement` at every
point against the brute-force sweep:

* periodic points: the same class and period, the y1 section points within 1e-6 of the
  state scale (4e-5 m);
* quasi-periodic and chaotic points: (a) the class, counted against how often two
  brute-force sweeps differ (near the periodic windows the class is not reproducible by
  any method); (c) the energy distance of the y1 Poincare clouds at most the null level:
  the 95th percentile over those points of the distance between the brute-force sweep
  and a brute-force sweep from a start perturbed by 1e-9 (relative, per component). A
  second perturbed sweep (another seed) judged by that level gives the count of points
  above it that a correct method shows (out of sample). (b), lambda_max, is checked on
  chosen points by tests/test_fast_sweep_rule.py (the sweep here computes no exponents).

With GEARDYN_BASELINE=OTHER/.venv/bin/python (a second checkout of an earlier commit, set up
with `make install`), the brute-force sweep also runs in that build, first, in the same run:
the row "brute_force, baseline build" and the fast finish's speed-up against it ("today's brute
force" of the commit that set the target).

Run: .venv/bin/python benchmarks/run.py fast_sweep   (or this file alone, which prints the rows)
"""

from __future__ import annotations

import json
import os
import subprocess
import time
from pathlib import Path

import numpy as np

import geardyn
from geardyn.sweep.agreement import NON_PERIODIC, cloud_distance, null_level
from geardyn.sweep.codes import FINISH_CODES
from geardyn.sweep.run import run_chunk
from geardyn.sweep.spec import grid_points, make_spec

TITLE = "Fig. 5 sweep: brute force, shooting and the fast finish (201 values, 2 threads)"

#: Key numbers of the last report() (see benchmarks/run.py).
SUMMARY: list[str] = []

VALUES = np.linspace(0, 5e-5, 201)
KW = dict(transient_revolutions=200, samples=100, coords=("y1",))
#: y1's state scale (m)
SCALE = 4e-5


def _sweep(finish: str, measures: bool = True):
    p = geardyn.presets.zhou2015()
    t, c = time.perf_counter(), time.process_time()
    ds = geardyn.sweep(p, "er", VALUES, workers=2, finish=finish, progress=False, measures=measures, **KW)
    return time.perf_counter() - t, time.process_time() - c, ds


def _best_of_two_alternating() -> tuple[tuple, tuple]:
    """The fast finish with and without the response measures, twice each, alternating: the
    faster run of each (wall and CPU time of that run) and its Dataset."""
    runs = {True: [], False: []}
    for _ in range(2):
        for measures in (True, False):
            runs[measures].append(_sweep("fast", measures))
    best = {m: min(r, key=lambda x: x[0]) for m, r in runs.items()}
    return best[True], best[False]


_BASELINE_PROBE = r"""
import json, time
import numpy as np
import geardyn
p = geardyn.presets.zhou2015()
t, c = time.perf_counter(), time.process_time()
ds = geardyn.sweep(p, "er", np.linspace(0, 5e-5, 201), workers=2, progress=False, transient_revolutions=200,
                   samples=100, coords=("y1",))
print("RESULT " + json.dumps({"wall": time.perf_counter() - t, "cpu": time.process_time() - c,
                              "rhs": int(ds["rhs_evals"].sum())}))
"""


def _baseline(python: str) -> tuple[float, float, int, str]:
    """The brute-force sweep in another build: wall and CPU time, RHS evaluations, its commit."""
    r = subprocess.run([python, "-c", _BASELINE_PROBE], capture_output=True, text=True, cwd="/")
    lines = [x for x in r.stdout.splitlines() if x.startswith("RESULT ")]
    if r.returncode != 0 or not lines:
        raise SystemExit(f"the baseline build's sweep failed:\n{r.stderr[-2000:]}")
    out = json.loads(lines[0][7:])
    repo = Path(python).absolute().parent.parent.parent  # OTHER/.venv/bin/python (not resolved: a link to the interpreter)
    commit = subprocess.run(["git", "-C", str(repo), "rev-parse", "--short", "HEAD"], capture_output=True,
                            text=True).stdout.strip() or "unknown"
    return out["wall"], out["cpu"], out["rhs"], commit


def _perturbed(seed: int):
    """The brute-force sweep from the static equilibrium perturbed by 1e-9 per component."""
    p = geardyn.presets.zhou2015()
    x0 = geardyn.static_equilibrium(p)
    x0 = x0 * (1.0 + 1e-9 * np.random.default_rng(seed).standard_normal(len(x0)))
    spec = make_spec(p, "er", VALUES, **KW)
    r = run_chunk(p, spec, grid_points(spec), threads=2, x0=x0)
    return (np.array([q["motion"] for q in r]), np.array([q["period"] for q in r]),
            np.array([q["poincare"] for q in r]))


def report() -> str:
    load0 = os.getloadavg()[0]
    base = os.environ.get("GEARDYN_BASELINE")
    tb0 = _baseline(base) if base else None
    tb, cb, a = _sweep("brute_force")
    ts, cs, s = _sweep("shoot")
    (tf, cf, f), (tn, cn, nm) = _best_of_two_alternating()
    load1 = os.getloadavg()[0]
    (m1, per_1, p1), (m2, per_2, p2) = _perturbed(7), _perturbed(8)
    ma, mf = a["motion"].values, f["motion"].values
    pa, pf = a["poincare"].values, f["poincare"].values
    per_a, per_f = a["period"].values, f["period"].values
    used = f["finish_used"].values
    non = np.isin(ma, NON_PERIODIC)
    periodic = ~non
    # periodic points: class, period and section points
    same_p = (mf == ma) & (per_f == per_a)
    dp = np.max(np.abs(pf - pa), axis=(1, 2)) / SCALE
    ok_periodic = periodic & same_p & (dp <= 1e-6)

    def distances(m, pts):
        return np.array([cloud_distance(pa[i], pts[i]) if non[i] and m[i] in NON_PERIODIC else np.nan
                         for i in range(201)])

    # non-periodic points: the null level from the first perturbed sweep; the second one's count
    # above it is a correct method's false alarms (out of sample)
    d1, d2, df = distances(m1, p1), distances(m2, p2), distances(mf, pf)
    null = null_level(d1[np.isfinite(d1)])
    over = {k: int(np.sum(d > null)) for k, d in (("1", d1), ("2", d2), ("f", df))}
    differs = {k: int(np.sum((m != ma) | ((m == 0) & (per != per_a))))
               for k, m, per in (("1", m1, per_1), ("2", m2, per_2), ("f", mf, per_f))}
    ra, rs, rf, rn = (int(x["rhs_evals"].sum()) for x in (a, s, f, nm))
    # without the measures the same integration: every other variable bit-identical
    same_nm = all(np.array_equal(f[k].values, nm[k].values, equal_nan=f[k].dtype.kind in "fc")
                  for k in nm.data_vars if k != "rhs_evals")
    n_non = int(non.sum())
    rtol = f.attrs.get("spec_json", "")
    rows = [
        "| finish | wall time (s) | CPU time, both threads (s) | plain RHS evaluations | variational evaluations |",
        "|---|---|---|---|---|",
        *([f"| brute_force, baseline build (commit {tb0[3]}) | {tb0[0]:.1f} | {tb0[1]:.1f} | {tb0[2]:,} | 0 |"]
          if tb0 else []),
        f"| brute_force (default) | {tb:.1f} | {cb:.1f} | {ra:,} | 0 |",
        f"| shoot | {ts:.1f} | {cs:.1f} | {rs:,} | {int(s['tangent_evals'].sum()):,} |",
        f"| fast | {tf:.1f} | {cf:.1f} | {rf:,} | {int(f['tangent_evals'].sum()):,} |",
        f"| fast, `measures=False` | {tn:.1f} | {cn:.1f} | {rn:,} | {int(nm['tangent_evals'].sum()):,} |",
        "",
        "The fast rows are the better of two runs each, alternating with and without the measures; the other "
        "rows one run each. `measures=False` (`geardyn sweep --no-measures`) leaves out the response measures "
        "(the dynamic factor, transmission error and bearing forces, sampled 64 times a mesh period: 4x the "
        "series' samples, on 11 channels): the sweep then computes what Fig. 5 draws, as every sweep did before "
        f"the measures were added. Its other results are bit-identical to the fast row's: {same_nm} (its plain RHS "
        "evaluations fewer: the dense output's extra stages, in the steps without a series sample).",
        f"Speed-up against brute_force: shoot {tb / ts:.2f}x, fast {tb / tf:.2f}x in wall time ({cb / cs:.2f}x, "
        f"{cb / cf:.2f}x in CPU time; {ra / rs:.2f}x, {ra / rf:.2f}x in plain RHS evaluations)."
        + (f" Against the baseline build's brute force: fast {tb0[0] / tf:.2f}x in wall time, {tb0[1] / cf:.2f}x in "
           f"CPU time; this build's brute force {tb0[0] / tb:.2f}x." if tb0 else ""),
        f"Brute-force classes: {int(periodic.sum())} periodic or not settled, {int(np.sum(ma == 1))} quasi-periodic, "
        f"{int(np.sum(ma == 2))} chaotic.",
        "Fast finish (record at the default fast_rtol, "
        + ("1e-7" if '"fast_rtol": 1e-07' in rtol else "see the store's spec") + "): "
        + ", ".join(f"{int(np.sum(used == c))} {name}" for name, c in FINISH_CODES.items())
        + " (fallback: the full transient, bit-identical to brute force: "
        f"{all(np.array_equal(pa[i], pf[i]) for i in np.nonzero(used == FINISH_CODES['fallback'])[0])}).",
        f"Periodic points: {int(ok_periodic.sum())} of {int(periodic.sum())} with the same class and period and "
        f"y1 section points within 1e-6 of the state scale.",
        f"Class or period differs from the brute-force sweep's at (of 201 points): fast {differs['f']}, perturbed "
        f"brute-force sweeps {differs['1']} and {differs['2']} (transient chaos near the periodic windows: "
        "docs/numerics.md, \"Fast sweeps\").",
        f"Non-periodic points ({n_non}): null level (95th percentile of the first perturbed sweep's energy "
        f"distance to the brute-force clouds) {null:.3f}; points above it: fast {over['f']}, the second perturbed "
        f"sweep {over['2']} (a correct method's false alarms), the first {over['1']} (in sample). Median distance: "
        f"fast {np.nanmedian(df):.3f}, perturbed {np.nanmedian(d1):.3f} and {np.nanmedian(d2):.3f}.",
        f"Load average of the machine (1 min) before and after the timed sweeps: {load0:.1f}, {load1:.1f} "
        "(other work shares the 2 cores: compare the rows, not with other sections).",
    ]
    SUMMARY[:] = [f"Fig. 5 sweep: fast finish {tf:.1f} s ({tn:.1f} s with measures=False), shooting {ts:.1f} s, brute force {tb:.1f} s on 2 threads "
                  f"({tb / tf:.2f}x and {tb / ts:.2f}x"
                  + (f"; the baseline build's brute force {tb0[0]:.1f} s, {tb0[0] / tf:.2f}x" if tb0 else "")
                  + f"); points off in class: fast {differs['f']}, a perturbed "
                  f"brute-force sweep {differs['2']}; clouds above the null level: fast {over['f']}, a perturbed "
                  f"brute-force sweep {over['2']} of {n_non}."]
    return "\n".join(rows) + "\n"


if __name__ == "__main__":
    print(report())
