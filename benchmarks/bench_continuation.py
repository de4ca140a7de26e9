"""Continuation of the two-stage gearbox's period-1 branch (examples/gearbox_two_stage.toml,
53 mesh periods of stage 1 per orbit, 20 states, 18 reduced) in the motor speed, by the
shooting corrector before and after its Broyden updates, in one run: Newton's corrector
(`newton="full"`: a flow map with every tangent vector at each iterate, the segments one
after the other) and the Broyden corrector (`newton="broyden"`, the default: the previous
point's Jacobian, Broyden updates, plain integrations for the iterates, one flow map of the
free tangent vectors by the closed-form product at the converged point).

For each: CPU and wall time of `geardyn.continuation` (the first orbit's transient
included), the points, the flow maps with tangent vectors and the plain integrations, the
right-hand-side evaluations of each kind and the tangent products (which do not depend on
the machine's load), and the branch's agreement (the same parameter values where the steps
agree, the largest multiplier). Then the command line itself (`geardyn continue ...
--quiet`) with the default corrector, timed from outside (wall and the child's CPU). The
load average (`uptime`) stands beside every time: the machine is shared.

Run: .venv/bin/python benchmarks/run.py continuation   (or this file alone, which prints the section)
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import resource  # noqa: E402
import shutil  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

import geardyn  # noqa: E402
from geardyn.analysis.periodic import continuation, shooting  # noqa: E402

TITLE = "Continuation of the two-stage gearbox: Newton's and the Broyden corrector"
SUMMARY: list[str] = []

HERE = Path(__file__).resolve().parent
SYSTEM = HERE.parent / "examples" / "gearbox_two_stage.toml"
#: the branch: motor speed 3000 -> 2000 r/min, at most 50 points, arclength steps up to 0.02
PARAM, START, STOP, KW = "speed.rpm", 3000.0, 2000.0, {"ds_max": 0.02, "max_points": 50}
CLI = ["continue", "--system", str(SYSTEM), "--param", PARAM, "--range", f"{START:g}:{STOP:g}", "--ds-max", "0.02",
       "--max-points", "50", "--quiet"]


def load() -> str:
    return open("/proc/loadavg").read().split()[0] if os.path.exists("/proc/loadavg") else "?"


class Counting:
    """A compiled model whose flow maps and plain integrations are counted (calls, RHS evaluations)."""

    def __init__(self, model, counts):
        self._m, self._c = model, counts

    def flow_map(self, *a, **k):
        d = self._m.flow_map(*a, **k)
        self._c["flow_maps"] += 1
        self._c["tangent_rhs"] += d["stats"]["rhs_evals"]
        self._c["tangent_products"] += d["stats"]["rhs_evals"] * np.asarray(d["phi"]).shape[1]
        return d

    def integrate_dop853(self, *a, **k):
        t, x, stats = self._m.integrate_dop853(*a, **k)
        self._c["plain"] += 1
        self._c["plain_rhs"] += stats["rhs_evals"]
        return t, x, stats

    def __getattr__(self, name):
        return getattr(self._m, name)


class CountingCore:
    def __init__(self, core, counts):
        self._core, self._c = core, counts

    def flow_maps(self, model, *a, **k):
        maps = self._core.flow_maps(model._m if isinstance(model, Counting) else model, *a, **k)
        self._c["flow_maps"] += 1
        for d in maps:
            self._c["tangent_rhs"] += d["stats"]["rhs_evals"]
            self._c["tangent_products"] += d["stats"]["rhs_evals"] * np.asarray(d["phi"]).shape[1]
        return maps

    def __getattr__(self, name):
        return getattr(self._core, name)


def run_api(newton: str) -> dict:
    counts = dict.fromkeys(("flow_maps", "tangent_rhs", "tangent_products", "plain", "plain_rhs"), 0)
    compiled, core = shooting.compiled, shooting._core
    shooting.compiled = lambda p: Counting(compiled(p), counts)
    shooting._core = CountingCore(core, counts)
    try:
        p = geardyn.load_system(SYSTEM)
        before = load()
        t, c = time.perf_counter(), time.process_time()
        ds = continuation(p, PARAM, START, STOP, newton=newton, progress=False, **KW)
        wall, cpu = time.perf_counter() - t, time.process_time() - c
    finally:
        shooting.compiled, shooting._core = compiled, core
    return {"ds": ds, "wall": wall, "cpu": cpu, "load": f"{before} / {load()}", **counts}


def run_cli() -> dict:
    out = Path(tempfile.mkdtemp()) / "branch.zarr"
    exe = Path(sys.executable).with_name("geardyn")
    before, r0 = load(), resource.getrusage(resource.RUSAGE_CHILDREN)
    t = time.perf_counter()
    proc = subprocess.run([str(exe), *CLI, "--out", str(out)], capture_output=True, text=True)
    wall = time.perf_counter() - t
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    shutil.rmtree(out.parent, ignore_errors=True)
    if proc.returncode:
        raise RuntimeError(proc.stderr)
    return {"wall": wall, "cpu": (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime), "load": f"{before} / {load()}",
            "said": proc.stdout.strip().splitlines()[-1]}


def report() -> str:
    SUMMARY.clear()
    res = {nw: run_api(nw) for nw in ("full", "broyden")}
    cli = run_cli()
    rows = ["| corrector | points | CPU (s) | wall (s) | load (before / after) | flow maps with tangents | "
            "plain integrations | RHS evals, with tangents | tangent products | RHS evals, plain | "
            "iterations per point |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for nw, r in res.items():
        n = r["ds"].sizes["point"]
        rows.append(f"| {nw} | {n} | {r['cpu']:.1f} | {r['wall']:.1f} | {r['load']} | {r['flow_maps']} | {r['plain']} | "
                    f"{r['tangent_rhs']:,} | {r['tangent_products']:,} | {r['plain_rhs']:,} | "
                    f"{np.mean(r['ds'].iterations.values[1:]):.2f} |")
    f, b = res["full"]["ds"], res["broyden"]["ds"]
    k = min(f.sizes["point"], b.sizes["point"])
    same = int(np.sum(np.abs(f.param.values[:k] - b.param.values[:k]) < 1e-6 * abs(STOP - START)))
    dmu = float(np.max(np.abs(f.max_multiplier.values[:k] - b.max_multiplier.values[:k])))
    work = res["full"]["tangent_products"] / max(res["broyden"]["tangent_products"], 1)
    cpu_ratio = res["full"]["cpu"] / res["broyden"]["cpu"]
    SUMMARY.append(f"Continuation, two-stage gearbox, {b.sizes['point']} points: Broyden corrector "
                   f"{cpu_ratio:.1f}x less CPU than Newton's ({res['broyden']['cpu']:.0f} s against "
                   f"{res['full']['cpu']:.0f} s), {work:.1f}x fewer tangent products; the command line "
                   f"{cli['wall']:.0f} s wall, {cli['cpu']:.0f} s CPU (load {cli['load']}).")
    return "\n".join([
        f"`geardyn.continuation(load_system('examples/gearbox_two_stage.toml'), '{PARAM}', {START:g}, {STOP:g}, "
        f"ds_max=0.02, max_points=50, newton=...)` (the first orbit's transient of 100 periods included; rtol 1e-10, "
        "tol 1e-9; one segment, so one thread integrates).",
        "",
        *rows,
        "",
        f"The same parameter values at {same} of the first {k} points (the step rule counts two Broyden iterations "
        f"as one of Newton's); the largest multiplier differs by at most {dmu:.1e} between the branches' points. "
        f"CPU ratio {cpu_ratio:.2f}x; tangent products {work:.2f}x.",
        "",
        f"The command line, `geardyn {' '.join(CLI[:2])} examples/gearbox_two_stage.toml {' '.join(CLI[3:])} --out "
        f"STORE.zarr` (Broyden, the default): {cli['wall']:.1f} s wall, {cli['cpu']:.1f} s CPU (the imports, the first "
        f"orbit's transient and the store included; `--quiet` prints no cost estimate), load {cli['load']}; it said: "
        f"`{cli['said'].split('(')[-1].rstrip(')')}`.",
        "",
        *[f"- {s}" for s in SUMMARY],
    ])


if __name__ == "__main__":
    print(report())
