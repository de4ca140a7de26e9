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
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from .errors import ParameterError
from .model import facts

WINDOWS = ("rect", "hann")
DETRENDS = ("mean", "linear", "none")
MIN_SAMPLES = 4
MAX_A = 40  # largest |a| in a label a f_r + b f_m
MAX_B = 6  # largest |b|
MAX_C = 10  # largest |c| in a f_r1 + c f_r2 + b f_m (driven gear of an unequal pair)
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
    """

    frequency: np.ndarray
    amplitude: np.ndarray
    f_r: float | None = None
    f_m: float | None = None
    window: str = "rect"
    units: str = "Hz"
    f_r2: float | None = None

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
        """The combination label of frequency `f` (see `peaks`); "" if none fits."""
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

    def to_xarray(self):
        """An `xarray.DataArray` of the amplitude over `frequency` (f_r, f_m, window in attrs)."""
        import xarray as xr  # heavy: imported on first use

        da = xr.DataArray(self.amplitude, coords={"frequency": self.frequency}, dims="frequency", name="amplitude")
        da["frequency"].attrs["units"] = self.units
        da.attrs["window"] = self.window
        for k in ("f_r", "f_m", "f_r2"):
            if getattr(self, k) is not None:
                da.attrs[k] = float(getattr(self, k))
        return da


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
    return amplitude_spectrum(x, dt, window=window, detrend=detrend, f_r=f_r, f_m=f_m, units=mf.frequency_unit,
                              f_r2=mf.driven_frequency)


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


__all__ = ["Spectrum", "Peak", "amplitude_spectrum", "spectrum", "combination_label", "driven_frequency", "BROAD_BAND"]
