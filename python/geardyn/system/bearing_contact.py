"""The Hertzian contact stiffness of a rolling element from the bearing's geometry and material
(docs/model.md, "Contact stiffness from the geometry"): the load-deflection law `Q = K delta^n`
of one element's contacts with both races in series, `n = 3/2` (ball, point contacts) or
`10/9` (roller, line contacts), used where a ball or roller bearing leaves out
`contact_stiffness`.

Balls: each race contact is Hertz's elliptical point contact (Harris & Kotzalas, Rolling
Bearing Analysis, 5th ed., ch. 6; Hamrock & Dowson 1981). With the effective radii `R_x`
(rolling direction) and `R_y` (across the groove), `R = 1 / (1/R_x + 1/R_y)` and the
curvature ratio `alpha_r = R_y / R_x`, the ellipticity `k = a / b` solves

    ((k^2 + 1) E(m) - 2 K(m)) / ((k^2 - 1) E(m)) = (alpha_r - 1) / (alpha_r + 1),   m = 1 - 1/k^2

(`K`, `E` the complete elliptic integrals of the first and second kind, solved exactly here,
not by the usual curve fits), and the contact's law is

    Q = pi k E' sqrt(2 E(m) R / 9) / K(m)^(3/2) delta^(3/2),   E' = E / (1 - nu^2)

(both bodies of the same material). The radii, `d` the ball and `D` the pitch diameter,
`alpha` the contact angle, `f = r_groove / d` the race conformities:

    inner: 1/R_x = 2/d + 2 cos(alpha) / (D - d cos(alpha)),   1/R_y = 2/d - 1 / (f_i d)
    outer: 1/R_x = 2/d - 2 cos(alpha) / (D + d cos(alpha)),   1/R_y = 2/d - 1 / (f_o d)

and the two contacts in series give `K = (K_i^(-2/3) + K_o^(-2/3))^(-3/2)`.

Rollers: Palmgren's line-contact law for steel, `delta = 3.84e-5 Q^0.9 / l^0.8` (mm, N; `l`
the roller's effective length), per race contact: `K_c = 8.06e4 l^(8/9)` N/mm^(10/9), both
contacts in series `K = K_c / 2^(10/9)`; an empirical law for steel rings and rollers only."""

from __future__ import annotations

import math
from dataclasses import dataclass

from scipy.optimize import brentq
from scipy.special import ellipe, ellipk

#: Palmgren's line-contact law for steel: delta (mm) = PALMGREN * Q^0.9 / l^0.8 (Q in N, l in mm).
PALMGREN = 3.84e-5


@dataclass(frozen=True)
class PointContact:
    """One race contact of a ball: effective radii (m), ellipticity and its law's stiffness."""

    r_x: float
    r_y: float
    ellipticity: float  # k = a / b
    stiffness: float    # Q = stiffness delta^1.5 (N/m^1.5)


def point_contact(r_x: float, r_y: float, youngs_modulus: float, poisson: float) -> PointContact:
    """Hertz's point contact of effective radii `r_x <= r_y` (m) between two bodies of one material."""
    alpha_r = r_y / r_x
    target = (alpha_r - 1.0) / (alpha_r + 1.0)
    if target <= 1e-9:  # equal radii (to 2e-9): a circular contact
        k = 1.0
        big_k = big_e = math.pi / 2
    else:
        def residual(k: float) -> float:
            m = 1.0 - 1.0 / (k * k)
            e = ellipe(m)
            return ((k * k + 1.0) * e - 2.0 * ellipk(m)) / ((k * k - 1.0) * e) - target
        # k grows like alpha_r^(2/pi) (Hamrock & Brewe): bracket it generously
        hi = 2.0 * alpha_r ** (2.0 / math.pi) + 2.0
        k = brentq(residual, 1.0 + 1e-6 * target, hi, xtol=1e-14, rtol=1e-14, maxiter=200)
        m = 1.0 - 1.0 / (k * k)
        big_k, big_e = float(ellipk(m)), float(ellipe(m))
    r = 1.0 / (1.0 / r_x + 1.0 / r_y)
    e_prime = youngs_modulus / (1.0 - poisson ** 2)
    stiffness = math.pi * k * e_prime * math.sqrt(2.0 * big_e * r / 9.0) / big_k ** 1.5
    return PointContact(r_x, r_y, float(k), float(stiffness))


@dataclass(frozen=True)
class BallContacts:
    """A ball's two race contacts and their series stiffness `stiffness` (N/m^1.5)."""

    inner: PointContact
    outer: PointContact
    stiffness: float


def ball_contact_stiffness(element_diameter: float, pitch_diameter: float, contact_angle_deg: float,
                           inner_conformity: float, outer_conformity: float, youngs_modulus: float,
                           poisson: float) -> BallContacts:
    """The load-deflection stiffness of one ball's contacts with both races (module docstring)."""
    d, dm = element_diameter, pitch_diameter
    ca = math.cos(math.radians(contact_angle_deg))
    inner = point_contact(1.0 / (2.0 / d + 2.0 * ca / (dm - d * ca)), 1.0 / (2.0 / d - 1.0 / (inner_conformity * d)),
                          youngs_modulus, poisson)
    outer = point_contact(1.0 / (2.0 / d - 2.0 * ca / (dm + d * ca)), 1.0 / (2.0 / d - 1.0 / (outer_conformity * d)),
                          youngs_modulus, poisson)
    k = (inner.stiffness ** (-2.0 / 3.0) + outer.stiffness ** (-2.0 / 3.0)) ** -1.5
    return BallContacts(inner, outer, float(k))


def roller_contact_stiffness(roller_length: float) -> float:
    """The load-deflection stiffness (N/m^(10/9)) of one steel roller's contacts with both races,
    Palmgren's law (module docstring); `roller_length` in m."""
    l_mm = roller_length * 1e3
    per_contact = (l_mm ** 0.8 / PALMGREN) ** (1.0 / 0.9)  # N / mm^(10/9)
    # N/mm^(10/9) -> N/m^(10/9): delta in m is 1e3 delta in mm
    return per_contact / 2.0 ** (10.0 / 9.0) * 1e3 ** (10.0 / 9.0)
