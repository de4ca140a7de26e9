"""Work-precision study: final-state error vs cost of geardyn RK4, geardyn DOP853
and the plain SciPy script (benchmarks/scipy_script.py) on the 8-DOF model.

Case: preset zhou2015 at 800 r/min with er = 1e-5 (periodic, no contact loss),
20 mesh periods from the static equilibrium; then a short case with contact
loss (er = 3e-5, 5 mesh periods) and the observed convergence orders.

Error of a final state x against the reference x_ref, in m: the maximum over
the 16 state components of |x - x_ref| converted to lengths, i.e. lateral
displacements in m, angles as arc lengths rb * th (th_d, th1 with rb1; th2,
th_l with rb2), velocities divided by the mesh frequency w_m (m/s / (rad/s) = m;
for angular rates rb * dth / w_m). This is b times the scaled error the solver
controls (state_scale). The positions-only maximum (8 components) is also shown.

Run: .venv/bin/python benchmarks/bench_work_precision.py  (prints markdown)
"""

from __future__ import annotations

import math
import time

import numpy as np

import geardyn
from geardyn.model import compiled, model_info
from geardyn.analysis.simulate import static_equilibrium

import scipy_script

TITLE = "Work-precision: final-state error vs cost (8-DOF model, 800 r/min)"

TARGET = 1e-8  # m
#: Key numbers of the last report() as sentences; benchmarks/run.py puts them in the
#: generated summary of docs/benchmarks.md, which docs/numerics.md refers to.
SUMMARY: list[str] = []
RK4_STEPS = (50, 100, 200, 400, 800, 1600, 3200)
DOP_RTOLS = (1e-2, 3e-3, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10, 1e-11, 1e-12)
SCIPY_RTOLS = (1e-2, 1e-3, 1e-4, 1e-6, 1e-8)
REF_RTOL, CHECK_RTOL = 1e-13, 1e-12
ROUNDS = 15  # interleaved timing rounds for geardyn runs (milliseconds each): best of 15
SCIPY_REPEATS = 2  # best-of for SciPy runs (0.1-1 s each)


class Case:
    def __init__(self, periods: float, **changes):
        self.p = geardyn.presets.zhou2015().replace(**changes)
        info = model_info(self.p)
        self.tm = info["mesh_period"]
        self.scale = np.asarray(info["state_scale"], float)
        self.to_m = self.p.b / self.scale  # component -> length (m)
        self.t_end = periods * self.tm
        self.periods = periods
        self.x0 = static_equilibrium(self.p)
        ref = self.dop(REF_RTOL)
        self.ref, self.ref_stats = ref.x[-1].copy(), ref.stats
        self.ref_unc = self.error(self.dop(CHECK_RTOL).x[-1])[0]

    def dop(self, rtol: float, t_end: float | None = None):
        t_end = self.t_end if t_end is None else t_end
        return geardyn.simulate(self.p, t_end=t_end, x0=self.x0, rtol=rtol, t_eval=[t_end])

    def rk4(self, n: int):
        return geardyn.simulate(self.p, t_end=self.t_end, x0=self.x0, method="rk4", steps_per_mesh=n,
                                save_every=1 << 40)

    def error(self, x) -> tuple[float, float]:
        e = np.abs(np.asarray(x) - self.ref) * self.to_m
        return float(e.max()), float(e[:8].max())


def best_of(fn, repeats: int):
    best, out = math.inf, None
    for _ in range(repeats):
        t = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t)
    return best, out


def points(case: Case, specs: list[tuple[str, object]], rounds: int = ROUNDS) -> list[dict]:
    """Runs each (method, setting) once for its result, then times all of them
    in `rounds` interleaved rounds (best time per point): a transient load on
    this shared 2-core machine then hits every point alike instead of a few."""
    runs = [(lambda s=s: case.rk4(s)) if m == "rk4" else (lambda s=s: case.dop(s)) for m, s in specs]
    out = []
    for (method, setting), fn in zip(specs, runs):
        tr = fn()
        st = tr.stats
        e, ep = case.error(tr.x[-1])
        out.append({"method": method, "setting": setting, "steps": st["steps"], "rejected": st["rejected"],
                    "rhs": st["rhs_evals"], "events": st["events"], "wall": math.inf, "err": e, "err_pos": ep})
    for _ in range(rounds):
        for d, fn in zip(out, runs):
            t = time.perf_counter()
            fn()
            d["wall"] = min(d["wall"], time.perf_counter() - t)
    return out


