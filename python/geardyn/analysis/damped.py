"""The damped, non-conservative eigenvalues of a gear train's linearization: the whirl
frequencies and growth rates with the bearings' damping and cross-coupled (circulatory)
stiffness, which the undamped modes (`geardyn.modes`) leave out or refuse.

At the operating point (every mesh in contact at its mean stiffness, the nominal speeds;
`compiled(system).linearization()`), the free motion obeys

    M q'' + (C + G) q' + (K - Kc + N) q = 0

(`K` with each bearing's stiffness `[[kx, kxy], [kyx, ky]]`, not symmetric where
`kxy != kyx`; `C` with its damping; `G` the gyroscopic and `Kc`, `N` the carrier-rotation
terms). `damped_modes` solves the state-space eigenproblem of these equations as a
standard one (`scipy.linalg.eig`), `M = L L^T` factored:

    [[0, I], [-L^-1 K' L^-T, -L^-1 (C + G) L^-T]] z = lambda z,

and reports the oscillating eigenvalues (Im lambda > 0): the damped frequency
`Im lambda / (2 pi)` (Hz) and the growth rate `Re lambda` (1/s; > 0: the motion grows, the
operating point is unstable, e.g. a cross-coupled stiffness above its damping's
`kxy > c w` on a Jeffcott rotor; a growth rate within `NEUTRAL_RTOL` of the largest |lambda|
is an undamped mode's round-off, neutral). Eigenvalues with |lambda| below `RIGID_RTOL` of the
largest are the rigid rotation, left out.

Each mode carries the displacement part `phi` of its eigenvector (`q(t) = Re(phi e^(lambda t))`),
normalised `phi^H M phi = 1` and turned so that the first DOF whose kinetic share
`Re(conj(phi_k) (M phi)_k)` is at least half the largest is real and positive (the rule of
`geardyn.modes`' complex shapes). Its whirl is the undamped modes' rule: the orbit of a body or
beam node with lateral amplitudes X (of `x`) and Y (of `y`) is, in `x + i y`, the sum of a
circle turning forward, `(X + i Y) / 2 e^(i w t)`, and one turning backward,
`conj(X - i Y) / 2 e^(-i w t)` (radii `|X + i Y| / 2` and `|X - i Y| / 2`); the whirl ratio

    r = (|X + i Y|^2 - |X - i Y|^2) / (|X + i Y|^2 + |X - i Y|^2) = -2 Im(conj(X) Y) / (|X|^2 + |Y|^2)

is +1 for a circle from +x towards +y (counter-clockwise seen from +z: with the spin, every
shaft of a train turning the positive way of its `th`), -1 against it, 0 for a line. A mode's
whirl is named at the body or node of largest `|X|^2 + |Y|^2` (forward above `WHIRL_TOL`,
backward below `-WHIRL_TOL`, planar between; '' for a mode whose lateral DOFs hold less than
half its kinetic energy), exactly as `geardyn.modes` names it, so that without damping and
cross-coupling the two agree. The sense can change along a shaft: `DampedModes.mixed` marks
the modes in which some body or node of amplitude at least `MIXED_AMPLITUDE` of the largest
whirls the other way (`point_whirl_ratios` gives every one), and along a beam shaft the sense
changes where the ratio crosses 0 between two nodes (linear in the axial position between
them: `whirl_changes`; every node of the shaft, a reduced shaft's condensed nodes expanded from
the kept ones and its modal coordinates, `shaft_whirl`). Strain-energy shares are `Re(phi^H K_e phi) / Re(phi^H K phi)` (the
symmetric part of a cross-coupled bearing stores the energy; its skew part does none).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from typing import Any, Mapping

import numpy as np

from ..errors import GeardynError, ParameterError
from ..model import compiled
from ..rotor.expansion import lateral_modal_dofs, shaft_expansions
from .modes import _BEAM_NODE, _SHAPE_UNITS, UNDRIVEN_WHIRL, WHIRL_TOL, _fix_phases, _lateral, _stage_element_bodies, _ties, \
    _whirl_ratios, point_senses

#: |lambda| at or below this fraction of the largest is a rigid-body eigenvalue (left out).
RIGID_RTOL = 1e-7
#: A growth rate within NEUTRAL_RTOL of the largest |lambda| of 0 is neutral, not growth: the
#: eigensolver's round-off in Re lambda of an undamped mode, measured 4e-17 of the largest |lambda|
#: on a beam rotor's undamped torsion (+8e-12 1/s at |lambda| = 2.0e5 1/s), whose sign means nothing.
NEUTRAL_RTOL = 1e-12
#: A body or node takes part in the whirl sense of a mode (`DampedModes.mixed`) when its lateral
#: amplitude sqrt(|X|^2 + |Y|^2) is at least this fraction of the mode's largest: a node nearly
#: at rest (a stiff support) has an orbit of round-off, whose sense means nothing.
MIXED_AMPLITUDE = 1e-2


@dataclass(frozen=True)
class DampedModes:
    """The oscillating modes of the damped linearization, lowest damped frequency first:
    `eigenvalues` (1/s, Im > 0), `frequency_hz` (Im / 2 pi), `growth_rate` (Re, 1/s),
    `damping_ratio` (-Re / |lambda|); `non_oscillating` the number of real ones left out.

    With the shapes (`damped_modes` gives them): `shapes` (n_dof, n) complex, the displacement
    part of each eigenvector, `phi^H M phi = 1`, phase fixed (the module notes), rows labelled
    by `dofs` (m/kg^0.5 for x, y; rad/(kg m^2)^0.5 for th, rx, ry); `kinetic_shares` (n, n_dof)
    `Re(conj(phi_k) (M phi)_k)`, each row summing to 1; `energy_shares` (n, n_elements) each
    element's strain-energy share, `elements` and `element_bodies` as `geardyn.modes` names
    them; `whirl_ratios`, `whirl`, `mixed`, `point_whirl_ratios` and `whirl_changes` from the
    orbits (the module notes)."""

    eigenvalues: np.ndarray
    frequency_hz: np.ndarray
    growth_rate: np.ndarray
    damping_ratio: np.ndarray
    non_oscillating: int
    shapes: np.ndarray | None = field(default=None, repr=False)
    dofs: tuple[str, ...] = ()
    kinetic_shares: np.ndarray | None = field(default=None, repr=False)
    elements: tuple[str, ...] = ()
    element_bodies: tuple[str, ...] = ()
    energy_shares: np.ndarray | None = field(default=None, repr=False)
    reference: str = ""
    reference_rpm: float = float("nan")
    #: each beam shaft's node positions along its axis (m, node 0 at 0), by shaft name
    beam_positions: Mapping[str, np.ndarray] | None = field(default=None, repr=False, compare=False)
    #: each beam shaft's expansion to every node (`geardyn.rotor.expansion.ShaftExpansion`), by name:
    #: a reduced shaft's condensed nodes in `shaft_whirl` and `whirl_changes`
    expansions: Mapping[str, Any] | None = field(default=None, repr=False, compare=False)
    #: a reduced beam shaft's modal coordinates that count as lateral (`geardyn.modes`' rule)
    lateral_dofs: tuple[str, ...] = ()
    #: each body's sense of rotation (body name -> +1 or -1, `geardyn.modes`' `senses`): the
    #: whirl is read relative to it
    senses: Mapping[str, float] | None = None

    @property
    def growing(self) -> np.ndarray:
        """Which modes grow: growth rate above `NEUTRAL_RTOL` of the largest |lambda| (round-off
        of a neutral mode is not growth)."""
        return self.growth_rate > _neutral(self.eigenvalues)

    @property
    def stable(self) -> bool:
        """True when no oscillating mode grows (`growing`: every growth rate at most round-off above 0)."""
        return not bool(np.any(self.growing))

    def __len__(self) -> int:
        return int(self.frequency_hz.size)

    @property
    def rigid(self) -> np.ndarray:
        """No damped mode is a rigid-body one (those are left out): all False."""
        return np.zeros(len(self), dtype=bool)

    def _need_shapes(self, what: str) -> None:
        if self.shapes is None:
            raise ParameterError(f"{what} needs the damped modes' shapes: damped_modes(system) gives them")

    @functools.cached_property
    def whirl_ratios(self) -> np.ndarray:
        """Each mode's whirl ratio at its body or node of largest lateral amplitude (+1 a forward
        circle, -1 a backward one, 0 a line; 0 for a mode that is not lateral): `geardyn.modes`'
        rule (the module notes)."""
        self._need_shapes("the whirl")
        return _whirl_ratios(self)

    @functools.cached_property
    def whirl(self) -> np.ndarray:
        """Each mode's whirl: 'forward', 'backward' or 'planar' for a lateral mode, '' for the others."""
        r = self.whirl_ratios
        out = np.where(r > WHIRL_TOL, "forward", np.where(r < -WHIRL_TOL, "backward", "planar"))
        out = np.where(_lateral(self), out, "")
        out.setflags(write=False)
        return out

    @functools.cached_property
    def _points(self) -> tuple[tuple[str, ...], np.ndarray, np.ndarray]:
        """The bodies and nodes with `x` and `y` (names), and per mode the whirl ratio and the
        amplitude sqrt(|X|^2 + |Y|^2) / its largest over them (n_modes x n_points each)."""
        self._need_shapes("the whirl")
        where = {d: k for k, d in enumerate(self.dofs)}
        pairs = [(d[:-2], k, where[d[:-2] + ".y"]) for k, d in enumerate(self.dofs)
                 if d.endswith(".x") and d[:-2] + ".y" in where]
        n = len(self)
        if not pairs:
            return (), np.zeros((n, 0)), np.zeros((n, 0))
        names, ix, iy = zip(*pairs)
        X, Y = self.shapes[list(ix)], point_senses(self, names)[:, None] * self.shapes[list(iy)]
        amp2 = np.abs(X) ** 2 + np.abs(Y) ** 2
        ratio = np.where(amp2 > 0, -2.0 * np.imag(np.conj(X) * Y) / np.where(amp2 > 0, amp2, 1.0), 0.0)
        top = np.max(amp2, axis=0)
        amp = np.sqrt(amp2 / np.where(top > 0, top, 1.0))
        for a in (ratio, amp):
            a.setflags(write=False)
        return tuple(names), ratio.T, amp.T

    @property
    def points(self) -> tuple[str, ...]:
        """The bodies and beam nodes with lateral DOFs (`x`, `y`), the columns of `point_whirl_ratios`."""
        return self._points[0]

    @property
    def point_whirl_ratios(self) -> np.ndarray:
        """(n_modes, n_points) the whirl ratio of every mode at every body or node of `points`."""
        return self._points[1]

    @property
    def point_amplitudes(self) -> np.ndarray:
        """(n_modes, n_points) the lateral amplitude sqrt(|X|^2 + |Y|^2) of every mode at every point,
        divided by its largest (1 where the mode's whirl is named)."""
        return self._points[2]

    @functools.cached_property
    def mixed(self) -> np.ndarray:
        """Which lateral modes whirl the other way at some body or node of amplitude at least
        `MIXED_AMPLITUDE` of the largest (the sense changes along the train or shaft): with
        `expansions` at every node of each beam shaft (its condensed ones too, as `shaft_whirl`
        and `whirl_changes` read it), else at the bodies and nodes of `points`."""
        _, ratio, amp = self._points
        if not ratio.size:
            out = np.zeros(len(self), dtype=bool)
            out.setflags(write=False)
            return out
        sign = np.sign(self.whirl_ratios)
        other = np.any((amp >= MIXED_AMPLITUDE) & (ratio * sign[:, None] < -WHIRL_TOL), axis=1)
        named = np.isin(self.whirl, ("forward", "backward"))
        if self.expansions and self.beam_positions:
            for i in np.flatnonzero(named & ~other):
                for shaft in self.beam_positions:
                    _, r, a = self.shaft_whirl(int(i), shaft)
                    if np.any((a >= MIXED_AMPLITUDE) & (r * sign[i] < -WHIRL_TOL)):
                        other[i] = True
                        break
        out = named & other
        out.setflags(write=False)
        return out

    def whirl_changes(self, i: int) -> list[tuple[str, float]]:
        """Where mode `i`'s whirl sense changes along the beam shafts: (shaft, axial position in
        m from its node 0), the root of the whirl ratio between two neighbouring nodes of amplitude
        at least `MIXED_AMPLITUDE` whose ratios have opposite signs, linear in the position between
        them (every node of the shaft: `shaft_whirl`). Empty for a mode that is not lateral or
        without beam shafts."""
        self._need_shapes("the whirl")
        if not (isinstance(i, (int, np.integer)) and 0 <= i < len(self)):
            raise ParameterError(f"invalid mode index {i!r}: allowed a whole number from 0 to {len(self) - 1}")
        if not self.whirl[i] or not self.beam_positions:
            return []
        out = []
        for shaft in self.beam_positions:
            z, ratio, amp = self.shaft_whirl(i, shaft)
            for za, zb, ra, rb, aa, ab in zip(z, z[1:], ratio, ratio[1:], amp, amp[1:]):
                if min(aa, ab) >= MIXED_AMPLITUDE and ra * rb < 0 and min(abs(ra), abs(rb)) > WHIRL_TOL:
                    out.append((shaft, float(za + (zb - za) * ra / (ra - rb))))
        return out

    def shaft_whirl(self, i: int, shaft: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Mode `i`'s orbit along the beam shaft `shaft`, node by node: the axial positions (m from
        node 0), the whirl ratios and the lateral amplitudes sqrt(|X|^2 + |Y|^2) over the mode's
        largest (of the bodies and nodes of `points` and of the shaft's nodes). With `expansions`
        every node of the shaft (a reduced shaft's condensed nodes from the kept ones and its modal
        coordinates, `geardyn.rotor.shaft_displacements`), else the nodes among `points`."""
        self._need_shapes("the whirl")
        names, ratio, amp = self._points
        z = (self.beam_positions or {})[shaft]
        e = (self.expansions or {}).get(shaft)
        if e is None or not {"x", "y"} <= set(e.dofs):
            col = {p: k for k, p in enumerate(names)}
            at = [j for j in range(len(z)) if f"{shaft}.node{j}" in col]
            k = [col[f"{shaft}.node{j}"] for j in at]
            return z[at], ratio[i, k], amp[i, k]
        q = e.expand(self.shapes[:, i], self.dofs, absent=set(e.block) - set(self.dofs))
        X, Y = q[:, e.dofs.index("x")], point_senses(self, [f"{shaft}.node0"])[0] * q[:, e.dofs.index("y")]
        amp2 = np.abs(X) ** 2 + np.abs(Y) ** 2
        r = np.where(amp2 > 0, -2.0 * np.imag(np.conj(X) * Y) / np.where(amp2 > 0, amp2, 1.0), 0.0)
        where = {d: k for k, d in enumerate(self.dofs)}
        top = max([float(np.max(amp2, initial=0.0))] +
                  [abs(self.shapes[where[f"{p}.x"], i]) ** 2 + abs(self.shapes[where[f"{p}.y"], i]) ** 2 for p in names])
        return z, r, np.sqrt(amp2 / top) if top > 0 else np.zeros_like(amp2)

    def dominant_element(self, i: int) -> str:
        """The element holding most of mode `i`'s strain energy (ties joined by '+'; '' without elements)."""
        if self.energy_shares is None or not self.elements:
            return ""
        return "+".join(self.elements[k] for k in _ties(self.energy_shares[i]))

    def dominant_dof(self, i: int) -> str:
        """The DOF with the largest kinetic share of mode `i` (ties joined by '+')."""
        self._need_shapes("the dominant DOF")
        return "+".join(self.dofs[k] for k in _ties(self.kinetic_shares[i]))

    @property
    def labels(self) -> list[str]:
        """One label per mode: dominant element and dominant DOF, as `geardyn.modes` labels them."""
        return [f"{self.dominant_element(i)} {self.dominant_dof(i)}".strip() for i in range(len(self))]

    def table(self) -> str:
        """The damped modes as text: frequency, growth rate, damping ratio, whirl (ratio; the
        sense changing along the train marked), the element holding the strain energy and the
        DOF that moves most (with their shares), one line each."""
        verdict = "stable (no mode grows)" if self.stable else \
            f"UNSTABLE: {int(np.count_nonzero(self.growing))} mode(s) grow (growth rate > 0)"
        rows = [f"damped modes at the operating point: {len(self)} oscillating, {self.non_oscillating} "
                f"non-oscillating left out; {verdict}"]
        if self.shapes is None:
            rows.append(f"{'mode':>4}  {'frequency (Hz)':>14}  {'growth rate (1/s)':>17}  {'damping ratio':>13}")
            rows += [f"{k:>4}  {f:14.4f}  {g:17.5g}  {z:13.5g}"
                     for k, (f, g, z) in enumerate(zip(self.frequency_hz, self.growth_rate, self.damping_ratio))]
            return "\n".join(rows)
        rows.append(f"{'mode':>4}  {'frequency (Hz)':>14}  {'growth rate (1/s)':>17}  {'damping ratio':>13}  "
                    f"{'whirl (ratio)':<26}  {'dominant element (strain-energy share)':<44}  dominant DOF (kinetic share)")
        for k in range(len(self)):
            turn = f"{self.whirl[k]} ({self.whirl_ratios[k]:+.2g}){', mixed' if self.mixed[k] else ''}" \
                if self.whirl[k] else "-"
            el = ""
            if self.energy_shares is not None and self.elements:
                es = _ties(self.energy_shares[k])
                bodies = ", ".join(self.element_bodies[e] for e in es if e < len(self.element_bodies)
                                   and self.element_bodies[e])
                el = (f"{'+'.join(self.elements[e] for e in es)}{f' ({bodies})' if bodies else ''} "
                      f"{self.energy_shares[k, es[0]]:.2f}{' each' if len(es) > 1 else ''}")
            ks = _ties(self.kinetic_shares[k])
            dof = f"{'+'.join(self.dofs[j] for j in ks)} {self.kinetic_shares[k, ks[0]]:.2f}{' each' if len(ks) > 1 else ''}"
            rows.append(f"{k:>4}  {self.frequency_hz[k]:14.4f}  {self.growth_rate[k]:17.5g}  {self.damping_ratio[k]:13.5g}  "
                        f"{turn:<26}  {el:<44}  {dof}")
        if np.any(self.mixed):
            rows.append(f"mixed: some body or node (amplitude >= {MIXED_AMPLITUDE:g} of the largest) whirls the other "
                        "way; the whirl is named where the amplitude is largest")
        return "\n".join(rows)

    def to_dict(self) -> dict[str, Any]:
        """Plain values for JSON: frequencies (Hz), growth rates (1/s), damping ratios, stability;
        with the shapes also the whirl (direction, ratio, mixed, the ratio at every body or node and
        where it changes sign along a beam shaft), labels, `shapes` (real parts) beside
        `shapes_imag` by DOF with `shape_units`, and the strain-energy shares by element."""
        out: dict[str, Any] = {"frequency_hz": self.frequency_hz.tolist(), "growth_rate": self.growth_rate.tolist(),
                               "damping_ratio": self.damping_ratio.tolist(), "non_oscillating": self.non_oscillating,
                               "stable": self.stable}
        if self.shapes is None:
            return out
        out.update({
            "whirl": [str(w) for w in self.whirl],
            "whirl_ratio": [float(r) for r in self.whirl_ratios],
            "whirl_mixed": [bool(v) for v in self.mixed],
            "point_whirl_ratio": {p: [float(v) for v in self.point_whirl_ratios[:, k]] for k, p in enumerate(self.points)},
            "whirl_changes_m": [[[s, z] for s, z in self.whirl_changes(i)] for i in range(len(self))],
            "labels": self.labels,
            "dofs": list(self.dofs),
            "shapes": {d: [float(v) for v in self.shapes[k].real] for k, d in enumerate(self.dofs)},
            "shapes_imag": {d: [float(v) for v in self.shapes[k].imag] for k, d in enumerate(self.dofs)},
            "shape_units": {d: _SHAPE_UNITS.get(d.rsplit(".", 1)[-1], "") for d in self.dofs},
        })
        if self.energy_shares is not None:
            out["energy_shares"] = {e: [float(v) for v in self.energy_shares[:, j]] for j, e in enumerate(self.elements)}
            out["element_bodies"] = dict(zip(self.elements, self.element_bodies))
        return out


def damped_eigenvalues(M: Any, K: Any, C: Any) -> np.ndarray:
    """Every eigenvalue of `M q'' + C q' + K q = 0` (`M` symmetric positive definite; `K`, `C`
    any real n x n), by the standard eigenproblem of the mass-normalised state matrix."""
    return _state_eig(M, K, C, vectors=False)[0]


def _state_eig(M: Any, K: Any, C: Any, vectors: bool) -> tuple[np.ndarray, np.ndarray | None]:
    """The eigenvalues of `M q'' + C q' + K q = 0` and, with `vectors`, the displacement parts
    `phi` (n x 2n) of their eigenvectors, `phi^H M phi = 1` each: the state matrix of `u = L^T q`
    (`M = L L^T`), whose eigenvectors are `(u, lambda u)`, so `phi = L^-T u`."""
    import scipy.linalg  # heavy: imported on first use

    M, K, C = (np.asarray(a, dtype=float) for a in (M, K, C))
    n = M.shape[0]
    L = scipy.linalg.cholesky(M, lower=True)
    Li = scipy.linalg.solve_triangular(L, np.eye(n), lower=True)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Li @ K @ Li.T, -Li @ C @ Li.T]])
    if vectors:
        lam, V = scipy.linalg.eig(A)
    else:
        lam, V = scipy.linalg.eigvals(A), None
    if not np.all(np.isfinite(lam)) or (V is not None and not np.all(np.isfinite(V))):
        raise GeardynError("damped modes: the eigensolver returned non-finite values")
    if V is None:
        return lam, None
    phi = Li.T @ V[:n]
    norm = np.sqrt(np.real(np.einsum("ki,kl,li->i", np.conj(phi), M, phi)))
    if np.any(norm <= 0):
        raise GeardynError("damped modes: an eigenvector without displacement (zero in M); the state matrix is "
                           "degenerate")
    return lam, phi / norm


