"""Time-varying mesh stiffness of a spur pair by the potential energy method.

Each tooth is a non-uniform cantilever on its involute (Yang & Lin 1987, Tian 2004): the
bending, shear and axial-compression energies of a unit contact force are integrated over the
pressure angle alpha of the flank points from the root to the contact point (Gauss-Legendre);
below the base circle (root circle inside it) the tooth continues with the constant thickness
of the involute start down to the root circle (closed form; the trochoidal root fillet itself
is not modelled). To these add the Hertzian contact compliance (Yang & Sun 1985) and the
fillet-foundation compliance of each gear body (Sainsot, Velex & Duverger 2004). The pairs in
contact act in parallel. Formulas: docs/geometry.md.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ParameterError
from .faults import Crack, Spall
from .foundation import N_GAUSS, ToothCompliance, _sainsot
from .internal import InternalGearPair
from .involute import GearPair, inv, largest_rack_tip_round
from .ring_tooth import ring_tooth_compliance

#: Default resolution: samples per contact zone.
N_ZONE = 48


def rack_tip_radius(module: float, addendum: float, dedendum: float, alpha: float) -> float:
    """The largest tip round of the basic rack (m): `involute.largest_rack_tip_round`."""
    return largest_rack_tip_round(module, addendum, dedendum, alpha)


def fillet_root_half_angle(pair: GearPair | InternalGearPair, i: int) -> float:
    """Half angle theta_f (rad) of an external tooth at its root circle, where the trochoidal root
    fillet meets it: the bottom point of the rack cutter's tip round rho (the pair's
    `rack_tip_round`, else `rack_tip_radius`) as it rolls on the reference circle,
    theta_f = (s / 2 + (d - rho) tan(alpha_t) + rho / (cos(alpha_n) cos(beta))) / r
    with s the transverse tooth thickness at the reference circle (allowance included), d = r - r_f
    the cutter's depth below the reference line (a helical pair: the normal rack's round seen in
    the transverse section, its horizontal offsets divided by cos(beta); spur: alpha_t = alpha_n,
    beta = 0); at most pi / z (fillets meeting at the root). The root thickness
    S_f = 2 r_f theta_f of Sainsot et al.'s foundation formula (docs/geometry.md)."""
    r, rf, al = pair.pitch_radius[i], pair.root_radius[i], pair.alpha
    ha = pair.addendum[i] if isinstance(pair.addendum, tuple) else pair.addendum
    rho = getattr(pair, "rack_tip_round", None)
    if rho is None:
        rho = rack_tip_radius(pair.module, ha, pair.dedendum, pair.normal_alpha)
    s = pair.thickness_at(i, r)
    cb = math.cos(math.radians(pair.helix_angle_deg))
    theta = (s / 2.0 + (r - rf - rho) * math.tan(al) + rho / math.cos(pair.normal_alpha) / cb) / r
    return min(theta, math.pi / pair.teeth[i])


