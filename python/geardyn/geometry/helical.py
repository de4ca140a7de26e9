"""Mesh stiffness and loaded transmission error of a helical pair by slicing.

The face width b is cut into N thin spur slices of width b/N. The contact line lies in the
plane of action, inclined by the base helix angle beta_b to the gear axis: across the face it
spans b tan(beta_b) = eps_beta p_bt along the transverse line of action (p_bt the transverse
base pitch). Slice k (centre at the axial position (k + 1/2) b / N from the face where a tooth
enters first) therefore sees its tooth pairs at the roll positions of the transverse (spur)
geometry shifted back by sigma_k = (k + 1/2) eps_beta / N base pitches: at the mesh position p
(fractions of the mesh period 2 pi / z1) its pairs are in contact at s = A + (u + n) p_bt,
u = (p - sigma_k) mod 1, n = 0, 1, ... while s <= E. Each slice's stiffness is the
potential-energy stiffness of the transverse spur section of width b/N at those positions; the
slices act in parallel and are summed.

Each slice is taken as a spur tooth pair of the transverse profile carrying the normal force F_n
(the slicing method as used for helical gears in the literature): its potential-energy stiffness
(bending, shear, compression and fillet foundation of the transverse section of width b/N, and the
Hertzian term over the slice's contact line, of length (b/N) / cos(beta_b)) is the stiffness along
the normal line of action, k_n (in the plane of action, inclined by beta_b to the transverse
plane). The planar train's mesh coordinate is the displacement along the transverse line of action,
delta_t = r_b1 theta_1 - r_b2 theta_2; without axial motion the flanks approach by
delta_n = delta_t cos(beta_b), so F_n = k_n cos(beta_b) delta_t, whose transverse part
F_t = F_n cos(beta_b) = k_n cos^2(beta_b) delta_t: the transverse stiffness a planar mesh gets is
k_t = k_n cos^2(beta_b) (the energy k_n delta_n^2 / 2 = k_t delta_t^2 / 2). With this reading the
sliced mean over ISO 6336's helical c_gamma_alpha is flat in beta (1.084 at 0 deg, 1.085 at 30 deg for
z = 20/40; docs/geometry.md); taking the slices' sum as k_t itself drifts to 1.36 at 30 deg.
Formulas: docs/geometry.md, "Helical pairs".
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from .faults import TipRelief
from .foundation import N_GAUSS
from .involute import GearPair
from .potential_energy import hertz_compliance, tooth_compliance
from .transmission_error import TransmissionError, relief_gap

#: Default number of slices of the face width: None, the limit of infinitely many (`face_nodes`).
N_SLICES = None
#: Gauss-Legendre nodes per piece of the face in that limit.
N_FACE_GAUSS = 12
#: Default number of uniform samples per mesh period.
N_SAMPLES = 128
#: Most slices / samples.
MAX_SLICES = 4096


def _check_count(name: str, n: object, lo: int) -> int:
    if isinstance(n, bool) or not isinstance(n, int) or not lo <= n <= MAX_SLICES:
        raise ParameterError(f"invalid key '{name}' = {n!r}: allowed an integer in [{lo}, {MAX_SLICES}]")
    return n


def normal_pair_stiffness(pair: GearPair, s: np.ndarray, n_gauss: int = N_GAUSS) -> np.ndarray:
    """Normal stiffness k_n (N/m) of one tooth pair over the whole face width b in contact at `s` (m from
    T1 along the transverse line of action): 1 / (c_H cos(beta_b) + c_1 + c_2), c_i the tooth
    compliances of the transverse section (`tooth_compliance`, width b), c_H cos(beta_b) the
    Hertzian compliance of the contact line b / cos(beta_b). A slice of width b/N has 1/N of it
    (every term scales with the width). For beta = 0 it is `pair_stiffness`'s value."""
    s = np.asarray(s, dtype=float)
    c1 = tooth_compliance(pair, 0, s, n_gauss).total
    c2 = tooth_compliance(pair, 1, pair.line_of_action_length - s, n_gauss).total
    return 1.0 / (hertz_compliance(pair) * math.cos(pair.base_helix_angle) + c1 + c2)


def transverse_pair_stiffness(pair: GearPair, s: np.ndarray, n_gauss: int = N_GAUSS) -> np.ndarray:
    """Transverse stiffness k_t = k_n cos^2(beta_b) (N/m) of one tooth pair over the face width (at `s`,
    as `normal_pair_stiffness`): along the transverse line of action, a planar mesh's."""
    return normal_pair_stiffness(pair, s, n_gauss) * math.cos(pair.base_helix_angle) ** 2


def slice_shifts(pair: GearPair, n_slices: int) -> np.ndarray:
    """sigma_k = (k + 1/2) eps_beta / N (in transverse base pitches), k = 0 .. N - 1."""
    return (np.arange(n_slices) + 0.5) * pair.overlap_ratio / n_slices