def _oscillating(lam: np.ndarray) -> tuple[np.ndarray, int]:
    """The indices of the oscillating eigenvalues (Im > 0, beyond `RIGID_RTOL` of the largest),
    lowest Im first, and the number of real elastic ones."""
    top = float(np.max(np.abs(lam))) if lam.size else 0.0
    elastic = np.abs(lam) > RIGID_RTOL * top
    osc = np.flatnonzero(elastic & (lam.imag > 0))
    return osc[np.argsort(lam.imag[osc], kind="stable")], int(np.count_nonzero(elastic & (lam.imag == 0)))


def _modes(M: Any, K: Any, C: Any, dofs: tuple[str, ...], parts: Mapping[str, Any] | None = None,
           **info: Any) -> DampedModes:
    """The oscillating damped modes of `M q'' + C q' + K q = 0` with their shapes (phase fixed)
    and kinetic shares; with `parts` (element stiffnesses summing to the strain stiffness) the
    strain-energy shares."""
    M = np.asarray(M, dtype=float)
    lam, phi = _state_eig(M, K, C, vectors=True)
    osc, real = _oscillating(lam)
    lam, phi = lam[osc], _fix_phases(phi[:, osc], M)
    kinetic = np.real(np.conj(phi) * (M @ phi)).T
    shares = None
    if parts is not None:
        names = tuple(parts)
        cphi = np.conj(phi)
        shares = np.array([np.real(np.sum(cphi * (np.asarray(parts[e], dtype=float) @ phi), axis=0))
                           for e in names]).T.reshape(lam.size, len(names))
        strain = np.sum(shares, axis=1)
        ok = strain > 0
        shares[ok] /= strain[ok, None]
        shares[~ok] = 0.0
        info["elements"] = names
    for a in (lam, phi, kinetic) + ((shares,) if shares is not None else ()):
        a.setflags(write=False)
    return DampedModes(eigenvalues=lam, frequency_hz=lam.imag / (2.0 * math.pi), growth_rate=lam.real.copy(),
                       damping_ratio=-lam.real / np.abs(lam), non_oscillating=real, shapes=phi, dofs=tuple(dofs),
                       kinetic_shares=kinetic, energy_shares=shares, **info)


