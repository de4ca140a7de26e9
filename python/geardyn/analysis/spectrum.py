"""Amplitude spectra of uniformly sampled signals and of trajectories.

Definitions
-----------
For samples x_k = x(t0 + k dt), k = 0..N-1, with the mean (or a linear trend)
removed and an optional window w_k applied, the single-sided amplitude
spectrum at f_j = j / (N dt), j = 0..floor(N/2), is

    A_j = s_j |X_j| / sum_k w_k,      X_j = sum_k w_k x_k exp(-2 pi i j k / N),

with s_j = 2 except s_0 = 1 and, for even N, s_{N/2} = 1 (those bins have no
mirror image). With the rectangular window (w_k = 1) a sinusoid
A sin(2 pi f t + p) with f = j / (N dt), 0 < j < N/2, gives exactly A_j = A.
The periodic Hann window w_k = (1 - cos(2 pi k / N)) / 2 is divided by its
coherent gain sum_k w_k / N = 1/2, so an on-bin sinusoid still peaks at A (its
two neighbour bins get A/2).

The record must span an integer number of periods of every component for the
amplitudes to be exact (no leakage): sample at t0 + k dt, k = 0..N-1, with
N dt a multiple of the period, *without* the end point t0 + N dt.
`spectrum` drops that end point when a trajectory includes it.

Peaks are labelled as combination tones a f_r + b f_m of the rotational
frequency f_r and the mesh frequency f_m (sidebands of gear spectra; e.g.
Randall, "A new method of modeling gear faults", J. Mech. Des. 104, 1982).
When the driven gear turns at another speed (z1 != z2), its rotational
frequency f_r2 = f_r z1 / z2 enters as well: labels a f_r1 + c f_r2 + b f_m,
with the two gears named apart.

A gear train has several meshes and bodies: its spectra carry every distinct
mesh frequency and body speed as named bases (`train_bases`), and peaks are
labelled a1 f_m(M1) + a2 f_m(M2) + c f_r(B) with up to two meshes and one
body, e.g. "8f_m(mesh 0)", "f_m(mesh 0) + f_m(mesh 1)",
"2f_m(mesh 1) - f_r(wheel1)".
"""

from __future__ import annotations

import dataclasses
import functools
import itertools
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import ParameterError
from ..model import compiled, facts, model_info
from ..system.system import System

WINDOWS = ("rect", "hann")
DETRENDS = ("mean", "linear", "none")
MIN_SAMPLES = 4
MAX_A = 40  # largest |a| in a label a f_r + b f_m
MAX_B = 6  # largest |b|
MAX_C = 10  # largest |c| in a f_r1 + c f_r2 + b f_m (driven gear of an unequal pair)
MAX_MESH = 12  # largest |a_i| of a mesh frequency in a train's combination label
MAX_HARMONIC = 200  # largest k of a pure harmonic k f_m of one mesh (a fast mode rung by the mesh's harmonics)
MESH_TERMS = 2  # most mesh frequencies in one train label
MAX_SIDEBAND = 10  # largest |c| of the body term next to a mesh term (a train's sidebands)
MAX_FAULT = 4  # largest |c| of a bearing defect's line c F in a label c F + k M (docs/model.md, "Bearing defects")
MAX_MODULATION = 3  # largest |k| of its modulation sidebands k M
RESOLVED = 10  # a train's body speed names lines only if it spans this many label tolerances
LINE_BINS = 2  # bins either side of a peak that hold a line's power
BROAD_BAND = "broad band"  # the label of a peak of a continuous band (no combination tone)


@dataclass(frozen=True)
class Peak:
    """A spectral line: bin frequency (Hz), amplitude, and its combination label ("" if none)."""

    frequency: float
    amplitude: float
    label: str = ""


