"""The damped, non-conservative eigenvalues of a gear train's linearization: the whirl
frequencies and growth rates with the bearings' damping and cross-coupled (circulatory)
stiffness, which the undamped modes (`geardyn.modes`) leave out or refuse.

At the operating point (every mesh in contact at its mean stiffness, the nominal speeds;
`compiled(system).linearization()`), the free motion obeys

    M q'' + (C + G) q' + (K - Kc + N) q = 0

(`K` with each bearing's stiffness `[[kx, kxy], [kyx, ky]]`, not symmetric where
`kxy != kyx`; `C` with its damping; `G` the gyroscopic and `Kc`, `N` the carrier-rotation
terms). `damped_modes` solves the state-space eigenproblem of these equations as a
standard one (`scipy.linalg.eig`), `M = L L^T` factored:

    [[0, I], [-L^-1 K' L^-T, -L^-1 (C + G) L^-T]] z = lambda z,

and reports the oscillating eigenvalues (Im lambda > 0): the damped frequency
`Im lambda / (2 pi)` (Hz) and the growth rate `Re lambda` (1/s; > 0: the motion grows, the
operating point is unstable, e.g. a cross-coupled stiffness above its damping's
`kxy > c w` on a Jeffcott rotor). Eigenvalues with |lambda| below `RIGID_RTOL` of the
largest are the rigid rotation, left out.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import GeardynError, ParameterError
from ..model import compiled

#: |lambda| at or below this fraction of the largest is a rigid-body eigenvalue (left out).
RIGID_RTOL = 1e-7


@dataclass(frozen=True)
class DampedModes:
    """The oscillating eigenvalues of the damped linearization, lowest damped frequency first:
    `eigenvalues` (1/s, Im > 0), `frequency_hz` (Im / 2 pi), `growth_rate` (Re, 1/s),
    `damping_ratio` (-Re / |lambda|); `non_oscillating` the number of real ones left out."""

    eigenvalues: np.ndarray
    frequency_hz: np.ndarray
    growth_rate: np.ndarray
    damping_ratio: np.ndarray
    non_oscillating: int

    @property
    def stable(self) -> bool:
        """True when no oscillating mode grows (every growth rate <= 0)."""
        return not bool(np.any(self.growth_rate > 0.0))

    def __len__(self) -> int:
        return int(self.frequency_hz.size)

    def table(self) -> str:
        """The damped modes as text: frequency, growth rate, damping ratio, one line each."""
        verdict = "stable (no mode grows)" if self.stable else \
            f"UNSTABLE: {int(np.count_nonzero(self.growth_rate > 0))} mode(s) grow (growth rate > 0)"
        rows = [f"damped modes at the operating point: {len(self)} oscillating, {self.non_oscillating} "
                f"non-oscillating left out; {verdict}",
                f"{'mode':>4}  {'frequency (Hz)':>14}  {'growth rate (1/s)':>17}  {'damping ratio':>13}"]
        rows += [f"{k:>4}  {f:14.4f}  {g:17.5g}  {z:13.5g}"
                 for k, (f, g, z) in enumerate(zip(self.frequency_hz, self.growth_rate, self.damping_ratio))]
        return "\n".join(rows)

    def to_dict(self) -> dict[str, Any]:
        """Plain values for JSON: frequencies (Hz), growth rates (1/s), damping ratios, stability."""
        return {"frequency_hz": self.frequency_hz.tolist(), "growth_rate": self.growth_rate.tolist(),
                "damping_ratio": self.damping_ratio.tolist(), "non_oscillating": self.non_oscillating,
                "stable": self.stable}


def damped_eigenvalues(M: Any, K: Any, C: Any) -> np.ndarray:
    """Every eigenvalue of `M q'' + C q' + K q = 0` (`M` symmetric positive definite; `K`, `C`
    any real n x n), by the standard eigenproblem of the mass-normalised state matrix."""
    import scipy.linalg  # heavy: imported on first use

    M, K, C = (np.asarray(a, dtype=float) for a in (M, K, C))
    n = M.shape[0]
    L = scipy.linalg.cholesky(M, lower=True)
    Li = scipy.linalg.solve_triangular(L, np.eye(n), lower=True)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Li @ K @ Li.T, -Li @ C @ Li.T]])
    lam = scipy.linalg.eigvals(A)
    if not np.all(np.isfinite(lam)):
        raise GeardynError("damped modes: the eigensolver returned non-finite values")
    return lam


def damped_modes(system: Any) -> DampedModes:
    """The oscillating eigenvalues of `system`'s damped linearization (the module's notes)."""

    lin = compiled(system).linearization()
    K = np.asarray(lin["K"]) - np.asarray(lin["centripetal"]) + np.asarray(lin["circulatory"])
    C = np.asarray(lin["C"]) + np.asarray(lin["gyroscopic"])
    lam = damped_eigenvalues(lin["M"], K, C)
    top = float(np.max(np.abs(lam))) if lam.size else 0.0
    elastic = np.abs(lam) > RIGID_RTOL * top
    osc = lam[elastic & (lam.imag > 0)]
    osc = osc[np.argsort(osc.imag, kind="stable")]
    real = int(np.count_nonzero(elastic & (lam.imag == 0)))
    return DampedModes(eigenvalues=osc, frequency_hz=osc.imag / (2.0 * math.pi), growth_rate=osc.real.copy(),
                       damping_ratio=-osc.real / np.abs(osc), non_oscillating=real)


@dataclass(frozen=True)
class DampedCrossing:
    """Where the `order` x line of the reference speed meets a damped whirl frequency: the
    reference speed `speed_rpm` (r/min), the frequency `frequency_hz` (= order speed / 60),
    the curve `curve` (0: the lowest damped frequency) and its growth rate there (1/s)."""

    speed_rpm: float
    frequency_hz: float
    curve: int
    growth_rate: float
    #: The excitation line it lies on (`DampedCampbell.lines`).
    line: str = ""


def excitation_lines(system: Any) -> list[tuple[str, float]]:
    """The excitation lines of a train as (label, order of the reference speed): each mesh
    frequency (a planetary stage's meshes share one line), then 1x each distinct body speed
    (the bodies at one speed named together, at most three)."""
    lin = compiled(system).linearization()
    meshes = [e for e in lin["elements"] if e.startswith("mesh[") or ".sun_planet[" in e or ".ring_planet[" in e]
    out: list[tuple[str, float]] = []
    for e, order in zip(meshes, lin["mesh_orders"]):
        label = f"{e.split('.', 1)[0]} meshes" if e.startswith("planetary[") else e
        if all(lab != label for lab, _ in out):
            out.append((label, float(order)))
    speeds: dict[float, list[str]] = {}
    for name, r in lin["speed_ratios"]:
        if r > 0:
            speeds.setdefault(float(r), []).append(name)
    for r, names in sorted(speeds.items(), reverse=True):
        out.append((f"1x {', '.join(names[:3])}{' +' + str(len(names) - 3) if len(names) > 3 else ''}", r))
    return out


@dataclass(frozen=True)
class DampedCampbell:
    """The damped whirl frequencies against the reference speed (`damped_campbell`):
    `speeds_rpm` (r/min), `frequency_hz` and `growth_rate` (speeds x curves: the lowest
    `frequency_hz.shape[1]` damped frequencies at the first speed, each followed over the
    speeds, and their Re lambda in 1/s), `order`, the `crossings` of the line
    `order speed / 60` with the curves and the `stability_limits`."""

    speeds_rpm: np.ndarray
    frequency_hz: np.ndarray
    growth_rate: np.ndarray
    order: float
    crossings: tuple[DampedCrossing, ...]
    #: Where a curve's growth rate changes sign between two speeds of the grid (a stability
    #: limit: above it the mode grows where `growth_rate` turns positive): (speed in r/min,
    #: frequency in Hz, curve, True where it turns unstable with rising speed), Re lambda = 0
    #: solved to 1e-10 r/min relative.
    stability_limits: tuple[tuple[float, float, int, bool], ...] = ()
    #: The excitation lines (label, order of the reference speed) the crossings are of.
    lines: tuple[tuple[str, float], ...] = ()

    def to_dict(self) -> dict[str, Any]:
        """Plain values for JSON: the speeds (r/min), the curves' frequencies (Hz) and growth
        rates (1/s) at each speed, the order and the crossings."""
        return {"speeds_rpm": self.speeds_rpm.tolist(), "frequency_hz": self.frequency_hz.tolist(),
                "growth_rate": self.growth_rate.tolist(), "order": self.order,
                "lines": [dict(label=lab, order=o) for lab, o in self.lines],
                "crossings": [dict(speed_rpm=c.speed_rpm, frequency_hz=c.frequency_hz, curve=c.curve,
                                   growth_rate=c.growth_rate, line=c.line) for c in self.crossings],
                "stability_limits": [dict(speed_rpm=v, frequency_hz=f, curve=k, onset=up)
                                     for v, f, k, up in self.stability_limits]}

    def table(self) -> str:
        """The crossings as text, one line each (speed, frequency, curve, growth rate there)."""
        what = ", ".join(lab for lab, _ in self.lines) if self.lines else f"{self.order:g}x"
        rows = [f"crossings of {what} with the damped whirl frequencies from {self.speeds_rpm[0]:g} to "
                f"{self.speeds_rpm[-1]:g} r/min: {len(self.crossings)}"]
        rows += [f"  {c.speed_rpm:10.1f} r/min  {c.frequency_hz:10.3f} Hz  curve {c.curve}  growth rate "
                 f"{c.growth_rate:.4g} 1/s" + (f"  {c.line}" if c.line else "") for c in self.crossings]
        unstable = np.any(self.growth_rate > 0, axis=0)
        rows.append(f"stability limits (growth rate 0): {len(self.stability_limits)}"
                    + ("" if self.stability_limits or not np.any(unstable) else
                       " (curves unstable over the whole range: " + ", ".join(str(k) for k in np.flatnonzero(unstable))
                       + ")"))
        rows += [f"  {v:10.1f} r/min  {f:10.3f} Hz  curve {k}  {'unstable above' if up else 'stable above'}"
                 for v, f, k, up in self.stability_limits]
        return "\n".join(rows)


def damped_campbell(system: Any, speeds_rpm: Any, n_curves: int = 12, order: float = 1.0,
                    lines: Any = None) -> DampedCampbell:
    """The damped Campbell diagram of `system` over the reference speeds `speeds_rpm` (r/min,
    ascending, > 0): the lowest `n_curves` damped whirl frequencies and growth rates of
    `damped_modes` at the first speed, each curve followed from speed to speed (the next
    speed's eigenvalues assigned to the curves' extrapolations at the least total distance,
    so that a forward and a backward whirl of nearly one frequency keep their curves); the
    crossings of the `order` x line of the reference speed with them, each a root of
    `f_k(speed) - order speed / 60` bracketed on the grid and solved to 1e-10 r/min relative
    (Brent), and the stability limits, the roots of `Re lambda_k(speed)` alike. `lines`
    (a list of (label, order), e.g. `excitation_lines(system)`) takes the place of the one
    `order` x line: the crossings of each. The gyroscopic, centripetal and circulatory terms scale
    with the speed (`s`, `s^2`, `s` of the nominal), exactly; a bearing with a speed table is
    linearized again at each speed. The damped counterpart of `geardyn.campbell`, for trains
    the undamped modes refuse (a cross-coupled bearing) or where the damping matters."""

    s = np.asarray(speeds_rpm, dtype=float)
    if s.ndim != 1 or s.size < 2 or not np.all(np.isfinite(s)) or s[0] <= 0 or np.any(np.diff(s) <= 0):
        raise ParameterError(f"invalid speeds_rpm (r/min): allowed at least 2 finite ascending speeds > 0, got "
                             f"{np.array2string(s.ravel()[:5])}")
    if not (isinstance(n_curves, (int, np.integer)) and not isinstance(n_curves, bool) and n_curves >= 1):
        raise ParameterError(f"invalid n_curves = {n_curves!r}: allowed a whole number >= 1")
    if not (isinstance(order, (int, float, np.floating, np.integer)) and math.isfinite(order) and order > 0):
        raise ParameterError(f"invalid order = {order!r}: allowed a finite number > 0 (cycles per revolution)")
    lines = [(f"{order:g}x", float(order))] if lines is None else [(str(lab), float(o)) for lab, o in lines]
    if not lines or not all(math.isfinite(o) and o > 0 for _, o in lines):
        raise ParameterError(f"invalid lines = {lines!r}: allowed (label, order) pairs with orders > 0")
    tables = any(e.get("speed_table") is not None for e in system.to_dict()["bearing"])
    nominal = float(system.speed_rpm)
    lin0 = None if tables else compiled(system).linearization()

    def eig(rpm: float) -> np.ndarray:
        if tables:
            lin, x = compiled(system.replace({"speed.rpm": rpm})).linearization(), 1.0
        else:
            lin, x = lin0, rpm / nominal
        K = np.asarray(lin["K"]) - x * x * np.asarray(lin["centripetal"]) + x * np.asarray(lin["circulatory"])
        lam = damped_eigenvalues(lin["M"], K, np.asarray(lin["C"]) + x * np.asarray(lin["gyroscopic"]))
        top = float(np.max(np.abs(lam))) if lam.size else 0.0
        osc = lam[(np.abs(lam) > RIGID_RTOL * top) & (lam.imag > 0)]
        return osc[np.argsort(osc.imag, kind="stable")]

    rows = [eig(float(v)) for v in s]
    k = min([n_curves] + [r.size for r in rows])
    import scipy.optimize  # heavy: imported on first use

    # each curve followed from speed to speed (not the k-th lowest at each speed: a forward and a
    # backward whirl of nearly one frequency would trade places): the assignment of the next
    # speed's eigenvalues to the curves' extrapolated values of least total distance
    lam = np.empty((s.size, k), dtype=complex)
    lam[0] = rows[0][:k]
    for j in range(1, s.size):
        guess = lam[j - 1] if j == 1 else 2.0 * lam[j - 1] - lam[j - 2]
        _, col = scipy.optimize.linear_sum_assignment(np.abs(guess[:, None] - rows[j][None, :]))
        lam[j] = rows[j][col]
    f, g = lam.imag / (2.0 * math.pi), lam.real

    def on_curve(x: float, c: int, j: int) -> complex:
        """Curve `c`'s eigenvalue at the speed `x` between s[j] and s[j + 1]: the one nearest the curve's chord."""
        ev = eig(x)
        target = lam[j, c] + (x - s[j]) / (s[j + 1] - s[j]) * (lam[j + 1, c] - lam[j, c])
        return complex(ev[np.argmin(np.abs(ev - target))])

    out = []
    for label, line in lines:
        for c in range(k):
            d = f[:, c] - line * s / 60.0
            for j in range(s.size - 1):
                if d[j] == 0.0 or (d[j] > 0) != (d[j + 1] > 0) and d[j + 1] != 0.0:
                    v = float(s[j]) if d[j] == 0.0 else scipy.optimize.brentq(
                        lambda x: on_curve(x, c, j).imag / (2.0 * math.pi) - line * x / 60.0, float(s[j]),
                        float(s[j + 1]), xtol=1e-10 * float(s[j + 1]), rtol=1e-14)
                    out.append(DampedCrossing(v, line * v / 60.0, c, float(on_curve(v, c, min(j, s.size - 2)).real),
                                              label if len(lines) > 1 else ""))
    out.sort(key=lambda c: (c.speed_rpm, c.curve))
    limits = []
    for c in range(k):
        for j in range(s.size - 1):
            a, b = g[j, c], g[j + 1, c]
            if (a > 0) != (b > 0) and a != 0.0 and b != 0.0:
                v = scipy.optimize.brentq(lambda x: on_curve(x, c, j).real, float(s[j]), float(s[j + 1]),
                                          xtol=1e-10 * float(s[j + 1]), rtol=1e-14)
                limits.append((float(v), float(on_curve(v, c, j).imag / (2.0 * math.pi)), c, bool(b > 0)))
    limits.sort()
    for a in (f, g):
        a.setflags(write=False)
    return DampedCampbell(s, f, g, float(lines[0][1]), tuple(out), tuple(limits), tuple(lines))


__all__ = ["DampedModes", "DampedCampbell", "DampedCrossing", "damped_modes", "damped_campbell", "excitation_lines",
           "damped_eigenvalues", "RIGID_RTOL"]