def scipy_point(case: Case, method: str, rtol: float) -> dict:
    wall, (x, nfev) = best_of(lambda: scipy_script.run(case.p, case.x0, 0.0, case.t_end, method=method, rtol=rtol),
                              SCIPY_REPEATS)
    e, ep = case.error(x)
    return {"method": f"scipy {method}", "setting": rtol, "steps": None, "rejected": None, "rhs": nfev,
            "events": None, "wall": wall, "err": e, "err_pos": ep}


def cost_at(points: list[dict], target: float, key: str, err: str = "err") -> tuple[float | None, str]:
    """Cost `key` at error `target` by log-log interpolation between the first
    point (in order of RHS evaluations, i.e. of the method's own setting) with
    err <= target and the one before it. Returns (value, note)."""
    pts = sorted(points, key=lambda d: d["rhs"])
    for i, d in enumerate(pts):
        if d[err] <= target:
            if i == 0:
                return d[key], "upper bound"
            a = pts[i - 1]
            u = (math.log(target) - math.log(a[err])) / (math.log(d[err]) - math.log(a[err]))
            return math.exp(math.log(a[key]) + u * (math.log(d[key]) - math.log(a[key]))), ""
    return None, "not reached"


def slope(xs, ys) -> float:
    """Least-squares slope of log10(ys) against log10(xs)."""
    return float(np.polyfit(np.log10(xs), np.log10(ys), 1)[0])


def fmt_setting(d: dict) -> str:
    if d["method"] == "rk4":
        return f"{d['setting']} steps/mesh"
    return f"rtol {d['setting']:.0e}"


def table(points: list[dict], case: Case, events: bool = False) -> list[str]:
    head = "| method | setting | steps (rejected) | steps / mesh period | RHS evals | wall (ms) | error (m) | position error (m) |"
    sep = "|---|---|---|---|---|---|---|---|"
    if events:
        head += " events |"
        sep += "---|"
    rows = [head, sep]
    for d in points:
        name = {"rk4": "geardyn rk4", "dop853": "geardyn dop853"}.get(d["method"], d["method"].replace("scipy", "SciPy"))
        steps = "-" if d["steps"] is None else f"{d['steps']} ({d['rejected']})"
        spm = "-" if d["steps"] is None else f"{d['steps'] / case.periods:.1f}"
        row = (f"| {name} | {fmt_setting(d)} | {steps} | {spm} | {d['rhs']} | {d['wall'] * 1e3:.3g} | "
               f"{d['err']:.2e} | {d['err_pos']:.2e} |")
        if events:
            row += f" {'-' if d['method'] == 'rk4' else d['events']} |"
        rows.append(row)
    return rows