@dataclass(frozen=True, eq=False)
class Spectrum:
    """A single-sided amplitude spectrum.

    Attributes
    ----------
    frequency : (m,) bin frequencies j / (N dt) (Hz, or cycles per unit time).
    amplitude : (m,) amplitudes, in the units of the signal (see module docstring).
    f_r, f_m : rotational and mesh frequency used to label peaks (optional).
    f_r2 : rotational frequency of the driven gear, given only when it differs from
        f_r (z1 != z2); labels then name the gears apart (f_r1, f_r2).
    window : the window applied ("rect" or "hann").
    bases : a gear train's named base frequencies, (("f_m", "mesh 0", 950.0), ...,
        ("f_r", "motor", 50.0), ..., ("f_b", "BPFO(bearing 0)", 150.0)): every distinct mesh
        frequency and body speed, and each rolling bearing's ball-pass frequency over the outer
        race (`train_bases`); with them, labels are combinations of these (see `label`).
    """

    frequency: np.ndarray
    amplitude: np.ndarray
    f_r: float | None = None
    f_m: float | None = None
    window: str = "rect"
    units: str = "Hz"
    f_r2: float | None = None
    bases: tuple[tuple[str, str, float], ...] | None = None

    @property
    def df(self) -> float:
        """Frequency resolution 1 / (N dt)."""
        return float(self.frequency[1] - self.frequency[0])

    def in_orders(self, base: float | str) -> np.ndarray:
        """Frequencies as orders of `base`: a frequency (Hz) or "f_r" / "f_m"."""
        if isinstance(base, str):
            if base not in ("f_r", "f_m"):
                raise ParameterError(f"invalid argument 'base' = {base!r}: allowed a frequency > 0, 'f_r' or 'f_m'")
            value = getattr(self, base)
            if value is None:
                raise ParameterError(f"invalid argument 'base' = {base!r}: this spectrum has no {base}")
            base = value
        _check_positive("base", base)
        return self.frequency / float(base)

    def peaks(self, n: int = 10, rel_height: float = 1e-3) -> list[Peak]:
        """The `n` largest spectral features above `rel_height` * max amplitude, largest first.

        A feature is a local maximum of the amplitude; local maxima within half
        the smallest base frequency (f_r, else f_m) of each other are one feature (a line
        broadened or split over neighbouring bins), represented by its largest bin.

        With f_r and/or f_m known, each peak gets the label of a combination
        a f_r + b f_m (|a| <= 40, |b| <= 6, not both 0) within the tolerance
        max(df, f_r / 100) of its frequency (f_m / 100 without f_r): one bin,
        because a line off the bin grid, or one whose amplitude or phase wanders
        over the record (as in chaotic motion), peaks in a bin next to its
        frequency. Among several, the smallest |a| + |b| wins, then the smallest
        |b|, then the nearest. A base that is not known takes coefficient 0 only.
        With f_r2 (an unequal pair) the labels are a f_r1 + c f_r2 + b f_m
        (|c| <= 10), the tolerance uses the smaller rotational frequency, and
        the smallest |a| + |b| + |c| wins, then the smallest |b|, then |c|.
        A peak of a continuous band (chaotic motion) is no line: labelled
        "broad band" when the two bins either side of it hold less than half
        the power within half a base frequency of it.
        """
        if not isinstance(n, (int, np.integer)) or isinstance(n, bool) or n < 1:
            raise ParameterError(f"invalid argument 'n' = {n!r}: allowed an integer >= 1")
        if not (_is_real(rel_height) and 0.0 <= rel_height < 1.0):
            raise ParameterError(f"invalid argument 'rel_height' = {rel_height!r}: allowed a number >= 0 and < 1")
        from scipy.signal import find_peaks  # heavy: imported on first use

        amp = self.amplitude
        top = float(np.max(amp)) if amp.size else 0.0
        if top <= 0.0:
            return []
        base = self.f_r if self.f_r is not None else self.f_m
        if self.f_r2 is not None and base:
            base = min(base, self.f_r2)
        if self.bases:
            base = min(f for _, _, f in self.bases)
        half = int(math.floor(0.5 * base / self.df)) if base and amp.size > 1 else 0
        idx, _ = find_peaks(amp, height=rel_height * top, distance=half + 1)
        idx = idx[np.argsort(-amp[idx], kind="stable")][:n]
        return [Peak(float(self.frequency[i]), float(amp[i]),
                     BROAD_BAND if self._is_broad(int(i), half - 1) else self.label(float(self.frequency[i])))
                for i in idx]

    def _is_broad(self, i: int, half: int) -> bool:
        """Whether the feature at bin `i` is part of a continuous band rather than a
        line: its two bins either side hold less than half the power within
        `half` bins of it (a line, on or off the bin grid, holds most of it)."""
        if half < 2 * LINE_BINS:
            return False  # too coarse a resolution to tell
        p = self.amplitude.astype(float) ** 2
        core = p[max(i - LINE_BINS, 0): i + LINE_BINS + 1].sum()
        total = p[max(i - half, 0): i + half + 1].sum()
        return bool(core < 0.5 * total)

    def label(self, f: float) -> str:
        """The combination label of frequency `f` (see `peaks`); "" if none fits.

        With a train's `bases`, within the tolerance max(df, f_r(slowest body) / 100)
        of `f`, one of: a1 f_m(M1) + a2 f_m(M2), harmonics and intermodulation of up
        to two distinct mesh frequencies (|a_i| <= 12); a f_m(M) + c f_r(B), a mesh
        harmonic with sidebands of one body speed (|c| <= 10); c f_r(B), a body's
        harmonic (|c| <= 40). A body speed below 10 tolerances is not resolved by
        the record and names no line. Among several, the smallest sum of
        |coefficients| wins, then the fewest terms, then the smallest |c|, then the
        nearest."""
        if self.bases:
            return self._train_label(float(f))
        if self.f_r is None and self.f_m is None:
            return ""
        fr = self.f_r or 0.0
        fm = self.f_m or 0.0
        a = np.arange(-MAX_A, MAX_A + 1) if self.f_r is not None else np.zeros(1, dtype=int)
        b = np.arange(-MAX_B, MAX_B + 1) if self.f_m is not None else np.zeros(1, dtype=int)
        fr2 = self.f_r2 or 0.0
        c = np.arange(-MAX_C, MAX_C + 1) if self.f_r2 is not None else np.zeros(1, dtype=int)
        A, B, C = (m.ravel() for m in np.meshgrid(a, b, c))
        dist = np.abs(A * fr + B * fm + C * fr2 - f)
        small = fr if self.f_r is not None else fm
        if self.f_r2 is not None:
            small = min(small, fr2)
        tol = max(self.df, 0.01 * small) * (1.0 + 1e-9)
        ok = (dist <= tol) & ((A != 0) | (B != 0) | (C != 0))
        if not ok.any():
            return ""
        A, B, C, dist = A[ok], B[ok], C[ok], dist[ok]
        best = np.lexsort((dist, np.abs(C), np.abs(B), np.abs(A) + np.abs(B) + np.abs(C)))[0]
        if self.f_r2 is None:
            return combination_label(int(A[best]), int(B[best]))
        return _terms_label([(int(B[best]), "f_m"), (int(A[best]), "f_r1"), (int(C[best]), "f_r2")])

    def _train_label(self, f: float) -> str:
        meshes, bodies = _train_grid(self.bases)
        (mesh_val, mesh_cost, mesh_terms, mesh_coef), rot = meshes, bodies
        small = min(fr for _, fr in rot) if rot else min(fm for _, _, fm in self.bases)
        tol = max(self.df, 0.01 * small) * (1.0 + 1e-9)
        # a body speed the record does not resolve (its lines closer than RESOLVED tolerances)
        # would explain any frequency: it names no line
        rot = [(name, fr) for name, fr in rot if fr >= RESOLVED * tol]
        best = None  # (cost, terms, |c|, dist, mesh index, body index, c)
        for k, (_, fr) in enumerate([(None, 0.0)] + rot):
            c = np.arange(-MAX_A, MAX_A + 1) if k else np.zeros(1, dtype=int)
            val = mesh_val[:, None] + c[None, :] * fr
            dist = np.abs(val - f)
            ok = dist <= tol
            ok &= ((np.abs(c)[None, :] <= MAX_SIDEBAND) & (mesh_terms[:, None] <= 1)) | (mesh_terms[:, None] == 0) | (c[None, :] == 0)
            ok &= (mesh_terms[:, None] > 0) | (c[None, :] != 0)
            if not ok.any():
                continue
            i, j = np.nonzero(ok)
            cost = mesh_cost[i] + np.abs(c[j])
            terms = mesh_terms[i] + (c[j] != 0)
            o = np.lexsort((dist[i, j], np.abs(c[j]), terms, cost))[0]
            cand = (int(cost[o]), int(terms[o]), abs(int(c[j[o]])), float(dist[i[o], j[o]]), int(i[o]), k - 1, int(c[j[o]]))
            if best is None or cand[:4] < best[:4]:
                best = cand
        fault = self._fault_label(f, tol, meshes, best)
        if fault is not None:
            return fault
        if best is None:
            return ""
        *_, i, body, c = best
        pairs = [(int(a), f"f_m({name})") for a, name in zip(mesh_coef[i], _mesh_names(self.bases))]
        if body >= 0:
            pairs.append((c, rot[body][0]))
        return _terms_label(pairs)

    def _fault_label(self, f: float, tol: float, meshes, best) -> str | None:
        """The label of `f` as a bearing defect's line with its modulation sidebands, c F + k M
        (|c| <= MAX_FAULT, 1 <= |k| <= MAX_MODULATION; F the fault frequency, M its modulation: an
        inner-race defect's BPFI and the body's turn, a ball defect's BSF and the cage's FTF), on
        its own or beside one mesh harmonic, where that is simpler than `best` (the plain search's
        (cost, terms, ...)); None if it is not."""
        value = {name: v for kind, name, v in self.bases if kind == "f_b"}
        mesh_val, mesh_cost, mesh_terms, mesh_coef = meshes
        one = mesh_terms <= 1
        found = None
        for kind, name, fm in self.bases:
            if kind != "f_s":
                continue
            fault, mod = name.split("|")
            ff = value[fault]
            for c in (*range(-MAX_FAULT, 0), *range(1, MAX_FAULT + 1)):
                for k in (*range(-MAX_MODULATION, 0), *range(1, MAX_MODULATION + 1)):
                    dist = np.abs(mesh_val[one] + c * ff + k * fm - f)
                    j = int(np.argmin(dist))
                    if dist[j] > tol:
                        continue
                    row = np.flatnonzero(one)[j]
                    cand = (int(mesh_cost[row]) + abs(c) + abs(k), int(mesh_terms[row]) + 2, abs(k), float(dist[j]))
                    if found is None or cand < found[0]:
                        found = (cand, row, c, fault, k, mod)
        if found is None or (best is not None and tuple(best[:4]) <= found[0]):
            return None
        _, row, c, fault, k, mod = found
        pairs = [(int(a), f"f_m({n})") for a, n in zip(mesh_coef[row], _mesh_names(self.bases))]
        return _terms_label(pairs + [(c, fault), (k, mod)])

    def to_xarray(self):
        """An `xarray.DataArray` of the amplitude over `frequency` (f_r, f_m, window in attrs)."""
        import xarray as xr  # heavy: imported on first use

        da = xr.DataArray(self.amplitude, coords={"frequency": self.frequency}, dims="frequency", name="amplitude")
        da["frequency"].attrs["units"] = self.units
        da.attrs["window"] = self.window
        for k in ("f_r", "f_m", "f_r2"):
            if getattr(self, k) is not None:
                da.attrs[k] = float(getattr(self, k))
        for kind, name, value in self.bases or ():
            if kind != "f_s":  # a modulation rule, not a frequency of its own
                da.attrs[name if kind == "f_b" else f"{kind}({name})"] = float(value)
        return da


