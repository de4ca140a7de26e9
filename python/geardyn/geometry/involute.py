"""Involute spur gear pair geometry (ISO 21771 / ISO 53 basic rack).

A pair is given by its module, tooth counts, pressure angle, face width, profile
shift coefficients, basic-rack addendum/dedendum coefficients, optionally the
working centre distance and tooth-thickness allowances. `GearPair` derives the
radii, the working pressure angle (by inverting the involute function), the path
of contact, the transverse contact ratio, the single and double contact zones and
the backlash, and refuses undercut or tip interference. Formulas and sources:
docs/geometry.md. All lengths in m, angles in rad unless named `*_deg`.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

from ..errors import GeardynWarning, ParameterError

#: The hands of a helix (gear 1's).
HANDS = ("right", "left")

#: ISO 53 basic rack profiles: addendum h_fP*, dedendum h_fP*, root radius rho_fP*.
ISO53_PROFILES = {"A": (1.0, 1.25, 0.38), "B": (1.0, 1.25, 0.30), "C": (1.0, 1.25, 0.25), "D": (1.0, 1.4, 0.39)}

#: A given rack tip round may pass the largest one that fits (`largest_rack_tip_round`) by this
#: fraction: ISO 53 profile A's 0.38 is the rounded 0.37995 of h_a* = 1, h_f* = 1.25, 20 deg.
ROUND_TOLERANCE = 0.01

class UndercutWarning(GeardynWarning):
    """A gear of the pair is undercut (allowed, with the approximation of docs/geometry.md)."""


#: Steel: Young's modulus (Pa) and Poisson's ratio.
STEEL_E = 2.06e11
STEEL_NU = 0.3


def inv(alpha: float) -> float:
    """The involute function inv(alpha) = tan(alpha) - alpha."""
    return math.tan(alpha) - alpha


def inv_inverse(value: float) -> float:
    """The angle alpha in [0, pi/2) with inv(alpha) = value (Newton from Cheng's start, to 1 ulp)."""
    if not (value >= 0.0 and math.isfinite(value)):
        raise ParameterError(f"invalid involute function value {value!r}: allowed a finite number >= 0")
    if value == 0.0:
        return 0.0
    # start: inv(a) ~ a^3/3 for small a; atan-based start for large values
    a = min((3.0 * value) ** (1.0 / 3.0), math.atan(value + math.pi / 2 * 0.999))
    for _ in range(60):
        f = math.tan(a) - a - value
        step = f / math.tan(a) ** 2  # d inv / d alpha = tan^2 alpha
        a -= step
        if abs(step) <= 1e-16 * a:
            break
    return a


def largest_rack_tip_round(module: float, addendum: float, dedendum: float, alpha: float) -> float:
    """The largest tip round rho (m) of the basic rack that cuts the gear: tangent to its tip line
    and flanks within the clearance, rho <= (h_f* - h_a*) m / (1 - sin(alpha)) (the straight flank
    ends at h_a* m), and within half the tip width, rho <= (pi / 2 - 2 h_f* tan(alpha)) m cos(alpha)
    / (2 (1 - sin(alpha))): 0.38 m for the standard rack (ISO 53 profile A), 0.39 m for
    h_f* = 1.4 (profile D). `module` and `alpha` of the normal (basic) rack."""
    s = 1.0 - math.sin(alpha)
    return module * max(min((dedendum - addendum) / s,
                            (math.pi / 2 - 2 * dedendum * math.tan(alpha)) * math.cos(alpha) / (2 * s)), 0.0)


def _positive(name: str, v: float, unit: str, hi: float = math.inf) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not (0.0 < v < hi) or not math.isfinite(v):
        upper = f" and < {hi:g}" if math.isfinite(hi) else ""
        raise ParameterError(f"invalid key '{name}' = {v!r} ({unit}): allowed a finite number > 0{upper}")
    return float(v)


def _real(name: str, v: float, lo: float, hi: float, unit: str = "") -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not (lo <= v <= hi):
        u = f" ({unit})" if unit else ""
        raise ParameterError(f"invalid key '{name}' = {v!r}{u}: allowed a finite number in [{lo:g}, {hi:g}]")
    return float(v)


class SpurPair:
    """What an external pair (`GearPair`) and an internal pair (`InternalGearPair`) compute
    alike from their radii, working pressure angle, path of contact and tooth thicknesses
    (each class gives those): the rack's angle, reference and base radii, base pitch, working
    pitch radii, the line of action and the contact zones, the normal backlash; and the checks
    of the keys both take alike."""

    def summary(self) -> dict[str, float | list[float]]:
        """The derived geometry as plain numbers (SI; angles in degrees)."""
        return {
            "module": self.module, "teeth": list(self.teeth), "pressure_angle_deg": self.pressure_angle_deg,
            "face_width": self.face_width, "profile_shift": list(self.profile_shift),
            "working_pressure_angle_deg": math.degrees(self.working_pressure_angle),
            "centre_distance": self.working_centre_distance,
            "pitch_radius": list(self.pitch_radius), "base_radius": list(self.base_radius),
            "tip_radius": list(self.tip_radius), "root_radius": list(self.root_radius),
            "base_pitch": self.base_pitch, "contact_length": self.contact_length,
            "contact_ratio": self.contact_ratio, "backlash": self.backlash,
        }

    def _check_teeth_and_rack(self) -> None:
        """Checks (and normalises to tuples of numbers) the keys both pairs take alike: module,
        teeth, pressure angle, face width, profile shifts and thickness allowances."""
        _positive("module", self.module, "m", 1.0)
        z = self.teeth
        if (not isinstance(z, (tuple, list)) or len(z) != 2
                or not all(isinstance(t, int) and not isinstance(t, bool) and 5 <= t <= 1000 for t in z)):
            raise ParameterError(f"invalid key 'teeth' = {z!r}: allowed two integers [z1, z2], each in [5, 1000]")
        object.__setattr__(self, "teeth", (int(z[0]), int(z[1])))
        _real("pressure_angle_deg", self.pressure_angle_deg, 10.0, 35.0, "deg")
        _positive("face_width", self.face_width, "m", 10.0)
        for name, pair, lo, hi in (("profile_shift", self.profile_shift, -1.5, 2.5),
                                   ("thickness_allowance", self.thickness_allowance, -0.5 * self.module, 0.0)):
            if not isinstance(pair, (tuple, list)) or len(pair) != 2:
                raise ParameterError(f"invalid key '{name}' = {pair!r}: allowed two numbers [gear 1, gear 2]")
            for i, v in enumerate(pair):
                _real(f"{name}[{i}]", v, lo, hi, "m" if name == "thickness_allowance" else "")
            object.__setattr__(self, name, (float(pair[0]), float(pair[1])))

    def _check_material(self) -> None:
        """Checks Young's modulus and Poisson's ratio."""
        _positive("youngs_modulus", self.youngs_modulus, "Pa", 1e13)
        _real("poisson", self.poisson, 0.0, 0.49)

    #: A spur pair: no helix (a `GearPair` may have one).
    helix_angle_deg = 0.0

    @property
    def alpha(self) -> float:
        """Pressure angle (rad) of the transverse section: the basic rack's for a spur pair."""
        return math.radians(self.pressure_angle_deg)

    @property
    def normal_alpha(self) -> float:
        """Pressure angle of the (normal) basic rack alpha_n (rad)."""
        return math.radians(self.pressure_angle_deg)

    @property
    def transverse_module(self) -> float:
        """m_t (m): the module for a spur pair."""
        return self.module

    @property
    def pitch_radius(self) -> tuple[float, float]:
        """Reference radii r = m_t z / 2 (m)."""
        return tuple(self.transverse_module * z / 2.0 for z in self.teeth)

    @property
    def base_radius(self) -> tuple[float, float]:
        """Base radii r_b = r cos(alpha) (m)."""
        return tuple(r * math.cos(self.alpha) for r in self.pitch_radius)

    @property
    def base_pitch(self) -> float:
        """Transverse base pitch p_b = pi m_t cos(alpha_t) (m): the distance between teeth along the
        (transverse) line of action."""
        return math.pi * self.transverse_module * math.cos(self.alpha)

    @property
    def working_pitch_radius(self) -> tuple[float, float]:
        """r_w = r_b / cos(alpha_w) (m)."""
        c = math.cos(self.working_pressure_angle)
        return tuple(rb / c for rb in self.base_radius)

    @property
    def line_of_action_length(self) -> float:
        """T1 T2 = a_w sin(alpha_w) (m): between the tangent points on the base circles."""
        return self.working_centre_distance * math.sin(self.working_pressure_angle)

    @property
    def roll_tip(self) -> tuple[float, float]:
        """Roll lengths of the tips: sqrt(r_a^2 - r_b^2) (m)."""
        return tuple(math.sqrt(ra * ra - rb * rb) for ra, rb in zip(self.tip_radius, self.base_radius))

    @property
    def contact_length(self) -> float:
        """g_alpha = E - A (m)."""
        a, e = self.path_of_contact
        return e - a

    @property
    def contact_ratio(self) -> float:
        """Transverse contact ratio eps_alpha = g_alpha / p_b."""
        return self.contact_length / self.base_pitch

    def zones(self) -> dict[str, list[tuple[float, float]]]:
        """Single and double contact zones along the path (m from T1) and in time (fractions of the
        mesh period, a pair entering at A at 0). For 1 < eps < 2: double [A, E - p_b] and [A + p_b, E],
        single [E - p_b, A + p_b]; in time double [0, eps - 1), single [eps - 1, 1)."""
        a, e = self.path_of_contact
        pb, eps = self.base_pitch, self.contact_ratio
        if not 1.0 < eps < 2.0:
            raise ParameterError(f"contact ratio eps_alpha = {eps:.4f}: the zone layout is given for 1 < eps < 2")
        return {"double_path": [(a, e - pb), (a + pb, e)], "single_path": [(e - pb, a + pb)],
                "double_time": [(0.0, eps - 1.0)], "single_time": [(eps - 1.0, 1.0)]}

    @property
    def backlash(self) -> float:
        """Normal backlash j_n (m, along the line of action): j_n = (p_w - s_w1 - s_w2) cos(alpha_w),
        p_w = 2 pi r_w1 / z1, s_wi the thicknesses at the working pitch circles."""
        rw = self.working_pitch_radius
        jt = 2 * math.pi * rw[0] / self.teeth[0] - self.thickness_at(0, rw[0]) - self.thickness_at(1, rw[1])
        return jt * math.cos(self.working_pressure_angle)


@dataclass(frozen=True)
class GearPair(SpurPair):
    """An external involute spur gear pair (gear 1 drives gear 2).

    Parameters (SI): `module` m (m), `teeth` (z1, z2), `pressure_angle_deg` alpha,
    `face_width` b (m), `profile_shift` (x1, x2), `addendum` h_a* and `dedendum` h_f*
    coefficients of the basic rack (1 and 1.25), `centre_distance` a_w (m; None: the
    zero-backlash distance of the shifts), `tip_shortening` (keep the bottom clearance
    when the centre distance is less than a + (x1 + x2) m; default true),
    `thickness_allowance` (A_s1, A_s2) (m, <= 0: tooth thickness reductions at the
    reference circle), `youngs_modulus` E (Pa), `poisson` nu, `bore_radius` (r_int1,
    r_int2) (m; None: half the root radius) for the fillet-foundation term.

    A helical pair: `helix_angle_deg` beta (0 to 45; 0 is the spur pair) at the reference
    cylinder and `hand` ("right" or "left", gear 1's; gear 2 has the other). Then `module` is
    the normal module m_n, `pressure_angle_deg` the normal pressure angle alpha_n of the
    (normal) basic rack, the shifts x m_n and the thickness allowances normal; the transverse
    section is the spur geometry of m_t = m_n / cos(beta), tan(alpha_t) = tan(alpha_n) /
    cos(beta) (ISO 21771). `root_radius_coefficient` rho_fP* of the basic rack's tip round
    (None: the largest round within the clearance and half the rack's tip width).
    """

    module: float
    teeth: tuple[int, int]
    pressure_angle_deg: float = 20.0
    face_width: float = 0.02
    profile_shift: tuple[float, float] = (0.0, 0.0)
    addendum: float = 1.0
    dedendum: float = 1.25
    centre_distance: float | None = None
    tip_shortening: bool = True
    thickness_allowance: tuple[float, float] = (0.0, 0.0)
    youngs_modulus: float = STEEL_E
    poisson: float = STEEL_NU
    bore_radius: tuple[float, float] | None = None
    helix_angle_deg: float = 0.0
    hand: str = "right"
    root_radius_coefficient: float | None = None

    def __post_init__(self) -> None:
        self._check_teeth_and_rack()
        _real("helix_angle_deg", self.helix_angle_deg, 0.0, 45.0, "deg")
        object.__setattr__(self, "helix_angle_deg", float(self.helix_angle_deg))
        if self.hand not in HANDS:
            raise ParameterError(f"invalid key 'hand' = {self.hand!r}: allowed {' or '.join(map(repr, HANDS))} (the "
                                 "hand of gear 1's helix; gear 2 has the other)")
        _real("addendum", self.addendum, 0.5, 1.5)
        _real("dedendum", self.dedendum, 0.6, 2.0)
        if self.dedendum <= self.addendum:
            raise ParameterError(f"invalid key 'dedendum' = {self.dedendum!r}: allowed a coefficient > addendum "
                                 f"= {self.addendum!r} (a bottom clearance)")
        if self.root_radius_coefficient is not None:
            hi = largest_rack_tip_round(1.0, self.addendum, self.dedendum, self.normal_alpha)
            v = self.root_radius_coefficient
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not 0.0 <= v <= hi * (1.0 + ROUND_TOLERANCE):
                raise ParameterError(
                    f"invalid key 'root_radius' = {v!r}: allowed a root radius coefficient rho_fP* in [0, "
                    f"{hi * (1.0 + ROUND_TOLERANCE):.4f}] (the largest tip round of the basic rack that fits its "
                    f"clearance and half its tip width, {hi:.5f} for h_a* = {self.addendum:g}, h_f* = {self.dedendum:g}, "
                    f"alpha_n = {self.pressure_angle_deg:g} deg, +{ROUND_TOLERANCE:.0%})")
            object.__setattr__(self, "root_radius_coefficient", float(v))
        self._check_material()
        if self.centre_distance is not None:
            _positive("centre_distance", self.centre_distance, "m", 100.0)
            lo = self.base_radius[0] + self.base_radius[1]
            if not self.centre_distance > lo:
                raise ParameterError(f"invalid key 'centre_distance' = {self.centre_distance!r} (m): allowed more than "
                                     f"the sum of the base radii {lo!r} m")
        if self.bore_radius is not None:
            if not isinstance(self.bore_radius, (tuple, list)) or len(self.bore_radius) != 2:
                raise ParameterError(f"invalid key 'bore_radius' = {self.bore_radius!r}: allowed two numbers (m)")
            for i, v in enumerate(self.bore_radius):
                _real(f"bore_radius[{i}]", v, 1e-6, 0.95 * self.root_radius[i], "m")
            object.__setattr__(self, "bore_radius", (float(self.bore_radius[0]), float(self.bore_radius[1])))
        object.__setattr__(self, "_undercut", (None, None))
        object.__setattr__(self, "_undercut", (self._undercut_section(0), self._undercut_section(1)))
        self._check_tooth_form()
        for message in self.undercut_warnings():
            warnings.warn(message, UndercutWarning, stacklevel=3)

    # ---- helix ----
    @property
    def beta(self) -> float:
        """Helix angle beta at the reference cylinder (rad)."""
        return math.radians(self.helix_angle_deg)

    @property
    def alpha(self) -> float:
        """Transverse pressure angle alpha_t (rad): tan(alpha_t) = tan(alpha_n) / cos(beta) (alpha_n for
        a spur pair)."""
        if self.helix_angle_deg == 0.0:
            return math.radians(self.pressure_angle_deg)
        return math.atan(math.tan(self.normal_alpha) / math.cos(self.beta))

    @property
    def transverse_module(self) -> float:
        """m_t = m_n / cos(beta) (m)."""
        return self.module / math.cos(self.beta)

    @property
    def base_helix_angle(self) -> float:
        """Base helix angle beta_b (rad): sin(beta_b) = sin(beta) cos(alpha_n)."""
        return math.asin(math.sin(self.beta) * math.cos(self.normal_alpha))

    @property
    def overlap_ratio(self) -> float:
        """Overlap ratio eps_beta = b sin(beta) / (pi m_n)."""
        return self.face_width * math.sin(self.beta) / (math.pi * self.module)

    @property
    def total_contact_ratio(self) -> float:
        """eps_gamma = eps_alpha + eps_beta."""
        return self.contact_ratio + self.overlap_ratio

    @property
    def rack_tip_round(self) -> float:
        """The basic rack's tip round rho_fP (m): rho_fP* m_n given, or the largest round within the
        clearance and half the rack's tip width (`largest_rack_tip_round`)."""
        if self.root_radius_coefficient is not None:
            return self.root_radius_coefficient * self.module
        return largest_rack_tip_round(self.module, self.addendum, self.dedendum, self.normal_alpha)

    def summary(self) -> dict[str, float | list[float]]:
        """The derived geometry as plain numbers (SI; angles in degrees), with the helix: beta, hand,
        m_t, alpha_t, beta_b, eps_alpha, eps_beta, eps_gamma."""
        out = super().summary()
        out.update({"helix_angle_deg": self.helix_angle_deg, "hand": self.hand if self.helix_angle_deg else None,
                    "transverse_module": self.transverse_module,
                    "transverse_pressure_angle_deg": math.degrees(self.alpha),
                    "base_helix_angle_deg": math.degrees(self.base_helix_angle),
                    "eps_alpha": self.contact_ratio, "eps_beta": self.overlap_ratio,
                    "eps_gamma": self.total_contact_ratio, "rack_tip_round": self.rack_tip_round})
        return out

    # ---- radii ----
    @property
    def working_pressure_angle(self) -> float:
        """Transverse alpha_w (rad): from inv(alpha_w) = inv(alpha_t) + 2 tan(alpha_n) (x1 + x2) / (z1 + z2)
        for the zero-backlash distance, or cos(alpha_w) = (r_b1 + r_b2) / a_w for a given centre distance."""
        if self.centre_distance is not None:
            return math.acos(sum(self.base_radius) / self.centre_distance)
        z1, z2 = self.teeth
        return inv_inverse(inv(self.alpha) + 2.0 * math.tan(self.normal_alpha) * sum(self.profile_shift) / (z1 + z2))

    @property
    def working_centre_distance(self) -> float:
        """a_w = (r_1 + r_2) cos(alpha_t) / cos(alpha_w) (m)."""
        if self.centre_distance is not None:
            return self.centre_distance
        return sum(self.pitch_radius) * math.cos(self.alpha) / math.cos(self.working_pressure_angle)

    @property
    def centre_distance_modification(self) -> float:
        """y = (a_w - a) / m_n, a = m_t (z1 + z2) / 2."""
        return (self.working_centre_distance - sum(self.pitch_radius)) / self.module

    @property
    def tip_shortening_coefficient(self) -> float:
        """k = x1 + x2 - y (>= 0) with tip shortening, 0 without: the tips are cut by k m to keep
        the bottom clearance (h_f* - h_a*) m."""
        if not self.tip_shortening:
            return 0.0
        return max(sum(self.profile_shift) - self.centre_distance_modification, 0.0)

    @property
    def tip_radius(self) -> tuple[float, float]:
        """r_a = r + m_n (h_a* + x - k) (m)."""
        k = self.tip_shortening_coefficient
        return tuple(r + self.module * (self.addendum + x - k) for r, x in zip(self.pitch_radius, self.profile_shift))

    @property
    def root_radius(self) -> tuple[float, float]:
        """r_f = r - m_n (h_f* - x) (m)."""
        return tuple(r - self.module * (self.dedendum - x) for r, x in zip(self.pitch_radius, self.profile_shift))

    @property
    def form_radius(self) -> tuple[float, float]:
        """Radius where the generated involute starts (m): the point of the flank generated by the end
        of the straight flank of the rack (at h_a* m_n below its reference line), in the transverse
        section r_form = sqrt(r_b^2 + (r sin(alpha_t) - (h_a* - x) m_n / sin(alpha_t))^2), at least r_b."""
        out = []
        for i, (r, rb, x) in enumerate(zip(self.pitch_radius, self.base_radius, self.profile_shift)):
            if self._undercut[i] is not None:  # undercut: the involute starts where the trochoid leaves it
                out.append(self._undercut[i][0])
                continue
            g = r * math.sin(self.alpha) - (self.addendum - x) * self.module / math.sin(self.alpha)
            out.append(math.sqrt(rb * rb + g * g) if g > 0 else rb)
        return tuple(out)

    # ---- undercut ----
    def undercut_limit(self, i: int) -> float:
        """The least profile shift without undercut, x_min = h_a* - z sin^2(alpha_t) / (2 cos(beta))."""
        return self.addendum - self.teeth[i] * math.sin(self.alpha) ** 2 / (2.0 * math.cos(self.beta))

    def trochoid_half_angle(self, i: int, radius: float) -> float:
        """Half angle (rad, transverse) bounding gear i's tooth at `radius` >= r - h, h = (h_a* - x) m_n,
        from the trochoid that the end of the rack's straight flank (depth h below the rolling line,
        u0 = s / 2 + h tan(alpha_t) from the tooth's centre line) traces as the rack rolls on the
        reference circle: theta = u0 / r - atan(w / (r - h)) + w / r, w = sqrt(radius^2 - (r - h)^2).
        It touches the involute at the form radius of a gear without undercut and cuts it below the
        undercut radius of an undercut gear."""
        r = self.pitch_radius[i]
        h = (self.addendum - self.profile_shift[i]) * self.module
        u0 = self.thickness_at(i, r) / 2.0 + h * math.tan(self.alpha)
        w = math.sqrt(max(radius * radius - (r - h) ** 2, 0.0))
        return u0 / r - math.atan(w / (r - h)) + w / r

    def _undercut_section(self, i: int) -> tuple[float, float] | None:
        """(r_u, X_u) of an undercut gear i, None without undercut: r_u the radius where the trochoid of
        the rack's flank end leaves the involute (above it the involute is whole; bisection to
        rounding), X_u the least half thickness of the tooth between r - h and r_u (the undercut
        neck: the smaller of the involute's and the trochoid's half angles, on 400 radii)."""
        if not self.profile_shift[i] < self.undercut_limit(i) - 1e-12:
            return None
        rb, ra = self.base_radius[i], self.tip_radius[i]
        r, h = self.pitch_radius[i], (self.addendum - self.profile_shift[i]) * self.module

        def inside(rho: float) -> float:  # > 0 where the trochoid cuts into the involute flank
            return self.thickness_at(i, rho) / (2.0 * rho) - self.trochoid_half_angle(i, rho)

        grid = [rb * (1.0 + 1e-12) + (ra - rb) * k / 400 for k in range(401)]
        cut = [k for k, rho in enumerate(grid) if inside(rho) > 0.0]
        if not cut or cut[-1] == len(grid) - 1:
            raise ParameterError(f"invalid key 'profile_shift[{i}]' = {self.profile_shift[i]!r}: gear {i + 1} "
                                 f"(z = {self.teeth[i]}) is undercut up to its tip; allowed x >= "
                                 f"{self.undercut_limit(i):.4f} or a slight undercut")
        lo, hi = grid[cut[-1]], grid[cut[-1] + 1]
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            if mid in (lo, hi):
                break
            lo, hi = (mid, hi) if inside(mid) > 0.0 else (lo, mid)
        r_u = hi
        neck = math.inf
        bottom = max(r - h, self.root_radius[i])
        for k in range(401):
            rho = bottom + (r_u - bottom) * k / 400
            half = self.trochoid_half_angle(i, rho)
            if rho > rb:
                half = min(half, self.thickness_at(i, rho) / (2.0 * rho))
            neck = min(neck, rho * math.sin(half))
        if not neck > 0.0:
            raise ParameterError(f"invalid key 'profile_shift[{i}]' = {self.profile_shift[i]!r}: gear {i + 1} "
                                 f"(z = {self.teeth[i]}) is undercut through its tooth; allowed x >= "
                                 f"{self.undercut_limit(i):.4f} or a slight undercut")
        return r_u, neck

    def undercut_section(self, i: int) -> tuple[float, float] | None:
        """(undercut radius r_u (m), least half thickness X_u (m) of the undercut neck) of gear i, or
        None without undercut: the tooth compliance takes the tooth below r_u at the constant half
        thickness X_u down to the root circle (docs/geometry.md, "Undercut")."""
        return self._undercut[i]

    @property
    def _unclipped_path(self) -> tuple[float, float]:
        return self.line_of_action_length - self.roll_tip[1], self.roll_tip[0]

    def undercut_warnings(self) -> list[str]:
        """One message per undercut gear: its undercut radius, the neck and the contact ratio lost."""
        out = []
        a0, e0 = self._unclipped_path
        eps0 = (e0 - a0) / self.base_pitch
        for i in (0, 1):
            if self._undercut[i] is None:
                continue
            r_u, neck = self._undercut[i]
            out.append(f"gear {i + 1} (z = {self.teeth[i]}, x = {self.profile_shift[i]:g}) is undercut (x < x_min = "
                       f"{self.undercut_limit(i):.4f}): its involute starts at the undercut radius {r_u:.6g} m (base "
                       f"radius {self.base_radius[i]:.6g} m), the contact starts there (eps_alpha {eps0:.4f} -> "
                       f"{self.contact_ratio:.4f}); the tooth below is taken at its undercut neck, {2 * neck:.4g} m "
                       "thick, down to the root circle (a softer tooth, docs/geometry.md, 'Undercut')")
        return out

    # ---- path of contact ----
    @property
    def path_of_contact(self) -> tuple[float, float]:
        """Start A and end E of contact, as distances from T1 along the line of action (m):
        A = T1T2 - sqrt(r_a2^2 - r_b2^2) (gear 2's tip), E = sqrt(r_a1^2 - r_b1^2) (gear 1's tip); on an
        undercut gear the contact starts at its undercut radius r_u at the latest:
        A = max(A, sqrt(r_u1^2 - r_b1^2)), E = min(E, T1T2 - sqrt(r_u2^2 - r_b2^2))."""
        a, e = self.line_of_action_length - self.roll_tip[1], self.roll_tip[0]
        u1, u2 = self._undercut
        if u1 is not None:
            a = max(a, math.sqrt(u1[0] ** 2 - self.base_radius[0] ** 2))
        if u2 is not None:
            e = min(e, self.line_of_action_length - math.sqrt(u2[0] ** 2 - self.base_radius[1] ** 2))
        return a, e

    # ---- tooth thickness and backlash ----
    def half_angle_base(self, i: int) -> float:
        """Half the angular tooth thickness at the base circle (rad, seen from the centre, transverse),
        without allowance: psi_b = pi / (2 z) + 2 x tan(alpha_n) / z + inv(alpha_t)."""
        z, x = self.teeth[i], self.profile_shift[i]
        return math.pi / (2 * z) + 2.0 * x * math.tan(self.normal_alpha) / z + inv(self.alpha)

    def thickness_at(self, i: int, radius: float) -> float:
        """Transverse arc tooth thickness of gear i at a radius (m), allowance included:
        s_y = 2 r_y (s / (2 r) + inv(alpha_t) - inv(alpha_y)), s = m_t (pi/2 + 2 x tan(alpha_n)) + A_s / cos(beta)
        (A_s the normal allowance)."""
        r, rb = self.pitch_radius[i], self.base_radius[i]
        s = (self.transverse_module * (math.pi / 2 + 2.0 * self.profile_shift[i] * math.tan(self.normal_alpha))
             + self.thickness_allowance[i] / math.cos(self.beta))
        return 2.0 * radius * (s / (2.0 * r) + inv(self.alpha) - inv(math.acos(rb / radius)))

    @property
    def bores(self) -> tuple[float, float]:
        """Inner rim radii r_int (m): given, or half the root radii."""
        return self.bore_radius if self.bore_radius is not None else tuple(0.5 * rf for rf in self.root_radius)

    # ---- checks ----
    def _check_tooth_form(self) -> None:
        for i, (z, x) in enumerate(zip(self.teeth, self.profile_shift)):
            if self.thickness_at(i, self.tip_radius[i]) <= 0.0:
                raise ParameterError(
                    f"invalid key 'profile_shift[{i}]' = {x!r}: gear {i + 1} has pointed teeth (zero thickness below "
                    f"its tip radius {self.tip_radius[i]:.6g} m); allowed a smaller shift or addendum")
        if self.backlash < -1e-12 * self.module:
            raise ParameterError(
                f"invalid key 'centre_distance' = {self.working_centre_distance!r} (m): the teeth overlap (backlash "
                f"{self.backlash:.3g} m < 0); allowed at least the zero-backlash distance of the shifts")
        a, e = self._unclipped_path
        t1t2 = self.line_of_action_length
        # contact must stay on the involutes: on gear 1 from A (radius sqrt(rb1^2 + A^2)) up, on gear 2 from E;
        # on an undercut gear the contact starts at its undercut radius (path_of_contact) unless the mating
        # tip reaches beyond the interference point T (roll < 0)
        for i, roll in ((0, a), (1, t1t2 - e)):
            r_contact = math.sqrt(self.base_radius[i] ** 2 + max(roll, 0.0) ** 2)
            clipped = self._undercut[i] is not None and roll >= 0
            if roll < 0 or (not clipped and r_contact < self.form_radius[i] * (1 - 1e-12)):
                other = 1 - i
                if self._undercut[i] is not None:
                    raise ParameterError(
                        f"invalid key 'profile_shift[{i}]' = {self.profile_shift[i]!r}: gear {i + 1} (z = "
                        f"{self.teeth[i]}) is undercut and the tip of gear {other + 1} (radius "
                        f"{self.tip_radius[other]:.6g} m) passes its interference point (tip interference); allowed "
                        f"x >= h_a* - z sin^2(alpha_t) / (2 cos(beta)) = {self.undercut_limit(i):.4f}, or a slight "
                        "undercut whose contact starts on the involute")
                raise ParameterError(
                    f"invalid key 'teeth' = {list(self.teeth)!r}: tip interference, the tip of gear {other + 1} "
                    f"(radius {self.tip_radius[other]:.6g} m) meets gear {i + 1} below its involute form radius "
                    f"{self.form_radius[i]:.6g} m; allowed profile shifts, addendum and teeth that keep the contact on "
                    f"the involutes (contact from radius {r_contact:.6g} m on gear {i + 1})")
        if self.helix_angle_deg == 0.0 and not self.contact_ratio > 1.0:
            raise ParameterError(f"contact ratio eps_alpha = {self.contact_ratio:.4f} of teeth {list(self.teeth)}: "
                                 f"allowed > 1 (continuous contact)")
        if self.helix_angle_deg != 0.0 and not self.total_contact_ratio > 1.0:
            raise ParameterError(f"total contact ratio eps_gamma = eps_alpha + eps_beta = {self.contact_ratio:.4f} + "
                                 f"{self.overlap_ratio:.4f} of teeth {list(self.teeth)}: allowed > 1 (continuous "
                                 "contact; a larger face width or helix angle raises eps_beta)")

