"""The keys of a gear-pair geometry (a `geardyn mesh --geometry` file, or `[mesh.geometry]`
in a system file): one record per key, parsing into a `GearPair`, its faults and
options, and the stiffness table a mesh uses (cached per geometry)."""

from __future__ import annotations

import functools
import json
import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from .. import _rules as R
from ..errors import ParameterError
from .faults import Crack, Spall, TipRelief
from .helical import SlicedStiffness, helical_transmission_error, sliced_stiffness
from .internal import InternalGearPair
from .involute import ISO53_PROFILES, STEEL_E, STEEL_NU, GearPair
from .potential_energy import StiffnessCurve, mesh_stiffness
from .transmission_error import MAX_HARMONICS, loaded_transmission_error

#: key -> (unit, meaning, default); None: not given (derived or off).
KEYS: dict[str, tuple[str, str, Any]] = {
    "module": ("m", "module m (a helical pair: the normal module m_n)", "required"),
    "teeth": ("", "tooth counts [z1, z2] (in a system file: the gears' teeth, may be left out)", "required"),
    "pressure_angle_deg": ("deg", "pressure angle of the basic rack (a helical pair: the normal pressure angle "
                           "alpha_n)", 20.0),
    "helix_angle_deg": ("deg", "helix angle beta at the reference cylinder, 0 to 45 (0: a spur pair); an external "
                        "pair only", 0.0),
    "hand": ("", "hand of gear 1's helix, 'right' or 'left' (gear 2 has the other)", "right"),
    "face_width": ("m", "face width b", "required"),
    "profile_shift": ("", "profile shift coefficients [x1, x2]", [0.0, 0.0]),
    "addendum": ("", "addendum coefficient h_a* of the basic rack (an internal pair: also [h_a1, h_a2], the ring's "
                 "often shorter)", 1.0),
    "dedendum": ("", "dedendum coefficient h_f* of the basic rack", 1.25),
    "root_radius": ("", "root radius coefficient rho_fP* of the basic rack (its tip round, in modules; default: "
                    "the largest round within the clearance, 0.38 for h_a* = 1, h_f* = 1.25, 20 deg)", None),
    "profile": ("", "an ISO 53 basic rack profile 'A', 'B', 'C' or 'D' (sets addendum, dedendum and root_radius: "
                "A 1/1.25/0.38, B 1/1.25/0.3, C 1/1.25/0.25, D 1/1.4/0.39)", None),
    "centre_distance": ("m", "working centre distance (default: the zero-backlash distance of the shifts)", None),
    "tip_shortening": ("", "shorten the tips to keep the bottom clearance (h_f* - h_a*) m", True),
    "thickness_allowance": ("m", "tooth thickness allowances [A_s1, A_s2] (<= 0) at the reference circles", [0.0, 0.0]),
    "youngs_modulus": ("Pa", "Young's modulus E of both gears (steel)", STEEL_E),
    "poisson": ("", "Poisson's ratio nu (steel)", STEEL_NU),
    "bore_radius": ("m", "inner rim radii [r_int1, r_int2] of the fillet-foundation term (default: half the root radii; "
                    "an internal pair: [pinion bore, ring's outer rim radius], default [0.5, 1.5] x the root radii)",
                    None),
    "internal": ("", "an internal pair: gear 2 is a ring gear (internal teeth) around gear 1; profile_shift[1] > 0 "
                 "thickens the ring's teeth (docs/geometry.md, 'Internal pairs'); no tip shortening", False),
    "torque": ("N m", "torque on gear 1 for the loaded transmission error and ISO 6336's load factor", None),
    "samples_per_zone": ("", "samples of the stiffness in each contact zone of a mesh period (the table of a mesh; a "
                         "helical pair: 8 x samples_per_zone uniform samples per mesh period)", 16),
    "slices": ("", "equal slices N of the face width of a helical pair for its stiffness and loaded TE (default: the "
               "limit of infinitely many, by Gauss-Legendre across the face; docs/geometry.md)", None),
    "crack": ("", "root crack on tooth 0 of gear 1: a table {depth (m), angle_deg}", None),
    "spall": ("", "spall on tooth 0 of gear 1: a table {start, length, width} (m)", None),
    "tip_relief": ("", "tip relief of both gears: a table {amount (m), length (m), kind = 'linear' | 'parabolic'}", None),
    "te": ("", "in a system file, the mesh's static transmission error e(t) from the geometry: 'loaded' (the loaded "
           "TE under `torque`, tip relief included, less its mean, as the series te_cos/te_sin; with stiffness = "
           "'constant')", None),
    "te_harmonics": ("", "mesh harmonics of the loaded TE series (te = 'loaded', and the series `geardyn mesh` "
                     "reports)", 16),
}