def _mesh_names(bases) -> list[str]:
    return [name for kind, name, _ in bases if kind == "f_m"]


@functools.lru_cache(maxsize=32)
def _train_grid(bases) -> tuple[tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray], list[tuple[str, float]]]:
    """The mesh part of every train label (value, cost sum |a_i|, number of mesh terms,
    the coefficients per mesh base) and the body speeds (name, frequency)."""
    fm = np.array([v for kind, _, v in bases if kind == "f_m"], dtype=float)
    # body speeds are written f_r(NAME); a rolling bearing's ball-pass line is its own name
    rot = [(f"f_r({name})" if kind == "f_r" else name, float(v)) for kind, name, v in bases if kind in ("f_r", "f_b")]
    rows = [np.zeros(len(fm), dtype=int)]
    coef = np.arange(-MAX_MESH, MAX_MESH + 1)
    coef = coef[coef != 0]
    for n in range(1, min(MESH_TERMS, len(fm)) + 1):
        for which in itertools.combinations(range(len(fm)), n):
            for values in itertools.product(coef, repeat=n):
                row = np.zeros(len(fm), dtype=int)
                row[list(which)] = values
                rows.append(row)
    # pure harmonics of one mesh beyond the combinations' range: the lines of a fast mode rung by
    # the mesh's harmonics (a 15 r/min stage's 42 f_m at 1040 Hz); ranked after every combination
    for i in range(len(fm)):
        for k in range(MAX_MESH + 1, MAX_HARMONIC + 1):
            row = np.zeros(len(fm), dtype=int)
            row[i] = k
            rows.append(row)
    a = np.array(rows, dtype=int).reshape(len(rows), len(fm))
    cost = np.minimum(np.abs(a).sum(axis=1), MAX_MESH + 1)
    return (a @ fm if len(fm) else np.zeros(len(a)), cost, (a != 0).sum(axis=1), a), rot


