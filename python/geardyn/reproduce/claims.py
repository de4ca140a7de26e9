"""The paper's claims, each checked against the computed data.

A claim is the paper's own statement (its text, quoted or closely
paraphrased) and a check that computes, from the stored results, the measured
evidence and a verdict: "reproduced" (the measured fraction or trend agrees,
>= 70 %), "partly" (>= 30 %, or the trend but not the range), or "not".
Nothing here is a stored answer: every number comes from the data."""

from __future__ import annotations

import json
import tomllib
from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..analysis.classify import LYAP_T95
from ..errors import GeardynError
from ..analysis.spectrum import combination_label
from .studies import STUDIES

CODES = {"periodic": (0,), "quasi-periodic": (1,), "chaotic": (2,), "non-periodic": (1, 2)}
REPRODUCED, PARTLY, NOT = "reproduced", "partly", "not reproduced"

REASON = (
    "The paper leaves the contact ratio, k_d/k_s, the excitation phases, the transient length and the RK4 step "
    "open (docs/model.md gives geardyn's documented choices); it judged motion types by eye from fixed-step runs, "
    "while geardyn locates every contact event and decides by Poincare periodicity, the 0-1 test and, where "
    "computed, the largest Lyapunov exponent. Each claim that does not hold names the likely reason its own data "
    "show (where the claimed behaviour is found instead, which line leads, ...); the sensitivity section shows how "
    "far the onset of chaos moves with the undetermined stiffness shape."
)


class ClaimDataError(GeardynError, KeyError):
    """A claim's study, probe or attribute is missing from the results: an error, never a silent verdict."""

    def __str__(self) -> str:  # KeyError would quote the message
        return str(self.args[0]) if self.args else ""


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


def _study(res: dict, key: str, cid: str):
    if key not in res:
        raise ClaimDataError(f"claim {cid}: no results for {key!r} (have: {', '.join(sorted(map(str, res))) or 'none'})")
    return res[key]


NAMES = {0: "periodic", 1: "quasi-periodic", 2: "chaotic", 3: "not settled", -1: "failed"}


def _classes(ds, lo, hi) -> str:
    sel = _in(ds, lo, hi)
    m = ds["motion"].values[sel]
    parts = [f"{int((m == c).sum())} {NAMES[c]}" for c in (0, 1, 2, 3, -1) if (m == c).any()]
    return ", ".join(parts) or "no values"


def _plural(n: int, noun: str, plural: str | None = None) -> str:
    """`n noun` with the noun in the plural unless n == 1 ("1 grid step", "3 grid steps")."""
    return f"{n} {noun if n == 1 else plural or noun + 's'}"


def _of(hit: int, n: int, noun: str = "value") -> str:
    """"hit of n values"; "the single value" where the only one is a hit, "0 of 1 value" where it is not."""
    if n == 1:
        return f"the single {noun}" if hit == 1 else f"{hit} of 1 {noun}"
    return f"{hit} of {_plural(n, noun)}"


def _where(ds, kind) -> list[tuple[float, float]]:
    """The contiguous stretches of the sweep (first and last swept value of each, in
    increasing order) where the motion is of `kind`; empty where it is found nowhere."""
    x = np.asarray(ds[_param(ds)].values, dtype=float)
    order = np.argsort(x, kind="stable")
    x = x[order]
    hit = np.isin(ds["motion"].values[order], CODES[kind])
    runs, start = [], None
    for i, h in enumerate(hit):
        if h and start is None:
            start = i
        if start is not None and (not h or i == len(hit) - 1):
            end = i if h else i - 1
            runs.append((float(x[start]), float(x[end])))
            start = None
    return runs