def report() -> str:
    out: list[str] = []
    # ---------------- main case: periodic, er = 1e-5 ----------------
    c = Case(20, er=1e-5)
    rs = c.ref_stats
    def probe() -> float:  # fixed per-call cost of simulate(): a zero-length run
        return best_of(lambda: geardyn.simulate(c.p, t_end=1e-9 * c.tm, x0=c.x0, t_eval=[1e-9 * c.tm]), 20)[0]

    overhead = probe()
    rk4 = points(c, [("rk4", n) for n in RK4_STEPS])
    dop = points(c, [("dop853", r) for r in DOP_RTOLS])
    overhead = min(overhead, probe())
    # independent check of the reference: the separate Python RHS, SciPy DOP853
    scipy_script.run(c.p, c.x0, 0.0, c.tm, method="RK45", rtol=1e-3)  # warm-up (imports)
    x_chk, _ = scipy_script.run(c.p, c.x0, 0.0, c.t_end, method="DOP853", rtol=1e-11, atol=1e-11 * c.scale)
    indep = c.error(x_chk)[0]
    sp45 = [scipy_point(c, "RK45", r) for r in SCIPY_RTOLS]
    sp853 = [scipy_point(c, "DOP853", r) for r in SCIPY_RTOLS]

    out += [
        f"Preset `zhou2015().replace(er=1e-5)`, 800 r/min, from the static equilibrium over 20 mesh periods "
        f"(T_m = {c.tm * 1e3:.4g} ms, t_end = {c.t_end * 1e3:.4g} ms). "
        "Error (m): maximum over the 16 state components of |x(t_end) - x_ref(t_end)| in lengths: "
        "displacements in m, angles as arc lengths r_b th, velocities divided by w_m "
        "(this is b times the scaled error of the solver's own norm); *position error*: the maximum over "
        "the 8 position components only. "
        f"Reference: geardyn dop853 at rtol {REF_RTOL:g}; it differs from the rtol {CHECK_RTOL:g} run by "
        f"{c.ref_unc:.1e} m and from SciPy DOP853 at rtol 1e-11 (the independent Python RHS) by {indep:.1e} m, "
        f"so its own error is below ~{max(c.ref_unc, 1e-18):.0e} m. "
        f"Events: the reference run locates {rs['events']} state events ({rs['contact_losses']} contact losses, "
        f"{rs['impacts']} impacts): {'no contact loss at er = 1e-5, ' if rs['events'] == 0 else ''}"
        "the only discontinuities are the switches of the rectangular mesh stiffness "
        "(two per mesh period), which DOP853 lands on and RK4 steps across.",
        "",
        f"geardyn times: best of {ROUNDS} `simulate(..., x0=x0, t_eval=[t_end])` calls, timed in interleaved rounds "
        "over all rows (RK4: `save_every` "
        f"larger than the run), including a fixed per-call cost of {overhead * 1e3:.2f} ms (a zero-length run). "
        f"SciPy: `scipy_script.run` (solve_ivp with the numpy RHS, its default atol = 1e-12), "
        f"{'one run' if SCIPY_REPEATS == 1 else f'best of {SCIPY_REPEATS}'} each (after a warm-up run); "
        "RHS evals = `nfev`. SciPy knows nothing of the stiffness switches; its step control finds them "
        "by rejecting steps.",
        "",
    ]
    out += table(rk4 + dop + sp45 + sp853, c)

    # cost at the target error
    methods = [("geardyn dop853", dop), ("geardyn rk4", rk4), ("SciPy RK45", sp45), ("SciPy DOP853", sp853)]
    costs = {name: (cost_at(pts, TARGET, "wall"), cost_at(pts, TARGET, "rhs")) for name, pts in methods}
    pos = {name: cost_at(pts, TARGET, "wall", "err_pos") for name, pts in methods}
    (w0, _), (r0, _) = costs["geardyn dop853"]
    p0, p0_note = pos["geardyn dop853"]
    ge = ">= " if p0_note else ""  # ratios against an upper bound are lower bounds
    out += ["", f"Cost at an error of {TARGET:g} m (log-log interpolation between the two table rows that bracket it; "
            "last column: the same for the position error, where dop853's cost is only an upper bound because "
            "its loosest run is already below the target):", "",
            "| method | wall (ms) | RHS evals | wall / geardyn dop853 | RHS evals / geardyn dop853 "
            "| position error: wall (ms), ratio |",
            "|---|---|---|---|---|---|"]
    for name, ((w, nw), (r, nr)) in costs.items():
        pw, pn = pos[name]
        pcol = "-" if pw is None else f"{'<= ' if pn else ''}{pw * 1e3:.3g}, {'' if pw == p0 else ge}{pw / p0:.3g}"
        if w is None or r is None:
            out.append(f"| {name} | {nw} | {nr} | - | - | {pcol} |")
            continue
        note = f" ({nw})" if nw else ""
        out.append(f"| {name} | {w * 1e3:.3g}{note} | {r:.0f} | {w / w0:.3g} | {r / r0:.3g} | {pcol} |")
    best_sp = min((costs[k][0][0] for k in ("SciPy RK45", "SciPy DOP853") if costs[k][0][0]), default=None)
    wr = costs["geardyn rk4"][0][0]
    out += [""]
    if wr and best_sp:
        out.append(
            f"Ratios at {TARGET:g} m: rk4 / dop853 = {wr / w0:.3g}x in wall time "
            f"({costs['geardyn rk4'][1][0] / r0:.3g}x in RHS evaluations; target >= 10x); "
            f"best SciPy / dop853 = {best_sp / w0:.3g}x in wall time (target >= 1000x). "
            f"Without the fixed per-call cost of simulate() the dop853 time would be {(w0 - overhead) * 1e3:.3g} ms "
            f"(rk4 / dop853 {(wr - overhead) / (w0 - overhead):.3g}x, SciPy / dop853 {best_sp / (w0 - overhead):.3g}x).")

    # per-step cost on a longer run (amortizes the per-call cost); with and
    # without the event checks (identical step sequences here: no events)
    tl_end = 200 * c.tm
    m = compiled(c.p)
    fns = [lambda: c.dop(1e-9, t_end=tl_end),
           lambda: m.integrate_dop853(c.x0, 0.0, tl_end, rtol=1e-9, t_eval=np.array([tl_end]), events=False),
           lambda: m.integrate_rk4(c.x0, 0.0, tl_end, c.tm / 100, 1 << 40)]
    best, res = [math.inf] * 3, [None] * 3
    for _ in range(ROUNDS):  # interleaved, best of ROUNDS
        for j, fn in enumerate(fns):
            t = time.perf_counter()
            res[j] = fn()
            best[j] = min(best[j], time.perf_counter() - t)
    (wl, wn, wk), tl, stn, stk = best, res[0], res[1][2], res[2][2]
    st = tl.stats
    att = st["steps"] + st["rejected"]
    out += ["", f"Cost per step, 200 mesh periods (per-call cost subtracted): dop853 rtol 1e-9 takes {st['steps']} steps + "
            f"{st['rejected']} rejected ({st['rejected'] / att:.0%} of the attempts) in {wl * 1e3:.3g} ms: "
            f"{(wl - overhead) / att * 1e6:.2f} us per attempt, {(wl - overhead) / st['rhs_evals'] * 1e9:.0f} ns per RHS "
            f"evaluation ({st['rhs_evals'] / att:.1f} RHS evaluations per attempt); with the event checks off "
            f"(same {stn['steps']} steps) {(wn - overhead) / att * 1e6:.2f} us per attempt. "
            f"RK4 at 100 steps/mesh: {(wk - overhead) / stk['steps'] * 1e9:.0f} ns per step, "
            f"{(wk - overhead) / stk['rhs_evals'] * 1e9:.0f} ns per RHS evaluation."]

    # ---------------- contact loss: er = 3e-5, 5 mesh periods ----------------
    cl = Case(5, er=3e-5)
    rsc = cl.ref_stats
    rk4c = points(cl, [("rk4", n) for n in RK4_STEPS + (6400, 12800)])
    dopc = points(cl, [("dop853", r) for r in DOP_RTOLS])
    out += ["", "### With contact loss: er = 3e-5, 5 mesh periods", "",
            f"Same error definition; reference dop853 rtol {REF_RTOL:g} with {rsc['events']} located events "
            f"({rsc['contact_losses']} contact losses, {rsc['impacts']} impacts, {rsc['back_impacts']} back impacts), "
            f"uncertainty {cl.ref_unc:.1e} m (difference to rtol {CHECK_RTOL:g}). RK4 reads the contact state "
            "from the state at every stage and locates nothing (no event count).", ""]
    out += table(rk4c + dopc, cl, events=True)
    # a grazing case: shallow separations can fall between the interior event samples of a long step
    gz = Case(5, er=4.8e-5)
    te = np.linspace(0.0, gz.t_end, 50001)[1:]
    dref = geardyn.simulate(gz.p, t_end=gz.t_end, x0=gz.x0, rtol=REF_RTOL, t_eval=te).delta
    sep = np.flatnonzero(np.diff((dref < gz.p.b).astype(int)))
    seps = [((te[b] - te[a]) / gz.tm, gz.p.b - dref[a:b + 1].min()) for a, b in zip(sep[::2], sep[1::2])]
    short = min(seps) if seps else (float("nan"), float("nan"))
    ev = []
    for r in DOP_RTOLS:
        tr = gz.dop(r)
        ev.append((r, tr.stats["events"], tr.stats["steps"] / gz.periods, gz.error(tr.x[-1])[0]))
    out += ["", f"Grazing: at er = 4.8e-5 (5 mesh periods) the reference locates {gz.ref_stats['events']} events; "
            f"its shortest separation lasts {short[0]:.3f} T_m and is {short[1]:.1e} m deep. "
            "Per rtol, dop853 locates (events, steps per mesh period, error in m): "
            + "; ".join(f"{r:.0e}: {e}, {spm:.1f}, {err:.1e}" for r, e, spm, err in ev)
            + ". A separation shorter than the spacing of the 3 interior event samples of a step "
            "(h / 4) can be missed: the step is then integrated in contact through it."]

    # ---------------- observed orders ----------------
    sm = Case(20, er=1e-5, stiffness="harmonic")
    rk4s = points(sm, [("rk4", n) for n in (50, 100, 200, 400, 800)], rounds=0)
    dops = points(sm, [("dop853", r) for r in DOP_RTOLS], rounds=0)

    def orders(rk, dp):
        return (slope([d["setting"] for d in rk], [d["err"] for d in rk]),
                slope([d["setting"] for d in dp], [d["err"] for d in dp]))

    rows = [("harmonic stiffness (smooth field), er = 1e-5, 20 T_m", rk4s, dops, "50-800"),
            ("rectangular stiffness, er = 1e-5, 20 T_m (no contact loss)", rk4, dop, "50-3200"),
            ("rectangular stiffness, er = 3e-5, 5 T_m (contact loss)", rk4c, dopc, "50-12800")]
    out += ["", "### Observed orders", "",
            "Least-squares slopes of log error against log (RK4 steps per mesh period) and log rtol (DOP853). "
            "RK4 is 4th order (slope -4) only when the vector field is smooth; every discontinuity inside a step "
            "(stiffness switch off the step grid, contact change) makes it first order (slope -1). "
            "DOP853 error stays proportional to rtol (slope ~1) because its steps never straddle a discontinuity.",
            "", "| case | RK4 slope (steps/mesh range) | DOP853 slope vs rtol (1e-2..1e-12) |", "|---|---|---|"]
    slopes = []
    for name, rk, dp, rng in rows:
        a, b = orders(rk, dp)
        slopes.append((a, b))
        out.append(f"| {name} | {a:.2f} ({rng}) | {b:.2f} |")

    # the key numbers, for the generated summary
    def ratio_range(pts, case):  # final-state error / (rtol b), DOP853 rtol 1e-3 .. 1e-12
        r = [d["err"] / (d["setting"] * case.p.b) for d in pts if d["setting"] <= 1e-3]
        return min(r), max(r)

    spm = {r: (next(d for d in dop if d["setting"] == r)["steps"] / c.periods,
               next(d for d in dopc if d["setting"] == r)["steps"] / cl.periods) for r in (1e-3, 1e-6, 1e-9, 1e-12)}
    lo1, hi1 = ratio_range(dop, c)
    lo2, hi2 = ratio_range(dopc, cl)
    SUMMARY[:] = [
        f"A `simulate()` call has a fixed cost of {overhead * 1e6:.0f} us (a zero-length run).",
        f"DOP853 at rtol 1e-9 over 200 mesh periods: {(wl - overhead) / st['rhs_evals'] * 1e9:.0f} ns per RHS "
        f"evaluation (the method's own work included), {(wl - overhead) / att * 1e6:.2f} us per step attempt; "
        f"RK4: {(wk - overhead) / stk['steps'] * 1e9:.0f} ns per step, {(wk - overhead) / stk['rhs_evals'] * 1e9:.0f} ns "
        "per RHS evaluation.",
        "DOP853 steps per mesh period from the static equilibrium (er = 1e-5, 20 T_m, no contact loss / "
        "er = 3e-5, 5 T_m, contact loss): "
        + "; ".join(f"rtol {r:.0e}: {a:.1f} / {b:.1f}" for r, (a, b) in spm.items()) + ".",
        f"Final-state error / (rtol b), rtol 1e-3 .. 1e-12: {lo1:.2g} to {hi1:.2g} (er = 1e-5, 20 T_m) and "
        f"{lo2:.2g} to {hi2:.2g} (er = 3e-5, 5 T_m); DOP853 slopes of log error against log rtol "
        f"{slopes[1][1]:.2f} and {slopes[2][1]:.2f}; RK4 slopes {slopes[0][0]:.2f} (smooth field), "
        f"{slopes[1][0]:.2f} and {slopes[2][0]:.2f} (stiffness switches, contact loss).",
    ]
    if wr and best_sp:
        SUMMARY.append(
            f"At a final-state error of {TARGET:g} m (er = 1e-5, 20 T_m): geardyn DOP853 {w0 * 1e3:.3g} ms and "
            f"{r0:.0f} RHS evaluations; RK4 {wr * 1e3:.3g} ms, {wr / w0:.3g}x the wall time and "
            f"{costs['geardyn rk4'][1][0] / r0:.3g}x the RHS evaluations ({(wr - overhead) / (w0 - overhead):.3g}x "
            f"without the per-call cost; target 10x); the best SciPy script {best_sp * 1e3:.3g} ms, "
            f"{best_sp / w0:.3g}x the wall time of DOP853 (target 1000x) with "
            f"{min(costs[k][1][0] for k in ('SciPy RK45', 'SciPy DOP853') if costs[k][1][0]) / r0:.3g}x its RHS "
            "evaluations.")
    return "\n".join(out) + "\n"


if __name__ == "__main__":
    print(report())