def _element_bodies(d: dict, names: Any) -> tuple[str, ...]:
    """The bodies each element joins, as `geardyn.modes` names them (`bearing[0]` -> its body,
    a mesh's two gears, a beam shaft's name)."""
    out = []
    for name in names:
        if name.startswith("planetary["):
            out.append(_stage_element_bodies(d, name))
            continue
        kind, j = name[:-1].split("[")
        el = d.get(kind, [])[int(j)] if kind in d and int(j) < len(d[kind]) else {}
        if kind == "bearing":
            out.append(str(el.get("body") or el.get("at") or ""))
        elif kind == "coupling":
            out.append(f"{el.get('a')}-{el.get('b')}")
        elif kind == "shaft":
            out.append(el["name"] if el.get("kind") == "beam" else f"{el.get('body_a')}-{el.get('body_b')}")
        elif kind == "mesh":
            out.append(f"{el.get('gear_a')}-{el.get('gear_b')}")
        else:
            out.append("")
    return tuple(out)


def _beam_positions(d: dict) -> dict[str, np.ndarray]:
    """Each beam shaft's node positions along its axis (m, node 0 at 0), by shaft name."""
    return {e["name"]: np.concatenate([[0.0], np.cumsum([el["L"] for el in e["elements"]])])
            for e in d.get("shaft", []) if e.get("kind") == "beam"}