def face_nodes(pair: GearPair, position: np.ndarray, n_slices: int | None,
               n_face: int = N_FACE_GAUSS) -> tuple[np.ndarray, np.ndarray]:
    """Shifts sigma (base pitches) and weights (summing to 1) of the slices at each position, shape
    (positions, slices). N equal slices: sigma_k, weights 1/N (the midpoint rule across the face).
    `n_slices` None: the limit N -> infinity, (1 / eps_beta) int_0^eps_beta K(p - sigma) d sigma with
    K the stiffness of the transverse section: the face is cut where a contact line meets an end of
    the path (p - sigma an integer or an integer + eps_alpha; K jumps there), each piece by
    Gauss-Legendre with `n_face` nodes (K is smooth between)."""
    eb = pair.overlap_ratio
    if n_slices is not None:
        sig = np.broadcast_to(slice_shifts(pair, n_slices), (len(position), n_slices))
        return sig, np.full(sig.shape, 1.0 / n_slices)
    g, w = np.polynomial.legendre.leggauss(n_face)
    frac = pair.contact_ratio % 1.0
    n_pieces = 2 * int(math.ceil(eb)) + 3
    sig = np.zeros((len(position), n_pieces * n_face))
    wt = np.zeros_like(sig)
    for j, p in enumerate(position):
        cuts = [0.0, eb]
        for m in range(int(math.floor(p - eb)) - 1, int(math.ceil(p)) + 2):
            for c in (p - m, p - m - frac):
                if 0.0 < c < eb:
                    cuts.append(c)
        cuts = sorted(cuts)
        for q, (lo, hi) in enumerate(zip(cuts[:-1], cuts[1:])):
            sig[j, q * n_face:(q + 1) * n_face] = lo + (hi - lo) * (g + 1.0) / 2.0
            wt[j, q * n_face:(q + 1) * n_face] = w * (hi - lo) / 2.0 / eb
    return sig, wt