def tooth_compliance(pair: GearPair, i: int, roll: np.ndarray, n_gauss: int = N_GAUSS,
                     crack: Crack | None = None) -> ToothCompliance:
    """Compliances of a tooth of gear `i` for a unit force at roll lengths `roll` (m: the contact
    point's distance from the gear's tangent point on the line of action, r_c^2 = r_b^2 + roll^2)."""
    roll = np.asarray(roll, dtype=float)
    E, nu, L = pair.youngs_modulus, pair.poisson, pair.face_width
    G = E / (2.0 * (1.0 + nu))
    rb, rf = pair.base_radius[i], pair.root_radius[i]
    psi_b = pair.half_angle_base(i)

    def flank(alpha):  # half thickness X and height Y of the flank point of pressure angle alpha
        r = rb / np.cos(alpha)
        psi = psi_b - (np.tan(alpha) - alpha)
        return r * np.sin(psi), r * np.cos(psi), r, psi

    undercut = pair.undercut_section(i) if hasattr(pair, "undercut_section") else None
    a0 = math.acos(rb / rf) if rf > rb else 0.0
    x_root, y_base = (flank(a0)[0], flank(a0)[1]) if rf > rb else (rb * math.sin(psi_b), rb * math.cos(psi_b))
    if undercut is not None:  # the involute from the undercut radius; below it the neck's half thickness
        r_u, x_root = undercut
        a0 = math.acos(rb / r_u)
        y_base = float(flank(a0)[1])
    if not rf > x_root:
        raise ParameterError(f"gear {i + 1}: the root circle (radius {rf:.6g} m) is narrower than the tooth; allowed "
                             "a larger dedendum-to-module geometry")
    y_root = math.sqrt(rf * rf - x_root * x_root) if (rf <= rb or undercut is not None) else y_base
    alpha_c = np.arctan(roll / rb)
    xc, yc, _, psi_c = flank(alpha_c)
    phi = alpha_c - psi_c  # angle of the force to the normal of the tooth centre line
    cphi, sphi = np.cos(phi), np.sin(phi)

    hq = math.inf  # half thickness kept on the cracked side
    if crack is not None and crack.depth > 0.0:
        hq = x_root - crack.depth * math.sin(math.radians(crack.angle_deg))
        if not hq > 0.0:
            raise ParameterError(f"invalid key 'crack.depth' = {crack.depth!r} (m): the crack crosses the tooth centre "
                                 f"line; allowed depth * sin(angle) < {x_root:.6g} m (half the root thickness)")

    def section(X):  # effective area and second moment per unit force terms
        h2 = np.where(X > hq, hq + X, 2.0 * X)
        return h2 * L, h2 ** 3 * L / 12.0

    # involute part, Gauss-Legendre over alpha in [a0, alpha_c]
    t, w = np.polynomial.legendre.leggauss(n_gauss)
    half = (alpha_c - a0)[:, None] / 2.0
    al = a0 + half * (t[None, :] + 1.0)
    X, Y, r, psi = flank(al)
    dr = rb * np.sin(al) / np.cos(al) ** 2
    dY = dr * np.cos(psi) + r * np.sin(psi) * np.tan(al) ** 2  # dpsi/dalpha = -tan^2(alpha)
    A, I = section(X)
    arm = cphi[:, None] * (yc[:, None] - Y) - sphi[:, None] * xc[:, None]
    wq = (w[None, :] * half) * dY
    bending = np.sum(wq * arm ** 2 / (E * I), axis=1)
    shear = np.sum(wq * 1.2 * cphi[:, None] ** 2 / (G * A), axis=1)
    axial = np.sum(wq * sphi[:, None] ** 2 / (E * A), axis=1)

    if rf < rb or undercut is not None:  # constant-thickness part from the root circle to the base circle (to the
        # undercut radius, at the undercut neck's half thickness, on an undercut gear) (closed form)
        A0, I0 = section(np.array(x_root))
        u_top = cphi * (yc - y_base) - sphi * xc
        u_bot = cphi * (yc - y_root) - sphi * xc
        bending = bending + (u_bot ** 3 - u_top ** 3) / (3.0 * cphi) / (E * I0)
        shear = shear + 1.2 * cphi ** 2 * (y_base - y_root) / (G * A0)
        axial = axial + sphi ** 2 * (y_base - y_root) / (E * A0)

    theta_f = fillet_root_half_angle(pair, i)
    hf = rf / pair.bores[i]
    sf = 2.0 * rf * theta_f
    uf = yc - xc * np.tan(phi) - rf * math.cos(theta_f)
    foundation = cphi ** 2 / (E * L) * (_sainsot("L", hf, theta_f) * (uf / sf) ** 2 + _sainsot("M", hf, theta_f) * uf / sf
                                        + _sainsot("P", hf, theta_f) * (1.0 + _sainsot("Q", hf, theta_f) * np.tan(phi) ** 2))
    return ToothCompliance(bending, shear, axial, foundation)


