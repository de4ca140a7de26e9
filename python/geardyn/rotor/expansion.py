"""A gear train's beam shafts along their whole length: every node's displacement from the
train's DOFs (docs/model.md, "Reduction of beam shafts", the expansion).

A beam shaft of a gear train (`[[shaft]] kind = "beam"`) has its nodes' DOFs `NAME.nodeK.x`,
`.y`, (`.z`,) `.rx`, `.ry`, `.th` in the train. A reduced one (`modes = N`) keeps the nodes
something is at and the modal coordinates `NAME.mode1 ... NAME.modeN` (m); its condensed nodes
are not DOFs of the train, but follow from the kept ones exactly as the reduction assumes them
to, through the Craig-Bampton transformation of the core,

    q_shaft = T [q_kept; eta]        (T = [[I, 0], [Psi, Phi]], every node's DOFs)

(`Psi` the static response of the condensed nodes to the kept ones, `Phi` the fixed-interface
modes). `shaft_displacements(system, result, shaft=...)` applies it to a result of the train:
a trajectory's positions, a mode shape (undamped or damped), the steady unbalance response or
a single state (the static equilibrium), and returns every node's displacement as an xarray
DataArray. On a shaft without a reduction `T` is the identity: the nodes' own DOFs.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .._rules import closest
from ..errors import ParameterError
from ..model import compiled
from ..system import System

#: The unit of each node DOF's displacement (the trajectory's, the static equilibrium's and the
#: unbalance response's amplitude), by its last label.
DISPLACEMENT_UNITS = {"x": "m", "y": "m", "z": "m", "rx": "rad", "ry": "rad", "th": "rad"}
#: The unit of a mass-normalised mode shape's entry (`geardyn.modes`, the damped modes).
SHAPE_UNITS = {"x": "m/kg^0.5", "y": "m/kg^0.5", "z": "m/kg^0.5", "rx": "rad/(kg m^2)^0.5",
               "ry": "rad/(kg m^2)^0.5", "th": "rad/(kg m^2)^0.5"}


@dataclass(frozen=True)
class ShaftExpansion:
    """One beam shaft of a train and its expansion to every node.

    - `name`, `index` (its index among the train's `[[shaft]]` entries);
    - `positions` (nodes,): each node's axial position from node 0 (m);
    - `kept`: the nodes that are DOFs of the train (all of them without a reduction);
    - `dofs`: the DOFs of a node (`x, y, rx, ry, th`, or with `axial = true` `z` after `y`);
    - `block`: the train's DOF labels the shaft's displacements follow from (the kept nodes'
      `NAME.nodeK.q`, then `NAME.mode1 ...`);
    - `T` (nodes * len(dofs), len(block)): row `len(dofs) * k + d` gives DOF `dofs[d]` of node
      `k` (dimensionless; a modal coordinate is a length, m)."""

    name: str
    index: int
    positions: np.ndarray
    kept: tuple[int, ...]
    dofs: tuple[str, ...]
    block: tuple[str, ...]
    T: np.ndarray

    @property
    def nodes(self) -> int:
        """The shaft's node count (the condensed nodes too)."""
        return int(self.positions.size)

    @property
    def reduced(self) -> bool:
        """Whether the shaft is reduced (condensed nodes or modal coordinates)."""
        return len(self.kept) < self.nodes or len(self.block) > len(self.kept) * len(self.dofs)

    def modal_kinds(self) -> dict[str, str]:
        """Each modal coordinate (`NAME.modeK`) by the DOFs its fixed-interface mode moves (its
        column of `T`): 'lateral' (x, y, rx, ry), 'th' (torsion) or 'z' (axial), the kind holding
        most of the column's squares (in a straight shaft each fixed-interface mode is one kind:
        bending, torsion and the axial motion are decoupled in its `M` and `K`)."""
        kind = np.array(["lateral" if q in ("x", "y", "rx", "ry") else q for q in self.dofs] * self.nodes)
        out = {}
        for c, lab in enumerate(self.block):
            if lab.startswith(f"{self.name}.mode"):
                col = self.T[:, c] ** 2
                out[lab] = max(("lateral", "th", "z"), key=lambda k: float(np.sum(col[kind == k])))
        return out

    def expand(self, values: Any, labels: Any, *, absent: Any = ()) -> np.ndarray:
        """Every node's DOFs from `values` (..., len(labels)), its last axis labelled by the
        train's DOF labels `labels`: an array (..., nodes, len(dofs)), real or complex as the
        values. A block DOF not among `labels` is 0 if it is in `absent` (a held DOF, which a mode
        shape leaves out: it does not move in a mode), else a ParameterError."""
        values = np.asarray(values)
        where = {lab: k for k, lab in enumerate(labels)}
        missing = [b for b in self.block if b not in where and b not in absent]
        if missing:
            raise ParameterError(f"the result lacks the DOF {missing[0]!r} of beam shaft {self.name!r}; allowed a "
                                 "result of this train (its DOFs include every DOF of the shaft's block)")
        cols = np.zeros(values.shape[:-1] + (len(self.block),), dtype=values.dtype)
        for c, b in enumerate(self.block):
            if b in where:
                cols[..., c] = values[..., where[b]]
        out = cols @ self.T.T
        return out.reshape(values.shape[:-1] + (self.nodes, len(self.dofs)))


def shaft_expansions(system: System) -> dict[str, ShaftExpansion]:
    """The beam shafts of the train `system` (a `geardyn.System`), by name, in the record's
    order: each one's expansion to every node (`ShaftExpansion`). Empty for a train without beam
    shafts."""
    if not isinstance(system, System):
        raise ParameterError(f"invalid argument 'system' = {type(system).__name__}: allowed a gear train "
                             "(geardyn.System, e.g. geardyn.load_system(path))")
    return system._memo("shaft_expansions", lambda: _expansions(system))


def lateral_modal_dofs(system: System) -> tuple[str, ...]:
    """The modal coordinates of the train's reduced beam shafts whose fixed-interface modes bend
    the shaft (`ShaftExpansion.modal_kinds`): lateral DOFs beside the nodes' x, y, rx, ry."""
    return tuple(lab for e in shaft_expansions(system).values() for lab, k in e.modal_kinds().items()
                 if k == "lateral")


def held_dofs(system: System) -> frozenset[str]:
    """The DOFs of the train whose motion is prescribed (a run-up's reference, a rotation at a
    prescribed speed): its modes leave them out (they do not move in a mode)."""
    return system._memo("held_dofs", lambda: frozenset(compiled(system).linearization()["held"]))


def _expansions(system: System) -> dict[str, ShaftExpansion]:
    shafts = system.to_dict()["shaft"]
    out = {}
    for e in compiled(system).beam_expansions():
        spec = shafts[e["index"]]
        z = np.concatenate([[0.0], np.cumsum([el["L"] for el in spec["elements"]])])
        labels = e["labels"]
        nd = len(labels) // e["nodes"]
        T = np.array(e["T"], dtype=float)
        for a in (z, T):
            a.setflags(write=False)
        out[e["name"]] = ShaftExpansion(e["name"], int(e["index"]), z, tuple(int(k) for k in e["kept"]),
                                        tuple(lab.rsplit(".", 1)[1] for lab in labels[:nd]), tuple(e["block"]), T)
    return out


def _shaft(system: System, shaft: str | None) -> ShaftExpansion:
    ex = shaft_expansions(system)
    if not ex:
        raise ParameterError("invalid argument 'system': this train has no beam shaft ([[shaft]] kind = \"beam\"); "
                             "allowed a train with one")
    if shaft is None:
        if len(ex) == 1:
            return next(iter(ex.values()))
        raise ParameterError(f"invalid argument 'shaft' = None: the train has {len(ex)} beam shafts; allowed one of "
                             f"{', '.join(map(repr, ex))}")
    if shaft not in ex:
        hint = closest(str(shaft), list(ex))
        raise ParameterError(f"invalid argument 'shaft' = {shaft!r}" + (f" (did you mean {hint!r}?)" if hint else "")
                             + f": allowed a beam shaft of the train: {', '.join(map(repr, ex))}")
    return ex[shaft]


def shaft_displacements(system: System, result: Any, shaft: str | None = None):
    """Every node's displacement of the beam shaft `shaft` (its name; None: the train's only beam
    shaft) in `result`, a result of the train `system`, as an xarray DataArray with the dims
    (..., `node`, `dof`): the condensed nodes of a reduced shaft from the kept ones and the modal
    coordinates through the reduction's `T` (module notes), the other nodes their own DOFs.

    `result` is one of:

    - a `geardyn.Trajectory` of the train: dims (`time`, `node`, `dof`), the positions (m, rad)
      at each recorded time (s);
    - its modes (`geardyn.modes(system)`, `geardyn.analysis.damped.damped_modes(system)`): dims
      (`mode`, `node`, `dof`), the mass-normalised shapes (m/kg^0.5, rad/(kg m^2)^0.5; complex
      where the modes' shapes are), a held DOF 0;
    - its unbalance response (`geardyn.unbalance_response`): dims (`speed`, `excitation`,
      `node`, `dof`), the complex amplitudes (m, rad) at each reference speed (r/min);
    - one state or position vector (`geardyn.static_equilibrium(system)`; the train's states
      or its position DOFs alone): dims (`node`, `dof`) (m, rad).

    Coordinates: `node` (the shaft's node index), `z` (its axial position from node 0, m) and
    `kept` (whether the node is a DOF of the train) on `node`; `dof` (`x`, `y`, (`z`,) `rx`,
    `ry`, `th`) with its `unit`. `attrs["units"]` names the units of each DOF."""
    s = _shaft(system, shaft)
    lead: dict[str, Any] = {}
    units = DISPLACEMENT_UNITS
    kind = ""
    if hasattr(result, "state_names") and hasattr(result, "x") and hasattr(result, "t"):
        values, labels = np.asarray(result.x), result.state_names
        lead = {"time": ("time", np.asarray(result.t), {"units": "s"})}
        kind = "trajectory"
    elif hasattr(result, "amplitudes") and hasattr(result, "speeds_rpm") and hasattr(result, "dofs"):
        values, labels = np.asarray(result.amplitudes), result.dofs
        lead = {"speed": ("speed", np.asarray(result.speeds_rpm), {"units": "r/min"}),
                "excitation": ("excitation", np.asarray(result.orders), {"units": "1",
                                                                       "long_name": "order of the reference speed"})}
        kind = "unbalance response"
    elif hasattr(result, "shapes") and hasattr(result, "dofs"):
        if result.shapes is None:
            raise ParameterError("invalid argument 'result': the modes carry no shapes; allowed modes with their "
                                 "shapes (geardyn.modes(system), geardyn.analysis.damped.damped_modes(system))")
        values, labels = np.asarray(result.shapes).T, result.dofs
        lead = {"mode": ("mode", np.arange(values.shape[0]), {})}
        units = SHAPE_UNITS
        kind = "mode shapes"
    elif isinstance(result, (np.ndarray, list, tuple)):
        values = np.asarray(result)
        states = compiled(system).info()["state_names"]
        n = len(states) // 2
        if values.ndim != 1 or values.size not in (len(states), n) or not np.issubdtype(values.dtype, np.number):
            raise ParameterError(f"invalid argument 'result': an array of shape {values.shape}; allowed one state "
                                 f"({len(states)} values) or the position DOFs ({n} values) of the train")
        labels = states[:values.size]
        kind = "state"
    else:
        raise ParameterError(f"invalid argument 'result' = {type(result).__name__}: allowed a Trajectory, Modes, "
                             "DampedModes or UnbalanceResponse of the train, or one of its states (e.g. "
                             "geardyn.static_equilibrium(system))")
    if not np.all(np.isfinite(values)):
        raise ParameterError(f"invalid argument 'result': the {kind} has values that are not finite")
    # a held rotation (a prescribed speed) is no DOF of the modes or of the unbalance response: it does not move
    out = s.expand(values, labels, absent=held_dofs(system) if kind in ("mode shapes", "unbalance response") else ())
    import xarray as xr  # heavy: imported on first use

    dims = tuple(lead) + ("node", "dof")
    coords = {k: v for k, v in lead.items()}
    coords.update(node=np.arange(s.nodes), z=("node", s.positions, {"units": "m", "long_name": "axial position"}),
                  kept=("node", np.isin(np.arange(s.nodes), s.kept)), dof=list(s.dofs),
                  unit=("dof", [units[d] for d in s.dofs]))
    return xr.DataArray(out, dims=dims, coords=coords, name=f"{s.name} displacements", attrs={
        "shaft": s.name, "kind": kind, "reduced": int(s.reduced),
        "units": ", ".join(f"{d} {units[d]}" for d in s.dofs),
        "long_name": f"displacement of every node of beam shaft {s.name}"})


__all__ = ["DISPLACEMENT_UNITS", "SHAPE_UNITS", "ShaftExpansion", "held_dofs", "lateral_modal_dofs", "shaft_expansions", "shaft_displacements"]