#: The values of the `te` key.
TE_CHOICES = ("loaded",)

_FAULT_KEYS = {"crack": ("depth", "angle_deg"), "spall": ("start", "length", "width"),
               "tip_relief": ("amount", "length", "kind")}


@dataclass(frozen=True)
class Geometry:
    """A parsed geometry: the pair, its faults and options."""

    pair: GearPair | InternalGearPair
    crack: Crack | None
    spall: Spall | None
    tip_relief: TipRelief | None
    torque: float | None
    samples_per_zone: int
    te: str | None = None
    te_harmonics: int = 16
    slices: int | None = None

    @property
    def faulty(self) -> bool:
        return self.crack is not None or self.spall is not None

    @property
    def helical(self) -> bool:
        return self.pair.helix_angle_deg != 0.0

    def stiffness(self, healthy: bool = False) -> StiffnessCurve | SlicedStiffness:
        """The potential-energy mesh stiffness (with the faults unless `healthy`); a helical pair's by
        slicing (`slices`, 8 x samples_per_zone uniform samples per mesh period; no faults)."""
        if self.helical:
            return sliced_stiffness(self.pair, self.slices, 8 * self.samples_per_zone)
        if healthy:
            return mesh_stiffness(self.pair, n_zone=self.samples_per_zone)
        return mesh_stiffness(self.pair, n_zone=self.samples_per_zone, crack=self.crack, spall=self.spall)

    def transmission_error(self, torque: float, relief: TipRelief | None = None, faults: bool = False):
        """The loaded TE under `torque` (N m on gear 1), with `relief`, with the faults if `faults` (a
        helical pair: by slicing, as `stiffness`)."""
        if self.helical:
            return helical_transmission_error(self.pair, torque, relief, self.slices, 8 * self.samples_per_zone)
        return loaded_transmission_error(self.pair, torque, relief=relief, crack=self.crack if faults else None,
                                         spall=self.spall if faults else None, n_zone=self.samples_per_zone)


def _unknown(where: str, name: Any, known) -> ParameterError:
    hint = R.closest(name, list(known))
    tail = f" (did you mean '{hint}'?)" if hint else f"; allowed: {', '.join(known)}"
    return ParameterError(f"unknown key '{where}{name}'{tail}")