def hertz_compliance(pair: GearPair, width: float | np.ndarray | None = None) -> float | np.ndarray:
    """1 / k_h = 4 (1 - nu^2) / (pi E b) (Yang & Sun 1985: independent of the position and load)."""
    b = pair.face_width if width is None else width
    return 4.0 * (1.0 - pair.poisson ** 2) / (math.pi * pair.youngs_modulus * b)


def pair_stiffness(pair: GearPair | InternalGearPair, s: np.ndarray, n_gauss: int = N_GAUSS, crack: Crack | None = None,
                   spall: Spall | None = None) -> np.ndarray:
    """Stiffness (N/m) of one tooth pair in contact at `s` (m from T1 along the line of action);
    `crack`/`spall` apply to the tooth of gear 1. For an `InternalGearPair` gear 2 is the ring
    (`ring_tooth.ring_tooth_compliance`)."""
    s = np.asarray(s, dtype=float)
    width = pair.face_width
    if spall is not None:
        a = pair.path_of_contact[0]
        on = (s >= a + spall.start) & (s <= a + spall.start + spall.length)
        if not spall.width < pair.face_width:
            raise ParameterError(f"invalid key 'spall.width' = {spall.width!r} (m): allowed less than the face width "
                                 f"{pair.face_width!r} m")
        width = np.where(on, pair.face_width - spall.width, pair.face_width)
    c1 = tooth_compliance(pair, 0, s, n_gauss, crack).total
    if isinstance(pair, InternalGearPair):  # the ring's roll length is s + T1T2
        c2 = ring_tooth_compliance(pair, pair.line_of_action_length + s, n_gauss).total
    else:
        c2 = tooth_compliance(pair, 1, pair.line_of_action_length - s, n_gauss).total
    return 1.0 / (hertz_compliance(pair, width) + c1 + c2)


@dataclass(frozen=True)
class StiffnessCurve:
    """Mesh stiffness over `periods` mesh periods: `position` (fractions of one mesh period from
    the entry of a pair at A; a jump appears as two equal positions, left then right value),
    `stiffness` (N/m), `jumps` (positions of the jumps, in [0, periods)), `zone_means` (N/m:
    the mean over the double and the single zone of each period, by Gauss-Legendre quadrature
    of the stiffness itself, independent of the sampling)."""

    position: np.ndarray
    stiffness: np.ndarray
    jumps: np.ndarray
    periods: int
    contact_ratio: float
    zone_means: np.ndarray

    @property
    def mean(self) -> float:
        """Mean stiffness (N/m) over the span."""
        e1 = self.contact_ratio - 1.0
        return float(np.mean(e1 * self.zone_means[:, 0] + (1.0 - e1) * self.zone_means[:, 1]))

    def at(self, pos: np.ndarray) -> np.ndarray:
        """Right-continuous piecewise-linear value at positions (fractions of a mesh period, wrapped)."""
        p = np.mod(np.asarray(pos, dtype=float), self.periods)
        x, k = self.position, self.stiffness
        j = np.clip(np.searchsorted(x, p, side="right") - 1, 0, len(x) - 2)
        span = np.where(x[j + 1] > x[j], x[j + 1] - x[j], 1.0)
        return k[j] + (k[j + 1] - k[j]) * (p - x[j]) / span

    def rectangular_equivalent(self) -> dict[str, float]:
        """The rectangular wave of the same mean, contact ratio and zone means: km, eps, kd_ks
        (kd, ks the mean stiffness over the double and the single zones)."""
        kd, ks = (float(v) for v in self.zone_means.mean(axis=0))
        return {"km": self.mean, "eps": self.contact_ratio, "kd_ks": kd / ks, "kd": kd, "ks": ks}

    def relative_table(self) -> dict[str, object]:
        """The record of the stiffness shape "table": positions (fractions of the span), values
        relative to the mean, the span in mesh periods, cubic-spline interpolation between the
        jumps (smooth for an adaptive integrator)."""
        return {"k_table_pos": (self.position / self.periods).tolist(),
                "k_table": (self.stiffness / self.mean).tolist(), "k_table_periods": self.periods,
                "k_table_interp": "cubic"}


