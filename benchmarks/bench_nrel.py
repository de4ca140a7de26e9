"""The NREL 5 MW gearbox (the preset `nrel_5mw_gearbox`, docs/gearboxes.md) simulated at the
preset's rated torque: 20 s from the static equilibrium with `geardyn.simulate`'s defaults
(this build: `method="auto"`, DOP853 switching to RODAS while stability bounds its step; a
baseline from before it: DOP853; rtol 1e-9, contact events located, 50 recorded samples per
mesh period), as simulated seconds per wall-clock second; and the instructions per DOP853 step
attempt under callgrind (`method="dop853"`, the recording call alone, `--toggle-collect` on the
binding's `record`; the difference of a 0.2 s and a 0.4 s run over the difference of their step
attempts, free of the start-up and of the machine's load).

The same runs with each of `auto`, DOP853 and RODAS (`method="rodas"`, the stiff method) in this
build, and a load step (from 60 % of the rated deflections) with each, as a second table.

Run: .venv/bin/python benchmarks/bench_nrel.py [--baseline OTHER/.venv/bin/python] [--rounds 3]
(`benchmarks/run.py nrel` reads the baseline interpreter from GEARDYN_BASELINE_PYTHON.)

With a baseline (a second checkout of the baseline commit set up with `make install`, e.g.
`git worktree add ../geardyn-base <commit> && make -C ../geardyn-base install`) the same
probe runs in both interpreters, alternating, so that the machine's load drifts over both
alike; each wall time is the best over the rounds. The end states of both builds are
compared bit for bit.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
TITLE = "NREL 5 MW gearbox: simulated seconds per wall-clock second"
T_END = 20.0

PROBE = r"""
import json, sys, time
import numpy as np
import geardyn
s = geardyn.presets.nrel_5mw_gearbox()
t_end = float(sys.argv[1])
method = sys.argv[2] if len(sys.argv) > 2 else "default"
kw = {} if method == "default" else {"method": method}  # "default": the build's own default method
load_step = len(sys.argv) > 3 and sys.argv[3] == "load_step"
# a load step: from 60 % of the rated static deflections (the meshes lose contact and impact)
x0 = 0.6 * geardyn.static_equilibrium(s) if load_step else None
geardyn.simulate(s, t_end=1e-3, **kw)  # compiled and warm
t = time.perf_counter()
tr = geardyn.simulate(s, t_end=t_end, x0=x0, **kw)
wall = time.perf_counter() - t
st = tr.stats
print("STEPS", st["steps"] + st["rejected"])
x = np.asarray(tr.x[-1])
print(json.dumps({"wall": wall, "steps": st["steps"], "rejected": st["rejected"], "rhs": st["rhs_evals"],
                  "events": st["events"], "implicit": st.get("implicit_steps", 0), "switches": st.get("method_switches", 0), "samples": int(np.asarray(tr.t).size), "states": int(x.size),
                  "x_end": x.tobytes().hex()}))
"""


def run_probe(python: str, t_end: float, method: str = "default", case: str = "rated") -> dict:
    r = subprocess.run([python, "-c", PROBE, str(t_end), method, case], capture_output=True, text=True, cwd="/",
                       env={**os.environ, "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"})
    if r.returncode != 0:
        sys.exit(f"NREL probe failed ({python}):\n{r.stderr[-2000:]}")
    return json.loads(r.stdout.strip().splitlines()[-1])


def instructions(python: str, t_end: float) -> tuple[int, int]:
    """(instructions of the recording calls, step attempts) of the probe under callgrind."""
    r = subprocess.run(["valgrind", "--tool=callgrind", "--callgrind-out-file=/dev/null",
                        "--toggle-collect=*PyModel>::record", python, "-c", PROBE, str(t_end), "dop853"],
                       capture_output=True, text=True, cwd="/",
                       env={**os.environ, "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"})
    steps = [int(line.split()[1]) for line in r.stdout.splitlines() if line.startswith("STEPS ")]
    ir = [int(line.split(":")[-1].replace(",", "")) for line in r.stderr.splitlines() if "Collected" in line]
    if r.returncode != 0 or not steps:
        sys.exit(f"callgrind NREL probe failed ({python}):\n{r.stderr[-2000:]}")
    return (ir[-1] if ir else 0), steps[0]


def per_step(python: str) -> float:
    (i1, s1), (i2, s2) = instructions(python, 0.2), instructions(python, 0.4)
    return (i2 - i1) / (s2 - s1) if s2 > s1 else 0.0


def measure(builds: dict[str, str], rounds: int = 3) -> dict[str, dict]:
    out: dict[str, dict] = {name: {"wall": float("inf")} for name in builds}
    for _ in range(rounds):
        for name, python in builds.items():
            r = run_probe(python, T_END)
            out[name] = {**r, "wall": min(out[name]["wall"], r["wall"])}
    if shutil.which("valgrind"):
        for name, python in builds.items():
            ir = per_step(python)
            if ir > 0:
                out[name]["ir_step"] = ir
            elif python == sys.executable:
                sys.exit(f"callgrind counted no instruction in the binding's record ({python}): its symbol changed?")
            # a baseline whose binding names its recording call otherwise: no count (n/a in the table)
    return out


STIFFNESS_PROBE = r"""
import json
import geardyn
s = geardyn.presets.nrel_5mw_gearbox()
out = {}
for rtol in (1e-9, 1e-6, 1e-4):
    st = geardyn.simulate(s, t_end=0.2, rtol=rtol, samples_per_mesh=None, method="dop853").stats
    out[str(rtol)] = st["steps"] + st["rejected"]