def parse(data: Any, where: str = "", teeth: tuple[int, int] | None = None) -> Geometry:
    """A `Geometry` from a mapping of the keys in `KEYS` (SI units); `where` prefixes key names
    in errors (`mesh[0].geometry.`); `teeth` fills (and must match) the tooth counts."""
    if not isinstance(data, Mapping):
        raise ParameterError(f"invalid '{where.rstrip('.') or 'geometry'}' = {R.show(data)}: allowed a table of keys "
                             f"({', '.join(KEYS)})")
    for name in data:
        if name not in KEYS:
            raise _unknown(where, name, KEYS)
    d = dict(data)
    if teeth is not None:
        given = d.get("teeth")
        if given is not None and list(given) != list(teeth):
            raise ParameterError(f"invalid key '{where}teeth' = {R.show(given)}: allowed the gears' tooth counts "
                                 f"{list(teeth)} (or leave it out)")
        d["teeth"] = list(teeth)
    for name, (unit, _, default) in KEYS.items():
        if default == "required" and name not in d:
            u = f", {unit}" if unit else ""
            raise ParameterError(f"missing key '{where}{name}' ({KEYS[name][1]}{u})")
    faults = {}
    for name, fields in _FAULT_KEYS.items():
        v = d.get(name)
        if v is None:
            faults[name] = None
            continue
        if not isinstance(v, Mapping):
            raise ParameterError(f"invalid key '{where}{name}' = {R.show(v)}: allowed a table with {', '.join(fields)}")
        for k in v:
            if k not in fields:
                raise _unknown(f"{where}{name}.", k, fields)
        cls = {"crack": Crack, "spall": Spall, "tip_relief": TipRelief}[name]
        try:
            faults[name] = cls(**v)
        except TypeError:
            raise ParameterError(f"missing key in '{where}{name}': allowed a table with {', '.join(fields)}") from None
        except ParameterError as e:
            raise ParameterError(str(e).replace("'", f"'{where}", 1)) from None
    n = d.get("samples_per_zone", KEYS["samples_per_zone"][2])
    if isinstance(n, bool) or not isinstance(n, int) or not 2 <= n <= 4096:
        raise ParameterError(f"invalid key '{where}samples_per_zone' = {R.show(n)}: allowed an integer in [2, 4096]")
    slices = d.get("slices")
    if slices is not None and (isinstance(slices, bool) or not isinstance(slices, int) or not 1 <= slices <= 4096):
        raise ParameterError(f"invalid key '{where}slices' = {R.show(slices)}: allowed an integer in [1, 4096]")
    torque = d.get("torque")
    if torque is not None and (isinstance(torque, bool) or not isinstance(torque, (int, float))
                               or not (math.isfinite(torque) and torque > 0)):
        raise ParameterError(f"invalid key '{where}torque' = {R.show(torque)} (N m): allowed a finite number > 0")
    if "youngs_modulus" in d:
        _check_modulus(where, d["youngs_modulus"])
    _rack_profile(where, d)
    args = {k: d[k] for k in ("module", "pressure_angle_deg", "face_width", "addendum", "dedendum", "centre_distance",
                              "tip_shortening", "youngs_modulus", "poisson", "helix_angle_deg", "hand") if k in d}
    if d.get("root_radius") is not None:
        args["root_radius_coefficient"] = d["root_radius"]
    for k in ("teeth", "profile_shift", "thickness_allowance", "bore_radius"):
        if d.get(k) is not None:
            v = d[k]
            args[k] = tuple(v) if isinstance(v, (list, tuple)) else v
    internal = d.get("internal", False)
    if not isinstance(internal, bool):
        raise ParameterError(f"invalid key '{where}internal' = {R.show(internal)}: allowed true or false")
    if internal:
        if "tip_shortening" in args:
            raise ParameterError(f"invalid key '{where}tip_shortening' with internal = true: allowed only for an "
                                 "external pair (leave it out)")
        if isinstance(args.get("addendum"), (list, tuple)):
            args["addendum"] = tuple(args["addendum"])
        for k in ("helix_angle_deg", "hand", "root_radius_coefficient"):
            if k in args and not (k == "helix_angle_deg" and args[k] == 0):
                name = "root_radius" if k == "root_radius_coefficient" else k
                raise ParameterError(f"invalid key '{where}{name}' = {R.show(args[k])} with internal = true: allowed "
                                     "only for an external pair (internal pairs are spur pairs; leave it out)")
        args.pop("helix_angle_deg", None)
    try:
        pair = (InternalGearPair if internal else GearPair)(**args)
    except ParameterError as e:
        msg = str(e)
        raise ParameterError(msg.replace("key '", f"key '{where}", 1) if where else msg) from None
    if torque is not None:
        _check_torque(where, float(torque), pair)
    if pair.helix_angle_deg != 0.0 and (faults["crack"] is not None or faults["spall"] is not None):
        name = "crack" if faults["crack"] is not None else "spall"
        raise ParameterError(f"invalid key '{where}{name}' with helix_angle_deg = {pair.helix_angle_deg:g}: allowed on "
                             "spur pairs only (tooth faults are modelled for helix_angle_deg = 0; tip relief is allowed)")
    if faults["spall"] is not None:
        _check_spall(where, faults["spall"], pair)
    te = d.get("te")
    if te is not None and te not in TE_CHOICES:
        raise ParameterError(f"invalid key '{where}te' = {R.show(te)}: allowed {', '.join(repr(c) for c in TE_CHOICES)} "
                             "(the loaded transmission error as the mesh's e(t))")
    nh = d.get("te_harmonics", KEYS["te_harmonics"][2])
    if isinstance(nh, bool) or not isinstance(nh, int) or not 1 <= nh <= MAX_HARMONICS:
        raise ParameterError(f"invalid key '{where}te_harmonics' = {R.show(nh)}: allowed an integer in "
                             f"[1, {MAX_HARMONICS}]")
    return Geometry(pair, faults["crack"], faults["spall"], faults["tip_relief"],
                    None if torque is None else float(torque), n, te, nh, slices)