def damped_modes(system: Any) -> DampedModes:
    """The oscillating modes of `system`'s damped linearization with their shapes, whirl and
    energy shares (the module's notes)."""

    lin = compiled(system).linearization()
    K = np.asarray(lin["K"]) - np.asarray(lin["centripetal"]) + np.asarray(lin["circulatory"])
    C = np.asarray(lin["C"]) + np.asarray(lin["gyroscopic"])
    d = system.to_dict()
    reference = next((b["name"] for b in d["body"] if b.get("at") == lin["reference"]), lin["reference"])
    return _modes(lin["M"], K, C, tuple(lin["labels"]), lin["elements"],
                  element_bodies=_element_bodies(d, lin["elements"]), reference=reference,
                  reference_rpm=float(system.speed_rpm), beam_positions=_beam_positions(d),
                  expansions=shaft_expansions(system), lateral_dofs=lateral_modal_dofs(system),
                  senses=dict(lin.get("senses", ())))


@dataclass(frozen=True)
class DampedCrossing:
    """Where the `order` x line of the reference speed meets a damped whirl frequency: the
    reference speed `speed_rpm` (r/min), the frequency `frequency_hz` (= order speed / 60),
    the curve `curve` (0: the lowest damped frequency) and its growth rate there (1/s)."""

    speed_rpm: float
    frequency_hz: float
    curve: int
    growth_rate: float
    #: The excitation line it lies on (`DampedCampbell.lines`).
    line: str = ""
    #: The crossing mode's whirl there ('forward', 'backward', 'planar'; '' not lateral) and ratio
    #: (`DampedModes.whirl`, recomputed at `speed_rpm`).
    whirl: str = ""
    whirl_ratio: float = 0.0
    #: The line's order (cycles per revolution of the reference body).
    order: float = float("nan")
    #: Whether some body or node of the crossing mode whirls the other way (`DampedModes.mixed`).
    mixed: bool = False

    @property
    def driven(self) -> bool:
        """False for a circular backward whirl (ratio at most `UNDRIVEN_WHIRL`) on a 1x line: a
        force turning forward (an unbalance) has no part in it (`geardyn.modes`' rule)."""
        one = self.order == 1.0 or self.line.startswith("1x")
        return not (one and self.whirl_ratio <= UNDRIVEN_WHIRL)