def _contacts(pair: GearPair, position: np.ndarray, sigma: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Roll positions s (m from T1) of every slice's pairs at each position, shape (positions,
    slices, pairs), and a mask of those in contact (A <= s <= E); `sigma` the slices' shifts
    (positions, slices)."""
    a, e = pair.path_of_contact
    pb, eps = pair.base_pitch, pair.contact_ratio
    u = np.mod(position[:, None] - sigma, 1.0)
    n = np.arange(int(math.ceil(eps)) + 1)
    t = u[:, :, None] + n[None, None, :]
    on = t <= eps
    s = np.where(on, a + t * pb, a)
    return np.minimum(s, e), on


@dataclass(frozen=True)
class SlicedStiffness:
    """Transverse mesh stiffness of a helical pair over one mesh period: `position` (fractions of
    the mesh period, uniform, 0 to 1 included), `stiffness` k_t (N/m, the sum of the slices),
    `slices` N (None: the limit of infinitely many slices), `mean` (N/m: the exact mean of k_t, the integral of one pair's stiffness over its
    path of contact per base pitch, the same for every N), the ratios and beta_b; the normal
    stiffness k_n = k_t / cos^2(beta_b) as `normal_stiffness`."""

    position: np.ndarray
    stiffness: np.ndarray
    slices: int | None
    mean: float
    contact_ratio: float
    overlap_ratio: float
    base_helix_angle: float
    periods: int = 1

    @property
    def normal_stiffness(self) -> np.ndarray:
        """k_n = k_t / cos^2(beta_b) (N/m): along the normal line of action."""
        return self.stiffness / math.cos(self.base_helix_angle) ** 2

    @property
    def fluctuation(self) -> float:
        """(max - min) / mean of the sampled stiffness."""
        return float((self.stiffness.max() - self.stiffness.min()) / self.mean)

    def at(self, pos: np.ndarray) -> np.ndarray:
        """Piecewise-linear value at positions (fractions of a mesh period, wrapped)."""
        return np.interp(np.mod(np.asarray(pos, dtype=float), 1.0), self.position, self.stiffness)

    def relative_table(self) -> dict[str, object]:
        """The record of the stiffness shape "table" (as `StiffnessCurve.relative_table`): the
        uniform samples relative to the mean, no jump (the limit of infinitely many slices is
        continuous; with N slices their entry and exit steps, of one N-th of a pair's stiffness, are
        left to the spline between the samples)."""
        return {"k_table_pos": self.position.tolist(), "k_table": (self.stiffness / self.mean).tolist(),
                "k_table_periods": 1, "k_table_interp": "cubic"}


def exact_mean(pair: GearPair, n_gauss: int = N_GAUSS) -> float:
    """Mean transverse mesh stiffness (N/m): (1 / p_bt) int_A^E k_t(s) ds (Gauss-Legendre with 4
    n_gauss nodes; k_pair is smooth on the path), independent of the slicing and of eps_beta."""
    a, e = pair.path_of_contact
    g, w = np.polynomial.legendre.leggauss(4 * n_gauss)
    s = a + (e - a) * (g + 1.0) / 2.0
    return float(np.dot(w, transverse_pair_stiffness(pair, s, n_gauss)) * (e - a) / 2.0 / pair.base_pitch)


def sliced_stiffness(pair: GearPair, n_slices: int | None = N_SLICES, n_samples: int = N_SAMPLES,
                     n_gauss: int = N_GAUSS) -> SlicedStiffness:
    """The sliced transverse mesh stiffness of `pair` (module docstring) at `n_samples` + 1 uniform
    positions of one mesh period (a tooth entering at A at the first face at position 0): N equal
    slices, or (None) their limit (`face_nodes`)."""
    if n_slices is not None:
        _check_count("slices", n_slices, 1)
    _check_count("samples", n_samples, 4)
    if n_slices is None and not pair.overlap_ratio > 0.0:
        raise ParameterError("the limit of infinitely many slices is for a helical pair (helix_angle_deg > 0); a "
                             "spur pair: mesh_stiffness (or n_slices slices, all alike)")
    pos = np.linspace(0.0, 1.0, n_samples + 1)
    sig, wt = face_nodes(pair, pos, n_slices)
    s, on = _contacts(pair, pos, sig)
    k = transverse_pair_stiffness(pair, s.ravel(), n_gauss).reshape(s.shape)
    total = np.sum(np.where(on, k, 0.0) * wt[:, :, None], axis=(1, 2))
    if not np.all(np.isfinite(total)) or not np.all(total > 0.0):
        raise ParameterError(f"the sliced stiffness of teeth {list(pair.teeth)} is not finite and positive at every "
                             "position (a position without contact: eps_gamma too small?)")
    return SlicedStiffness(pos, total, n_slices, exact_mean(pair, n_gauss), pair.contact_ratio, pair.overlap_ratio,
                           pair.base_helix_angle)


def helical_transmission_error(pair: GearPair, torque: float, relief: TipRelief | None = None,
                               n_slices: int | None = N_SLICES, n_samples: int = N_SAMPLES, n_gauss: int = N_GAUSS):
    """Loaded quasi-static TE (m along the transverse line of action) of a helical pair under
    `torque` (N m on gear 1): F_t = T / r_b1 (in the transverse plane, tangent to the base circle)
    shared by every slice's pairs in contact, each of transverse stiffness k_t(s) / N with the unloaded gap g(s) of the tip relief at its contact point;
    delta solves sum_i k_i max(delta - g_i, 0) = F_t (exactly: the sum is piecewise linear and
    increasing in delta; its breaks are the sorted gaps). A `TransmissionError` over one mesh
    period at the positions of `sliced_stiffness`."""
    if not (isinstance(torque, (int, float)) and not isinstance(torque, bool) and math.isfinite(torque) and torque > 0):
        raise ParameterError(f"invalid key 'torque' = {torque!r} (N m): allowed a finite number > 0")
    if n_slices is not None:
        _check_count("slices", n_slices, 1)
    _check_count("samples", n_samples, 4)
    force = torque / pair.base_radius[0]
    pos = np.linspace(0.0, 1.0, n_samples + 1)
    sig, wt = face_nodes(pair, pos, n_slices)
    s, on = _contacts(pair, pos, sig)
    k = np.where(on, transverse_pair_stiffness(pair, s.ravel(), n_gauss).reshape(s.shape) * wt[:, :, None], 0.0)
    k = k.reshape(len(pos), -1)
    gap = np.where(on, relief_gap(pair, s, relief), np.inf).reshape(len(pos), -1)
    order = np.argsort(gap, axis=1, kind="stable")
    g = np.take_along_axis(gap, order, axis=1)
    kk = np.take_along_axis(k, order, axis=1)
    ksum = np.cumsum(kk, axis=1)
    kg = np.cumsum(kk * np.where(np.isfinite(g), g, 0.0), axis=1)
    # with the first j pairs loaded: delta_j = (F + sum k g) / sum k, valid where delta_j <= g_{j+1}
    delta_j = np.where(ksum > 0, (force + kg) / np.where(ksum > 0, ksum, 1.0), np.inf)
    nxt = np.concatenate([g[:, 1:], np.full((len(pos), 1), np.inf)], axis=1)
    valid = (ksum > 0) & (delta_j <= nxt) & (delta_j > g)
    if not np.all(valid.any(axis=1)):
        raise ParameterError(f"the loaded TE of teeth {list(pair.teeth)} found no load sharing at some position "
                             "(no pair in contact)")
    j = np.argmax(valid, axis=1)
    rows = np.arange(len(pos))
    delta = delta_j[rows, j]
    loaded = np.sum(np.where(g < delta[:, None], kk, 0.0), axis=1)
    return TransmissionError(pos, delta, loaded, force, 1)