print(json.dumps(out))
"""


def attempts_by_rtol(python: str) -> dict[str, int]:
    """Step attempts of 0.2 s simulated at rtol 1e-9, 1e-6, 1e-4: equal counts say that the
    step size is set by the stability of the fastest modes, not by the accuracy asked for."""
    r = subprocess.run([python, "-c", STIFFNESS_PROBE], capture_output=True, text=True, cwd="/", check=True)
    return json.loads(r.stdout.strip().splitlines()[-1])


def rev(python: str) -> str:
    """The commit of the checkout `python` runs from (its interpreter's geardyn)."""
    src = subprocess.run([python, "-c", "import geardyn, os; print(os.path.dirname(geardyn.__file__))"],
                         capture_output=True, text=True).stdout.strip()
    return subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True,
                          cwd=src or HERE).stdout.strip()


#: The load step's simulated time (s): long enough for its impacts and the ringing of every mode.
T_STEP = 0.05


def methods_table(rounds: int) -> list[str]:
    """auto, DOP853 and RODAS in this build, alternating, on the rated-torque run above and on a
    load step (from 60 % of the rated deflections: contact losses, impacts, every mode ringing),
    with the end states compared with DOP853's (state scales)."""
    cases = {"rated": T_END, "load_step": T_STEP}
    methods = ("auto", "dop853", "rodas")
    res = {(c, m): {"wall": float("inf")} for c in cases for m in methods}
    for _ in range(rounds):
        for (case, method) in res:
            r = run_probe(sys.executable, cases[case], method, case)
            res[case, method] = {**r, "wall": min(res[case, method]["wall"], r["wall"])}
    import numpy as np
    import geardyn
    scale = np.array(geardyn.model_info(geardyn.presets.nrel_5mw_gearbox())["state_scale"])
    lines = ["", "The same run and a load step (from 60 % of the rated static deflections, "
             f"{T_STEP:g} s: the meshes lose contact and impact, every mode rings) with each adaptive method "
             "at the same defaults (rtol 1e-9, events located, 50 samples per mesh period), this build, best of "
             f"{rounds} alternating rounds:", "",
             "| run | method | wall (s) | simulated s per wall s | step attempts | of them RODAS steps | switches | RHS evaluations | events | end state from DOP853's (state scales) |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for case, t_end in cases.items():
        ref = np.frombuffer(bytes.fromhex(res[case, "dop853"]["x_end"]))
        for method in methods:
            r = res[case, method]
            apart = float(np.max(np.abs(np.frombuffer(bytes.fromhex(r["x_end"])) - ref) / scale))
            lines.append(f"| {'rated torque' if case == 'rated' else 'load step'}, {t_end:g} s | {method} | {r['wall']:.3f} | "
                         f"{t_end / r['wall']:.3g} | {r['steps'] + r['rejected']} | {r['implicit']} | {r['switches']} | "
                         f"{r['rhs']} | {r['events']} | {apart:.1e} |")
    rated, step = res["rated", "rodas"], res["load_step", "rodas"]
    SUMMARY.append(f"NREL 5 MW gearbox with RODAS alone (`method=\"rodas\"`): {T_END / rated['wall']:.1f} simulated seconds "
                   f"per wall second at rated torque, {T_STEP / step['wall']:.3g} on a load step; "
                   f"`auto` {T_END / res['rated', 'auto']['wall']:.1f} and {T_STEP / res['load_step', 'auto']['wall']:.3g} "
                   f"(DOP853 {T_END / res['rated', 'dop853']['wall']:.1f} and {T_STEP / res['load_step', 'dop853']['wall']:.3g}).")
    return lines


#: Key numbers of the last report() (see benchmarks/run.py).
SUMMARY: list[str] = []


def report(baseline: str | None = None, rounds: int = 3) -> str:
    baseline = baseline or os.environ.get("GEARDYN_BASELINE_PYTHON")
    builds = {}
    if baseline:
        builds[f"baseline ({rev(baseline)})"] = baseline
    builds[f"this build ({rev(sys.executable)})"] = sys.executable
    res = measure(builds, rounds)
    load = os.getloadavg()
    names = list(builds)
    now = res[names[-1]]
    SUMMARY[:] = [f"NREL 5 MW gearbox, 20 s at rated torque (`simulate`'s defaults: events, recording): "
                  f"{T_END / now['wall']:.1f} simulated seconds per wall second"
                  + (f" ({T_END / res[names[0]]['wall']:.1f} at the baseline, measured in the same run)" if baseline else "")
                  + (f"; {now['ir_step']:.0f} instructions per DOP853 step attempt" if "ir_step" in now else "") + "."]
    lines = [f"{now['states']} states; {T_END:g} s simulated from the static equilibrium with `geardyn.simulate(s, "
             f"t_end=20)`, each build's defaults (this build `method=\"auto\"`, a baseline from before it DOP853), rtol "
             f"1e-9, contact events located, {now['samples']} samples recorded (50 per mesh period); wall time best of "
             f"{rounds} alternating rounds per build; instructions per DOP853 step attempt under callgrind "
             f"(`method=\"dop853\"`, the recording call only, 0.2 s against 0.4 s simulated). Load average during the "
             f"run {load[0]:.1f}, {load[1]:.1f}, {load[2]:.1f} on the cores the section names.", "",
             "| build | states | wall (s) | simulated s per wall s | step attempts | of them RODAS steps | RHS evaluations | events | instructions per DOP853 step attempt |",
             "|---|---|---|---|---|---|---|---|---|"]
    for name in names:
        r = res[name]
        ir = f"{r['ir_step']:.0f}" if "ir_step" in r else "n/a (no valgrind)"
        lines.append(f"| {name} | {r['states']} | {r['wall']:.3f} | {T_END / r['wall']:.1f} | {r['steps'] + r['rejected']} | "
                     f"{r.get('implicit', 0)} | {r['rhs']} | {r['events']} | {ir} |")
    lines += methods_table(rounds)
    by_rtol = attempts_by_rtol(sys.executable)
    lines += ["", "DOP853's step attempts over 0.2 s simulated against the tolerance (this build, `method=\"dop853\"`): "
              + ", ".join(f"rtol {k}: {v}" for k, v in by_rtol.items())
              + ". The step size hardly follows the tolerance: the explicit method's stability bound on the "
              "train's fastest modes sets it, so the cost per simulated second is the cost per step times a "
              "fixed step count."]
    if baseline:
        a, b = res[names[0]], res[names[-1]]
        import numpy as np
        import geardyn
        scale = np.array(geardyn.model_info(geardyn.presets.nrel_5mw_gearbox())["state_scale"])
        xa, xb = (np.frombuffer(bytes.fromhex(r["x_end"])) for r in (a, b))
        same = (f"end states {float(np.max(np.abs(xa - xb) / scale)):.1e} state scales apart between the builds' defaults"
                if xa.size == xb.size else
                f"the baseline's gearbox has {xa.size} states, this build's {xb.size} (the preset changed between them)")
        lines += ["", f"Speed-up {a['wall'] / b['wall']:.2f}x in wall time"
                  + (f", {a['ir_step'] / b['ir_step']:.2f}x in instructions per DOP853 step attempt"
                     if "ir_step" in b and "ir_step" in a else "")
                  + f"; {same}."]
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--baseline", help="the baseline checkout's interpreter")
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args()
    print(report(args.baseline, args.rounds))