def excitation_lines(system: Any) -> list[tuple[str, float]]:
    """The excitation lines of a train as (label, order of the reference speed): each mesh
    frequency (a planetary stage's meshes share one line), then 1x each distinct body speed
    (the bodies at one speed named together, at most three; a beam shaft's nodes by the shaft's
    name)."""
    lin = compiled(system).linearization()
    meshes = [e for e in lin["elements"] if e.startswith("mesh[") or ".sun_planet[" in e or ".ring_planet[" in e]
    out: list[tuple[str, float]] = []
    for e, order in zip(meshes, lin["mesh_orders"]):
        label = f"{e.split('.', 1)[0]} meshes" if e.startswith("planetary[") else e
        if all(lab != label for lab, _ in out):
            out.append((label, float(order)))
    speeds: dict[float, list[str]] = {}
    for name, r in lin["speed_ratios"]:
        if r > 0:  # a beam shaft's nodes turn together: the shaft's name once (as geardyn.modes names them)
            node = _BEAM_NODE.fullmatch(name)
            name = node.group(1) if node else name
            if name not in speeds.setdefault(float(r), []):
                speeds[float(r)].append(name)
    for r, names in sorted(speeds.items(), reverse=True):
        out.append((f"1x {', '.join(names[:3])}{' +' + str(len(names) - 3) if len(names) > 3 else ''}", r))
    return out


