"""Harmonic balance against shooting: the difference of the orbits against the number
of harmonics H, and the cost of the same branches by both methods, in one run.

Run: .venv/bin/python benchmarks/bench_hb.py   (writes its section of docs/benchmarks.md,
between the `<!-- bench: hb -->` markers; `benchmarks/run.py` keeps that section as it is).
LAPACK/BLAS run on one thread (OPENBLAS_NUM_THREADS=1, set before numpy loads) for both
methods: on a shared 2-core machine threaded LAPACK made small solves 25x slower.
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import re  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from datetime import date  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

import geardyn  # noqa: E402
from geardyn.analysis.periodic import continuation, periodic_orbit  # noqa: E402
from geardyn.analysis.periodic.reduced import reduced_coordinates  # noqa: E402
from geardyn.reproduce.runinfo import machine  # noqa: E402

HERE = Path(__file__).resolve().parent
DOC = HERE.parent / "docs" / "benchmarks.md"
TITLE = "Harmonic balance against shooting"
SUMMARY: list[str] = []


def _seed():
    return geardyn.presets.zhou2015().replace(er=1.5e-5)


def _train():
    return geardyn.load_system(str(HERE.parent / "examples" / "two_stage.toml"))


#: (name, parameter set, harmonics for the orbit table)
ORBITS = [("Kahraman-Singh pair, Omega = 0.5 (4 contact events)", lambda: geardyn.SdofParams(omega=0.5), (10, 20, 40, 80)),
          ("seed, 800 r/min, e_r = 1.5e-5 m (20 mesh periods a period)", _seed, (80, 160, 320)),
          ("two-stage train examples/two_stage.toml, 1500 r/min (8 mesh periods)", _train, (64, 128, 256))]
#: (name, parameter set, param, start, stop, harmonics, keyword arguments of both runs)
BRANCHES = [("Kahraman-Singh pair in Omega", lambda: geardyn.SdofParams(omega=0.5), "omega", 0.5, 1.0, 40,
             {"ds_max": 0.1}),
            ("seed at 800 r/min in e_r (m)", lambda: geardyn.presets.zhou2015().replace(er=1.5e-5), "er", 1.5e-5,
             1.65e-5, 160, {"ds_max": 0.2}),
            ("two-stage train in speed (r/min)", _train, "speed.rpm", 1500.0, 1400.0, 128,
             {"ds_max": 0.2, "max_points": 25})]


def _difference(p, hb, orbit) -> tuple[float, float]:
    red = reduced_coordinates(p)
    ys = (orbit.states @ red.P.T)[:, red.free] / red.scale[red.free]
    yh = (hb.at(orbit.t) @ red.P.T)[:, red.free] / red.scale[red.free]
    e = np.abs(yh - ys)
    return float(e.max()), float(e[:, : e.shape[1] // 2].max())


def orbit_table() -> list[str]:
    rows = ["| system | H | HB wall (s) | Newton iterations | max difference, all states | positions | "
            "max multiplier difference |", "|---|---|---|---|---|---|---|"]
    for name, make, Hs in ORBITS:
        p = make()
        t0 = time.perf_counter()
        o = periodic_orbit(p, rtol=1e-11, tol=1e-11, samples_per_period=2000)
        ts = time.perf_counter() - t0
        errs = []
        for H in Hs:
            t0 = time.perf_counter()
            hb = geardyn.harmonic_balance(p, o, harmonics=H, tol=1e-10)
            th = time.perf_counter() - t0
            e_all, e_pos = _difference(p, hb, o)
            errs.append((H, e_all, e_pos))
            dmu = float(np.max(np.abs(hb.multipliers - o.multipliers)))
            rows.append(f"| {name} | {H} | {th:.2f} | {hb.iterations} | {e_all:.2e} | {e_pos:.2e} | {dmu:.1e} |")
        H = np.array([r[0] for r in errs], dtype=float)
        order = -np.polyfit(np.log(H), np.log([r[1] for r in errs]), 1)[0]
        order_pos = -np.polyfit(np.log(H), np.log([r[2] for r in errs]), 1)[0]
        rows.append(f"| {name}: order in H | | shooting {ts:.2f} s | | {order:.2f} | {order_pos:.2f} | |")
    return rows


def branch_table() -> list[str]:
    rows = ["| branch | method | points | last value | wall (s) | s / point | bifurcations (parameter) |",
            "|---|---|---|---|---|---|---|"]
    for name, make, param, start, stop, H, kw in BRANCHES:
        p = make()
        out = {}
        for method in ("shooting", "hb"):
            extra = {"method": "hb", "harmonics": H} if method == "hb" else {}
            t0 = time.perf_counter()
            ds = continuation(p, param, start, stop, progress=False, **kw, **extra)
            wall = time.perf_counter() - t0
            n = ds.sizes["point"]
            bif = ", ".join(f"{k} {v:.6g}" for k, v in zip(ds.bifurcation_kind.values, ds.bifurcation_param.values))
            label = method if method == "shooting" else f"hb, H = {H}"
            rows.append(f"| {name} | {label} | {n} | {float(ds.param.values[-1]):.6g} | {wall:.1f} | {wall / n:.2f} | "
                        f"{bif or 'none'} |")
            out[method] = wall / n
        SUMMARY.append(f"Harmonic balance, {name}: {out['hb'] / out['shooting']:.2f}x the shooting branch's time per point.")
    return rows


def report() -> str:
    SUMMARY.clear()
    lines = [
        "Orbits: the HB series (`geardyn.harmonic_balance`, oversampling 16, tol 1e-10) started from the shooting "
        "orbit (rtol 1e-11, tol 1e-11, 2000 samples per period) and compared with it at those samples, in reduced "
        "coordinates and state scales. The rectangular mesh stiffness of the seed and the train (a force that jumps "
        "in time) and the impacts of the pair make the convergence algebraic: order about 2 for the pair, about 1 "
        "for the largest difference (rates) of the seed and the train, 1.5 for the train's positions.",
        "",
        *orbit_table(),
        "",
        "Branches: `geardyn.continuation` with the same arguments by both methods (HB: its harmonics as given; the "
        "Floquet multipliers of every HB point from one variational flow over the period, as the shooting's); one "
        "run each, bifurcation detection on.",
        "",
        *branch_table(),
    ]
    return "\n".join(lines) + "\n"


def write(body: str) -> None:
    rev = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, cwd=HERE).stdout.strip()
    stamp = f"Measured at commit {rev}, {date.today().isoformat()}, on {machine()}. Command: `.venv/bin/python benchmarks/bench_hb.py`."
    section = f"<!-- bench: hb -->\n## {TITLE}\n\n{stamp}\n\n{body.rstrip()}\n\nSummary:\n" + \
        "\n".join(f"- {s}" for s in SUMMARY) + "\n<!-- /bench: hb -->\n"
    old = DOC.read_text()
    pat = re.compile(r"<!-- bench: hb -->\n.*?<!-- /bench: hb -->\n", re.S)
    DOC.write_text(pat.sub(lambda _: section, old) if pat.search(old) else old.rstrip("\n") + "\n" + section)


if __name__ == "__main__":
    body = report()
    print(body)
    if "--no-write" not in sys.argv:
        write(body)
