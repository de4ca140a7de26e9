"""`System`: a validated gear-train description that every API call takes wherever
it takes a parameter set (`simulate`, `analyze`, `sweep`, `static_equilibrium`).

Immutable; built from a mapping (`System.from_dict`, `System(body=[...], ...)`) or a
TOML file (`load_system`); `replace({"mesh.0.er": 1e-5})` gives a changed copy. The
core model is "train", built from `core_dict()` (the assembled record, made once).
"""

from __future__ import annotations

import copy
import math
from pathlib import Path
from typing import Any, Mapping

import numpy as np
import tomli_w

from .. import _core
from .. import _rules as R
from .._html import block, number, paragraph, table
from ..atomic import check_output, write_text
from ..errors import ParameterError
from . import paths
from .describe import describe_system
from .fields import LISTS, SECTIONS, Key
from .from_params import train_description
from .record import assembled_record, check_bearings
from .validate import check_description

#: First line of a gear-train file written by geardyn.
HEADER = "# geardyn gear train; SI units (docs/systems.md)\n"


def _plain(v: Any) -> Any:
    if isinstance(v, tuple):
        return list(v)
    if isinstance(v, dict):
        return {k: _plain(x) for k, x in v.items()}
    if isinstance(v, list):
        return [_plain(x) for x in v]
    return v


def _without_none(e: dict) -> dict:
    """An element without its unset keys (TOML has no null), in its sub-tables too."""
    return {k: (_without_none(v) if isinstance(v, dict) else v) for k, v in e.items() if v is not None}