def train_bases(p: Any) -> tuple[tuple[str, str, float], ...] | None:
    """The named base frequencies of a gear train's spectra (None for a parameter set):
    every distinct mesh frequency ("f_m", name, Hz) and every distinct nonzero body
    speed ("f_r", name, Hz), from the train's kinematics (the reference body's
    rotational frequency times each mesh's order and each body's speed ratio, the
    core's linearization). Meshes of one frequency share a name: "mesh 0" (a
    parallel mesh), "meshes 0,2", a planetary stage's name for its sun-planet and
    ring-planet meshes; bodies of one speed (a shaft) are named by the first. Each
    rolling-element bearing adds ("f_b", "BPFO(bearing I)", Hz), its balls' passes over the
    loaded outer race (`System.bearing_frequencies`); a bearing with an inner-race defect adds
    "BPFI(bearing I)", one with a ball defect "BSF(bearing I)" and "FTF(bearing I)"; each is
    labelled like a body speed (its harmonics, and sidebands of a mesh harmonic)."""
    if not isinstance(p, System):
        return None
    return p._memo("spectrum_bases", lambda: _train_bases(p))


def _train_bases(p: System) -> tuple[tuple[str, str, float], ...]:
    f_ref = facts(p).rotation_frequency
    lin = compiled(p).linearization()
    labels = [n[len("delta["):-1] for n in model_info(p)["observable_names"] if n.startswith("delta[")]
    # the orders of the meshes in channel order (parallel meshes, then each stage's); the
    # linearization lists a stage's meshes once more after them (its Campbell excitations)
    orders = [float(o) for o in lin["mesh_orders"]][:len(labels)]
    if len(labels) != len(orders):
        raise RuntimeError(f"the core gives {len(labels)} mesh channels but {len(orders)} mesh orders")
    stages = [st.get("name", f"planetary[{s}]") for s, st in enumerate(p.to_dict().get("planetary", []))]
    groups: list[tuple[float, list[str]]] = []
    for label, order in zip(labels, orders):
        f = abs(order) * f_ref
        if not f > 0:
            continue
        for g in groups:
            if abs(g[0] - f) <= 1e-9 * f:
                g[1].append(label)
                break
        else:
            groups.append((f, [label]))
    out = [("f_m", _group_name(names, stages), f) for f, names in groups]
    speeds: list[tuple[str, float]] = []
    for body, ratio in lin["speed_ratios"]:
        f = abs(float(ratio)) * f_ref
        if f > 0 and not any(abs(g - f) <= 1e-9 * f for _, g in speeds):
            speeds.append((body, f))
    out += [("f_r", name, f) for name, f in speeds]
    # a rolling bearing's varying compliance: its balls pass the load zone at BPFO
    # (docs/model.md, "Rolling-element bearings"); a defect adds its own lines: an outer-race
    # defect is struck at BPFO, an inner-race one at BPFI, a ball's at 2 BSF (its harmonic) and
    # carried round at the cage's FTF; a healthy bearing has no BPFI, BSF or FTF line to name
    bearings = p.to_dict().get("bearing", [])
    for name, fr in p.bearing_frequencies().items():
        label = name.replace('[', ' ').rstrip(']')
        i = int(name[len("bearing["):-1])
        # the varying compliance: the balls pass the load zone, fixed with the fixed ring
        turning = bearings[i].get("rotating") or "inner"
        fixed_pass, turning_pass = ("BPFI", "BPFO") if turning == "outer" else ("BPFO", "BPFI")
        out.append(("f_b", f"{fixed_pass}({label})", fr[fixed_pass]))
        defect = bearings[i].get("defect") or {}
        # with its modulation ("f_s", "FAULT|MODULATION", its frequency): a defect on the turning ring
        # meets the load zone once a turn of its body, a ball's defect goes round with the cage
        if defect.get("race") == turning:
            f_body = fr["f_o" if turning == "outer" else "f_i"]
            body = next((b for b, f in speeds if abs(f - f_body) <= 1e-9 * f_body), bearings[i]["body"])
            out += [("f_b", f"{turning_pass}({label})", fr[turning_pass]),
                    ("f_s", f"{turning_pass}({label})|f_r({body})", f_body)]
        elif defect.get("race") == "ball":
            out += [("f_b", f"BSF({label})", fr["BSF"]), ("f_b", f"FTF({label})", fr["FTF"]),
                    ("f_s", f"BSF({label})|FTF({label})", fr["FTF"])]
    return tuple(out)


