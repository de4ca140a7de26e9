"""Finite-element rotors: a stepped shaft of Timoshenko beam elements with rigid
discs and linear bearings at its nodes, its whirl modes and Campbell diagram
(docs/rotors.md); `shaft_displacements` gives every node's displacement of a gear train's beam
shaft, a reduced one's condensed nodes too (`geardyn.rotor.expansion`).

The shaft lies along `z`; node `i` (0..N for N elements) sits at `z_i`, the sum
of the lengths before it. Each node has six DOFs, in this order: `x`, `y`
(lateral, m), `z` (axial, m), `rx`, `ry` (tilts about x and y, rad), `rz`
(torsion, rad); their labels are `node3.x`, ... (`BeamShaft.dofs`). The matrices
come from the Rust core (`geardyn._core.rotor_matrices`) and give, at a spin
speed `Omega` (rad/s) about `+z`,

    M q'' + (C + Omega G) q' + K q = f

(`G` skew-symmetric, per unit spin speed). `BeamShaft.whirl_modes` solves the
state-space eigenproblem of these equations on the DOFs not held by `fixed`,
as a standard eigenproblem (`scipy.linalg.eig`, LAPACK's balanced `geev`; the
mass matrix factored by Cholesky):

    [[0, I], [-M^-1 K, -M^-1 (C + Omega G)]] z = lambda z,   z = (q, q')

(the generalized form with `[[I, 0], [0, M]]` on the right, solved by QZ
without balancing, lost digits: 3e-10 relative against the symmetric solver on
a 32-element shaft, against 1e-12 here). It reports each oscillating mode (Im lambda > 0) by its damped frequency
`Im lambda / (2 pi)` (Hz), undamped-equivalent natural frequency `|lambda| / (2 pi)`,
damping ratio `-Re lambda / |lambda|` (eigenvalues with |lambda| below RIGID_TOL
of the largest are rigid-body motions, left out), kind (lateral, torsional or axial: the
group holding most of the mode's kinetic energy `Re(conj(q) . (M q))`) and, for
a lateral mode, its whirl direction from the orbit at the node of largest
lateral amplitude `|X|^2 + |Y|^2` (X, Y the complex amplitudes of x and y,
`x(t) = Re(X e^(lambda t))`): the whirl ratio

    r = -2 Im(conj(X) Y) / (|X|^2 + |Y|^2)

is +1 for a circular orbit turning with the spin (counter-clockwise seen from
+z: forward), -1 for one turning against it (backward), 0 for a straight-line
(planar) orbit; a mode is forward if r > WHIRL_TOL, backward if r < -WHIRL_TOL,
planar otherwise. At zero speed the two planes of an axisymmetric rotor have
equal frequencies, so the direction of such a pair is whatever combination the
solver returns and means nothing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np

from .. import _core
from ..errors import ParameterError

#: The DOFs of a node, in their order.
NODE_DOFS = ("x", "y", "z", "rx", "ry", "rz")
#: |whirl ratio| at or below which a lateral mode is 'planar' (neither forward nor backward).
WHIRL_TOL = 1e-6
#: Eigenvalues with |lambda| below this fraction of the largest are rigid-body motions (left out).
RIGID_TOL = 1e-6
RPM = 2.0 * math.pi / 60.0  # rad/s per r/min

_GROUP = {"x": "lateral", "y": "lateral", "rx": "lateral", "ry": "lateral", "z": "axial", "rz": "torsional"}


@dataclass(frozen=True)
class Material:
    """An isotropic elastic material: Young's modulus `E` (Pa), density `rho`
    (kg/m^3), exactly one of the shear modulus `G` (Pa) or Poisson's ratio `nu`,
    and optionally the shear coefficient `shear_coefficient` of every element
    (default: Cowper's for each element's hollow circle, docs/rotors.md)."""

    E: float
    rho: float
    G: float | None = None
    nu: float | None = None
    shear_coefficient: float | None = None


@dataclass(frozen=True)
class Element:
    """One shaft element: length `L`, outer diameter `od`, inner diameter `id` (m; 0: solid)."""

    L: float
    od: float
    id: float = 0.0


@dataclass(frozen=True)
class Disc:
    """A rigid disc at `node`: mass `mass` (kg, on x, y, z), polar inertia `Jp`
    (kg m^2, on the torsion and in the gyroscopic matrix), diametral inertia `Id`
    (kg m^2, on both tilts)."""

    node: int
    mass: float
    Jp: float = 0.0
    Id: float = 0.0


@dataclass(frozen=True)
class Bearing:
    """A linear bearing from `node` to the ground. Lateral stiffness `kxx kyy kxy
    kyx` (N/m) and damping `cxx cyy cxy cyx` (N s/m), `[[kxx, kxy], [kyx, kyy]]`
    on (x, y); `kyy` / `cyy` default to `kxx` / `cxx`. Optional axial `kzz`
    (N/m), `czz` (N s/m); tilting `k_tilt` (N m/rad), `c_tilt` (N m s/rad) on
    both tilts; torsional `k_torsion` (N m/rad), `c_torsion` (N m s/rad)."""

    node: int
    kxx: float = 0.0
    kyy: float | None = None
    kxy: float = 0.0
    kyx: float = 0.0
    cxx: float = 0.0
    cyy: float | None = None
    cxy: float = 0.0
    cyx: float = 0.0
    kzz: float = 0.0
    czz: float = 0.0
    k_tilt: float = 0.0
    c_tilt: float = 0.0
    k_torsion: float = 0.0
    c_torsion: float = 0.0

    def record(self) -> dict[str, float]:
        d = {k: getattr(self, k) for k in self.__dataclass_fields__}
        d["kyy"] = self.kxx if self.kyy is None else self.kyy
        d["cyy"] = self.cxx if self.cyy is None else self.cyy
        return d


@dataclass(frozen=True)
class BeamOptions:
    """Which effects the beam elements keep: shear deformation (`shear`), the
    rotary inertia of the sections (`rotary_inertia`), the shaft's own
    gyroscopic matrix (`gyroscopic`). All off but the masses: Euler-Bernoulli."""

    shear: bool = True
    rotary_inertia: bool = True
    gyroscopic: bool = True


@dataclass(frozen=True)
class ShaftMatrices:
    """The assembled matrices of a shaft over all its DOFs (`dofs`): mass `M`,
    stiffness `K`, damping `C`, gyroscopic `G` (per unit spin speed, rad/s), the
    node positions `z` (m) and each element's shear parameter `phi`."""

    M: np.ndarray
    K: np.ndarray
    C: np.ndarray
    G: np.ndarray
    z: np.ndarray
    phi: np.ndarray
    dofs: tuple[str, ...]