@dataclass(frozen=True)
class DampedCampbell:
    """The damped whirl frequencies against the reference speed (`damped_campbell`):
    `speeds_rpm` (r/min), `frequency_hz` and `growth_rate` (speeds x curves: the lowest
    `frequency_hz.shape[1]` damped frequencies at the first speed, each followed over the
    speeds, and their Re lambda in 1/s), `order`, the `crossings` of the line
    `order speed / 60` with the curves and the `stability_limits`; `whirl` and `whirl_ratio`
    (speeds x curves) each curve's whirl at each speed (`DampedModes.whirl`), each crossing's
    whirl recomputed at its speed, `critical_speeds` the crossings an unbalance or a mesh
    drives (all but a circular backward whirl's on a 1x line)."""

    speeds_rpm: np.ndarray
    frequency_hz: np.ndarray
    growth_rate: np.ndarray
    order: float
    crossings: tuple[DampedCrossing, ...]
    #: Where a curve's growth rate changes sign between two speeds of the grid (a stability
    #: limit: above it the mode grows where `growth_rate` turns positive): (speed in r/min,
    #: frequency in Hz, curve, True where it turns unstable with rising speed), Re lambda = 0
    #: solved to 1e-10 r/min relative.
    stability_limits: tuple[tuple[float, float, int, bool], ...] = ()
    #: The excitation lines (label, order of the reference speed) the crossings are of.
    lines: tuple[tuple[str, float], ...] = ()
    #: Each curve's whirl at each speed (speeds x curves: 'forward', 'backward', 'planar', '' not
    #: lateral; `DampedModes.whirl`) and its whirl ratio.
    whirl: np.ndarray | None = None
    whirl_ratio: np.ndarray | None = None
    #: The whirl of the mode at each stability limit (in `stability_limits`' order).
    stability_whirl: tuple[str, ...] = ()
    #: (speeds x curves) where a curve grows: its growth rate above `NEUTRAL_RTOL` of the largest
    #: |lambda| at that speed (None: every growth rate > 0).
    grows: np.ndarray | None = None

    @property
    def growing(self) -> np.ndarray:
        """(speeds x curves) where each curve grows (`grows`; round-off of a neutral mode is not growth)."""
        return self.growth_rate > 0 if self.grows is None else self.grows

    @property
    def critical_speeds(self) -> tuple[DampedCrossing, ...]:
        """The crossings an unbalance or a mesh drives: all but a circular backward whirl's on a 1x
        line (`DampedCrossing.driven`)."""
        return tuple(c for c in self.crossings if c.driven)

    def to_dict(self) -> dict[str, Any]:
        """Plain values for JSON: the speeds (r/min), the curves' frequencies (Hz) and growth
        rates (1/s) at each speed, the order and the crossings."""
        return {"speeds_rpm": self.speeds_rpm.tolist(), "frequency_hz": self.frequency_hz.tolist(),
                "growth_rate": self.growth_rate.tolist(), "order": self.order,
                "lines": [dict(label=lab, order=o) for lab, o in self.lines],
                "crossings": [dict(speed_rpm=c.speed_rpm, frequency_hz=c.frequency_hz, curve=c.curve,
                                   growth_rate=c.growth_rate, line=c.line, whirl=c.whirl, whirl_ratio=c.whirl_ratio,
                                   whirl_mixed=c.mixed, driven=c.driven) for c in self.crossings],
                "stability_limits": [dict(speed_rpm=v, frequency_hz=f, curve=k, onset=up, whirl=w)
                                     for (v, f, k, up), w in zip(self.stability_limits, self._limit_whirl())],
                **({} if self.whirl is None else {"whirl": self.whirl.tolist(),
                                                  "whirl_ratio": self.whirl_ratio.tolist()})}

    def _limit_whirl(self) -> tuple[str, ...]:
        return self.stability_whirl if len(self.stability_whirl) == len(self.stability_limits) else \
            ("",) * len(self.stability_limits)

    def table(self) -> str:
        """The crossings as text, one line each (speed, frequency, curve, growth rate there)."""
        what = ", ".join(lab for lab, _ in self.lines) if self.lines else f"{self.order:g}x"
        rows = [f"crossings of {what} with the damped whirl frequencies from {self.speeds_rpm[0]:g} to "
                f"{self.speeds_rpm[-1]:g} r/min: {len(self.crossings)}"]
        rows += [f"  {c.speed_rpm:10.1f} r/min  {c.frequency_hz:10.3f} Hz  curve {c.curve}  growth rate "
                 f"{c.growth_rate:.4g} 1/s" + (f"  {c.line}" if c.line else "")
                 + (f"  ({_whirl_words(c.whirl, c.whirl_ratio, c.mixed)})" if c.whirl else "  (not lateral)")
                 + ("" if c.driven else "  circular backward: no unbalance drives it") for c in self.crossings]
        unstable = np.any(self.growing, axis=0)
        rows.append(f"stability limits (growth rate 0): {len(self.stability_limits)}"
                    + ("" if self.stability_limits or not np.any(unstable) else
                       " (curves unstable over the whole range: " + ", ".join(str(k) for k in np.flatnonzero(unstable))
                       + ")"))
        rows += [f"  {v:10.1f} r/min  {f:10.3f} Hz  curve {k}  {'unstable above' if up else 'stable above'}"
                 + (f"  ({_whirl_words(w)})" if w else "")
                 for (v, f, k, up), w in zip(self.stability_limits, self._limit_whirl())]
        return "\n".join(rows)