def _group_name(labels: list[str], stages: list[str]) -> str:
    """The name of meshes of one frequency: "mesh 0", "meshes 0,2", a stage's name."""
    parallel = [j for j in labels if j.isdigit()]
    stage_idx = sorted({int(j[len("planetary["):j.index("]")]) for j in labels if not j.isdigit()})
    parts = []
    if parallel:
        parts.append(("mesh " if len(parallel) == 1 else "meshes ") + ",".join(parallel))
    parts += [stages[s] if s < len(stages) else f"planetary[{s}]" for s in stage_idx]
    return "/".join(parts)


def with_train_bases(spec: Spectrum, p: Any) -> Spectrum:
    """`spec` labelled by the train `p`'s mesh frequencies and body speeds (`train_bases`);
    `spec` itself for a parameter set or when it has its bases already."""
    bases = train_bases(p)
    if not bases or spec.bases:
        return spec
    out = dataclasses.replace(spec, bases=bases)
    for k, v in vars(spec).items():  # tags set after construction (the record's mean speed)
        if k not in {fld.name for fld in dataclasses.fields(spec)}:
            object.__setattr__(out, k, v)
    return out


def combination_label(a: int, b: int) -> str:
    """Text of a f_r + b f_m, positive term first: "f_m", "2f_m - f_r", "3f_r - f_m"."""
    return _terms_label([(b, "f_m"), (a, "f_r")])