class System:
    """A gear train: bodies, bearings, shafts, meshes, torques, the reference speed, gravity.

    Parameters are the sections of docs/systems.md: `body`, `bearing`, `shaft`, `mesh`,
    `torque` (lists of mappings), `speed` (a mapping with `body` and `rpm`) and `gravity`
    (bool), optionally `poincare_period` (s). Every key is checked; a bad one raises one `ParameterError` naming its path."""

    #: The core model that assembles a system.
    model = "train"

    def __init__(self, *, body: Any = (), bearing: Any = (), shaft: Any = (), mesh: Any = (), torque: Any = (),
                 speed: Any = None, gravity: Any = True, poincare_period: Any = None, planetary: Any = (),
                 coupling: Any = (), unbalance: Any = ()) -> None:
        desc = dict(body=body, bearing=bearing, shaft=shaft, mesh=mesh, torque=torque, speed=speed, gravity=gravity,
                    poincare_period=poincare_period, planetary=planetary, coupling=coupling,
                    unbalance=unbalance)
        self.__dict__["_d"] = check_description(desc)
        check_bearings(self._d)

    def __setattr__(self, name: str, value: Any) -> None:
        raise AttributeError("a System is immutable: use replace({...})")

    # -- construction -----------------------------------------------------------
    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "System":
        """A system from a mapping of sections (the structure of the TOML file)."""
        if not isinstance(data, Mapping):
            check_description(data)  # raises the message for a non-mapping
        unknown = [k for k in data if k not in SECTIONS]
        if unknown:
            check_description(data)  # names the unknown section with a hint
        return cls(**data)

    @classmethod
    def from_params(cls, p: Any) -> "System":
        """The gear train of a parameter set (`GearParams`, model 'gear8' or 'torsional2'):
        the seed pair or its torsional reduction assembled by the builder, the same
        equations as the hand-written model (`system/from_params.py`: the bodies, names and
        signs; what a train cannot describe yet is refused naming the field)."""
        try:
            return cls.from_dict(train_description(p))
        except ParameterError as e:
            raise ParameterError(f"the gear train of these parameters (System.from_params): {e}") from None

    def to_dict(self) -> dict[str, Any]:
        """The canonical description (every key, defaults filled; a new dict each call)."""
        return _plain(copy.deepcopy(self._d))

    def replace(self, changes: Mapping[str, Any] | None = None, /, **kw: Any) -> "System":
        """A new system with the values at key paths changed, e.g.
        `replace({"mesh.0.er": 1e-5, "body.gear1.J": 2.0})` or `replace(gravity=False)`.

        A new reference speed scales a given `poincare_period` with it (every excitation of a
        train, mesh, rotation order or rolling element, turns with the reference speed, so their
        common period at the new speed is the file's times old / new speed), unless the same
        call sets `poincare_period` too."""
        d = self.to_dict()
        given = {**(changes or {}), **kw}
        for path, value in given.items():
            paths.set_value(d, path, value)
        rpm0, rpm = self._d["speed"]["rpm"], d["speed"]["rpm"]
        if d.get("poincare_period") and rpm != rpm0 and "poincare_period" not in given:
            d["poincare_period"] = d["poincare_period"] * (rpm0 / rpm)
        return System.from_dict(d)

    # -- key records ------------------------------------------------------------
    def field_info(self, path: str) -> Mapping[str, Any]:
        """Unit, rule and meaning of the key at `path` (`mesh.0.er`)."""
        key: Key = paths.resolve(self._d, path)[2]
        return {"unit": key.unit, "rule": key.rule, "doc": key.doc}

    def value(self, path: str) -> Any:
        """The value at a key path."""
        return paths.get_value(self._d, path)

    def parse_assignment(self, text: str) -> tuple[str, Any]:
        """A `PATH=VALUE` text (CLI `--set mesh.0.er=1e-5`) as a checked (path, value) pair."""
        if not isinstance(text, str) or "=" not in text:
            raise ParameterError(f"--set expects KEY.PATH=VALUE (e.g. mesh.0.er=1e-5), got {R.show(text)}")
        path, raw = (s.strip() for s in text.split("=", 1))
        key = paths.resolve(self._d, path)[2]
        return path, paths.parse_value(key, path, raw)

    # -- the core model ---------------------------------------------------------
    def core_dict(self) -> dict[str, Any]:
        """The assembled record handed to the Rust core (built once; read-only)."""
        return self._memo("core_dict", lambda: assembled_record(self._d))

    def _memo(self, name: str, make):
        key = "_memo_" + name
        v = self.__dict__.get(key)
        if v is None:
            v = make()
            self.__dict__[key] = v
        return v

    @property
    def speed_rpm(self) -> float:
        """The reference speed (r/min) of the body named in `speed`."""
        return self._d["speed"]["rpm"]

    @property
    def f_r(self) -> float:
        """Rotational frequency of the reference body (Hz)."""
        return self._d["speed"]["rpm"] / 60.0

    @property
    def f_m(self) -> float:
        """Mesh frequency of the first mesh (Hz), from the assembled model."""
        return 1.0 / self.mesh_period

    @property
    def mesh_period(self) -> float:
        """Mesh period of the first mesh (s), from the assembled model."""
        return self._info()["mesh_period"]

    @property
    def revolution_period(self) -> float:
        """Period of one revolution of the reference body (s), from the assembled model."""
        return self._info()["revolution_period"]

    @property
    def excitation_period(self) -> float:
        """Common period of all excitations (s), from the assembled model."""
        return self._info()["excitation_period"]

    def _info(self) -> dict:
        # the memo names of geardyn.model.compiled / model_info: one core model per system
        return self._memo("model_info", self.core_model().info)

    def core_model(self) -> "_core.Model":
        """The core's assembled model (built once): errors of the assembly (kinematic loops,
        tooth counts, the Poincare period) name the elements as the description does (the core
        names them so: docs/systems.md, "The assembled record")."""
        return self._memo("model", lambda: _core.Model(self.model, self.core_dict()))

    def operating_point_text(self) -> str:
        """The operating point in words (figure titles): the reference speed, the meshes'
        transmission-error amplitudes (where any is not zero) and the fluctuating torques."""
        d = self._d
        er = ", ".join(f"{m['er'] * 1e6:.3g}" for m in d["mesh"])
        parts = [f"{d['speed']['body']} at {d['speed']['rpm']:g} r/min"]
        if any(m["er"] for m in d["mesh"]):
            parts.append(f"e_r = {er} um" + (f" (meshes 0-{len(d['mesh']) - 1})" if len(d["mesh"]) > 1 else ""))
        parts += [f"{t['body']} T_r = {t['amplitude']:g} N m" for t in d["torque"] if t["amplitude"] and t["order"]]
        return ", ".join(parts)

    def bearing_frequencies(self) -> dict[str, dict[str, float]]:
        """The characteristic frequencies (Hz) of each rolling-element bearing (`bearing[i]`, kind ball
        or roller) at the nominal speed of its body (docs/model.md, "Rolling-element bearings"):
        `f_i`, `f_o` the inner and the outer ring's rotation (the ring `rotating` turns with the
        body, the other is fixed), `FTF` the cage (`f_i (1 - g) / 2 + f_o (1 + g) / 2`, `g = d/D
        cos(alpha)`), `BPFO = Z |f_o - FTF|` and `BPFI = Z |f_i - FTF|` (the ball passes over the
        outer and the inner race; the one over the fixed race is the varying-compliance frequency)
        and `BSF = D / (2 d) |f_i - f_o| (1 - g^2)`. With the outer ring fixed: FTF `f_i (1 - g) / 2`,
        BPFO `Z FTF`, BPFI `Z f_i (1 + g) / 2`. Empty without rolling bearings."""
        out: dict[str, dict[str, float]] = {}
        rolling = [(i, e) for i, e in enumerate(self._d["bearing"]) if e["kind"] != "linear"]
        if not rolling:
            return out
        ratios = dict(self.core_model().linearization()["speed_ratios"])
        for i, e in rolling:
            f = ratios[e["body"]] * self.f_r
            f_i, f_o = (0.0, f) if e["rotating"] == "outer" else (f, 0.0)
            g = e["element_diameter"] / e["pitch_diameter"] * math.cos(math.radians(e["contact_angle_deg"] or 0.0))
            z = e["elements"]
            f_c = 0.5 * (f_i * (1 - g) + f_o * (1 + g))
            out[f"bearing[{i}]"] = {"f_i": f_i, "f_o": f_o, "FTF": abs(f_c), "BPFO": z * abs(f_o - f_c),
                                    "BPFI": z * abs(f_i - f_c),
                                    "BSF": e["pitch_diameter"] / (2 * e["element_diameter"]) * abs(f_i - f_o) * (1 - g * g)}
        return out

    @property
    def n_states(self) -> int:
        """Dimension of the assembled state (every DOF and its rate)."""
        return self._info()["dim"]

    @property
    def body_names(self) -> tuple[str, ...]:
        return tuple(b["name"] for b in self._d["body"])

    @property
    def n_meshes(self) -> int:
        """Number of meshes: the [[mesh]] list, then two per planet of each stage."""
        return len(self._d["mesh"]) + sum(2 * st["planets"] for st in self._d["planetary"])

    # -- text -------------------------------------------------------------------
    def to_toml(self, path: str | Path | None = None, *, overwrite: bool = False) -> str:
        """The system as TOML (every key); written to `path` if given (atomically; an existing
        file is replaced only with `overwrite=True`, and only a geardyn file)."""
        d = self.to_dict()
        top = {"gravity": d["gravity"], **({"poincare_period": d["poincare_period"]} if d["poincare_period"] else {})}
        lists = {s: [_without_none(e) for e in d[s]] for s in (*LISTS, "planetary") if d[s]}
        ordered = {**top, "speed": d["speed"], **lists}
        text = HEADER + tomli_w.dumps(ordered)
        if path is not None:
            write_text(check_output(path, "parameter set", overwrite), text)
        return text

    def bearing_loads(self) -> dict[str, dict[str, float]]:
        """Each rolling-element bearing's load at the static equilibrium (cage angle 0, the healthy
        bearing; docs/model.md, "Rolling-element bearings"): `force` (N) and its `direction_deg`
        (from x towards y) of the elements' force on the outer ring, `loaded_elements`, the
        largest element load `element_force_max` (N), the `deflection` (m: the body centre's
        distance from the bearing's centre), the load zone's centre `load_zone_centre_deg` (the
        direction of the loaded elements: the load's with the inner ring turning, opposite with
        the outer) and its half angle `load_zone_deg` (an element within it of the centre is in
        contact: `cos(psi) > (c/2) / deflection`, Harris & Kotzalas; 90 without clearance).
        Empty without rolling bearings; a ParameterError naming the cause where the train has
        no static equilibrium."""
        rolling = [(i, e) for i, e in enumerate(self._d["bearing"]) if e["kind"] != "linear"]
        if not rolling:
            return {}
        m = self.core_model()
        x = np.asarray(m.static_equilibrium(), dtype=float)
        info = m.info()
        names = list(info["state_names"])
        obs = dict(zip(info["observable_names"], m.observe(np.zeros(1), x[None, :])[0]))
        out: dict[str, dict[str, float]] = {}
        for i, e in rolling:
            cx, cy = x[names.index(f"{e['body']}.x")], x[names.index(f"{e['body']}.y")]
            r, gap = math.hypot(cx, cy), 0.5 * (e["clearance"] or 0.0)
            zone = 0.0 if r <= gap else math.degrees(math.acos(gap / r))
            # the observables are named by the bearing's index among all the [[bearing]] tables
            fx, fy = float(obs[f"bearing_force_x[{i}]"]), float(obs[f"bearing_force_y[{i}]"])
            direction = math.degrees(math.atan2(fy, fx))
            centre = direction if e["rotating"] != "outer" else (direction + 360.0) % 360.0 - 180.0
            out[f"bearing[{i}]"] = {"force": math.hypot(fx, fy), "direction_deg": direction,
                                    "loaded_elements": int(obs[f"loaded_elements[{i}]"]),
                                    "element_force_max": float(obs[f"element_force_max[{i}]"]), "deflection": r,
                                    "load_zone_centre_deg": centre, "load_zone_deg": zone}
        return out

    def describe(self) -> str:
        """Every element with its keys, values and units; each rolling-element bearing's
        characteristic frequencies (`bearing_frequencies`) and static load (`bearing_loads`)."""
        lines = [f"{name} frequencies (Hz): " + ", ".join(f"{k} {v:.6g}" for k, v in f.items())
                 for name, f in self.bearing_frequencies().items()]
        for i, e in enumerate(self._d["bearing"]):
            if e["kind"] != "linear" and e["contact_stiffness"] is None:
                unit = "N/m^1.5" if e["kind"] == "ball" else "N/m^(10/9)"
                how = "Hertz's point contacts" if e["kind"] == "ball" else "Palmgren's line contacts"
                lines.append(f"bearing[{i}] contact stiffness {self.core_dict()['bearings'][i]['contact_stiffness']:.6g} "
                             f"{unit} (from the geometry: {how})")
        try:
            loads = self.bearing_loads()
        except ParameterError as err:  # no static equilibrium: the frequencies still stand
            loads, lines = {}, lines + [f"bearing static loads: none ({err})"]
        lines += [f"{name} static load: {v['force']:.6g} N towards {v['direction_deg']:.4g} deg, "
                  f"{v['loaded_elements']} elements loaded (load zone +-{v['load_zone_deg']:.4g} deg about "
                  f"{v['load_zone_centre_deg']:.4g} deg), "
                  f"largest element load {v['element_force_max']:.6g} N, deflection {v['deflection']:.4g} m"
                  for name, v in loads.items()]
        return describe_system(self) + "".join(line + "\n" for line in lines)

    #: The columns of each element table in a notebook (`_repr_html_`).
    _HTML_COLUMNS = {"body": ("name", "kind", "J", "mass", "base_radius", "teeth"),
                     "bearing": ("body", "at", "kind", "kx", "ky", "cx", "cy", "kxy", "kyx", "elements", "clearance",
                                 "contact_stiffness"),
                     "shaft": ("body_a", "body_b", "kt", "ct"),
                     "mesh": ("gear_a", "gear_b", "stiffness", "km", "cm", "b", "er"),
                     "torque": ("body", "mean", "amplitude", "order", "series"),
                     "coupling": ("a", "b", "kx", "ky", "krx", "kry", "kt"),
                     "unbalance": ("at", "me", "phase_deg", "name"),
                     "planetary": ("name", "planets", "carrier_rotation", "held")}

    def _repr_html_(self) -> str:
        """The train in a notebook: the reference speed and one table per kind of element
        (the main keys, with units)."""
        d = self._d
        parts = [paragraph(f"reference speed: {d['speed']['body']} at {d['speed']['rpm']:g} r/min; "
                           f"gravity {'on' if d['gravity'] else 'off'}")]
        for section, keys in self._HTML_COLUMNS.items():
            if not d[section]:
                continue
            header = []
            for k in keys:
                try:
                    unit = self.field_info(f"{section}.0.{k}")["unit"]
                except (ParameterError, KeyError):
                    unit = ""
                header.append(f"{k} ({unit})" if unit else k)
            rows = [[number(e.get(k)) if e.get(k) is not None else "" for k in keys] for e in d[section]]
            parts.append(table(header, rows, caption=f"{section} ({len(rows)})"))
        n_b, n_st = len(d["body"]), len(d["planetary"])
        title = (f"System: {n_b} bod{'y' if n_b == 1 else 'ies'}" + (f", {n_st} planetary stage{'' if n_st == 1 else 's'}"
                                                                       if n_st else "")
                 + f", {self.n_meshes} mesh{'' if self.n_meshes == 1 else 'es'}")
        return block(title, *parts)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, System) and other._d == self._d

    def __hash__(self) -> int:
        return hash(self.to_toml())

    def __repr__(self) -> str:
        d = self._d
        n = len(d["mesh"])
        return (f"System({len(d['body'])} bod{'y' if len(d['body']) == 1 else 'ies'}, {n} mesh{'' if n == 1 else 'es'}, "
                f"speed {d['speed']['body']} "
                f"{d['speed']['rpm']:g} r/min)")

    def __reduce__(self):
        return (System.from_dict, (self.to_dict(),))