def _neutral(lam: np.ndarray) -> float:
    """The largest growth rate (1/s) that is round-off of a neutral mode among the eigenvalues `lam`."""
    return NEUTRAL_RTOL * float(np.max(np.abs(lam), initial=0.0))


def _whirl_words(whirl: str, ratio: float | None = None, mixed: bool = False) -> str:
    """'forward whirl, ratio +0.98', 'backward whirl, mixed, ratio -0.21', 'planar orbit' ..."""
    if whirl == "planar":
        return "planar orbit"
    return f"{whirl} whirl" + (", mixed" if mixed else "") + ("" if ratio is None else f", ratio {ratio:+.2g}")


def damped_campbell(system: Any, speeds_rpm: Any, n_curves: int = 12, order: float = 1.0,
                    lines: Any = None) -> DampedCampbell:
    """The damped Campbell diagram of `system` over the reference speeds `speeds_rpm` (r/min,
    ascending, > 0): the lowest `n_curves` damped whirl frequencies and growth rates of
    `damped_modes` at the first speed, each curve followed from speed to speed (the next
    speed's eigenvalues assigned to the curves' extrapolations at the least total distance,
    so that a forward and a backward whirl of nearly one frequency keep their curves); the
    crossings of the `order` x line of the reference speed with them, each a root of
    `f_k(speed) - order speed / 60` bracketed on the grid and solved to 1e-10 r/min relative
    (Brent), and the stability limits, the roots of `Re lambda_k(speed)` alike. `lines`
    (a list of (label, order), e.g. `excitation_lines(system)`) takes the place of the one
    `order` x line: the crossings of each. The gyroscopic, centripetal and circulatory terms scale
    with the speed (`s`, `s^2`, `s` of the nominal), exactly; a bearing with a speed table is
    linearized again at each speed. Each curve carries its whirl at each speed (the
    eigenvectors at the grid's speeds: the whirl of the mode assigned to the curve there), each
    crossing and stability limit the whirl of its mode at its speed. The damped counterpart of
    `geardyn.campbell`, for trains the undamped modes refuse (a cross-coupled bearing) or where
    the damping matters."""

    s = np.asarray(speeds_rpm, dtype=float)
    if s.ndim != 1 or s.size < 2 or not np.all(np.isfinite(s)) or s[0] <= 0 or np.any(np.diff(s) <= 0):
        raise ParameterError(f"invalid speeds_rpm (r/min): allowed at least 2 finite ascending speeds > 0, got "
                             f"{np.array2string(s.ravel()[:5])}")
    if not (isinstance(n_curves, (int, np.integer)) and not isinstance(n_curves, bool) and n_curves >= 1):
        raise ParameterError(f"invalid n_curves = {n_curves!r}: allowed a whole number >= 1")
    if not (isinstance(order, (int, float, np.floating, np.integer)) and math.isfinite(order) and order > 0):
        raise ParameterError(f"invalid order = {order!r}: allowed a finite number > 0 (cycles per revolution)")
    lines = [(f"{order:g}x", float(order))] if lines is None else [(str(lab), float(o)) for lab, o in lines]
    if not lines or not all(math.isfinite(o) and o > 0 for _, o in lines):
        raise ParameterError(f"invalid lines = {lines!r}: allowed (label, order) pairs with orders > 0")
    tables = any(e.get("speed_table") is not None for e in system.to_dict()["bearing"])
    nominal = float(system.speed_rpm)
    lin0 = None if tables else compiled(system).linearization()
    lateral = lateral_modal_dofs(system)
    senses = dict((lin0 or compiled(system).linearization()).get("senses", ()))
    # the whirl read along every node of each beam shaft, as damped_modes reads it
    expansions, positions = shaft_expansions(system), _beam_positions(system.to_dict())

    def matrices(rpm: float) -> tuple[Any, np.ndarray, np.ndarray, tuple[str, ...]]:
        if tables:
            lin, x = compiled(system.replace({"speed.rpm": rpm})).linearization(), 1.0
        else:
            lin, x = lin0, rpm / nominal
        K = np.asarray(lin["K"]) - x * x * np.asarray(lin["centripetal"]) + x * np.asarray(lin["circulatory"])
        return lin["M"], K, np.asarray(lin["C"]) + x * np.asarray(lin["gyroscopic"]), tuple(lin["labels"])

    def eig(rpm: float) -> np.ndarray:
        M, K, C, _ = matrices(rpm)
        lam = damped_eigenvalues(M, K, C)
        return lam[_oscillating(lam)[0]]

    def modes_at(rpm: float) -> DampedModes:
        """The damped modes at `rpm` with their shapes (for the whirl), no energy shares."""
        M, K, C, labels = matrices(rpm)
        return _modes(M, K, C, labels, lateral_dofs=lateral, senses=senses, expansions=expansions,
                      beam_positions=positions)

    def whirl_at(rpm: float, value: complex) -> tuple[str, float, bool]:
        """The whirl (direction, ratio, mixed) of the mode at `rpm` whose eigenvalue is nearest `value`."""
        m = modes_at(rpm)
        i = int(np.argmin(np.abs(m.eigenvalues - value)))
        return str(m.whirl[i]), float(m.whirl_ratios[i]), bool(m.mixed[i])

    at = [modes_at(float(v)) for v in s]
    rows = [m.eigenvalues for m in at]
    k = min([n_curves] + [r.size for r in rows])
    import scipy.optimize  # heavy: imported on first use

    # each curve followed from speed to speed (not the k-th lowest at each speed: a forward and a
    # backward whirl of nearly one frequency would trade places): the assignment of the next
    # speed's eigenvalues to the curves' extrapolated values of least total distance
    lam = np.empty((s.size, k), dtype=complex)
    whirl = np.empty((s.size, k), dtype=object)
    ratio = np.empty((s.size, k))
    lam[0], whirl[0], ratio[0] = rows[0][:k], at[0].whirl[:k], at[0].whirl_ratios[:k]
    for j in range(1, s.size):
        guess = lam[j - 1] if j == 1 else 2.0 * lam[j - 1] - lam[j - 2]
        _, col = scipy.optimize.linear_sum_assignment(np.abs(guess[:, None] - rows[j][None, :]))
        lam[j], whirl[j], ratio[j] = rows[j][col], at[j].whirl[col], at[j].whirl_ratios[col]
    whirl = whirl.astype(str)
    f, g = lam.imag / (2.0 * math.pi), lam.real
    tol = np.array([_neutral(r) for r in rows])  # round-off of a neutral mode's Re lambda at each speed

    def on_curve(x: float, c: int, j: int) -> complex:
        """Curve `c`'s eigenvalue at the speed `x` between s[j] and s[j + 1]: the one nearest the curve's chord."""
        ev = eig(x)
        target = lam[j, c] + (x - s[j]) / (s[j + 1] - s[j]) * (lam[j + 1, c] - lam[j, c])
        return complex(ev[np.argmin(np.abs(ev - target))])

    out = []
    for label, line in lines:
        for c in range(k):
            d = f[:, c] - line * s / 60.0
            for j in range(s.size - 1):
                if d[j] == 0.0 or (d[j] > 0) != (d[j + 1] > 0) and d[j + 1] != 0.0:
                    v = float(s[j]) if d[j] == 0.0 else scipy.optimize.brentq(
                        lambda x: on_curve(x, c, j).imag / (2.0 * math.pi) - line * x / 60.0, float(s[j]),
                        float(s[j + 1]), xtol=1e-10 * float(s[j + 1]), rtol=1e-14)
                    ev = on_curve(v, c, min(j, s.size - 2))
                    w, r, mixed = whirl_at(v, ev)
                    out.append(DampedCrossing(v, line * v / 60.0, c, float(ev.real), label if len(lines) > 1 else "",
                                              w, r, order=line, mixed=mixed))
    out.sort(key=lambda c: (c.speed_rpm, c.curve))
    limits = []
    for c in range(k):
        for j in range(s.size - 1):
            a, b = g[j, c], g[j + 1, c]
            if (a > 0) != (b > 0) and a != 0.0 and b != 0.0 and max(abs(a), abs(b)) > max(tol[j], tol[j + 1]):
                v = scipy.optimize.brentq(lambda x: on_curve(x, c, j).real, float(s[j]), float(s[j + 1]),
                                          xtol=1e-10 * float(s[j + 1]), rtol=1e-14)
                ev = on_curve(v, c, j)
                limits.append((float(v), float(ev.imag / (2.0 * math.pi)), c, bool(b > 0), whirl_at(v, ev)[0]))
    limits.sort()
    growing = g > tol[:, None]
    for a in (f, g, whirl, ratio, growing):
        a.setflags(write=False)
    return DampedCampbell(s, f, g, float(lines[0][1]), tuple(out), tuple(x[:4] for x in limits), tuple(lines),
                          whirl, ratio, tuple(x[4] for x in limits), growing)


__all__ = ["DampedModes", "DampedCampbell", "DampedCrossing", "damped_modes", "damped_campbell", "excitation_lines",
           "damped_eigenvalues", "RIGID_RTOL", "MIXED_AMPLITUDE", "NEUTRAL_RTOL"]