@dataclass(frozen=True)
class WhirlModes:
    """The oscillating modes of a shaft at one spin speed, lowest damped
    frequency first. Arrays, one entry per mode: `frequency_hz` (damped, Hz),
    `natural_hz` (|lambda| / 2 pi, Hz), `damping_ratio`, `kind` ('lateral',
    'torsional', 'axial'), `whirl` ('forward', 'backward', 'planar' for lateral
    modes, '' for the others), `whirl_ratio` (+1 circular forward ... -1
    circular backward), `eigenvalues` (1/s), `shapes` (complex, one column per
    mode over all `dofs`, 0 on the fixed ones). `speed_rpm` the spin speed;
    `rigid` the number of rigid-body eigenvalues left out, `non_oscillating` the
    number of real (overdamped) ones."""

    speed_rpm: float
    frequency_hz: np.ndarray
    natural_hz: np.ndarray
    damping_ratio: np.ndarray
    kind: np.ndarray
    whirl: np.ndarray
    whirl_ratio: np.ndarray
    eigenvalues: np.ndarray
    shapes: np.ndarray
    dofs: tuple[str, ...]
    rigid: int
    non_oscillating: int

    def __len__(self) -> int:
        return len(self.frequency_hz)

    def select(self, kind: str | None = None, whirl: str | None = None) -> np.ndarray:
        """Indices of the modes of this kind and whirl direction (None: any)."""
        keep = np.ones(len(self), bool)
        if kind is not None:
            keep &= self.kind == kind
        if whirl is not None:
            keep &= self.whirl == whirl
        return np.flatnonzero(keep)

    def table(self) -> str:
        rows = [f"{'mode':>4} {'f (Hz)':>12} {'zeta':>9} {'kind':>9} {'whirl':>8}"]
        for i in range(len(self)):
            rows.append(f"{i:>4} {self.frequency_hz[i]:>12.5g} {self.damping_ratio[i]:>9.3g} {self.kind[i]:>9} {self.whirl[i]:>8}")
        return "\n".join(rows)


