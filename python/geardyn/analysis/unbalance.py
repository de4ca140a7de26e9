"""The steady unbalance response of a gear train against speed (docs/analysis.md, "Unbalance
response").

At each reference speed `W` (rad/s) the train is linearised as `geardyn.modes` does
(`compiled(system).linearization()`: every mesh in contact at its mean stiffness, the
bearings', shafts' and meshes' damping `C`, the gyroscopic matrix `G`, the carrier-rotation
terms `Kc`, `N`), each at the speed: every nominal speed of a train is a fixed multiple of the
reference speed, so with `s = W / W_nom`

    G(W) = s G_nom,   Kc(W) = s^2 Kc_nom,   N(W) = s N_nom

exactly (a beam shaft's and a disc's gyroscopic term is `J w`, the carrier terms `2 m Omega`,
`m Omega^2`, `c Omega`); a bearing with a speed table has coefficients that are not
polynomial in the speed, so a train with one is linearised again at every speed.

A body's eccentricity `rho` excites as an unbalance `me = m rho` at `rho_phase` (named
`BODY.rho`): on a beam node that is its force exactly; on a lumped lateral body it is the
leading term of its exact eccentric inertia (the mean `m rho^2` on the rotation is in the
linearised mass), and a gear's `rho` also moves its mesh point, an excitation of the mesh that
this response leaves out.

An unbalance `me` (kg m) at phase `p` on a body of nominal speed `r W` (`r` its speed ratio)
is the force `me (rW)^2 (cos(rW t + p), sin(rW t + p))` on the body's `x, y`
(docs/model.md, "Unbalance"): a harmonic of frequency `Omega = r W`, complex amplitude
`F_x = me Omega^2 e^{ip}`, `F_y = -i s me Omega^2 e^{ip}` (`f(t) = Re(F e^{i Omega t})`; `s` the
body's sense, +1 but for a clockwise body of `[speed] senses = "physical"`, whose unbalance is at
`-(r W t + p)`). The
unbalances of one speed ratio excite together; those of bodies at other speeds excite at
their own frequency, and the response is the sum of one harmonic per excitation frequency,
each the solution of

    (K - s^2 Kc + s N - Omega^2 M + i Omega (C + s G)) X = F.

A point's orbit at one frequency, `x + i y = f e^{i Omega t} + b e^{-i Omega t}`, has the
forward radius `|f| = |X_x + i s X_y| / 2`, the backward radius `|b| = |X_x - i s X_y| / 2` (forward:
turning with the point's own spin), the
major semi-axis `|f| + |b|` and the minor `| |f| - |b| |`. With several frequencies the
orbit is no ellipse: `major` is then the sum of the frequencies' major semi-axes (the
largest displacement the harmonics can add up to). The peaks of the response are the
critical speeds the unbalances excite (refined between the grid's speeds).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Any, Mapping, Sequence

import numpy as np

from .._html import block, paragraph, table
from ..errors import GeardynError, ParameterError
from ..model import compiled
from ..system import System
from ..system.node_rule import NodeRule
from ..system.unbalance_record import unbalance_names, unbalance_target
from .modes import point_senses

#: Most speeds of one response (each a complex linear solve per excitation frequency).
MAX_SPEEDS = 100_001

#: The largest dynamic amplification of a solve (response x the dynamic stiffness's size / force)
#: taken as a result: beyond it the terms cancel to round-off (1e-4 / eps).
MAX_AMPLIFICATION = 1e12

#: A peak is refined to this fraction of its speed.
PEAK_RTOL = 1e-9


@dataclass(frozen=True)
class UnbalanceResponse:
    """The steady unbalance response of a train over reference speeds (see the module).

    Attributes
    ----------
    speeds_rpm : (S,) the reference speeds (r/min)
    reference : the reference body's name
    dofs : (n,) the DOF labels (`NAME.x`, `NAME.y`, `NAME.th`, ...)
    orders : (E,) each excitation frequency as a multiple of the reference speed (the
        unbalanced bodies' speed ratios)
    excitations : (E,) the names of the unbalances of each excitation frequency
    amplitudes : (S, E, n) complex amplitudes `X` (m or rad): `q(t) = sum_e Re(X e^{i Omega_e t})`
    points : the lateral points (bodies and beam nodes with `x`, `y`), in DOF order
    senses : each body's sense of rotation (body name -> +1 counter-clockwise seen from +z, -1
        clockwise; `[speed] senses`): `orbit`'s forward turns with the point's own spin
    peaks_rpm, peak_amplitudes, peak_points : the critical speeds found from the response (r/min),
        the major semi-axis there (m) and the point it is largest at
    """

    speeds_rpm: np.ndarray
    reference: str
    dofs: tuple[str, ...]
    orders: np.ndarray
    excitations: tuple[tuple[str, ...], ...]
    amplitudes: np.ndarray
    points: tuple[str, ...]
    peaks_rpm: np.ndarray
    peak_amplitudes: np.ndarray
    peak_points: tuple[str, ...]
    senses: Mapping[str, float] | None = None

    def _xy(self, point: str) -> tuple[int, int]:
        if point not in self.points:
            raise ParameterError(f"invalid point {point!r}: allowed a body or beam node with x, y DOFs "
                                 f"({', '.join(self.points)})")
        return self.dofs.index(f"{point}.x"), self.dofs.index(f"{point}.y")

    def orbit(self, point: str) -> dict[str, np.ndarray]:
        """The orbit of `point` per speed and excitation frequency, (S, E) arrays (m): `forward`
        and `backward` radii (turning with the point's own spin and against it: a clockwise body's,
        `[speed] senses = "physical"`, forward is clockwise), `major` and `minor` semi-axes."""
        ix, iy = self._xy(point)
        x, y = self.amplitudes[:, :, ix], point_senses(self, [point])[0] * self.amplitudes[:, :, iy]
        fwd, bwd = 0.5 * np.abs(x + 1j * y), 0.5 * np.abs(x - 1j * y)
        return {"forward": fwd, "backward": bwd, "major": fwd + bwd, "minor": np.abs(fwd - bwd)}

    def major(self, point: str) -> np.ndarray:
        """The largest displacement of `point` per speed (m): the major semi-axis of its orbit,
        summed over the excitation frequencies (exact with one frequency)."""
        return self.orbit(point)["major"].sum(axis=1)

    def amplitude(self, dof: str) -> np.ndarray:
        """The amplitude of one DOF per speed (m or rad), summed over the excitation frequencies."""
        if dof not in self.dofs:
            raise ParameterError(f"invalid DOF {dof!r}: allowed one of the train's DOFs ({', '.join(self.dofs[:6])}"
                                 f"{', ...' if len(self.dofs) > 6 else ''})")
        return np.abs(self.amplitudes[:, :, self.dofs.index(dof)]).sum(axis=1)

    def table(self) -> str:
        """The critical speeds found from the response and each point's largest amplitude."""
        lo, hi = float(self.speeds_rpm[0]), float(self.speeds_rpm[-1])
        ex = "; ".join(f"{r:g}x: {', '.join(n)}" for r, n in zip(self.orders, self.excitations))
        lines = [f"unbalance response over {lo:g} to {hi:g} r/min of {self.reference} ({self.speeds_rpm.size} "
                 f"speeds); excitations (order of the reference speed: unbalances) {ex}"]
        if self.peaks_rpm.size:
            lines.append(f"{'critical speed (r/min)':>24} {'excitation (Hz)':>16} {'major semi-axis (m)':>20}  point")
            for rpm, a, p in zip(self.peaks_rpm, self.peak_amplitudes, self.peak_points):
                f = ", ".join(f"{r * rpm / 60.0:.6g}" for r in self.orders)
                lines.append(f"{rpm:24.6g} {f:>16} {a:20.4e}  {p}")
        else:
            lines.append("no peak inside the speed range (the response rises or falls throughout)")
        lines.append(f"{'point':>24} {'largest major semi-axis (m)':>28} {'at (r/min)':>12}")
        for p in self.points:
            m = self.major(p)
            k = int(np.argmax(m))
            lines.append(f"{p:>24} {m[k]:28.4e} {self.speeds_rpm[k]:12.6g}")
        return "\n".join(lines)

    def __str__(self) -> str:
        return self.table()

    def _repr_html_(self) -> str:
        rows = [(f"{rpm:.6g}", f"{a:.4e}", p) for rpm, a, p in zip(self.peaks_rpm, self.peak_amplitudes,
                                                                     self.peak_points)]
        return block("unbalance response",
                     paragraph(f"speed of {self.reference}: {self.speeds_rpm[0]:g} to {self.speeds_rpm[-1]:g} r/min"),
                     table(("critical speed (r/min)", "major semi-axis (m)", "point"), rows))

    def to_dataset(self):
        """The response as an xarray Dataset: the amplitude and phase of every DOF per speed and
        excitation, each point's forward and backward radii and semi-axes; units in `attrs`."""
        import xarray as xr  # heavy: imported on first use

        units = ["rad" if d.rsplit(".", 1)[-1] in ("th", "rx", "ry") else "m" for d in self.dofs]
        coords = {
            "speed": ("speed", self.speeds_rpm, {"units": "r/min", "long_name": f"speed of {self.reference}"}),
            "excitation": ("excitation", self.orders, {"units": "1", "long_name": "excitation frequency / "
                                                                                   "reference speed"}),
            "dof": ("dof", list(self.dofs), {"units": "1", "long_name": "degree of freedom"}),
            "dof_units": ("dof", units, {"units": "1", "long_name": "unit of the DOF's amplitude"}),
            "point": ("point", list(self.points), {"units": "1", "long_name": "body or beam node"}),
        }
        amp = np.abs(self.amplitudes)
        ds = xr.Dataset(coords=coords)
        ds["amplitude"] = (("speed", "excitation", "dof"), amp,
                           {"units": "m or rad (dof_units)", "long_name": "amplitude of the DOF"})
        ds["phase"] = (("speed", "excitation", "dof"), np.angle(self.amplitudes),
                       {"units": "rad", "long_name": "phase of the DOF (q = amplitude cos(Omega t + phase))"})
        orbits = [self.orbit(p) for p in self.points]
        for key, what in (("forward", "forward whirl radius"), ("backward", "backward whirl radius"),
                          ("major", "major semi-axis of the orbit"), ("minor", "minor semi-axis of the orbit")):
            ds[key] = (("speed", "excitation", "point"), np.stack([o[key] for o in orbits], axis=-1),
                       {"units": "m", "long_name": what})
        ds.attrs.update(title="steady unbalance response", reference=self.reference,
                        excitations="; ".join(", ".join(n) for n in self.excitations),
                        peaks_rpm=np.asarray(self.peaks_rpm, dtype=float), peak_points=", ".join(self.peak_points))
        return ds