def _terms_label(pairs: list[tuple[int, str]]) -> str:
    """Text of sum c_i name_i over the non-zero c_i, in the given order but with a
    positive term first."""
    terms = [(c, name) for c, name in pairs if c != 0]
    terms.sort(key=lambda t: t[0] < 0)  # stable: f_m first unless it is negative
    out = ""
    for i, (c, name) in enumerate(terms):
        mag = "" if abs(c) == 1 else str(abs(c))
        if i == 0:
            out = ("-" if c < 0 else "") + mag + name
        else:
            out += (" - " if c < 0 else " + ") + mag + name
    return out


def amplitude_spectrum(
    signal: Any,
    dt: float,
    *,
    window: str | None = None,
    detrend: str | None = "mean",
    f_r: float | None = None,
    f_m: float | None = None,
    units: str = "Hz",
    f_r2: float | None = None,
) -> Spectrum:
    """Single-sided amplitude spectrum of `signal` sampled every `dt` (see module docstring).
    `units` names the frequency unit (Hz; cycles per time unit for dimensionless models).

    Parameters
    ----------
    signal : (N,) real samples at t0 + k dt, k = 0..N-1 (no end point), N >= 4,
        spanning an integer number of periods for leakage-free amplitudes.
    dt : sampling step (s), > 0.
    window : None or "rect" (none), or "hann" (periodic, coherent-gain corrected).
    detrend : "mean" (default), "linear" or None/"none", applied before the window.
    f_r, f_m : rotational and mesh frequency (Hz) stored for `Spectrum.peaks` labels.
    f_r2 : rotational frequency of the driven gear (Hz), only when it differs from f_r.
    """
    x = np.asarray(signal, dtype=float)
    if x.ndim != 1:
        raise ParameterError(f"invalid argument 'signal': shape {x.shape}, allowed a 1-D array")
    if x.size < MIN_SAMPLES:
        raise ParameterError(f"invalid argument 'signal': {x.size} samples, allowed at least {MIN_SAMPLES}")
    if not np.all(np.isfinite(x)):
        raise ParameterError("invalid argument 'signal': all values must be finite")
    _check_positive("dt", dt)
    for name, v in (("f_r", f_r), ("f_m", f_m), ("f_r2", f_r2)):
        if v is not None:
            _check_positive(name, v)
    win = "rect" if window is None else window
    if win not in WINDOWS:
        raise ParameterError(f"invalid argument 'window' = {window!r}: allowed None or one of {', '.join(map(repr, WINDOWS))}")
    trend = "none" if detrend is None else detrend
    if trend not in DETRENDS:
        raise ParameterError(f"invalid argument 'detrend' = {detrend!r}: allowed None or one of {', '.join(map(repr, DETRENDS))}")

    n = x.size
    if trend == "mean":
        x = x - x.mean()
    elif trend == "linear":
        from scipy.signal import detrend as _detrend  # heavy: imported on first use

        x = _detrend(x, type="linear")
    w = 0.5 - 0.5 * np.cos(2.0 * np.pi * np.arange(n) / n) if win == "hann" else np.ones(n)
    amp = np.abs(np.fft.rfft(w * x)) / w.sum()
    amp[1 : (n + 1) // 2] *= 2.0  # bins with a negative-frequency mirror
    freq = np.fft.rfftfreq(n, d=float(dt))
    amp.flags.writeable = False
    freq.flags.writeable = False
    return Spectrum(
        units=units,
        frequency=freq,
        amplitude=amp,
        f_r=None if f_r is None else float(f_r),
        f_m=None if f_m is None else float(f_m),
        window=win,
        f_r2=None if f_r2 is None else float(f_r2),
    )


def spectrum(
    traj: Any,
    coord: str,
    *,
    f_r: float | None = None,
    f_m: float | None = None,
    window: str | None = None,
    detrend: str | None = "mean",
) -> Spectrum:
    """Amplitude spectrum of the quantity `coord` of a `Trajectory` (`traj[coord]` over `traj.t`).

    The output times must be uniform. If the record spans an integer number of
    excitation periods (the model's Poincare period, to 1e-9 relative), its
    last sample is the end point of that span and is dropped. f_r and f_m
    default to the model's reference frequencies (`geardyn.model.facts`): the
    driving gear's rotation and the mesh (gear models, Hz), f_m = omega / (2 pi)
    and no rotation for the SDOF model (cycles per unit dimensionless time).
    """
    t = np.asarray(traj.t, dtype=float)
    x = np.asarray(traj[coord], dtype=float)
    if t.size < MIN_SAMPLES + 1:
        raise ParameterError(f"invalid argument 'traj': {t.size} samples, allowed at least {MIN_SAMPLES + 1}")
    steps = np.diff(t)
    dt = float(steps[0])
    if not (dt > 0 and np.allclose(steps, dt, rtol=1e-6, atol=0.0)):
        raise ParameterError(
            "invalid argument 'traj': output times are not uniformly spaced "
            f"(steps from {steps.min()!r} to {steps.max()!r}); allowed a uniform time grid"
        )
    mf = facts(traj.params)
    period = mf.poincare_period
    cycles = (t[-1] - t[0]) / period
    if round(cycles) >= 1 and abs(cycles - round(cycles)) <= 1e-9 * cycles:
        t, x = t[:-1], x[:-1]
    if f_r is None:
        f_r = mf.rotation_frequency
    if f_m is None:
        f_m = mf.mesh_frequency
    return with_train_bases(amplitude_spectrum(x, dt, window=window, detrend=detrend, f_r=f_r, f_m=f_m,
                                               units=mf.frequency_unit, f_r2=mf.driven_frequency), traj.params)


def driven_frequency(params: Any) -> float | None:
    """Rotational frequency f_r2 = f_r z1 / z2 of the driven gear (Hz) when it differs
    from the driver's (z1 != z2), else None (one f_r names both gears; a model
    without rotation). From the model's facts."""
    return facts(params).driven_frequency


def _is_real(v: Any) -> bool:
    return isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, bool)


def _check_positive(name: str, v: Any) -> None:
    if not (_is_real(v) and math.isfinite(v) and v > 0):
        raise ParameterError(f"invalid argument '{name}' = {v!r}: allowed a finite number > 0")


__all__ = ["Spectrum", "Peak", "amplitude_spectrum", "spectrum", "combination_label", "driven_frequency", "BROAD_BAND",
           "train_bases", "with_train_bases"]