def _stretches(runs: list[tuple[float, float]], unit: str, most: int = 4) -> str:
    """"0 to 120 N m, 780 to 800 N m and 900 N m": the stretches, each with the unit."""
    parts = [f"{a:g} {unit}" if a == b else f"{a:g} to {b:g} {unit}" for a, b in runs[:most]]
    if len(runs) > most:
        parts.append(_plural(len(runs) - most, "more stretch", "more stretches"))
    return parts[0] if len(parts) == 1 else ", ".join(parts[:-1]) + " and " + parts[-1]


def _speed(ds, fig: str) -> float | None:
    """The input speed (r/min) of the study `fig`: from its results, else from the study table."""
    if "speed_rpm" in getattr(ds, "attrs", {}):
        return float(ds.attrs["speed_rpm"])

    return next((st.speed_rpm for st in STUDIES if st.fig == fig), None)


def _sensitivity_applies(sens: dict, ds, fig: str) -> bool:
    """Whether the sensitivity grid was computed for the sweep `fig`: the same study, or an
    e_r sweep at the same speed. A grid without that metadata is the Fig. 5 sweep's (the
    only one the reproduction computes)."""
    if _param(ds) != "er":
        return False
    study = sens.get("study", "fig5" if "speed_rpm" not in sens else None)
    if study is not None:
        return study == fig
    speed = _speed(ds, fig)
    return speed is not None and abs(float(sens["speed_rpm"]) - speed) < 1e-9


def _mesh_probe_explains(pr: dict, kind: str) -> bool:
    """The probe supports the mesh-period reading: periodic at the excitation section,
    but many points (read as quasi-periodic or n-periodic) at a mesh-period section."""
    exc, mesh = pr["excitation"], pr["mesh"]
    return (kind in ("quasi-periodic", "non-periodic") and exc["label"].startswith("period-")
            and mesh["distinct_points"] > 2 * exc["distinct_points"])


def _motion_reason(ds, res, fig, lo, hi, kind, unit, probe) -> str:
    reasons = []
    sel = _in(ds, lo, hi)
    m = ds["motion"].values[sel]
    if (m == -1).any():
        nf = int((m == -1).sum())
        reasons.append(f"{_plural(nf, 'value')} in the range failed to integrate")
    if probe and probe in res and _mesh_probe_explains(res[probe], kind):
        pr = res[probe]
        reasons.append(f"the motion is {pr['excitation']['label']} at the excitation section, and sampled once per mesh "
                       f"period (not per revolution) it shows {pr['mesh']['distinct_points']} points, which reads as "
                       f"{kind}")
    found = _where(ds, kind)
    counts = {NAMES[c]: int((m == c).sum()) for c in (0, 1, 2, 3) if (m == c).any()}
    main = max(counts, key=counts.get) if counts else None
    if not found:
        reasons.append(f"no value of the sweep shows {kind} motion; the range is mostly {main}" if main
                       else f"no value of the sweep shows {kind} motion")
    else:
        n_all = int(ds["motion"].values.size)
        n_hit = int(np.isin(ds["motion"].values, CODES[kind]).sum())
        where = (f"only at {_stretches(found, unit)}" if n_hit == 1 else
                 f"at {_of(n_hit, n_all)} of the sweep: {_stretches(found, unit)}")
        reasons.append(f"{kind} motion is found {where}"
                       + (f"; the paper's range is mostly {main} here" if main and main != kind else ""))
    sens = res.get("sensitivity")
    if kind == "chaotic" and sens and _sensitivity_applies(sens, ds, fig):
        onsets = [r["onset_er"] for r in sens["rows"] if r["onset_er"] is not None]
        if onsets:
            reasons.append(f"over the (eps, k_d/k_s) grid of the sensitivity study the onset of chaos in this sweep "
                           f"moves between {min(onsets):.3g} and {max(onsets):.3g} m")
    return "; ".join(reasons)