def _rack_profile(where: str, d: dict) -> None:
    """An ISO 53 `profile` turned into addendum, dedendum and root_radius in `d` (in place); an
    explicit one of those that differs from the profile's is an error."""
    prof = d.pop("profile", None)
    if prof is None:
        return
    if prof not in ISO53_PROFILES:
        raise ParameterError(f"invalid key '{where}profile' = {R.show(prof)}: allowed an ISO 53 profile "
                             f"{', '.join(repr(k) for k in ISO53_PROFILES)}")
    for name, value in zip(("addendum", "dedendum", "root_radius"), ISO53_PROFILES[prof]):
        given = d.get(name)
        if given is not None and given != value:
            raise ParameterError(f"invalid key '{where}{name}' = {R.show(given)} with profile = {prof!r}: allowed "
                                 f"{value:g} (profile {prof} of ISO 53) or leave it out (or leave out profile)")
        d[name] = value


#: Plausible Young's moduli of gear materials (Pa): from polymers (POM, nylon: 2-3.5 GPa) to
#: cemented carbides (about 600 GPa) and diamond (1.2e12 Pa).
MODULUS_RANGE = (1e9, 1.2e12)
#: Most nominal tooth stress F_t / (b m) at the reference circle, as a fraction of Young's
#: modulus: 1 % (2.06 GPa for steel, several times the root strength of any gear; the
#: elastic, small-deflection tooth model holds far below it).
MAX_NOMINAL_STRAIN = 0.01


def _check_modulus(where: str, e: Any) -> None:
    """A Young's modulus in `MODULUS_RANGE`, with a hint when it looks like GPa or MPa typed as Pa."""
    lo, hi = MODULUS_RANGE
    if isinstance(e, bool) or not isinstance(e, (int, float)) or not math.isfinite(e) or not lo <= e <= hi:
        hint = ""
        if isinstance(e, (int, float)) and not isinstance(e, bool) and math.isfinite(e):
            for unit, scale in (("GPa", 1e9), ("MPa", 1e6)):
                if lo <= e * scale <= hi:
                    hint = f" ({unit} typed as Pa? {e:g} {unit} = {e * scale:.3g} Pa)"
                    break
        raise ParameterError(f"invalid key '{where}youngs_modulus' = {R.show(e)} (Pa): allowed {lo:g} to {hi:g} Pa "
                             f"(gear materials from polymers to carbides; steel 2.06e11 Pa){hint}")


def _check_torque(where: str, torque: float, pair) -> None:
    """A torque on gear 1 that the teeth can carry: the nominal stress F_t / (b m), with
    F_t = T / (m z1 / 2) at the reference circle, at most `MAX_NOMINAL_STRAIN` of E."""
    m, z1, b = pair.module, pair.teeth[0], pair.face_width
    t_max = MAX_NOMINAL_STRAIN * pair.youngs_modulus * b * m * (m * z1 / 2)
    if torque > t_max:
        raise ParameterError(
            f"invalid key '{where}torque' = {torque:g} (N m): allowed at most {t_max:.3g} N m for this pair (the "
            f"nominal tooth stress F_t / (b m) with F_t = T / (m z1 / 2) reaches {MAX_NOMINAL_STRAIN:.0%} of Young's "
            f"modulus {pair.youngs_modulus:g} Pa there, beyond the strength of any gear tooth)")


