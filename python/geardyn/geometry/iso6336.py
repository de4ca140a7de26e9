"""Tooth stiffness of ISO 6336-1:2006, method B (clause 9): the single stiffness c' and the
mesh stiffnesses c_gamma_alpha and c_gamma_beta of a spur or helical pair, in the standard's
N/(mm um) (per mm of face width and um of deflection in the transverse plane along the line of
action) and as a stiffness of the whole face width in N/m. A helical pair enters by its virtual
numbers of teeth z_n = z / (cos^2(beta_b) cos(beta)), the factor cos(beta) of c' and C_B of the
normal basic rack."""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import ParameterError
from .involute import GearPair

#: Coefficients C1 ... C9 of q' (mm um / N), ISO 6336-1:2006 Table 10 (method B).
Q_COEFFS = (0.04723, 0.15551, 0.25791, -0.00635, -0.11654, -0.00193, -0.24188, 0.00529, 0.00182)

#: C_M: the correction from the theoretical to the measured stiffness of solid gears (0.8).
C_M = 0.8

#: Line load K_A F_t / b (N/mm) above which c' no longer depends on the load.
FULL_LOAD_N_PER_MM = 100.0


@dataclass(frozen=True)
class Iso6336Stiffness:
    """The stiffness values of method B (see `iso6336`)."""

    q_prime: float        # minimum flexibility of a tooth pair q' (mm um / N)
    c_th: float           # theoretical single stiffness c'_th = 1 / q' (N/(mm um))
    c_m: float            # C_M
    c_r: float            # gear blank factor C_R
    c_b: float            # basic rack factor C_B
    load_factor: float    # ((K_A F_t / b) / 100)^0.25 below 100 N/mm, else 1
    c_prime: float        # single stiffness c' (N/(mm um))
    c_gamma_alpha: float  # mesh stiffness c_gamma_alpha = c' (0.75 eps_alpha + 0.25) (N/(mm um))
    face_width: float     # b (m)
    virtual_teeth: tuple[float, float] = (0.0, 0.0)  # z_n1, z_n2 (z for a spur pair)
    cos_beta: float = 1.0  # cos(beta), the helix factor of c'

    @property
    def c_gamma_beta(self) -> float:
        """c_gamma_beta = 0.85 c_gamma_alpha (N/(mm um)): the mesh stiffness of ISO 6336-1:2006, clause
        9.3, used for the face load factor K_H_beta."""
        return 0.85 * self.c_gamma_alpha

    @property
    def c_prime_n_per_m(self) -> float:
        """c' of the whole face width (N/m): c' [N/(mm um)] * b [mm] * 1e6."""
        return self.c_prime * self.face_width * 1e3 * 1e6

    @property
    def c_gamma_alpha_n_per_m(self) -> float:
        """c_gamma_alpha of the whole face width (N/m)."""
        return self.c_gamma_alpha * self.face_width * 1e3 * 1e6


def q_prime(z1: float, z2: float, x1: float, x2: float) -> float:
    """q' = C1 + C2/z_n1 + C3/z_n2 + C4 x1 + C5 x1/z_n1 + C6 x2 + C7 x2/z_n2 + C8 x1^2 + C9 x2^2
    (mm um / N), z1, z2 the virtual numbers of teeth z_n (spur gears: z_n = z)."""
    c = Q_COEFFS
    return (c[0] + c[1] / z1 + c[2] / z2 + c[3] * x1 + c[4] * x1 / z1 + c[5] * x2 + c[6] * x2 / z2
            + c[7] * x1 ** 2 + c[8] * x2 ** 2)


def blank_factor(rim_width_ratio: float | None, web_thickness_ratio: float | None) -> float:
    """C_R = 1 for solid blanks (None); for a web: 1 + ln(b_s / b) / (5 exp(s_R / (5 m_n))),
    b_s / b limited to [0.2, 1.2] and s_R / m_n to >= 1."""
    if rim_width_ratio is None:
        return 1.0
    bs_b = min(max(rim_width_ratio, 0.2), 1.2)
    sr_m = max(web_thickness_ratio if web_thickness_ratio is not None else 1.0, 1.0)
    return 1.0 + math.log(bs_b) / (5.0 * math.exp(sr_m / 5.0))