def motion_claim(cid, fig, text, lo, hi, kind, unit, probe: str | None = None) -> "Claim":
    def check(res):
        ds = _study(res, fig, cid)
        frac, hit, n = motion_fraction(ds, lo, hi, kind)
        ev = (f"{_of(hit, n)} in [{lo:g}, {hi:g}] {unit} {'is' if n == 1 or hit == 1 else 'are'} {kind} "
              f"({100 * frac:.0f} %); "
              f"all classes there: {_classes(ds, lo, hi)}")
        measured = {"fraction": frac, "hits": hit, "values": n}
        if probe:
            pr = _study(res, probe, cid)
            ev += (f". At {pr['param']} = {pr['value']:g} {unit} the motion is {pr['excitation']['label']} at the "
                   f"excitation section ({_points(pr['excitation']['distinct_points'])}), while a section "
                   f"once per mesh period shows {_points(pr['mesh']['distinct_points'])} of "
                   f"{pr['mesh']['samples']} ({pr['mesh']['label']})")
            measured["mesh_section"] = pr["mesh"]
        v = _verdict(frac)
        return v, ev, measured, ("" if v == REPRODUCED else _motion_reason(ds, res, fig, lo, hi, kind, unit, probe))

    return Claim(cid, fig, text, check, "motion")


def _line_name(order: float, z1: int) -> str:
    for m in range(-3, 4):  # order = n + m z1 with small integers
        n = order - m * z1
        if abs(n - round(n)) < 1e-9 and abs(round(n)) <= 3 * z1:
            label = combination_label(int(round(n)), m)
            if label and abs(round(n)) <= 4:
                return label
    return f"{order:g} f_r"


def _most_common(orders, z1: int) -> str:
    vals, counts = np.unique(np.round(np.asarray(orders, float), 9), return_counts=True)
    name = _line_name(float(vals[np.argmax(counts)]), z1)
    if len(orders) == 1:
        return f"{name} (at the single such value)"
    return f"most often {name} ({_of(int(counts.max()), len(orders))})"


def dominant_claim(cid, fig, text, lo, hi, first: str, second: str | None, unit) -> "Claim":
    """`first` has the largest amplitude (and `second` the second largest) in [lo, hi]."""

    def check(res):
        ds = _study(res, fig, cid)
        z1 = _z1(ds)
        order = {"f_r": 1.0, "f_m": float(z1)}
        sel = _in(ds, lo, hi)
        ok = rank_of(ds, order[first])[sel] == 1
        if second:
            ok &= rank_of(ds, order[second])[sel] == 2
        frac = float(ok.mean()) if ok.size else float("nan")
        what = f"{first} largest" + (f" and {second} second" if second else "")
        v = _verdict(frac)
        reason = ""
        if v != REPRODUCED:
            amp = ds["amplitude"].sel(coord="y1").values[sel][:, 1:]
            orders = ds["order"].values[1:]
            ranked = orders[np.argsort(-amp, axis=1)]  # orders by decreasing amplitude, per value
            first_ok = rank_of(ds, order[first])[sel] == 1
            if not ok.size:
                reason = "no swept value lies in the paper's range"
            elif second and first_ok.mean() >= 0.7:
                reason = (f"{first} is the largest at {_of(int(first_ok.sum()), ok.size)}, but the second line is "
                          f"{_most_common(ranked[~ok, 1], z1)}")
            else:
                reason = f"the largest line is {_most_common(ranked[~first_ok, 0], z1)}"
        return v, f"{what} at {_of(int(ok.sum()), ok.size)} in [{lo:g}, {hi:g}] {unit} ({100 * frac:.0f} %)", {"fraction": frac}, reason

    return Claim(cid, fig, text, check, "dominant")


