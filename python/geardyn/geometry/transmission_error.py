"""Loaded static transmission error of a spur pair over a mesh period.

Under a force F = T / r_b1 along the line of action, the pairs in contact (stiffness k_i
from the potential energy method, at their contact points) share the load; a pair with an
unloaded gap g_i (tip relief of either gear at its contact point) carries k_i (delta - g_i)
only once delta > g_i. The loaded TE is the delta (m along the line of action) with
sum_i k_i max(delta - g_i, 0) = F: without modifications delta = F / k_mesh.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from .faults import Crack, Spall, TipRelief
from .involute import GearPair
from .potential_energy import N_GAUSS, N_ZONE, pair_stiffness

#: Most harmonics of a TE series (as the core).
MAX_HARMONICS = 10_000


@dataclass(frozen=True)
class TransmissionError:
    """Loaded TE `te` (m) at `position` (fractions of a mesh period, as StiffnessCurve), with the
    load-carrying stiffness `stiffness` (N/m: the sum over the loaded pairs) and the force (N)."""

    position: np.ndarray
    te: np.ndarray
    stiffness: np.ndarray
    force: float
    periods: int

    @property
    def mean(self) -> float:
        """Mean TE (m): trapezoidal rule."""
        x, e = self.position, self.te
        return float(np.sum(np.diff(x) * (e[1:] + e[:-1]) / 2.0) / self.periods)

    @property
    def peak_to_peak(self) -> float:
        return float(self.te.max() - self.te.min())

    def harmonics(self, n: int = 4) -> list[tuple[float, float]]:
        """(amplitude, phase) of the first `n` mesh harmonics: te = mean + sum_k a_k sin(k w_m t + phase_k),
        t = 0 at position 0. The model's e(t) = em + er sin(w_m t + phi_m) takes the first, with a
        constant mesh stiffness (with the table stiffness the elastic part would count twice;
        docs/geometry.md)."""
        x, e = self.position, self.te
        out = []
        for k in range(1, n + 1):
            w = 2 * math.pi * k * x
            c = np.sum(np.diff(x) * ((e * np.cos(w))[1:] + (e * np.cos(w))[:-1]) / 2.0) * 2 / self.periods
            s = np.sum(np.diff(x) * ((e * np.sin(w))[1:] + (e * np.sin(w))[:-1]) / 2.0) * 2 / self.periods
            out.append((float(math.hypot(c, s)), float(math.atan2(c, s))))
        return out


    def fourier_series(self, n: int) -> tuple[np.ndarray, np.ndarray]:
        """Cosine and sine coefficients (m) of mesh harmonics 1..n of the TE less its mean, exact
        for the piecewise-linear curve through the samples: te - mean ~ sum_k c_k cos(k theta) +
        s_k sin(k theta), theta = 2 pi x (x the position in mesh periods; w_m t + phi_m in a run).
        The series of one mesh period (a fault spans a revolution: not in mesh harmonics)."""
        if self.periods != 1:
            raise ParameterError(f"the loaded TE spans {self.periods} mesh periods (a tooth fault): its series in mesh "
                                 "harmonics is for a healthy pair (one mesh period)")
        if isinstance(n, bool) or not isinstance(n, int) or not 1 <= n <= MAX_HARMONICS:
            raise ParameterError(f"invalid key 'te_harmonics' = {n!r}: allowed an integer in [1, {MAX_HARMONICS}]")
        x0, x1 = self.position[:-1], self.position[1:]
        f0, f1 = self.te[:-1], self.te[1:]
        keep = x1 > x0  # a repeated position (a jump) spans nothing
        x0, x1, f0, f1 = x0[keep], x1[keep], f0[keep], f1[keep]
        beta = (f1 - f0) / (x1 - x0)
        alpha = f0 - beta * x0
        w = 2.0 * np.pi * np.arange(1, n + 1)[:, None]

        def prim(x):  # a primitive of (alpha + beta x) exp(-i w x)
            return np.exp(-1j * w * x) * ((alpha + beta * x) / (-1j * w) + beta / w**2)

        z = np.sum(prim(x1) - prim(x0), axis=1)  # int_0^1 te exp(-i w x) dx
        return 2.0 * z.real, -2.0 * z.imag


def series_value(cos: np.ndarray, sin: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """sum_k cos[k-1] cos(k theta) + sin[k-1] sin(k theta) (the series of `fourier_series`)."""
    k = np.arange(1, len(cos) + 1)[:, None]
    th = np.asarray(theta, dtype=float)[None, :]
    return np.asarray(cos) @ np.cos(k * th) + np.asarray(sin) @ np.sin(k * th)


def relief_gap(pair: GearPair, s: np.ndarray, relief: TipRelief | None) -> np.ndarray:
    """Unloaded gap (m) of the tip relief of both gears at contact positions `s` (m from T1): zero
    without relief."""
    if relief is None:
        return np.zeros_like(s)
    a, e = pair.path_of_contact
    ln, p = relief.length, relief.power
    if not ln <= e - a:
        raise ParameterError(f"invalid key 'tip_relief.length' = {ln!r} (m): allowed at most the length of the path of "
                             f"contact {e - a:.6g} m")
    g1 = relief.amount * np.clip((s - (e - ln)) / ln, 0.0, None) ** p   # tip of gear 1 at E
    g2 = relief.amount * np.clip(((a + ln) - s) / ln, 0.0, None) ** p   # tip of gear 2 at A
    return g1 + g2


def loaded_transmission_error(pair: GearPair, torque: float, relief: TipRelief | None = None,
                              crack: Crack | None = None, spall: Spall | None = None, n_zone: int = N_ZONE,
                              n_gauss: int = N_GAUSS) -> TransmissionError:
    """Quasi-static TE of `pair` under `torque` (N m on gear 1) over one mesh period (a revolution
    of gear 1 with a fault on tooth 0). Positions as in `mesh_stiffness`: a pair enters at A at 0.
    A helical pair (helix angle > 0) is refused: its TE is `helical.helical_transmission_error`."""
    if not (isinstance(torque, (int, float)) and math.isfinite(torque) and torque > 0):
        raise ParameterError(f"invalid key 'torque' = {torque!r} (N m): allowed a finite number > 0")
    if pair.helix_angle_deg != 0.0:
        raise ParameterError(f"a helical pair (helix_angle_deg = {pair.helix_angle_deg:g}): its loaded TE is "
                             "geardyn.geometry.helical_transmission_error (loaded_transmission_error is the spur "
                             "pair's)")
    force = torque / pair.base_radius[0]
    eps = pair.contact_ratio
    if not 1.0 < eps < 2.0:
        raise ParameterError(f"contact ratio eps_alpha = {eps:.4f}: the loaded TE is computed for 1 < eps_alpha < 2")
    a, pb = pair.path_of_contact[0], pair.base_pitch
    e1 = eps - 1.0
    # with relief the load sharing changes smoothly: one grid over the period, three pairs
    # (entering, middle, leaving) at s = a + (t + k - 1) pb, each loaded only on [A, E]
    t = np.concatenate([np.linspace(0.0, e1, n_zone), np.linspace(e1, 1.0, n_zone)])
    periods = 1 if crack is None and spall is None else pair.teeth[0]
    pos, te, kk = [], [], []
    e_end = pair.path_of_contact[1]
    for p in range(periods):
        ks, gs = [], []
        for k in (0, 1):  # tooth p (entering), tooth p - 1 (leaving)
            s = a + (t + k) * pb
            on = np.ones_like(s, dtype=bool)
            on &= s <= e_end + 1e-12 * pb
            if k == 1:
                on[n_zone:] = False  # the single zone: the leaving pair has left at E
            faulty = (p == 0 and k == 0) or ((p - 1) % pair.teeth[0] == 0 and k == 1 and periods > 1)
            kp = pair_stiffness(pair, np.minimum(s, e_end), n_gauss, crack if faulty else None, spall if faulty else None)
            ks.append(np.where(on, kp, 0.0))
            gs.append(relief_gap(pair, np.minimum(s, e_end), relief))
        K, Gp = np.array(ks), np.array(gs)
        active = K > 0
        for _ in range(4):  # active set: at most two pairs
            ksum = np.sum(np.where(active, K, 0.0), axis=0)
            delta = (force + np.sum(np.where(active, K * Gp, 0.0), axis=0)) / ksum
            new = active & (delta[None, :] > Gp)
            if np.array_equal(new, active):
                break
            active = new
        pos.append(p + t)
        te.append(delta)
        kk.append(np.sum(np.where(active, K, 0.0), axis=0))
    return TransmissionError(np.concatenate(pos), np.concatenate(te), np.concatenate(kk), force, periods)