def rack_factor(dedendum: float, pressure_angle_deg: float) -> float:
    """C_B = (1 + 0.5 (1.2 - h_fP / m_n)) (1 - 0.02 (20 deg - alpha_n)), h_fP / m_n the basic
    rack dedendum coefficient, alpha_n in degrees."""
    return (1.0 + 0.5 * (1.2 - dedendum)) * (1.0 - 0.02 * (20.0 - pressure_angle_deg))


def virtual_teeth(pair: GearPair) -> tuple[float, float]:
    """z_n = z / (cos^2(beta_b) cos(beta)) (ISO 6336-1:2006, clause 9, for q'); z for a spur pair."""
    if pair.helix_angle_deg == 0.0:
        return tuple(float(z) for z in pair.teeth)
    f = math.cos(pair.base_helix_angle) ** 2 * math.cos(pair.beta)
    return tuple(z / f for z in pair.teeth)


def iso6336(pair: GearPair, torque: float | None = None, application_factor: float = 1.0,
            rim_width_ratio: float | None = None, web_thickness_ratio: float | None = None,
            dedendum_gear2: float | None = None) -> Iso6336Stiffness:
    """Single and mesh stiffness of `pair` by ISO 6336-1 method B.

    `torque` (N m, on gear 1; None: full load, >= 100 N/mm): the line load
    K_A F_t / b with F_t = T / r_1 (tangential force at the reference circle) scales c'
    by ((K_A F_t / b) / 100)^0.25 when below 100 N/mm. `rim_width_ratio` b_s / b and
    `web_thickness_ratio` s_R / m_n describe a webbed blank (None: solid, C_R = 1).
    Valid for the standard's range (x1 + x2 in [-0.5, 2], eps_alpha >= 1.2 for c_gamma_alpha).
    A helical pair: q' of the virtual numbers of teeth (`virtual_teeth`), C_B of the normal
    basic rack (the pair's dedendum coefficient and normal pressure angle), c' with cos(beta).
    `dedendum_gear2`: gear 2 cut by another rack (h_fP2 / m_n): C_B = 0.5 (C_B1 + C_B2).
    """
    zn1, zn2 = virtual_teeth(pair)
    x1, x2 = pair.profile_shift
    q = q_prime(zn1, zn2, x1, x2)
    cr = blank_factor(rim_width_ratio, web_thickness_ratio)
    cb = rack_factor(pair.dedendum, pair.pressure_angle_deg)
    if dedendum_gear2 is not None:
        if isinstance(dedendum_gear2, bool) or not isinstance(dedendum_gear2, (int, float)) or not 0.6 <= dedendum_gear2 <= 2.0:
            raise ParameterError(f"invalid dedendum_gear2 = {dedendum_gear2!r}: allowed a dedendum coefficient h_fP2 / m_n "
                                 "in [0.6, 2]")
        cb = 0.5 * (cb + rack_factor(dedendum_gear2, pair.pressure_angle_deg))
    load = 1.0
    if torque is not None:
        if not (torque > 0 and math.isfinite(torque)):
            raise ParameterError(f"invalid torque {torque!r} (N m): allowed a finite number > 0")
        line_load = application_factor * torque / pair.pitch_radius[0] / (pair.face_width * 1e3)  # N/mm
        if line_load < FULL_LOAD_N_PER_MM:
            load = (line_load / FULL_LOAD_N_PER_MM) ** 0.25
    c_th = 1.0 / q
    cos_beta = math.cos(pair.beta) if pair.helix_angle_deg != 0.0 else 1.0
    c_prime = c_th * C_M * cr * cb * load
    if pair.helix_angle_deg != 0.0:
        c_prime = c_prime * cos_beta
    c_ga = c_prime * (0.75 * pair.contact_ratio + 0.25)
    return Iso6336Stiffness(q, c_th, C_M, cr, cb, load, c_prime, c_ga, pair.face_width, (zn1, zn2), cos_beta)