@dataclass(frozen=True)
class CriticalSpeed:
    """A crossing of a forward whirl curve with the 1x line: the spin speed
    `speed_rpm` (r/min) where the `order`-th forward mode (0: lowest) whirls at
    the spin frequency (`frequency_hz` = speed_rpm / 60)."""

    speed_rpm: float
    order: int

    @property
    def frequency_hz(self) -> float:
        return self.speed_rpm / 60.0


@dataclass(frozen=True)
class RotorCampbell:
    """Whirl frequencies over spin speed: `speeds_rpm` (r/min), `frequency_hz`
    (speeds x modes, damped, Hz, each row sorted), `whirl` and `kind` (the same
    shape), and the `critical_speeds` (crossings of the forward curves with 1x,
    lowest first)."""

    speeds_rpm: np.ndarray
    frequency_hz: np.ndarray
    whirl: np.ndarray
    kind: np.ndarray
    critical_speeds: tuple[CriticalSpeed, ...] = field(default=())

    def forward(self) -> np.ndarray:
        """The forward lateral curves: speeds x k, the k-th lowest forward frequency per speed (Hz)."""
        return _curves(self, "forward")

    def backward(self) -> np.ndarray:
        """The backward lateral curves, as `forward`."""
        return _curves(self, "backward")


def _curves(c: RotorCampbell, whirl: str) -> np.ndarray:
    rows = [c.frequency_hz[i][c.whirl[i] == whirl] for i in range(len(c.speeds_rpm))]
    k = min((len(r) for r in rows), default=0)
    return np.array([r[:k] for r in rows]).reshape(len(rows), k)


def _check_number(field_name: str, v: Any) -> None:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise ParameterError(f"rotor field '{field_name}' = {v!r}: allowed a finite number")