def trend_claim(cid, fig, text, order_name: str) -> "Claim":
    """The amplitude at f_r or f_m increases over the sweep (Spearman rank correlation > 0.5)."""

    def check(res):
        ds = _study(res, fig, cid)
        order = 1.0 if order_name == "f_r" else float(_z1(ds))
        a = amp_at(ds, order)
        x = ds[_param(ds)].values
        rho = _spearman(x, a)
        v = REPRODUCED if rho > 0.5 else PARTLY if rho > 0.0 else NOT
        reason = ""
        if v != REPRODUCED:
            k = int(np.nanargmax(a))
            reason = (f"the {order_name} amplitude peaks at {_param(ds)} = {x[k]:g} ({a[k]:.3g} m) and ends at "
                      f"{a[-1]:.3g} m: it does not grow steadily over the sweep")
        return v, f"rank correlation of the {order_name} amplitude with {_param(ds)}: {rho:+.2f} (from {a[0]:.3g} to {a[-1]:.3g} m)", {"spearman": rho}, reason

    return Claim(cid, fig, text, check, "trend")


def crossing_claim(cid, fig, text, at: float, unit) -> "Claim":
    """The f_r amplitude exceeds the f_m amplitude from about `at` on."""

    def check(res):
        ds = _study(res, fig, cid)
        fr, fm = amp_at(ds, 1.0), amp_at(ds, float(_z1(ds)))
        x = ds[_param(ds)].values
        above = fr > fm
        idx = np.nonzero(above & np.concatenate([[True], ~above[:-1]]))[0]
        first = float(x[idx[-1]]) if len(idx) and above[idx[-1]:].all() else None
        if first is None:
            if above.any():
                last = float(x[np.nonzero(above)[0][-1]])
                reason = (f"f_r exceeds f_m at {_of(int(above.sum()), above.size)} but not after "
                          f"{last:g} {unit}")
            else:
                reason = "f_m stays above f_r at every value of the sweep"
            return NOT, "the f_r amplitude does not stay above f_m to the end of the sweep", {"crossing": None}, reason
        span = x[-1] - x[0]
        v = REPRODUCED if abs(first - at) <= 0.1 * span else PARTLY
        reason = "" if v == REPRODUCED else (f"the crossing lies {abs(first - at):g} {unit} "
                                             f"{'above' if first > at else 'below'} the paper's value")
        return v, f"f_r exceeds f_m from {first:g} {unit} on (paper: {at:g} {unit})", {"crossing": first}, reason

    return Claim(cid, fig, text, check, "crossing")


def point_claim(cid, fig, text, kind) -> "Claim":
    def check(res):
        an = _study(res, fig, cid)
        cl = an["classification"]
        label = cl["label"]
        is_kind = (kind == "chaotic" and label == "chaotic") or (kind == "periodic" and label.startswith("period-"))
        lt = an.get("lyapunov_tangent", {})
        lb = an.get("lyapunov_two_trajectory", {})
        def _ci(d):  # the 95 % interval (older analyses: 2.262 standard errors, the same rule)
            return d.get("ci95_per_s") or LYAP_T95 * d.get("stderr_per_s", float("nan"))

        sig = cl.get("lyapunov_significance")
        ev = (f"{label} ({_plural(cl['distinct_points'], 'distinct section point')}), lambda_max = "
              f"{lt.get('exponent_per_s', float('nan')):.3g} +- {_ci(lt):.2g} 1/s (tangent, 95 %), "
              f"{lb.get('exponent_per_s', float('nan')):.3g} +- {_ci(lb):.2g} 1/s (two-trajectory)"
              + (", not significant" if sig == "not significant" else "")
              + f", K = {an.get('K') if an.get('K') is None else round(an['K'], 2)}, "
              f"contact: {cl.get('contact')}"
              + (f"; contradiction: {cl['contradiction']}" if cl.get("contradiction") else ""))
        reason = ""
        if not is_kind:
            if label.startswith("period-"):
                reason = f"the section points repeat with period {cl['period']} ({_points(cl['distinct_points'])})"
            elif cl.get("lyapunov_per_period") is not None:
                reason = (f"the section points do not repeat and lambda_max T = {cl['lyapunov_per_period']:.3g} "
                          f"{'is above' if label == 'chaotic' else 'is not above'} the chaos threshold")
            else:
                reason = f"the section points do not repeat and the 0-1 test gives K = {an.get('K')}"
        return (REPRODUCED if is_kind else NOT), ev, {"label": label}, reason

    return Claim(cid, fig, text, check, "point")


