"""The paper's claims, each checked against the computed data.

A claim is the paper's own statement (its text, quoted or closely
paraphrased) and a check that computes, from the stored results, the measured
evidence and a verdict: "reproduced" (the measured fraction or trend agrees,
>= 70 %), "partly" (>= 30 %, or the trend but not the range), or "not".
Nothing here is a stored answer: every number comes from the data."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

CODES = {"periodic": (0,), "quasi-periodic": (1,), "chaotic": (2,), "non-periodic": (1, 2)}
REPRODUCED, PARTLY, NOT = "reproduced", "partly", "not reproduced"

REASON = (
    "The paper leaves the contact ratio, k_d/k_s, the excitation phases, the transient length and the RK4 step "
    "open (docs/model.md gives geardyn's documented choices); it judged motion types by eye from fixed-step runs, "
    "while geardyn locates every contact event and decides by Poincare periodicity, the 0-1 test and, where "
    "computed, the largest Lyapunov exponent. A claim that is not reproduced most likely depends on one of those "
    "undetermined values (see the sensitivity section) or on the paper's reading of its own diagrams."
)
#: Short, claim-type specific likely reasons for a claim that does not hold.
REASONS = {
    "motion": "motion types shift with the undetermined stiffness shape and transient; a period-1 motion dominated by "
              "f_r sampled once per mesh period (not per revolution) shows z1 points and reads as nT- or quasi-periodic",
    "dominant": "the ranking of the spectral lines depends on the undetermined stiffness ratio and phases",
    "trend": "the amplitude trend depends on where the motion type changes along the sweep",
    "crossing": "the crossing point depends on the undetermined phases of the torque and error excitations",
    "point": "the motion at one operating point is sensitive to the undetermined values (see the sweep around it)",
    "peaks": "the ranking of the spectral lines depends on the undetermined stiffness ratio and phases",
    "speed": "the speed trend compares motion types across sweeps, each sensitive to the undetermined values",
    "fig4": "the amplitude ratio depends on the lateral coupling, the bearing values and the eccentricity",
}


@dataclass(frozen=True)
class Verdict:
    claim_id: str
    fig: str
    claim: str
    verdict: str
    evidence: str
    measured: dict

    def to_dict(self) -> dict:
        return self.__dict__.copy()


def _param(ds) -> str:
    import json

    return json.loads(ds.attrs["spec_json"])["params"][0]


def _in(ds, lo, hi):
    x = ds[_param(ds)].values
    return (x >= lo - 1e-15 * abs(hi)) & (x <= hi + 1e-15 * abs(hi))


def motion_fraction(ds, lo, hi, kind) -> tuple[float, int, int]:
    sel = _in(ds, lo, hi)
    m = ds["motion"].values[sel]
    hit = int(np.isin(m, CODES[kind]).sum())
    return (hit / len(m) if len(m) else float("nan")), hit, int(len(m))


def amp_at(ds, order: float, coord: str = "y1") -> np.ndarray:
    """Amplitude at `order` x f_r (the nearest bin) for every swept value."""
    orders = ds["order"].values
    i = int(np.argmin(np.abs(orders - order)))
    return ds["amplitude"].sel(coord=coord).isel(frequency=i).values


def rank_of(ds, order: float, coord: str = "y1") -> np.ndarray:
    """Rank (1 = largest) of the bin at `order` x f_r among all non-DC bins, per swept value."""
    amp = ds["amplitude"].sel(coord=coord).values[:, 1:]
    orders = ds["order"].values[1:]
    i = int(np.argmin(np.abs(orders - order)))
    return (amp > amp[:, [i]]).sum(axis=1) + 1


def _verdict(frac: float) -> str:
    if not np.isfinite(frac):
        return NOT
    return REPRODUCED if frac >= 0.7 else PARTLY if frac >= 0.3 else NOT


def _classes(ds, lo, hi) -> str:
    sel = _in(ds, lo, hi)
    m = ds["motion"].values[sel]
    names = {0: "periodic", 1: "quasi-periodic", 2: "chaotic", -1: "failed"}
    parts = [f"{int((m == c).sum())} {names[c]}" for c in (0, 1, 2, -1) if (m == c).any()]
    return ", ".join(parts) or "no values"


def motion_claim(cid, fig, text, lo, hi, kind, unit, probe: str | None = None) -> "Claim":
    def check(res):
        ds = res[fig]
        frac, hit, n = motion_fraction(ds, lo, hi, kind)
        ev = (f"{hit} of {n} values in [{lo:g}, {hi:g}] {unit} are {kind} ({100 * frac:.0f} %); "
              f"all classes there: {_classes(ds, lo, hi)}")
        measured = {"fraction": frac, "hits": hit, "values": n}
        if probe and probe in res:
            pr = res[probe]
            ev += (f". At {pr['param']} = {pr['value']:g} {unit} the motion is {pr['excitation']['label']} at the "
                   f"excitation section ({_points(pr['excitation']['distinct_points'])}), while a section "
                   f"once per mesh period shows {pr['mesh']['distinct_points']} distinct points of "
                   f"{pr['mesh']['samples']} ({pr['mesh']['label']})")
            measured["mesh_section"] = pr["mesh"]
        return _verdict(frac), ev, measured

    return Claim(cid, fig, text, check, "motion")


def dominant_claim(cid, fig, text, lo, hi, first: str, second: str | None, unit) -> "Claim":
    """`first` has the largest amplitude (and `second` the second largest) in [lo, hi]."""

    def check(res):
        ds = res[fig]
        z1 = _z1(ds)
        order = {"f_r": 1.0, "f_m": float(z1)}
        sel = _in(ds, lo, hi)
        ok = rank_of(ds, order[first])[sel] == 1
        if second:
            ok &= rank_of(ds, order[second])[sel] == 2
        frac = float(ok.mean()) if ok.size else float("nan")
        what = f"{first} largest" + (f" and {second} second" if second else "")
        return _verdict(frac), f"{what} at {int(ok.sum())} of {ok.size} values in [{lo:g}, {hi:g}] {unit} ({100 * frac:.0f} %)", {"fraction": frac}

    return Claim(cid, fig, text, check, "dominant")


def trend_claim(cid, fig, text, order_name: str) -> "Claim":
    """The amplitude at f_r or f_m increases over the sweep (Spearman rank correlation > 0.5)."""

    def check(res):
        ds = res[fig]
        order = 1.0 if order_name == "f_r" else float(_z1(ds))
        a = amp_at(ds, order)
        x = ds[_param(ds)].values
        rho = _spearman(x, a)
        v = REPRODUCED if rho > 0.5 else PARTLY if rho > 0.0 else NOT
        return v, f"rank correlation of the {order_name} amplitude with {_param(ds)}: {rho:+.2f} (from {a[0]:.3g} to {a[-1]:.3g} m)", {"spearman": rho}

    return Claim(cid, fig, text, check, "trend")


def crossing_claim(cid, fig, text, at: float, unit) -> "Claim":
    """The f_r amplitude exceeds the f_m amplitude from about `at` on."""

    def check(res):
        ds = res[fig]
        fr, fm = amp_at(ds, 1.0), amp_at(ds, float(_z1(ds)))
        x = ds[_param(ds)].values
        above = fr > fm
        idx = np.nonzero(above & np.concatenate([[True], ~above[:-1]]))[0]
        first = float(x[idx[-1]]) if len(idx) and above[idx[-1]:].all() else None
        if first is None:
            return NOT, "the f_r amplitude does not stay above f_m to the end of the sweep", {"crossing": None}
        span = x[-1] - x[0]
        v = REPRODUCED if abs(first - at) <= 0.1 * span else PARTLY
        return v, f"f_r exceeds f_m from {first:g} {unit} on (paper: {at:g} {unit})", {"crossing": first}

    return Claim(cid, fig, text, check, "crossing")


def point_claim(cid, fig, text, kind) -> "Claim":
    def check(res):
        an = res[fig]
        cl = an["classification"]
        label = cl["label"]
        is_kind = (kind == "chaotic" and label == "chaotic") or (kind == "periodic" and label.startswith("period-"))
        lt = an.get("lyapunov_tangent", {})
        lb = an.get("lyapunov_two_trajectory", {})
        ev = (f"{label} ({cl['distinct_points']} distinct section points), lambda_max = "
              f"{lt.get('exponent_per_s', float('nan')):.3g} +- {lt.get('stderr_per_s', float('nan')):.2g} 1/s (tangent), "
              f"{lb.get('exponent_per_s', float('nan')):.3g} 1/s (two-trajectory), K = {an.get('K') if an.get('K') is None else round(an['K'], 2)}, "
              f"contact: {cl.get('contact')}")
        return (REPRODUCED if is_kind else NOT), ev, {"label": label}

    return Claim(cid, fig, text, check, "point")


def peaks_claim(cid, fig, text, first: str, second: str) -> "Claim":
    def check(res):
        an = res[fig]
        labels = [pk["label"] for pk in an["peaks"]]
        ok = labels[:2] == [first, second]
        part = first in labels[:2] and second in labels[:3]
        ev = "leading peaks: " + ", ".join(f"{pk['label'] or '?'} ({pk['amplitude']:.3g})" for pk in an["peaks"][:4])
        return (REPRODUCED if ok else PARTLY if part else NOT), ev, {"peaks": labels[:4]}

    return Claim(cid, fig, text, check, "peaks")


def speed_claim(cid, text, figs: tuple[str, ...], what: str, increasing: bool) -> "Claim":
    """Across speeds (figs in increasing speed order): a quantity increases / decreases."""

    def check(res):
        vals = []
        for f in figs:
            ds = res[f]
            if what == "chaos":
                vals.append(float(np.mean(ds["motion"].values == 2)))
            else:
                vals.append(float(np.nanmean(ds["rms"].sel(coord="y1").values)))
        d = np.diff(vals)
        mono = np.all(d > 0) if increasing else np.all(d < 0)
        some = (d > 0).any() if increasing else (d < 0).any()
        label = "chaotic fraction" if what == "chaos" else "mean RMS of y1 (m)"
        ev = f"{label} at " + ", ".join(f"{f}: {v:.3g}" for f, v in zip(figs, vals))
        return (REPRODUCED if mono else PARTLY if some else NOT), ev, {"values": vals}

    return Claim(cid, "+".join(figs), text, check, "speed")


def fig4_claim(cid, text) -> "Claim":
    def check(res):
        ds = res["fig4"]
        d8 = ds["delta_8dof"].values
        d2 = ds["delta_2dof"].values
        r8, r2 = float(np.std(d8)), float(np.std(d2))
        ev = f"RMS of the dynamic transmission error: 8-DOF {r8:.3g} m, 2-DOF {r2:.3g} m (ratio {r8 / r2:.2f})"
        return (REPRODUCED if r8 > r2 else NOT), ev, {"rms_8dof": r8, "rms_2dof": r2}

    return Claim(cid, "fig4", text, check, "fig4")


@dataclass(frozen=True)
class Claim:
    claim_id: str
    fig: str
    text: str
    check: Callable
    kind: str = "motion"

    def evaluate(self, results: dict) -> Verdict:
        try:
            v, ev, measured = self.check(results)
        except KeyError as e:
            v, ev, measured = NOT, f"no data for {e}", {}
        if v != REPRODUCED:
            ev += f". Likely reason: {REASONS[self.kind]}"
        return Verdict(self.claim_id, self.fig, self.text, v, ev, measured)


def _points(n: int) -> str:
    return f"{n} distinct point" + ("" if n == 1 else "s")


def _z1(ds) -> int:
    import tomllib

    return int(tomllib.loads(ds.attrs["params_toml"].split("\n", 1)[1])["z1"])


def _spearman(x, y) -> float:
    rx = np.argsort(np.argsort(x))
    ry = np.argsort(np.argsort(y))
    if np.std(rx) == 0 or np.std(ry) == 0:
        return 0.0
    return float(np.corrcoef(rx, ry)[0, 1])


M = "m"
NM = "N m"
CLAIMS: tuple[Claim, ...] = (
    fig4_claim("4a", "The vibration amplitudes of the 8-DOF model are larger than those of the 2-DOF model of Shen [36]."),
    dominant_claim("5a", "fig5", "At 800 r/min, f_r and f_m are the main components: f_m is the second largest after f_r for e_r in [0, 0.7]e-5 m.", 0.0, 0.7e-5, "f_r", "f_m", M),
    motion_claim("5b", "fig5", "Quasi-periodic motion for e_r in [0, 0.7]e-5 m (Fig. 5b).", 0.0, 0.7e-5, "quasi-periodic", M, "fig5_mesh"),
    motion_claim("5c", "fig5", "nT-periodic motion for e_r in [0.7, 3.2]e-5 m.", 0.7e-5, 3.2e-5, "periodic", M),
    motion_claim("5d", "fig5", "Chaotic motion for e_r in [3.2, 5.0]e-5 m.", 3.2e-5, 5.0e-5, "chaotic", M),
    trend_claim("5e", "fig5", "The amplitudes of f_m (and f_r) increase markedly with the error fluctuation.", "f_m"),
    point_claim("6a", "fig6", "At e_r = 4.8e-5 m (800 r/min) the motion is chaotic: non-periodic waveform, continuous spectrum, disordered phase portrait, irregular Poincare points.", "chaotic"),
    motion_claim("7a", "fig7", "At 600 r/min the system shows chaotic motion at large error fluctuation (as at 800 r/min, e_r in [3.2, 5.0]e-5 m).", 3.2e-5, 5.0e-5, "chaotic", M),
    motion_claim("8a", "fig8", "At 1000 r/min chaotic motion at large error fluctuation, e_r in [3.5, 5.0]e-5 m.", 3.5e-5, 5.0e-5, "chaotic", M),
    speed_claim("578a", "With increasing speed (600, 800, 1000 r/min) the vibration amplitude increases.", ("fig7", "fig5", "fig8"), "rms", True),
    speed_claim("578b", "With increasing speed (600, 800, 1000 r/min) the region of chaotic motion narrows.", ("fig7", "fig5", "fig8"), "chaos", False),
    dominant_claim("9a", "fig9", "At 500 r/min the amplitude of f_m is the largest for T_r in [0, 120] N m.", 0.0, 120.0, "f_m", None, NM),
    motion_claim("9b", "fig9", "Quasi-periodic motion for T_r in [0, 120] N m.", 0.0, 120.0, "quasi-periodic", NM, "fig9_mesh"),
    motion_claim("9c", "fig9", "Chaotic motion as T_r increases from 120 to 560 N m.", 120.0, 560.0, "chaotic", NM),
    crossing_claim("9d", "fig9", "The amplitude of f_r exceeds that of f_m at T_r = 325 N m.", 325.0, NM),
    motion_claim("9e", "fig9", "nT-periodic motion for T_r in [560, 610] N m and in [670, 780] N m (quasi-periodic between).", 560.0, 780.0, "periodic", NM),
    trend_claim("9f", "fig9", "The amplitude of f_r increases with the load fluctuation.", "f_r"),
    point_claim("10a", "fig10", "At T_r = 600 N m (500 r/min) the motion is nT-periodic (several discrete Poincare points).", "periodic"),
    peaks_claim("10b", "fig10", "At T_r = 600 N m the amplitude of f_m is the second largest after that of f_r.", "f_r", "f_m"),
    trend_claim("11a", "fig11", "At 200 r/min the amplitude of f_r increases with the load fluctuation.", "f_r"),
    trend_claim("12a", "fig12", "At 1500 r/min the amplitude of f_r increases with the load fluctuation.", "f_r"),
    speed_claim("91112a", "At low speed chaos turns out more easily: the chaotic region shrinks from 200 to 500 to 1500 r/min.", ("fig11", "fig9", "fig12"), "chaos", False),
    speed_claim("91112b", "With increasing speed (200, 500, 1500 r/min) the vibration amplitude increases.", ("fig11", "fig9", "fig12"), "rms", True),
)


def evaluate_all(results: dict) -> list[Verdict]:
    return [c.evaluate(results) for c in CLAIMS]
