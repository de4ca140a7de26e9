"""Craig-Bampton reduction of beam shafts (docs/model.md, "Reduction of beam shafts"): the geared
rotor of examples/geared_beam_rotor_fine.toml (two shafts of 20 elements) full, reduced with N = 2, 4,
8 fixed-interface modes per shaft, and its lumped equivalent (the same bodies on torsional shafts,
the gears' lateral support the full shafts' static stiffness at the gear nodes): the natural
frequencies' error against the full model, the nonlinear response's difference (the mesh force over
the last mesh periods of a run from the static equilibrium), and the cost of one DOP853 run (steps,
right-hand-side evaluations, wall time) as ratios measured in one run. The step size of an explicit
method on this stiff system is bounded by the highest frequency the model keeps: each model's largest
|lambda| of the linearization is reported with its mean step times it.

Run: .venv/bin/python benchmarks/beam_reduction.py   (prints a markdown report; `benchmarks/run.py
beam_reduction` writes it into docs/benchmarks.md)
"""

from __future__ import annotations

import inspect
import os
import time
from pathlib import Path

import numpy as np

import geardyn
from geardyn.model import compiled
from geardyn.system.load import load_system

TITLE = "Reduction of beam shafts: error and cost of a geared FE rotor"
EXAMPLE = Path(__file__).resolve().parent.parent / "examples" / "geared_beam_rotor_fine.toml"
#: The run: from the static equilibrium over this many mesh periods, the last `TAIL` compared.
PERIODS, TAIL, RTOL = 60, 20, 1e-8
#: The natural frequencies compared: the lowest (the full model's up to 7.6 kHz, the mesh frequency 1 kHz).
LOWEST = 20
#: A looser tolerance: a step bounded by stability hardly changes with it, one bounded by accuracy grows.
LOOSE = 1e-5
SUMMARY: list[str] = []
#: The former boundary (every DOF of the kept nodes, `boundary = "nodes"`) beside the default.
NODES = "N = 4, boundary nodes"


def _system(d: dict) -> geardyn.System:
    """A system from a description (its empty sections that `System` does not take left out)."""
    takes = inspect.signature(geardyn.System.__init__).parameters
    return geardyn.System.from_dict({k: v for k, v in d.items() if k in takes or v})


def with_modes(s: geardyn.System, modes: int | None, boundary: str | None = None) -> geardyn.System:
    """The system with `modes` on every beam shaft (None: the full shafts) and its `boundary` (None: the
    default, the DOFs something acts on; "nodes": every DOF of the kept nodes)."""
    d = s.to_dict()
    for e in d["shaft"]:
        e.pop("modes", None)
        e.pop("boundary", None)
        if modes is not None:
            e["modes"] = modes
            e["boundary"] = boundary
    return _system(d)


def lumped(full: geardyn.System) -> geardyn.System:
    """The lumped equivalent: drive_end - kt1 - pinion | mesh | wheel - kt2 - load_end; the gears lateral
    on bearings of the full model's static lateral stiffness at their nodes (the shaft in bending on its
    two bearings), the journals between the bearings left out."""
    d = full.to_dict()
    lin = compiled(full).linearization()
    labels = list(lin["labels"])
    k = sum(np.asarray(v) for name, v in lin["elements"].items() if not name.startswith("meshes"))
    lateral = [i for i, n in enumerate(labels) if not n.endswith(".th")]
    kl = k[np.ix_(lateral, lateral)]
    flex = np.linalg.inv(kl)
    pos = {labels[i]: p for p, i in enumerate(lateral)}
    bodies = {b["name"]: b for b in d["body"]}
    sh = {e["name"]: e for e in d["shaft"]}

    def kt(shaft: dict, a: int, b: int) -> float:
        g = shaft["E"] / (2 * (1 + shaft["nu"]))
        return 1.0 / sum(e["L"] / (g * np.pi * (e["od"] ** 4 - e.get("id", 0.0) ** 4) / 32)
                         for e in shaft["elements"][a:b])

    def node(name: str) -> str:
        return bodies[name]["at"]

    def gear(name: str, k_lat: float, shaft: dict) -> dict:
        b = {k: v for k, v in bodies[name].items() if k not in ("at", "Id")}
        m_shaft = sum(shaft["rho"] * np.pi / 4 * (e["od"] ** 2 - e.get("id", 0.0) ** 2) * e["L"] for e in shaft["elements"])
        return {**b, "lateral": True, "mass": b["mass"] + 0.5 * m_shaft}

    ky = {g: 1.0 / flex[pos[f"{node(g)}.y"], pos[f"{node(g)}.y"]] for g in ("pinion", "wheel")}
    kx = {g: 1.0 / flex[pos[f"{node(g)}.x"], pos[f"{node(g)}.x"]] for g in ("pinion", "wheel")}
    out = {
        "speed": d["speed"],
        "body": [{k: v for k, v in bodies["drive_end"].items() if k not in ("at", "Id")},
                 gear("pinion", ky["pinion"], sh["s1"]), gear("wheel", ky["wheel"], sh["s2"]),
                 {k: v for k, v in bodies["load_end"].items() if k not in ("at", "Id")}],
        "bearing": [{"body": g, "kx": kx[g], "ky": ky[g], "cx": 1600.0, "cy": 1600.0} for g in ("pinion", "wheel")],
        "shaft": [{"body_a": "drive_end", "body_b": "pinion", "kt": kt(sh["s1"], 0, 10), "ct": 0.0},
                  {"body_a": "wheel", "body_b": "load_end", "kt": kt(sh["s2"], 10, 20), "ct": 0.0}],
        "mesh": d["mesh"], "torque": d["torque"],
    }
    for b in out["body"]:
        b.pop("lateral", None) if b["name"] in ("drive_end", "load_end") else None
    return geardyn.System.from_dict(out)


