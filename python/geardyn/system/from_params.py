"""The gear train of a parameter set: the seed pair (`model = "gear8"`, docs/model.md) and
its torsional reduction (`model = "torsional2"`) described as a `System`, so that the
builder integrates what the hand-written models do (`System.from_params`, `train_description`).

The seed pair is driver - shaft 1 - gear 1 - mesh - gear 2 - shaft 2 - load, with the
gears on lateral bearings, as `presets_data/zhou2015.toml`; the torsional model is the two
gears without lateral DOFs, the drive torque on gear 1 and the load on gear 2, the mesh
damping as the parameter set's (`mesh_damping`). The names follow the train: bodies
`driver`, `gear1`, `gear2`, `load` (`gear1`, `gear2` for the torsional model), the
reference speed on `gear1`. A load torque `Tlm` of the pair is a train torque of
`-Tlm` on the load (a train's torques are positive in the body's direction of rotation),
and a load history's scale turns sign likewise.

The drive and load laws become the torques' speed laws (`[[torque]] law`): the linear
motor characteristic (`drive = 'linear'`, `drive_slope`) and the linear and quadratic
loads (`load_slope`), and the prescribed driver speed (`drive = 'speed'`,
`speed_ripple`) the torque law `'speed'` on the driver (its torque the reaction). What
the trains do not have is refused before anything is built, naming the field: a
gravity other than 0 or 9.81 m/s^2 (a train's `gravity` switches standard gravity),
and a prescribed speed on the torsional model (its driver is gear 1, a lateral gear in
the 8-DOF layout; the torsional model has no driver body).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from .. import _rules as R
from ..errors import ParameterError
from .fields import G

#: The mesh stiffness keys each shape of the parameter set takes along.
_SHAPE_KEYS = {"rectangular": ("eps", "kd_ks"), "harmonic": ("k_amp",), "fourier": ("k_cos", "k_sin"), "constant": ()}


def _refuse(field: str, value: Any, allowed: str) -> None:
    raise ParameterError(f"invalid parameter {field!r} = {R.show(value)} for a gear train (System.from_params): {allowed}")


def _check(p: Any) -> None:
    """What a train cannot describe yet, refused by field."""
    if p.drive == "speed" and p.model == "torsional2":
        _refuse("drive", p.drive, "allowed 'torque' or 'linear' for model 'torsional2' (a prescribed speed holds "
                "gear 1 itself, which would leave one free gear; use model 'gear8', whose driver is its own body)")
    if p.g not in (0.0, G):
        _refuse("g", p.g, f"allowed 0 or {G} m/s^2 (a train's gravity = true is standard gravity)")


def _series(p: Any, side: str, sign: float) -> dict[str, Any]:
    """The series keys of a torque from the parameter set's `side` history (none: {})."""
    path = getattr(p, f"{side}_series")
    if not path:
        return {}
    keys = {"series": str(Path(path).resolve()), "interpolation": getattr(p, f"{side}_interpolation"),
            "scale": sign * getattr(p, f"{side}_scale")}
    if getattr(p, f"{side}_variable"):
        keys["variable"] = getattr(p, f"{side}_variable")
    return keys


def _torque(p: Any, side: str, body: str) -> dict[str, Any]:
    """The drive (on `body`, `Tdm + Tdr sin(w t + phi_d)`) or the load (`-(Tlm + Tlr sin(w t + phi_l))`)."""
    sign, mean, amp, phase = (1.0, p.Tdm, p.Tdr, p.phi_d) if side == "drive" else (-1.0, p.Tlm, p.Tlr, p.phi_l)
    law = p.drive if side == "drive" else p.load
    if law == "speed":
        # the prescribed speed w1 + speed_ripple sin(w1 t + phi_d): no torque of its own
        return {"body": body, "mean": 0.0, "amplitude": 0.0, "order": 1.0, "of": body, "phase": phase, "law": "speed",
                "ripple": p.speed_ripple}
    slope = {"linear": {"law": "linear", "slope": getattr(p, f"{side}_slope")}, "quadratic": {"law": "quadratic"}}
    return {"body": body, "mean": sign * mean, "amplitude": sign * amp, "order": 1.0, "of": body, "phase": phase,
            **_series(p, side, sign), **slope.get(law, {})}


def _mesh(p: Any, damping: str) -> dict[str, Any]:
    mesh = {"gear_a": "gear1", "gear_b": "gear2", "km": p.km, "cm": p.cm, "b": p.b, "pressure_angle_deg": p.alpha_deg,
            "stiffness": p.stiffness, "phi_k": p.phi_k, "em": p.em, "er": p.er, "phi_m": p.phi_m, "damping": damping}
    for key in _SHAPE_KEYS[p.stiffness]:
        v = getattr(p, key)
        mesh[key] = list(v) if isinstance(v, tuple) else v
    return mesh