@dataclass(frozen=True)
class BeamShaft:
    """A stepped shaft of Timoshenko beam elements with discs and bearings.

    `material` (`Material`), `elements` (`Element`s, from node 0), `discs`
    (`Disc`s), `bearings` (`Bearing`s), `options` (`BeamOptions`), and `fixed`:
    DOFs held at zero (rigid supports), each a label `node3.x` or a node
    `node0` (all six of its DOFs)."""

    material: Material
    elements: tuple[Element, ...]
    discs: tuple[Disc, ...] = ()
    bearings: tuple[Bearing, ...] = ()
    options: BeamOptions = BeamOptions()
    fixed: tuple[str, ...] = ()

    def __post_init__(self):
        for name in ("elements", "discs", "bearings", "fixed"):
            object.__setattr__(self, name, tuple(getattr(self, name)))
        if not isinstance(self.material, Material):
            raise ParameterError(f"rotor field 'material' = {self.material!r}: allowed a Material(E, rho, G or nu)")
        if not isinstance(self.options, BeamOptions):
            raise ParameterError(f"rotor field 'options' = {self.options!r}: allowed a BeamOptions(shear, rotary_inertia, gyroscopic)")
        for name, cls, form in (("elements", Element, "Element(L, od, id)"), ("discs", Disc, "Disc(node, mass, Jp, Id)"),
                                ("bearings", Bearing, "Bearing(node, kxx, ...)")):
            for i, e in enumerate(getattr(self, name)):
                if not isinstance(e, cls):
                    raise ParameterError(f"rotor field '{name}[{i}]' = {e!r}: allowed a {form}")
        self._free()  # checks the labels of `fixed`

    @property
    def nodes(self) -> int:
        """Number of nodes, N + 1."""
        return len(self.elements) + 1

    @property
    def dofs(self) -> tuple[str, ...]:
        """The DOF labels in matrix order: `node0.x`, `node0.y`, ..., `nodeN.rz`."""
        return tuple(f"node{i}.{d}" for i in range(self.nodes) for d in NODE_DOFS)

    def index(self, label: str) -> int:
        """The matrix index of a DOF label (`node2.ry`)."""
        try:
            return self.dofs.index(label)
        except ValueError:
            raise ParameterError(f"rotor DOF '{label}': allowed nodeI.D with I in 0..{self.nodes - 1} and D one of "
                                 f"{', '.join(NODE_DOFS)}") from None

    def _free(self) -> np.ndarray:
        held = set()
        for f in self.fixed:
            if "." in f:
                held.add(self.index(f))
            else:
                base = self.index(f"{f}.x")
                held.update(range(base, base + 6))
        return np.array([i for i in range(6 * self.nodes) if i not in held], dtype=int)

    def record(self) -> dict[str, Any]:
        """The dict the core reads (`geardyn._core.rotor_matrices`)."""
        m = self.material
        return {
            "material": {"E": m.E, "rho": m.rho, "G": m.G, "nu": m.nu, "shear_coefficient": m.shear_coefficient},
            "elements": [{"L": e.L, "od": e.od, "id": e.id} for e in self.elements],
            "discs": [{"node": d.node, "mass": d.mass, "Jp": d.Jp, "Id": d.Id} for d in self.discs],
            "bearings": [b.record() for b in self.bearings],
            "options": {"shear": self.options.shear, "rotary_inertia": self.options.rotary_inertia,
                        "gyroscopic": self.options.gyroscopic},
        }

    def matrices(self) -> ShaftMatrices:
        """The assembled M, K, C, G over all DOFs (the fixed ones included)."""
        r = _core.rotor_matrices(self.record())
        return ShaftMatrices(M=r["M"], K=r["K"], C=r["C"], G=r["G"], z=r["z"], phi=r["phi"], dofs=self.dofs)

    def whirl_modes(self, speed_rpm: float = 0.0) -> WhirlModes:
        """The oscillating modes at spin speed `speed_rpm` (r/min) about +z (the
        module's documentation gives the eigenproblem and the whirl test)."""
        _check_number("speed_rpm", speed_rpm)
        return _whirl(self.matrices(), self._free(), float(speed_rpm))

    def campbell(self, speeds_rpm: Sequence[float], n_modes: int = 8) -> RotorCampbell:
        """Whirl frequencies of the lowest `n_modes` modes at each of `speeds_rpm`
        (r/min, ascending) and the critical speeds: where the k-th lowest
        forward lateral frequency crosses the 1x line `f = speed / 60` between
        two speeds of the grid, located by Brent's method on the eigenproblem to
        1e-10 relative (the k-th forward curve is followed by its rank, so two
        forward curves that cross each other between grid speeds are not told
        apart)."""
        from scipy.optimize import brentq  # heavy

        s = np.asarray(speeds_rpm, dtype=float)
        if s.ndim != 1 or len(s) < 1 or not np.all(np.isfinite(s)) or np.any(np.diff(s) <= 0):
            raise ParameterError(f"speeds_rpm = {speeds_rpm!r}: allowed a list of finite speeds (r/min), strictly ascending")
        if isinstance(n_modes, bool) or not isinstance(n_modes, int) or n_modes < 1:
            raise ParameterError(f"n_modes = {n_modes!r}: allowed an integer >= 1")
        mats, free = self.matrices(), self._free()
        modes = [_whirl(mats, free, float(v)) for v in s]
        k = min(n_modes, min(len(m) for m in modes))
        freq = np.array([m.frequency_hz[:k] for m in modes]).reshape(len(s), k)
        whirl = np.array([m.whirl[:k] for m in modes]).reshape(len(s), k)
        kind = np.array([m.kind[:k] for m in modes]).reshape(len(s), k)

        def fwd(m: WhirlModes, order: int) -> float | None:
            f = m.frequency_hz[m.whirl == "forward"]
            return float(f[order]) if order < len(f) else None

        crit = []
        for order in range(k):
            for a in range(len(s) - 1):
                fa, fb = fwd(modes[a], order), fwd(modes[a + 1], order)
                if fa is None or fb is None:
                    continue
                ga, gb = fa - s[a] / 60.0, fb - s[a + 1] / 60.0
                if ga == 0.0:
                    crit.append(CriticalSpeed(float(s[a]), order))
                    continue
                if ga * gb >= 0.0:
                    continue

                def g(v: float) -> float:
                    f = fwd(_whirl(mats, free, v), order)
                    if f is None:
                        raise ParameterError(f"forward mode {order} not found at {v} r/min while locating its critical speed")
                    return f - v / 60.0

                crit.append(CriticalSpeed(float(brentq(g, s[a], s[a + 1], xtol=1e-12, rtol=1e-10)), order))
        crit.sort(key=lambda c: c.speed_rpm)
        return RotorCampbell(speeds_rpm=s, frequency_hz=freq, whirl=whirl, kind=kind, critical_speeds=tuple(crit))