def peaks_claim(cid, fig, text, first: str, second: str) -> "Claim":
    def check(res):
        an = _study(res, fig, cid)
        labels = [pk["label"] for pk in an["peaks"]]
        ok = labels[:2] == [first, second]
        part = first in labels[:2] and second in labels[:3]
        ev = "leading peaks: " + ", ".join(f"{pk['label'] or '?'} ({pk['amplitude']:.3g})" for pk in an["peaks"][:4])
        reason = ""
        if not ok:
            rank = {name: (labels.index(name) + 1 if name in labels else None) for name in (first, second)}
            reason = ", ".join(f"{name} ranks {r if r else f'below the {len(labels)} leading peaks' if len(labels) != 1 else 'below the only peak found'}"
                               for name, r in rank.items())
            reason = reason.replace(" ranks 1", " is the largest") + (f"; the largest line is {labels[0] or 'unlabelled'}"
                                                                       if labels and labels[0] not in (first, second) else "")
        return (REPRODUCED if ok else PARTLY if part else NOT), ev, {"peaks": labels[:4]}, reason

    return Claim(cid, fig, text, check, "peaks")


def speed_claim(cid, text, figs: tuple[str, ...], what: str, increasing: bool) -> "Claim":
    """Across speeds (figs in increasing speed order): a quantity increases / decreases."""

    def check(res):
        vals, speeds = [], []
        for f in figs:
            ds = _study(res, f, cid)
            speeds.append(_speed(ds, f))
            if what == "chaos":
                vals.append(float(np.mean(ds["motion"].values == 2)))
            else:
                vals.append(float(np.nanmean(ds["rms"].sel(coord="y1").values)))
        d = np.diff(vals)
        mono = np.all(d > 0) if increasing else np.all(d < 0)
        some = (d > 0).any() if increasing else (d < 0).any()
        label = "chaotic fraction" if what == "chaos" else "mean RMS of y1 (m)"
        at = [f"{f} ({s:g} r/min)" if s is not None else f for f, s in zip(figs, speeds)]
        ev = f"{label} at " + ", ".join(f"{a}: {v:.3g}" for a, v in zip(at, vals))
        reason = "" if mono else _trend_reason(label.removesuffix(" (m)"), "" if what == "chaos" else " m", vals, speeds, figs)
        return (REPRODUCED if mono else PARTLY if some else NOT), ev, {"values": vals}, reason

    return Claim(cid, "+".join(figs), text, check, "speed")


def _trend_reason(label: str, unit: str, vals, speeds, figs) -> str:
    """What the values across speeds do: "the chaotic fraction rises with speed: 0 at 600 r/min,
    0.52 at 800 r/min and 0.81 at 1000 r/min", or step by step where the direction changes."""
    names = [f"{s:g} r/min" if s is not None else f for s, f in zip(speeds, figs)]
    pts = [f"{v:.3g}{unit} at {n}" for v, n in zip(vals, names)]
    listed = ", ".join(pts[:-1]) + " and " + pts[-1]
    d = np.diff(vals)
    if np.all(d > 0):
        return f"the {label} rises with speed: {listed}"
    if np.all(d < 0):
        return f"the {label} falls with speed: {listed}"
    if np.all(d == 0):
        return f"the {label} is {vals[0]:.3g}{unit} at every speed ({', '.join(names)})"
    word = lambda x: "rises" if x > 0 else "falls" if x < 0 else "stays the same"  # noqa: E731
    steps = [f"{word(d[i])} from {names[i]} to {names[i + 1]}" for i in range(len(d))]
    return f"the {label} is {listed}: it " + " and ".join(steps)