def frequencies(s: geardyn.System) -> np.ndarray:
    m = geardyn.modes(s)
    return np.sort(m.frequencies_hz[~m.rigid])


def largest_rate(s: geardyn.System) -> float:
    """The largest |lambda| of the linearization (1/s; lambda = -zeta w +- i w sqrt(1 - zeta^2) of a mode
    of circular frequency w): the fastest dynamics the model keeps, which bounds an explicit step."""
    m = geardyn.modes(s)
    lam = m.lambdas if m.lambdas is not None else np.sqrt(np.abs(m.eigenvalues))
    return float(np.max(np.abs(lam)))


def steps_at(s: geardyn.System, rtol: float) -> int:
    """The DOP853 steps of the same run at another tolerance."""
    tm = s.mesh_period
    return geardyn.simulate(s, t_end=PERIODS * tm, t_eval=np.array([PERIODS * tm]), rtol=rtol).stats["steps"]


def run(s: geardyn.System, repeat: int = 3) -> dict:
    tm = s.mesh_period
    t_eval = np.linspace((PERIODS - TAIL) * tm, PERIODS * tm, 40 * TAIL + 1)
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        tr = geardyn.simulate(s, t_end=PERIODS * tm, t_eval=t_eval, rtol=RTOL)
        best = min(best, time.perf_counter() - t0)
    f = np.asarray(tr.mesh_force).reshape(len(tr.t), -1)[:, 0]
    return {"wall": best, "steps": tr.stats["steps"], "rhs": tr.stats["rhs_evals"], "force": f,
            "losses": tr.stats["contact_losses"], "dofs": s.n_states // 2, "h": PERIODS * tm / tr.stats["steps"]}


def measure() -> dict:
    base = load_system(EXAMPLE)
    full = with_modes(base, None)
    models = {"full": full, **{f"N = {n}": with_modes(base, n) for n in (2, 4, 8)},
              NODES: with_modes(base, 4, "nodes"), "lumped": lumped(full)}
    ff = frequencies(full)
    freq = {}
    for name, s in models.items():
        if name in ("full", "lumped"):
            continue
        f = frequencies(s)[:LOWEST]
        e = np.abs(f - ff[:LOWEST]) / ff[:LOWEST]
        freq[name] = (float(np.max(e[:4])), float(np.max(e)), f[:6])
    runs = {name: run(s) for name, s in models.items()}
    rates = {name: largest_rate(s) for name, s in models.items()}
    for name in ("full", "N = 4", NODES, "lumped"):
        runs[name]["loose"] = steps_at(models[name], LOOSE)
    ref = runs["full"]["force"]
    for name, r in runs.items():
        r["force_diff"] = float(np.sqrt(np.mean((r["force"] - ref) ** 2)) / np.sqrt(np.mean(ref ** 2)))
        r["rms"] = float(np.sqrt(np.mean(r["force"] ** 2)))
    return {"ff": ff, "freq": freq, "runs": runs, "rates": rates,
            "load": os.getloadavg()[0]}


def report() -> str:
    r = measure()
    runs, full = r["runs"], r["runs"]["full"]
    lines = [
        f"The geared rotor of `examples/geared_beam_rotor_fine.toml` (two shafts of 20 Timoshenko elements, "
        f"the bodies at nodes 0, 10, 20); DOP853 at rtol {RTOL:g} from the static equilibrium over {PERIODS} mesh "
        f"periods, the mesh force compared over the last {TAIL}; the lumped equivalent: the same four bodies on "
        "torsional shafts, the gears lateral on the full shafts' static stiffness at their nodes. Load average "
        f"{r['load']:.2f}. Command: `.venv/bin/python benchmarks/run.py beam_reduction` (the script alone: "
        "`.venv/bin/python benchmarks/beam_reduction.py`).",
        "",
        f"Natural frequencies: the full model's lowest {LOWEST} (up to {r['ff'][LOWEST - 1]:.0f} Hz; the lowest six "
        + ", ".join(f"{x:.1f}" for x in r["ff"][:6]) + " Hz) against the reduced models':",
        "",
        f"| model | largest relative error, lowest 4 | largest relative error, lowest {LOWEST} | lowest six (Hz) |",
        "|---|---|---|---|",
    ]
    for name, (e4, err, f) in r["freq"].items():
        lines.append(f"| {name} | {e4:.2e} | {err:.2e} | " + ", ".join(f"{x:.1f}" for x in f) + " |")
    lines += [
        "",
        "Cost of the run and the response (the mesh force's RMS difference from the full model's over its RMS):",
        "",
        "| model | DOFs | largest \\|lambda\\| (1/s) | mean step h (s) | h \\|lambda\\| | steps | RHS evaluations "
        "| wall (s) | RHS / full | wall / full | mesh force RMS (N) | difference |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for name, x in runs.items():
        lam = r["rates"][name]
        lines.append(f"| {name} | {x['dofs']} | {lam:.3g} | {x['h']:.3g} | {x['h'] * lam:.2f} | {x['steps']} | "
                     f"{x['rhs']} | {x['wall']:.3f} | {x['rhs'] / full['rhs']:.3f} | {x['wall'] / full['wall']:.3f} | "
                     f"{x['rms']:.1f} | {x['force_diff']:.2e} |")
    n4, lp, nn = runs["N = 4"], runs["lumped"], runs[NODES]
    err4 = r["freq"]["N = 4"][1]
    SUMMARY[:] = [
        f"Reduction of beam shafts (2 x 20 elements, 210 DOFs): N = 4 modes per shaft ({n4['dofs']} DOFs) keeps "
        f"the lowest {LOWEST} natural frequencies within {err4:.1e} and the mesh force within {n4['force_diff']:.1e} (RMS) "
        f"of the full model, at {n4['wall'] / full['wall']:.3f}x its wall time and {n4['rhs'] / full['rhs']:.3f}x "
        f"its RHS evaluations; the lumped equivalent {lp['wall'] / full['wall']:.3f}x and "
        f"{lp['rhs'] / full['rhs']:.3f}x ({n4['wall'] / lp['wall']:.1f}x the lumped model's wall time with "
        f"{n4['rhs'] / lp['rhs']:.2f}x its RHS evaluations; with every DOF of the kept nodes physical, "
        f"boundary = \"nodes\", {nn['dofs']} DOFs: {nn['wall'] / full['wall']:.3f}x and {nn['rhs'] / full['rhs']:.3f}x). "
        "The mean DOP853 step times the largest |lambda| of the linearization: "
        f"{full['h'] * r['rates']['full']:.2f} full ({r['rates']['full']:.3g} 1/s), "
        f"{n4['h'] * r['rates']['N = 4']:.2f} reduced ({r['rates']['N = 4']:.3g} 1/s), "
        f"{lp['h'] * r['rates']['lumped']:.2f} lumped ({r['rates']['lumped']:.3g} 1/s); steps at rtol {LOOSE:g} over "
        f"those at {RTOL:g}: {full['loose'] / full['steps']:.2f} full, {n4['loose'] / n4['steps']:.2f} reduced, "
        f"{lp['loose'] / lp['steps']:.2f} lumped."]
    lines += [
        "",
        f"The full shafts keep dynamics up to |lambda| = {r['rates']['full']:.3g} 1/s (the short elements' "
        f"highest modes); DOP853's mean step times it is {full['h'] * r['rates']['full']:.2f}, and at rtol {LOOSE:g} "
        f"it takes {full['loose'] / full['steps']:.2f} of the steps it takes at {RTOL:g} (reduced "
        f"{n4['loose'] / n4['steps']:.2f}, lumped {lp['loose'] / lp['steps']:.2f}): where the ratio is near 1 the "
        "explicit method's stability on the fastest retained dynamics sets the step, not the tolerance. The reduction removes the condensed nodes' modes above the N "
        f"retained ones; what is left fastest are the kept nodes' own motions on the constraint modes "
        f"({r['rates']['N = 4']:.3g} 1/s with N = 4), and the mean step grows "
        f"{n4['h'] / full['h']:.2f}x. With every DOF of the kept nodes physical (boundary = \"nodes\") the fastest "
        f"are the tilts of the shafts' end nodes on their constraint modes ({r['rates'][NODES]:.3g} 1/s: a small "
        "rotary inertia on the bending stiffness, nothing outside the shaft acting on them); the default condenses "
        "a kept node's tilts unless a bearing's tilting coefficients, a coupling or a helical mesh act on them. "
        f"The reduced block ({n4['dofs'] // 2} x {n4['dofs'] // 2} per shaft with N = 4) couples more DOFs per row "
        "than the band (the products run over the nonzeros of both: the bending planes and the torsion stay "
        f"uncoupled), so an RHS evaluation costs {1e6 * n4['wall'] / n4['rhs']:.2f} us against "
        f"{1e6 * full['wall'] / full['rhs']:.2f} us full (banded, 105 DOFs per shaft) and "
        f"{1e6 * lp['wall'] / lp['rhs']:.2f} us lumped (wall over evaluations, the method's own work included).",
    ]
    return "\n".join(lines) + "\n"


if __name__ == "__main__":
    print(report())
    print("\n".join(SUMMARY))
