"""The result of a simulation: times, states, derived observables."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import numpy as np

from .._core import __version__
from .._html import block, number, table
from .._rules import closest
from ..errors import ParameterError
from ..model import DIMENSIONLESS, compiled, facts
from ..rotor.expansion import shaft_expansions
from ..system import System


@dataclass(frozen=True, eq=False)
class Trajectory:
    """A simulated trajectory.

    Attributes
    ----------
    t : (n,) array of times (s; dimensionless time for the SDOF model).
    x : (n, dim) array of states, columns named by `state_names`.
    params : the parameter set that produced it.
    method : the integrator used.
    stats : step, RHS-evaluation and contact-event counts of the recorded run.
    """

    t: np.ndarray
    x: np.ndarray
    params: Any
    method: str
    stats: dict = field(default_factory=dict)
    state_names: tuple[str, ...] = ()
    observable_names: tuple[str, ...] = ()

    def __len__(self) -> int:
        return len(self.t)

    @cached_property
    def _observables(self) -> np.ndarray:
        return compiled(self.params).observe(np.ascontiguousarray(self.t), np.ascontiguousarray(self.x))

    def __getitem__(self, name: str) -> np.ndarray:
        """A state component (`"y1"`, `"dth1"`) or an observable (`"delta"`, `"mesh_force"`); on a
        train with a reduced beam shaft also a DOF of any of its nodes or its rate (`"s1.node5.y"`,
        `"s1.node5.dy"`: a condensed node's, or a kept node's condensed tilt), from the shaft's
        expansion (`geardyn.rotor.shaft_displacements`; docs/model.md, "Reduction of beam shafts")."""
        if name in self.state_names:
            return self.x[:, self.state_names.index(name)]
        if name in self.observable_names:
            return self._observables[:, self.observable_names.index(name)]
        expanded = self._node_dof(name)
        if expanded is not None:
            return expanded
        names = self.state_names + self.observable_names
        hint = closest(name, names)
        raise ParameterError(
            f"unknown quantity '{name}'" + (f" (did you mean '{hint}'?)" if hint else "") + f"; allowed: {', '.join(names)}"
        )

    def _node_dof(self, name: str) -> np.ndarray | None:
        """`NAME.nodeK.q` or its rate `NAME.nodeK.dq` of a reduced beam shaft of the trajectory's
        train that is not a state: the row of the shaft's `T` times the block's states (or rates);
        None where `name` is no such DOF."""
        head, _, q = name.rpartition(".")
        shaft, _, node = head.rpartition(".")
        if not (isinstance(self.params, System) and node.startswith("node") and node[4:].isdigit()):
            return None
        e = shaft_expansions(self.params).get(shaft)
        rate = q.startswith("d") and q[1:] in (e.dofs if e else ())
        q = q[1:] if rate else q
        k = int(node[4:])
        if e is None or q not in e.dofs or k >= e.nodes:
            return None
        block = [f"{b.rpartition('.')[0]}.d{b.rpartition('.')[2]}" for b in e.block] if rate else list(e.block)
        if any(b not in self.state_names for b in block):
            return None
        cols = self.x[:, [self.state_names.index(b) for b in block]]
        return cols @ e.T[len(e.dofs) * k + e.dofs.index(q)]

    @property
    def names(self) -> tuple[str, ...]:
        return self.state_names + self.observable_names

    def per_mesh(self, name: str) -> np.ndarray:
        """An observable of every mesh: (n,) for a model with one mesh (`"delta"`), (n, meshes)
        for a gear train (its columns `"delta[0]"`, `"delta[1]"`, ... in mesh order)."""
        if name in self.observable_names:
            return self[name]
        cols = [n for n in self.observable_names if n.startswith(name + "[") and n.endswith("]")]
        if not cols:
            return self[name]  # the error naming the known quantities
        return np.column_stack([self[c] for c in cols])

    def element_forces(self, bearing: int = 0) -> tuple[np.ndarray, np.ndarray]:
        """The rolling elements of the train's rolling bearing `bearing[i]` (`bearing`: its index
        among the `[[bearing]]` tables) at every output: their angles `theta_j` (rad, from x in
        the sense of the body's rotation; the cage turns them) and their contact forces `F_j`
        (N), two arrays (n, Z): the load zone over time (docs/model.md, "Rolling-element
        bearings"). A ParameterError for a model without rolling bearings or an index that is no
        rolling bearing."""
        if not isinstance(bearing, (int, np.integer)) or isinstance(bearing, bool) or bearing < 0:
            raise ParameterError(f"invalid argument 'bearing' = {bearing!r}: allowed the index (>= 0) of a rolling "
                                 "bearing among the train's [[bearing]] tables")
        return compiled(self.params).rolling_element_forces(int(bearing), np.ascontiguousarray(self.t),
                                                            np.ascontiguousarray(self.x))

    @property
    def delta(self) -> np.ndarray:
        """Dynamic transmission error along the line of action (m): (n,), or (n, meshes) for a gear train."""
        return self.per_mesh("delta")

    @property
    def mesh_force(self) -> np.ndarray:
        """Dynamic mesh force F_m (N): (n,), or (n, meshes) for a gear train."""
        return self.per_mesh("mesh_force")

    @property
    def stiffness(self) -> np.ndarray:
        """Mesh stiffness k(t) at the output times (N/m): (n,), or (n, meshes) for a gear train."""
        return self.per_mesh("stiffness")

    @property
    def final_state(self) -> np.ndarray:
        return self.x[-1].copy()

    def _repr_html_(self) -> str:
        """The run in a notebook: its span, samples and counts, and the range of the mesh
        observables (transmission error, mesh force), with units."""
        f = facts(self.params)
        tu = "" if f.time_unit == DIMENSIONLESS else f.time_unit
        rows = [("time", f"{number(float(self.t[0]))} ... {number(float(self.t[-1]))}" if len(self.t) else "-", tu),
                ("samples", str(len(self.t)), ""),
                ("states", str(len(self.state_names)), "")]
        rows += [(k.replace("_", " "), str(int(v)), "") for k, v in self.stats.items()]
        head = table(("", "value", "unit"), rows)
        shown = [n for n in self.observable_names if n.split("[")[0] in ("delta", "mesh_force")][:12]
        obs = []
        if len(self.t):
            for n in shown:
                v = self[n]
                unit = f.unit(n) or ""
                obs.append((n, number(float(v.min()), 4), number(float(v.mean()), 4), number(float(v.max()), 4),
                            "" if unit == DIMENSIONLESS else unit))
        parts = [head] + ([table(("observable", "min", "mean", "max", "unit"), obs)] if obs else [])
        return block(f"Trajectory: {f.display_name}, {self.method}", *parts)

    def to_xarray(self):
        """An `xarray.Dataset` with every state and observable over `time`."""
        import xarray as xr  # heavy: imported on first use

        data = {n: ("time", self.x[:, i]) for i, n in enumerate(self.state_names)}
        obs = self._observables
        data.update({n: ("time", obs[:, i]) for i, n in enumerate(self.observable_names)})
        ds = xr.Dataset(data, coords={"time": self.t})
        f = facts(self.params)
        ds["time"].attrs["units"] = f.time_unit
        for n, u in f.states + f.observables:
            if n in ds and u != DIMENSIONLESS:
                ds[n].attrs["units"] = u
        ds.attrs.update(
            {
                "geardyn_version": __version__,
                "model": self.params.model,
                "method": self.method,
                "params_toml": self.params.to_toml(),
                **{f"stats_{k}": int(v) for k, v in self.stats.items()},
            }
        )
        return ds