def _speeds(speeds_rpm: Any) -> np.ndarray:
    s = np.atleast_1d(np.asarray(speeds_rpm, dtype=float)) if not isinstance(speeds_rpm, str) else None
    if s is None or s.ndim != 1 or s.size < 2 or s.size > MAX_SPEEDS or not np.all(np.isfinite(s)) \
            or np.any(s < 0) or np.any(np.diff(s) <= 0):
        shown = speeds_rpm if isinstance(speeds_rpm, str) else (f"{s.size} values" if s is not None else "?")
        raise ParameterError(f"invalid speeds_rpm = {shown!s:.80}: allowed 2 to {MAX_SPEEDS} ascending finite "
                             "speeds >= 0 (r/min)")
    return s


class _Train:
    """The linearised train and its unbalances' forces, solved at any reference speed."""

    def __init__(self, system: System):

        if not isinstance(system, System):
            raise ParameterError(f"invalid system {type(system).__name__}: allowed a gear train "
                                 "(geardyn.load_system(path)) with [[unbalance]] elements")
        d = system.to_dict()
        eccentric = [b for b in d["body"] if b["rho"] and (b["lateral"] or b["at"] is not None)]
        if not d.get("unbalance") and not eccentric:
            raise ParameterError("the train has no unbalance: allowed a train with at least one [[unbalance]] "
                                 "(at = a beam node SHAFT.nodeK or a lateral body, me = mass x radius in kg m) or a "
                                 "lateral body with an eccentricity rho")
        self.system = system
        self.nominal = system.speed_rpm
        self.retabled = any(e.get("speed_table") for e in d["bearing"])
        lin = compiled(system).linearization()
        self.dofs = tuple(lin["labels"])
        at = {_node_name(b["at"]): b["name"] for b in d["body"] if b["at"] is not None}
        self.reference = at.get(lin["reference"], lin["reference"])
        self._set(lin)
        ratios = dict(lin["speed_ratios"])
        #: each body's sense of rotation (+1 counter-clockwise seen from +z, -1 clockwise; `[speed] senses`)
        self.senses = dict(lin.get("senses", ()))
        names = unbalance_names(d)
        # each unbalance and each eccentric body (its m rho at rho_phase): (name, body, me e^{ip})
        sources = [(names[i], unbalance_target(d, f"unbalance[{i}].at", e["at"]),
                    e["me"] * np.exp(1j * math.radians(e["phase_deg"]))) for i, e in enumerate(d.get("unbalance") or ())]
        sources += [(f"{b['name']}.rho", _node_name(b["at"]) if b["at"] is not None else b["name"],
                     b["mass"] * b["rho"] * np.exp(1j * b["rho_phase"])) for b in eccentric]
        groups: dict[float, list[tuple[str, int, int, complex]]] = {}
        for name, body, me in sources:
            ix, iy = self.dofs.index(f"{body}.x"), self.dofs.index(f"{body}.y")
            # a clockwise body's unbalance at -(Omega t + p): F_y = +i me Omega^2 e^{ip}
            groups.setdefault(float(ratios[body]), []).append((name, ix, iy, me, float(self.senses.get(body, 1.0))))
        self.orders = np.array(sorted(groups))
        self.excitations = tuple(tuple(u[0] for u in groups[r]) for r in self.orders)
        n = len(self.dofs)
        # each excitation frequency's force per Omega^2
        self.unit_forces = np.zeros((self.orders.size, n), dtype=complex)
        for k, r in enumerate(self.orders):
            for _, ix, iy, me, sense in groups[r]:
                self.unit_forces[k, ix] += me
                self.unit_forces[k, iy] += -1j * sense * me
        self.points = tuple(dict.fromkeys(lab[:-2] for lab in self.dofs
                                          if lab.endswith(".x") and f"{lab[:-2]}.y" in self.dofs))

    def _set(self, lin: dict) -> None:
        n = len(self.dofs)
        zero = np.zeros((n, n))
        self.M, self.K, self.C = (np.asarray(lin[k], dtype=float) for k in ("M", "K", "C"))
        self.G, self.Kc, self.N = (np.asarray(lin.get(k, zero), dtype=float)
                                   for k in ("gyroscopic", "centripetal", "circulatory"))

    def _at(self, rpm: float) -> None:
        """A train with speed tables linearised again at `rpm` (its nominal matrices are then those at `rpm`)."""

        if self.retabled and rpm > 0:
            self._set(compiled(self.system.replace({"speed.rpm": float(rpm)})).linearization())
            self.nominal = float(rpm)

    def solve(self, rpm: float) -> np.ndarray:
        """The complex amplitudes (E, n) at the reference speed `rpm`."""
        import scipy.linalg  # heavy: imported on first use

        out = np.zeros((self.orders.size, len(self.dofs)), dtype=complex)
        if rpm == 0.0:
            return out
        self._at(rpm)
        s = rpm / self.nominal
        w = 2.0 * math.pi * rpm / 60.0
        base = self.K - s * s * self.Kc + s * self.N
        for k, r in enumerate(self.orders):
            om = r * w
            z = base - om * om * self.M + 1j * om * (self.C + s * self.G)
            try:
                with warnings.catch_warnings():
                    # scipy's estimate of the reciprocal condition below the round-off: singular
                    warnings.simplefilter("error", scipy.linalg.LinAlgWarning)
                    x = scipy.linalg.solve(z, om * om * self.unit_forces[k])
            except (np.linalg.LinAlgError, scipy.linalg.LinAlgWarning):
                x = np.full(len(self.dofs), np.nan)
            f = om * om * self.unit_forces[k]
            scale = (np.max(np.abs(base)) + om * om * np.max(np.abs(self.M))
                     + om * np.max(np.abs(self.C + s * self.G), initial=0.0))
            # the response over the force, against the size of the terms that cancel in z: beyond
            # MAX_AMPLIFICATION the solve is round-off (an undamped resonance on the grid speed)
            if np.all(np.isfinite(x)) and np.max(np.abs(x)) * scale > MAX_AMPLIFICATION * np.max(np.abs(f)):
                x[:] = np.nan
            if not np.all(np.isfinite(x)):
                raise GeardynError(f"unbalance response failed at {rpm:g} r/min (excitation {r:g}x, {om / (2 * math.pi):.6g} "
                                   "Hz): the dynamic stiffness is singular there (an undamped natural frequency; give "
                                   "the train damping, or other speeds)")
            out[k] = x
        return out