def _check_spall(where: str, spall: Spall, pair) -> None:
    """A spall on the path of contact (it starts before its end E; from A) and narrower than the face."""
    path = pair.contact_length
    if not spall.start < path:
        raise ParameterError(f"invalid key '{where}spall.start' = {spall.start!r} (m): allowed less than the length "
                             f"of the path of contact, {path:.6g} m (start is measured from the start of contact A "
                             "along the line of action; beyond the path the spall never carries load)")
    if not spall.width < pair.face_width:
        raise ParameterError(f"invalid key '{where}spall.width' = {spall.width!r} (m): allowed less than the face "
                             f"width {pair.face_width!r} m")


@functools.lru_cache(maxsize=64)
def _table(text: str, teeth: tuple[int, int]) -> tuple[dict, float, float]:
    g = parse(json.loads(text), teeth=teeth)
    curve = g.stiffness()
    return curve.relative_table(), curve.mean, g.pair.contact_ratio


def stiffness_table(geometry: Mapping[str, Any], teeth: tuple[int, int]) -> tuple[dict, float]:
    """The table record of the stiffness shape "table" (`k_table_pos`, `k_table`,
    `k_table_periods`) and the mean stiffness (N/m) of a geometry (cached)."""
    table, mean, _ = _table(json.dumps(geometry, sort_keys=True), tuple(teeth))
    return dict(table), mean


def mean_stiffness(geometry: Mapping[str, Any], teeth: tuple[int, int]) -> float:
    """The potential-energy mean mesh stiffness (N/m) of a geometry, faults included (cached)."""
    return _table(json.dumps(geometry, sort_keys=True), tuple(teeth))[1]


@functools.lru_cache(maxsize=64)
def _te_series(text: str, teeth: tuple[int, int]) -> tuple[tuple[float, ...], tuple[float, ...]]:
    g = parse(json.loads(text), teeth=teeth)
    te = g.transmission_error(g.torque, relief=g.tip_relief)
    c, s = te.fourier_series(g.te_harmonics)
    return tuple(map(float, c)), tuple(map(float, s))


def loaded_te_series(geometry: Mapping[str, Any], teeth: tuple[int, int]) -> tuple[list[float], list[float]]:
    """The mesh's e(t) of `te = "loaded"`: the cosine and sine coefficients (m) of the first
    `te_harmonics` mesh harmonics of the loaded TE under `torque` (tip relief included) less its
    mean (`TransmissionError.fourier_series`; cached). Needs `torque`; refuses a tooth fault
    (its TE spans a revolution)."""
    g = parse(geometry, teeth=teeth)
    if g.torque is None:
        raise ParameterError("missing key 'torque' (N m on gear 1): te = 'loaded' needs the static torque the mesh "
                             "carries")
    if g.faulty:
        raise ParameterError("invalid key 'te' = 'loaded' with a crack or spall: allowed for a healthy pair (the TE of "
                             "a faulty tooth spans a revolution, not one mesh period); tip relief is allowed")
    c, s = _te_series(json.dumps(geometry, sort_keys=True), tuple(teeth))
    return list(c), list(s)


@dataclass(frozen=True)
class GeometryRule:
    """The rule of a mesh's `geometry` key: a table of the geometry keys (docs/geometry.md)."""

    kind: str = "geometry"

    @property
    def allowed(self) -> str:
        return "a table of gear geometry keys (module, face_width, ...; docs/geometry.md)"

    def check(self, name: str, v: Any, unit: str | None = None, what: str = "key") -> dict:
        if not isinstance(v, Mapping):
            raise ParameterError(f"invalid {what} '{name}' = {R.show(v)}: allowed {self.allowed}")
        for k in v:
            if k not in KEYS:
                raise _unknown(f"{name}.", k, KEYS)
        return json.loads(json.dumps(dict(v)))  # plain values (a copy)