def _rattle(p: Any) -> dict[str, Any]:
    """The rattle pair (`RattleParams`): the driving gear a body whose speed is prescribed
    (`law = 'speed'`: `theta_d = Omega t + phi_a sin(n Omega t)` is the speed ripple
    `phi_a n Omega sin(n Omega t + pi / 2)`), the loose gear of the same base radius and
    tooth count (speed ratio 1) in a constant-stiffness backlash mesh damped in contact, its
    drag `-c_d theta'` the linear law of mean `-c_d Omega` and slope `c_d` (none for
    `c_d = 0`: then the start touches the drive flank, where the hand-written model starts
    centred in the backlash). The Poincare period is the ripple's, `2 pi / (n Omega)`."""
    omega = 2.0 * math.pi * p.speed_rpm / 60.0
    gear = lambda name: {"name": name, "kind": "gear", "J": p.J, "base_radius": p.rb, "teeth": 20}  # noqa: E731
    drag = ({"body": "loose", "mean": -p.c_d * omega, "law": "linear", "slope": p.c_d} if p.c_d > 0.0 else
            {"body": "loose", "mean": 0.0})
    return {
        "gravity": False,
        "speed": {"body": "driver", "rpm": p.speed_rpm},
        "poincare_period": 2.0 * math.pi / (p.n * omega),
        "body": [gear("driver"), gear("loose")],
        "mesh": [{"gear_a": "driver", "gear_b": "loose", "km": p.km, "cm": p.cm, "b": p.b, "stiffness": "constant",
                  "damping": "contact"}],
        "torque": [{"body": "driver", "law": "speed", "ripple": p.phi_a * p.n * omega, "order": float(p.n),
                    "phase": math.pi / 2.0}, drag],
    }


def train_description(p: Any) -> dict[str, Any]:
    """The description (the sections of a system file, docs/systems.md) of the gear train of
    the parameter set `p` (a `GearParams`, model 'gear8' or 'torsional2'): the same equations
    assembled by the builder (module documentation; `System.from_params` builds it). Raises
    `ParameterError` for what a train cannot describe yet, naming the field."""
    model = getattr(p, "model", None)
    if model == "rattle":
        return _rattle(p)
    if model not in ("gear8", "torsional2"):
        raise ParameterError(f"invalid argument 'p': a GearParams (model 'gear8' or 'torsional2') or a RattleParams has "
                             f"a gear train; got {type(p).__name__}" + (f" with model = {model!r}" if model else ""))
    _check(p)
    gear = lambda name, J, m, rb, z, rho, lateral: {  # noqa: E731
        "name": name, "kind": "gear", "J": J, "base_radius": rb, "teeth": z, "lateral": lateral,
        **({"mass": m, "rho": rho} if lateral else {})}
    if model == "gear8":
        data = {
            "gravity": p.g != 0.0,
            "speed": {"body": "gear1", "rpm": p.speed_rpm},
            "body": [{"name": "driver", "kind": "rotor", "J": p.Jd},
                     gear("gear1", p.J1, p.m1, p.rb1, p.z1, p.rho1, True),
                     gear("gear2", p.J2, p.m2, p.rb2, p.z2, p.rho2, True),
                     {"name": "load", "kind": "rotor", "J": p.Jl}],
            "bearing": [{"body": f"gear{i}", "kx": getattr(p, f"kx{i}"), "ky": getattr(p, f"ky{i}"),
                         "cx": getattr(p, f"cx{i}"), "cy": getattr(p, f"cy{i}")} for i in (1, 2)],
            "shaft": [{"body_a": "driver", "body_b": "gear1", "kt": p.kt1, "ct": p.ct1},
                      {"body_a": "gear2", "body_b": "load", "kt": p.kt2, "ct": p.ct2}],
            "mesh": [_mesh(p, p.mesh_damping)],
            "torque": [_torque(p, "drive", "driver"), _torque(p, "load", "load")],
        }
    else:
        data = {
            "gravity": False,
            "speed": {"body": "gear1", "rpm": p.speed_rpm},
            "body": [gear("gear1", p.J1, 0.0, p.rb1, p.z1, 0.0, False), gear("gear2", p.J2, 0.0, p.rb2, p.z2, 0.0, False)],
            "mesh": [_mesh(p, p.mesh_damping)],
            "torque": [_torque(p, "drive", "gear1"), _torque(p, "load", "gear2")],
        }
    return data