def fig4_claim(cid, text) -> "Claim":
    def check(res):
        ds = _study(res, "fig4", cid)
        d8 = ds["delta_8dof"].values
        d2 = ds["delta_2dof"].values
        r8, r2 = float(np.std(d8)), float(np.std(d2))
        ev = f"RMS of the dynamic transmission error: 8-DOF {r8:.3g} m, 2-DOF {r2:.3g} m (ratio {r8 / r2:.2f})"
        reason = "" if r8 > r2 else f"the 2-DOF model's RMS is {r2 / r8:.2f}x that of the 8-DOF model at this speed"
        return (REPRODUCED if r8 > r2 else NOT), ev, {"rms_8dof": r8, "rms_2dof": r2}, reason

    return Claim(cid, "fig4", text, check, "fig4")


@dataclass(frozen=True)
class Claim:
    claim_id: str
    fig: str
    text: str
    check: Callable
    kind: str = "motion"

    def evaluate(self, results: dict) -> Verdict:
        """The verdict from `results`; a missing study, probe, variable or attribute
        raises `ClaimDataError` (never a silent "not reproduced")."""
        try:
            v, ev, measured, reason = self.check(results)
        except ClaimDataError:
            raise
        except KeyError as e:
            raise ClaimDataError(f"claim {self.claim_id}: missing data {e}") from None
        if v != REPRODUCED and reason:
            ev += f". Likely reason: {reason}"
        measured = {**measured, "likely_reason": reason}
        return Verdict(self.claim_id, self.fig, self.text, v, ev, measured)


def sensitivity_summary(sens: dict, paper_onset: float = 3.2e-5) -> str:
    """What the sensitivity grid shows about the onset of chaos, from its spread:
    whether the onset stays on one side of the paper's value over every setting of
    the undetermined (eps, k_d/k_s), or moves across it."""
    rows = sens["rows"]
    ers = np.asarray(sens["er_values"], dtype=float)
    step = float(np.min(np.diff(ers))) if len(ers) > 1 else float("nan")
    onsets = [r["onset_er"] for r in rows if r["onset_er"] is not None]
    if not onsets:
        return f"No setting of the grid becomes chaotic in e_r <= {ers.max():.3g} m."
    lo, hi = min(onsets), max(onsets)
    text = (f"Over this grid the onset of chaos lies between {lo:.3g} m and {hi:.3g} m (a spread of {hi - lo:.2g} m, "
            f"{_plural(int(round((hi - lo) / step)), 'grid step')} of {step:.2g} m; {_of(len(onsets), len(rows), 'setting')} "
            f"{'becomes' if len(rows) == 1 else 'become'} chaotic "
            f"below e_r = {ers.max():.3g} m; the paper: {paper_onset:.3g} m). ")
    if len(onsets) < len(rows):
        k = len(rows) - len(onsets)
        return text + (f"{_plural(k, 'setting')} {'shows' if k == 1 else 'show'} no chaos at all: whether chaos sets in within the "
                       "range depends on the undetermined stiffness shape.")
    if hi < paper_onset or lo > paper_onset:
        side = "below" if hi < paper_onset else "above"
        return text + (f"Every setting puts the onset {side} the paper's value, so that difference does not hinge on "
                       "the undetermined stiffness shape.")
    return text + ("The onset moves across the paper's value within the grid: agreement with the paper hinges on the "
                   "undetermined stiffness shape.")


def _points(n: int) -> str:
    return f"{n} distinct point" + ("" if n == 1 else "s")


def _z1(ds) -> int:
    return int(tomllib.loads(ds.attrs["params_toml"].split("\n", 1)[1])["z1"])


def _spearman(x, y) -> float:
    """Spearman's rank correlation with tied values at their average rank (a flat series
    has no trend: 0, not the +1 that ranking ties in index order would give)."""
    from scipy.stats import rankdata  # heavy: imported on first use

    rx, ry = rankdata(x), rankdata(y)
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