def _whirl(mats: ShaftMatrices, free: np.ndarray, speed_rpm: float) -> WhirlModes:
    from scipy.linalg import LinAlgError, cho_factor, cho_solve, eig  # heavy

    ix = np.ix_(free, free)
    M, K, D = mats.M[ix], mats.K[ix], mats.C[ix] + speed_rpm * RPM * mats.G[ix]
    n = len(free)
    try:
        chol = cho_factor(M)
    except LinAlgError:
        raise ParameterError("the rotor's mass matrix on the free DOFs is not positive definite (a DOF without "
                             "inertia: raise rho or add a disc)") from None
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-cho_solve(chol, K), -cho_solve(chol, D)]])
    if not np.all(np.isfinite(A)):
        raise ParameterError("the rotor's state matrix has non-finite entries (overflow in M^-1 K or M^-1 C)")
    lam, vec = eig(A)
    scale = np.max(np.abs(lam))
    rigid = np.abs(lam) <= RIGID_TOL * scale
    osc = (~rigid) & (lam.imag > RIGID_TOL * scale)
    real = (~rigid) & (np.abs(lam.imag) <= RIGID_TOL * scale)
    order = np.flatnonzero(osc)[np.argsort(lam.imag[osc], kind="stable")]
    lam, q = lam[order], vec[:n, order]
    shapes = np.zeros((len(mats.dofs), len(order)), complex)
    shapes[free] = q
    dof_kind = np.array([_GROUP[d.split(".")[1]] for d in mats.dofs])
    energy = np.real(np.conj(shapes) * (mats.M @ shapes))
    kinds = ("lateral", "torsional", "axial")
    share = np.array([energy[dof_kind == k].sum(axis=0) for k in kinds])
    kind = np.array([kinds[j] for j in np.argmax(share, axis=0)], dtype=object)
    X, Y = shapes[0::6], shapes[1::6]
    amp = np.abs(X) ** 2 + np.abs(Y) ** 2
    at = np.argmax(amp, axis=0)
    cols = np.arange(len(order))
    Xa, Ya, Aa = X[at, cols], Y[at, cols], amp[at, cols]
    ratio = np.where(Aa > 0, -2.0 * np.imag(np.conj(Xa) * Ya) / np.where(Aa > 0, Aa, 1.0), 0.0)
    whirl = np.where(kind != "lateral", "", np.where(ratio > WHIRL_TOL, "forward", np.where(ratio < -WHIRL_TOL, "backward", "planar")))
    absl = np.abs(lam)
    return WhirlModes(speed_rpm=speed_rpm, frequency_hz=lam.imag / (2 * math.pi), natural_hz=absl / (2 * math.pi),
                      damping_ratio=-lam.real / absl, kind=kind.astype(str), whirl=whirl.astype(str), whirl_ratio=ratio,
                      eigenvalues=lam, shapes=shapes, dofs=mats.dofs, rigid=int(rigid.sum()),
                      non_oscillating=int(real.sum()))


__all__ = ["NODE_DOFS", "WHIRL_TOL", "RIGID_TOL", "Material", "Element", "Disc", "Bearing", "BeamOptions", "BeamShaft",
           "ShaftMatrices", "WhirlModes", "CriticalSpeed", "RotorCampbell", "ShaftExpansion", "shaft_expansions",
           "shaft_displacements"]


# a gear train's beam shafts along their whole length (imported last: it uses nothing above)
from .expansion import ShaftExpansion, shaft_displacements, shaft_expansions  # noqa: E402