def mesh_stiffness(pair: GearPair, n_zone: int = N_ZONE, n_gauss: int = N_GAUSS, crack: Crack | None = None,
                   spall: Spall | None = None) -> StiffnessCurve:
    """Mesh stiffness of `pair` as a function of the rotation of gear 1 (one mesh period
    2 pi / z1 is one unit of position). A pair enters at A at position 0: the double-tooth zone
    [0, eps - 1] comes first, then the single-tooth zone [eps - 1, 1] (as the rectangular wave of
    docs/model.md). With a `crack` or `spall` on tooth 0 of gear 1 the curve spans one revolution
    of gear 1 (z1 mesh periods); tooth j enters at position j. Needs 1 < eps_alpha < 2. A helical
    pair (helix angle > 0) is refused: its stiffness is `helical.sliced_stiffness`."""
    if pair.helix_angle_deg != 0.0:
        raise ParameterError(f"a helical pair (helix_angle_deg = {pair.helix_angle_deg:g}): its mesh stiffness is "
                             "geardyn.geometry.sliced_stiffness (mesh_stiffness is the spur pair's)")
    eps = pair.contact_ratio
    if not 1.0 < eps < 2.0:
        raise ParameterError(f"contact ratio eps_alpha = {eps:.4f}: the potential-energy stiffness is computed for "
                             "1 < eps_alpha < 2 (one or two pairs in contact)")
    for name, n, lo in (("n_zone", n_zone, 2), ("n_gauss", n_gauss, 2)):
        if isinstance(n, bool) or not isinstance(n, int) or not lo <= n <= 4096:
            raise ParameterError(f"invalid {name} = {n!r}: allowed an integer in [{lo}, 4096]")
    a, pb = pair.path_of_contact[0], pair.base_pitch
    e1 = eps - 1.0
    g, w = np.polynomial.legendre.leggauss(N_GAUSS)
    td = np.concatenate([np.linspace(0.0, e1, n_zone), e1 * (g + 1) / 2])             # double zone: samples, then
    ts = np.concatenate([np.linspace(e1, 1.0, n_zone), e1 + (1 - e1) * (g + 1) / 2])  # quadrature nodes; single zone

    def zones(crack_, spall_):  # stiffness of the entering and leaving pairs (double zone), the single pair
        s_new, s_old, s_one = a + td * pb, a + (td + 1.0) * pb, a + ts * pb
        s_old[n_zone - 1] = pair.path_of_contact[1]  # exactly at E (rounding)
        k = pair_stiffness(pair, np.concatenate([s_new, s_old, s_one]), n_gauss, crack_, spall_)
        return np.split(k, 3)

    def period(new, old):  # samples and zone means of one period (entering tooth `new`, leaving `old`)
        kd, ks = new[0] + old[1], new[2]
        means = (np.dot(w, kd[n_zone:]) / 2, np.dot(w, ks[n_zone:]) / 2)
        return kd[:n_zone], ks[:n_zone], means

    healthy = zones(None, None)
    if crack is None and spall is None:
        kd, ks, means = period(healthy, healthy)
        pos = np.concatenate([td[:n_zone], ts[:n_zone]])
        return StiffnessCurve(pos, np.concatenate([kd, ks]), np.array([0.0, e1]), 1, eps, np.array([means]))
    faulty = zones(crack, spall)
    z1 = pair.teeth[0]
    pos, k, zm = [], [], []
    for p in range(z1):
        # tooth p enters at p (new pair of the double zone, then alone); tooth p - 1 leaves
        kd, ks, means = period(faulty if p == 0 else healthy, faulty if (p - 1) % z1 == 0 else healthy)
        pos += [p + td[:n_zone], p + ts[:n_zone]]
        k += [kd, ks]
        zm.append(means)
    jumps = np.sort(np.concatenate([np.arange(z1, dtype=float), np.arange(z1) + e1]))
    return StiffnessCurve(np.concatenate(pos), np.concatenate(k), jumps, z1, eps, np.array(zm))