def _node_name(v: str) -> str:

    m = NodeRule.pattern.match(v)
    return f"{m.group(1)}.node{int(m.group(2))}"


def _envelope(t: _Train, amps: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The largest major semi-axis over the points per speed, and the point index it is at."""
    rows = []
    for p in t.points:
        ix, iy = t.dofs.index(f"{p}.x"), t.dofs.index(f"{p}.y")
        x, y = amps[..., ix], amps[..., iy]
        rows.append((0.5 * np.abs(x + 1j * y) + 0.5 * np.abs(x - 1j * y)).sum(axis=-1))
    rows = np.array(rows)
    return rows.max(axis=0), rows.argmax(axis=0)


def _peaks(t: _Train, speeds: np.ndarray, amps: np.ndarray) -> tuple[np.ndarray, np.ndarray, tuple[str, ...]]:
    """The interior local maxima of the envelope, each refined by a bounded search between the
    grid's neighbours of the maximum."""
    from scipy.optimize import minimize_scalar  # heavy: imported on first use

    env, _ = _envelope(t, amps)
    out_rpm, out_amp, out_pt = [], [], []
    for k in range(1, speeds.size - 1):
        if not (env[k] > env[k - 1] and env[k] >= env[k + 1]):
            continue
        lo, hi = speeds[k - 1], speeds[k + 1]

        def minus(rpm: float) -> float:
            return -float(_envelope(t, t.solve(float(rpm))[None])[0][0])

        r = minimize_scalar(minus, bounds=(lo, hi), method="bounded",
                            options={"xatol": PEAK_RTOL * speeds[k]})
        rpm = float(r.x) if -r.fun >= env[k] else float(speeds[k])
        a, i = _envelope(t, t.solve(rpm)[None])
        out_rpm.append(rpm)
        out_amp.append(float(a[0]))
        out_pt.append(t.points[int(i[0])])
    return np.array(out_rpm), np.array(out_amp), tuple(out_pt)


def unbalance_response(system: System, speeds_rpm: Sequence[float] | np.ndarray) -> UnbalanceResponse:
    """The steady response of `system` to its `[[unbalance]]` elements at each reference speed
    of `speeds_rpm` (r/min, ascending, >= 0): see the module documentation. A train without
    unbalance, bad speeds: a ParameterError; a singular dynamic stiffness (an undamped
    resonance on a grid speed): a GeardynError naming the speed."""
    t = _Train(system)
    speeds = _speeds(speeds_rpm)
    amps = np.stack([t.solve(float(rpm)) for rpm in speeds])
    peaks_rpm, peak_amp, peak_pts = _peaks(t, speeds, amps)
    for a in (speeds, amps, peaks_rpm, peak_amp, t.orders):
        a.setflags(write=False)
    return UnbalanceResponse(speeds_rpm=speeds, reference=t.reference, dofs=t.dofs, orders=t.orders,
                             excitations=t.excitations, amplitudes=amps, points=t.points, peaks_rpm=peaks_rpm,
                             peak_amplitudes=peak_amp, peak_points=peak_pts, senses=t.senses)


def default_speeds(system: System, n: int = 401) -> np.ndarray:
    """The speeds the CLI uses without --speeds: `n` speeds from 0 to 1.5 x the larger of the
    operating speed and the lowest critical speed the unbalances can excite (the lowest
    undamped natural frequency at the operating speed whose mode moves an unbalanced point,
    over the highest excitation order). A 15 r/min wind rotor with a first mode at 0.4 Hz
    (24 r/min at 1x) gets 0 to 36 r/min; a 3000 r/min gearbox whose first lateral mode is at
    800 Hz gets 0 to 72000 r/min."""
    import scipy.linalg  # heavy: imported on first use

    t = _Train(system)
    rpm = t.nominal
    lam, phi = scipy.linalg.eigh(t.K, t.M)
    top = float(np.max(np.abs(lam))) if lam.size else 0.0
    cols = np.flatnonzero(t.unit_forces.sum(axis=0) != 0)
    moved = np.max(np.abs(phi[cols]) ** 2, axis=0) if cols.size else np.zeros(lam.size)
    elastic = (lam > 1e-9 * top) & (moved > 1e-6 * np.max(moved, initial=0.0))
    first = float(np.sqrt(lam[elastic].min())) / (2 * math.pi) if np.any(elastic) else 0.0
    critical = 60.0 * first / float(t.orders.max())
    hi = 1.5 * max(rpm, critical)
    return np.linspace(0.0, hi, n)


__all__ = ["UnbalanceResponse", "unbalance_response", "default_speeds"]
