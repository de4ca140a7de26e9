"""Modal analysis of a gear train and the data of its Campbell diagram.

The train is linearised by the core (`compiled(system).linearization()`) at the
mean mesh stiffness with every mesh in contact: `M q'' + C q' + K q = f` over the
position DOFs (`NAME.x`, `NAME.y`, `NAME.th`), with `K` the sum of the element
stiffnesses `K_e` (each bearing, shaft and mesh). The undamped modes solve the
symmetric generalized eigenproblem

    K phi = omega^2 M phi,    phi^T M phi = 1    (scipy.linalg.eigh(K, M))

and a mode's modal strain-energy share of element `e` is

    s_e = phi^T K_e phi / phi^T K phi        (sum over the elements = 1)

(the fraction of the mode's strain energy stored in that element: which mesh,
shaft or bearing the mode lives in). docs/systems.md, "Modal analysis and
Campbell diagram", states the same with the thresholds below.

With carrier rotation (`carrier_rotation = true` on a planetary stage) the
linearisation also has the gyroscopic matrix `G` (skew-symmetric, Coriolis) and
the centripetal matrix `Kc` of the stage translations at the nominal speed, and
the undamped modes solve the quadratic eigenproblem

    (lambda^2 M + lambda G + K - Kc) phi = 0

(state space, `scipy.linalg.eig`): lambda = i omega while the mode is stable,
complex shapes, and a real part beyond round-off reported as an instability
(`Modes.unstable`). Without those terms (G = Kc = 0) the symmetric problem
above is solved exactly as before.

A lateral mode's whirl (`Modes.whirl`) is read off its orbit at the body or node of
largest lateral amplitude (every node of a reduced beam shaft, its condensed ones expanded
from the kept nodes and the modal coordinates, `geardyn.rotor.shaft_displacements`)
`|X|^2 + |Y|^2` (X, Y the complex amplitudes of its `x`, `y`,
`x(t) = Re(X e^(i omega t))`), as `geardyn.rotor` does: the whirl ratio
`r = -2 Im(conj(X) Y) / (|X|^2 + |Y|^2)` is +1 for a circle turning from x towards y (with
the spin: every body of a train turns the positive way of its own rotation `th`, and its
lateral frame is the train's x-y plane, so "forward" is counter-clockwise seen from +z for
every shaft, the convention of the eccentricities' `phi = w t + th`; with `[speed] senses =
"physical"` a body turning clockwise has its ratio taken with `-Y`, `point_senses`, so that
"forward" turns with its own spin, clockwise), -1 against it,
0 for a straight line; a mode is lateral when its `x, y, rx, ry` hold at least half its
kinetic energy (a beam node's tilts and a spatial body's alike; a reduced beam shaft's modal
coordinates count with them when their fixed-interface modes bend the shaft). A spatial body's axial `z`
is not lateral: a mode that the axial DOFs dominate has no orbit in the x-y plane, so it is
not lateral and has no whirl (`''`), like a torsional one. Undamped modes without gyroscopic terms are planar (real shapes). For a stage
with carrier rotation the members' DOFs turn with the carrier, and so does their whirl.

The Campbell diagram sets the natural frequencies against the reference speed
beside the excitation lines through the origin (each mesh frequency, orders 1x
and 2x of each body's rotation); a resonance speed is where a line meets a
natural frequency. Without carrier rotation the linearised train has no
speed-dependent term (the eccentric coupling of the mass matrix averages out
over a revolution; the mesh stiffness is its mean), so its natural frequencies
do not change with speed: the lines of the modes are horizontal and the
resonance speeds are in closed form `speed = 60 f_n / c` for a line
`f = c speed / 60`. With carrier rotation `G` grows with the speed and `Kc`
with its square (`s G`, `s^2 Kc`, `s` = speed / nominal speed): the modes are
recomputed at every speed, the frequencies become curves and a resonance is a
bracketed root of `f_n(speed) - c speed / 60` (`Campbell.curves_hz`).
"""

from __future__ import annotations

import dataclasses
import functools
import math
import numbers
import re
from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

import numpy as np

from .._html import block, number, paragraph, scrolled, table
from ..errors import GeardynError, ParameterError
from ..model import compiled
from ..params import ParamSet
from ..rotor.expansion import lateral_modal_dofs, shaft_expansions
from ..system import System

#: A mode is a rigid-body mode (reported at exactly 0 Hz) when its eigenvalue
#: omega^2 is at most RIGID_RTOL times the largest one, i.e. its frequency is
#: below 1e-5 of the highest. The eigensolver's round-off in omega^2 is about
#: n * 1e-16 of the largest (measured on the seed system: 2.9e-16), so this
#: leaves five orders of magnitude either way.
RIGID_RTOL = 1e-10
#: Two frequencies are repeated (one eigenspace) when their omega^2 differ by at
#: most REPEATED_RTOL of the larger; the shapes of a repeated frequency are then
#: chosen to localise the energy (see `Modes`). Measured spread of the seed
#: system's triple mode: 7.2e-15.
REPEATED_RTOL = 1e-8
#: Shares within this relative distance of a mode's largest share tie for "dominant"
#: (a symmetric train puts equal energy in mirror elements; round-off must not pick one).
TIE_RTOL = 1e-9
#: A gyroscopic mode is unstable (divergence or flutter) when its growth rate Re(lambda)
#: exceeds GROWTH_RTOL times the largest |lambda|. The state-space eigensolver's round-off in
#: Re(lambda) of a stable mode is about 1e-16 to 1e-14 of the largest |lambda| (measured on the
#: planetary example at 100 to 30000 r/min of the carrier: 3e-16, repeated planet modes included),
#: and about sqrt(1e-16) = 1e-8 where two modes coalesce (a defective eigenvalue, the onset of
#: an instability), so a growth rate above 1e-6 of the largest |lambda| is not round-off.
GROWTH_RTOL = 1e-6
#: The most speeds a speed-dependent Campbell diagram recomputes the modes at (one
#: eigenproblem of twice the DOFs each).
MAX_GYROSCOPIC_SPEEDS = 2001
#: The shaft orders drawn in a Campbell diagram (multiples of each body's rotation).
SHAFT_ORDERS = (1, 2)
#: The default top of a Campbell diagram's frequency range is FMAX_MARGIN times the lower of
#: the highest excitation line at the top speed (the highest mesh frequency there) and the
#: highest natural frequency: every crossing (on a line, at a natural frequency) lies below
#: both, so all of them are inside with a margin, and the modes just above the lines' reach
#: (near-resonances at the top speed) are shown too.
FMAX_MARGIN = 1.5

#: A beam shaft's node, `SHAFT.nodeK`.
_BEAM_NODE = re.compile(r"(.+)\.node\d+")
#: |whirl ratio| at or below which a lateral mode's orbit is 'planar' (geardyn.rotor's rule).
WHIRL_TOL = 1e-6
#: The whirl ratio at or below which a mode is circular backward: an unbalance (a force turning
#: forward) does not drive it, so its 1x crossing is no critical speed (`Campbell.critical_speeds`).
UNDRIVEN_WHIRL = -(1.0 - 1e-3)
#: The lateral DOFs of a body or node (the tilts of a beam node or a spatial body included; a
#: spatial body's axial z is not lateral): a mode is lateral when they hold at least half its
#: kinetic energy.
_LATERAL = ("x", "y", "rx", "ry", "radial", "tangential")

#: The units of a mass-normalised shape's entry, by the DOF's last label (a spatial body's axial
#: z in m/kg^0.5 as x, y; its tilts rx, ry as a beam node's).
_SHAPE_UNITS = {"x": "m/kg^0.5", "y": "m/kg^0.5", "z": "m/kg^0.5", "th": "rad/(kg m^2)^0.5",
                "rx": "rad/(kg m^2)^0.5", "ry": "rad/(kg m^2)^0.5"}


def compact_elements(elements) -> str:
    """Element names joined by '+', the indices of one indexed element written once, in the order
    of its first appearance: `a[0]+b[0]+a[1]+c` -> `a[0,1]+b[0]+c`."""
    out: dict[str, list[str]] = {}
    for e in elements:
        m = re.fullmatch(r"(.*)\[(\d+)\]", e)
        head, index = (m.group(1), m.group(2)) if m else (e, None)
        out.setdefault(head, [])
        if index is not None and index not in out[head]:
            out[head].append(index)
    return "+".join(f"{h}[{','.join(sorted(i, key=int))}]" if i else h for h, i in out.items())


@dataclass(frozen=True)
class Modes:
    """The undamped modes of a linearised gear train (`geardyn.modes(system)`).

    Attributes (mode `i` is column/row `i`, ascending in frequency):

    - `frequencies_hz` (n,): natural frequencies (Hz); rigid-body modes are 0.0
      exactly (`rigid`), decided by `RIGID_RTOL` (omega^2 below 1e-10 of the largest).
    - `eigenvalues` (n,): omega^2 ((rad/s)^2) as the eigensolver returned them.
    - `shapes` (n_dof, n): mass-normalised mode shapes, `shapes.T @ M @ shapes = I`,
      rows labelled by `dofs` (units m/kg^0.5 for x, y, z; rad/(kg m^2)^0.5 for th, rx, ry).
      Each shape's sign is fixed: the first DOF (in `dofs` order) whose kinetic
      share is at least half of the largest moves positively.
    - `dofs`: the DOF labels `NAME.x`, `NAME.y`, `NAME.th` (a spatial body's `NAME.z`,
      `NAME.rx`, `NAME.ry` besides).
    - `elements`: the element names (`bearing[0]`, `shaft[1]`, `mesh[0]`, as
      the core names them) and `element_bodies` the bodies each one joins.
    - `energy_shares` (n, n_elements): modal strain-energy share of every element;
      each elastic mode's row sums to 1, a rigid mode's row is 0.
    - `kinetic_shares` (n, n_dof): `phi_k (M phi)_k`, each row sums to 1: which
      DOF moves.
    - `rigid` (n,): which modes are rigid-body modes.
    - the kinematics for a Campbell diagram: `reference` (body name),
      `reference_rpm`, `speed_ratios` (body name -> w / w_ref) and `mesh_orders`
      (each mesh's frequency as a multiple of the reference rotation frequency).

    Repeated frequencies are returned repeated (to round-off). Within a repeated
    frequency any M-orthonormal basis of the eigenspace is a valid set of shapes;
    geardyn picks the one that diagonalises the energy of the element whose
    energy varies most across the eigenspace, so each shape lives in as few
    elements as possible and the result does not depend on the eigensolver's
    arbitrary basis (e.g. the seed's three 159 Hz modes: all in bearing 0, all
    in bearing 1, and half in each).

    Gyroscopic modes (a train with carrier rotation, or `from_matrices` with a
    nonzero `gyroscopic=` / `centripetal=`; `gyroscopic` is then True) solve
    `(lambda^2 M + lambda G + K - Kc) phi = 0`:

    - `lambdas` (n,): one eigenvalue lambda (1/s) per mode, `Im lambda >= 0`;
      `frequencies_hz` is `Im lambda / 2 pi` (0.0 for a rigid mode, `|lambda|^2`
      below `RIGID_RTOL` of the largest), `eigenvalues` is `-Re(lambda^2)`
      (omega^2 for a stable mode);
    - `growth_rates` (n,): `Re lambda` (1/s); `unstable` marks the elastic modes
      whose growth rate exceeds `GROWTH_RTOL` of the largest `|lambda|`
      (divergence at 0 Hz, flutter at a nonzero frequency), `stable` is True
      when there is none;
    - `shapes` complex, `phi^H M phi = 1`, the phase fixed so that the first DOF
      whose kinetic share is at least half the largest is real and positive;
      strain-energy shares `Re(phi^H K_e phi) / Re(phi^H K phi)` (the real and
      imaginary parts each contribute their energy), kinetic shares
      `Re(conj(phi_k) (M phi)_k)`; a repeated frequency's shapes M-orthonormal
      and localised as above.

    `at_speed(rpm)` gives the modes at another reference speed (G scaled by
    `rpm / reference_rpm`, Kc by its square); `speed_dependent` says whether the
    modes change with speed at all.
    """

    frequencies_hz: np.ndarray
    eigenvalues: np.ndarray
    shapes: np.ndarray
    dofs: tuple[str, ...]
    elements: tuple[str, ...]
    element_bodies: tuple[str, ...]
    energy_shares: np.ndarray
    kinetic_shares: np.ndarray
    rigid: np.ndarray
    reference: str = ""
    reference_rpm: float = float("nan")
    speed_ratios: Mapping[str, float] | None = None
    #: each body's sense of rotation in the common lateral frame (body name -> +1 counter-clockwise
    #: seen from +z, -1 clockwise; `[speed] senses`): the whirl is read relative to it
    senses: Mapping[str, float] | None = None
    mesh_orders: tuple[float, ...] = ()
    #: each rolling bearing's ball pass over its fixed ring (the varying compliance) as an order
    #: of the reference speed: ((`bearing[i]` (body), order), ...)
    bearing_orders: tuple[tuple[str, float], ...] = ()
    lambdas: np.ndarray | None = None
    #: DOFs beside the `x, y, rx, ry` of bodies and nodes that count as lateral: a reduced beam
    #: shaft's modal coordinates whose fixed-interface modes bend it (`_lateral`)
    lateral_dofs: tuple[str, ...] = ()
    #: each beam shaft's expansion to every node (`geardyn.rotor.expansion.ShaftExpansion`), by name:
    #: a reduced shaft's whirl is read at every node, its condensed ones too (`_whirl_ratios`)
    expansions: Mapping[str, Any] | None = field(default=None, repr=False, compare=False)
    #: the matrices at the reference speed, for `at_speed` (M, K, element parts, G, Kc)
    matrices: Mapping[str, Any] | None = field(default=None, repr=False, compare=False)

    # -- construction -------------------------------------------------------------
    @classmethod
    def from_matrices(cls, M: Any, K: Any, dofs: Sequence[str], elements: Mapping[str, Any] | None = None,
                      *, gyroscopic: Any = None, centripetal: Any = None, **kinematics: Any) -> "Modes":
        """The modes of `K phi = omega^2 M phi` for given matrices (n x n, symmetric;
        M positive definite, K positive semi-definite); `elements` maps element
        names to stiffness contributions that sum to K (default: K itself as one
        element "K"). A ParameterError names a matrix that breaks these rules.

        With `gyroscopic=G` (skew-symmetric) and/or `centripetal=Kc` (symmetric),
        the matrices at the reference speed `reference_rpm`, the modes of
        `(lambda^2 M + lambda G + K - Kc) phi = 0` (see `Modes`); both absent or
        all zero: the symmetric problem above, exactly."""
        n = len(dofs)
        G = None if gyroscopic is None else _skew("gyroscopic", gyroscopic, n)
        Kc = None if centripetal is None else _matrix("centripetal", centripetal, n)
        nominal = None
        if G is not None or Kc is not None:
            G = np.zeros((n, n)) if G is None else G
            Kc = np.zeros((n, n)) if Kc is None else Kc
            nominal = {"G": G, "Kc": Kc, "rpm": float(kinematics.get("reference_rpm", float("nan")))}
        return cls._solve(M, K, dofs, elements, nominal, 1.0, **kinematics)

    @classmethod
    def _solve(cls, M, K, dofs, elements, nominal, scale, **kinematics) -> "Modes":
        """The modes with G scaled by `scale` and Kc by its square (the nominal ones in `nominal`)."""
        M = _matrix("M", M, len(dofs))
        K = _matrix("K", K, len(dofs))
        parts = {"K": K} if elements is None else {str(k): _matrix(f"elements[{k!r}]", v, len(dofs))
                                                   for k, v in elements.items()}
        total = sum(parts.values(), np.zeros_like(K))
        if np.max(np.abs(total - K), initial=0.0) > 1e-12 * np.max(np.abs(K), initial=0.0):
            raise ParameterError(f"invalid elements: their stiffnesses sum to a matrix {np.max(np.abs(total - K)):.6g} "
                                 "away from K; allowed element contributions that sum to K")
        bodies = kinematics.pop("element_bodies", None) or ("",) * len(parts)
        import scipy.linalg  # heavy: imported on first use

        _check_mass(M, dofs)
        matrices = None if nominal is None else {"M": M, "K": K, "parts": parts, **nominal}
        if nominal is not None and (np.any(nominal["G"]) or np.any(nominal["Kc"])) and scale != 0.0:
            G, Kc = scale * nominal["G"], scale * scale * nominal["Kc"]
            return cls._build_gyroscopic(M, K, G, Kc, tuple(dofs), parts, tuple(bodies), matrices, **kinematics)
        lam, phi = scipy.linalg.eigh(K, M)
        out = cls._build(M, K, lam, phi, tuple(dofs), parts, tuple(bodies), **kinematics)
        return out if matrices is None else _replace(out, matrices=matrices)

    @classmethod
    def _build_gyroscopic(cls, M, K, G, Kc, dofs, parts, bodies, matrices, **kinematics) -> "Modes":
        lam, phi = _quadratic_modes(M, K, G, Kc)
        rigid, freq, order = _sorted_modes(lam)
        lam, phi, rigid, freq = lam[order], phi[:, order], rigid[order], freq[order]
        names = tuple(parts)
        Ke = [parts[k] for k in names]
        for group in _clusters(lam ** 2, rigid):
            if len(group) > 1 and not rigid[group[0]]:
                phi[:, group] = _localised_complex(phi[:, group], M, Ke)
        phi = _fix_phases(phi, M)
        kinetic = np.real(np.conj(phi) * (M @ phi)).T
        cphi = np.conj(phi)
        strain = np.real(np.sum(cphi * (K @ phi), axis=0))
        shares = np.zeros((lam.size, len(names)))
        for e, k in enumerate(Ke):
            shares[:, e] = np.real(np.sum(cphi * (k @ phi), axis=0))
        elastic = ~rigid & (strain > 1e-300)
        shares[elastic] /= strain[elastic, None]
        shares[~elastic] = 0.0
        if not (np.all(np.isfinite(lam)) and np.all(np.isfinite(phi))):
            raise GeardynError("modal analysis failed: the eigensolver returned non-finite values")
        omega2 = -np.real(lam ** 2)
        for a in (freq, omega2, phi, shares, kinetic, rigid, lam):
            a.setflags(write=False)
        return cls(frequencies_hz=freq, eigenvalues=omega2, shapes=phi, dofs=dofs, elements=names,
                   element_bodies=bodies, energy_shares=shares, kinetic_shares=kinetic, rigid=rigid, lambdas=lam,
                   matrices=matrices, **kinematics)

    @classmethod
    def _build(cls, M, K, lam, phi, dofs, parts, bodies, **kinematics) -> "Modes":
        top = float(np.max(np.abs(lam))) if lam.size else 0.0
        rigid = np.abs(lam) <= RIGID_RTOL * top
        if np.any(lam < -RIGID_RTOL * top):
            i = int(np.argmin(lam))
            raise ParameterError(f"invalid stiffness matrix K: eigenvalue omega^2 = {lam[i]:.6g} (rad/s)^2 < 0 "
                                 f"(largest {top:.6g}); allowed a positive semi-definite K (springs)")
        names = tuple(parts)
        Ke = [parts[k] for k in names]
        for group in _clusters(lam, rigid):
            if len(group) > 1:
                phi[:, group] = _localised(phi[:, group], Ke)
        phi = _fix_signs(phi, M)
        Mphi = M @ phi
        kinetic = (phi * Mphi).T
        strain = np.einsum("ki,kl,li->i", phi, K, phi)
        shares = np.zeros((lam.size, len(names)))
        for e, k in enumerate(Ke):
            shares[:, e] = np.einsum("ki,kl,li->i", phi, k, phi)
        elastic = ~rigid
        shares[elastic] /= strain[elastic, None]
        shares[rigid] = 0.0
        freq = np.where(rigid, 0.0, np.sqrt(np.where(rigid, 0.0, lam)) / (2.0 * math.pi))
        if not (np.all(np.isfinite(freq)) and np.all(np.isfinite(phi))):
            raise GeardynError("modal analysis failed: the eigensolver returned non-finite values")
        for a in (freq, lam, phi, shares, kinetic, rigid):
            a.setflags(write=False)
        return cls(frequencies_hz=freq, eigenvalues=lam, shapes=phi, dofs=dofs, elements=names, element_bodies=bodies,
                   energy_shares=shares, kinetic_shares=kinetic, rigid=rigid, **kinematics)

    # -- per mode -------------------------------------------------------------------
    def __len__(self) -> int:
        return int(self.frequencies_hz.size)

    def shape(self, i: int) -> dict[str, float]:
        """Mode `i`'s mass-normalised shape by DOF label (complex values for gyroscopic modes)."""
        cast = complex if self.gyroscopic else float
        return dict(zip(self.dofs, map(cast, self.shapes[:, i])))

    # -- gyroscopic modes -------------------------------------------------------------
    @property
    def gyroscopic(self) -> bool:
        """Whether these are the modes of the quadratic (gyroscopic) eigenproblem."""
        return self.lambdas is not None

    @property
    def growth_rates(self) -> np.ndarray:
        """`Re lambda` of every mode (1/s): zeros for the symmetric problem."""
        return np.zeros(len(self)) if self.lambdas is None else self.lambdas.real.copy()

    @property
    def unstable(self) -> np.ndarray:
        """The elastic modes whose growth rate exceeds `GROWTH_RTOL` of the largest |lambda|."""
        if self.lambdas is None:
            return np.zeros(len(self), dtype=bool)
        top = float(np.max(np.abs(self.lambdas))) if len(self) else 0.0
        return ~self.rigid & (self.lambdas.real > GROWTH_RTOL * top)

    @property
    def stable(self) -> bool:
        """True when no mode is unstable."""
        return not bool(np.any(self.unstable))

    @functools.cached_property
    def whirl_ratios(self) -> np.ndarray:
        """Each mode's whirl ratio `-2 Im(conj(X) Y) / (|X|^2 + |Y|^2)` at the body or node of
        largest lateral amplitude (+1: a forward circle, -1: a backward one, 0: a line; 0 for a
        mode that is not lateral and for a rigid one). See the module notes."""
        return _whirl_ratios(self)

    @functools.cached_property
    def whirl(self) -> np.ndarray:
        """Each mode's whirl direction: 'forward', 'backward' or 'planar' for a lateral mode
        (`x, y, rx, ry` holding at least half its kinetic energy), '' for the others and the
        rigid ones (`WHIRL_TOL` decides 'planar')."""
        r = self.whirl_ratios
        out = np.where(r > WHIRL_TOL, "forward", np.where(r < -WHIRL_TOL, "backward", "planar"))
        out = np.where(_lateral(self) & ~self.rigid, out, "")
        out.setflags(write=False)
        return out

    @property
    def speed_dependent(self) -> bool:
        """Whether the modes change with speed (a nonzero gyroscopic or centripetal matrix)."""
        mat = self.matrices
        return mat is not None and (bool(np.any(mat["G"]) or np.any(mat["Kc"])) or mat.get("at_speed") is not None)

    def frequencies_at(self, rpm: float) -> np.ndarray:
        """The natural frequencies (Hz, ascending) at the reference speed `rpm`, as `at_speed(rpm)`
        gives them, from the eigenvalues alone (no shapes: what a root search needs)."""
        mat = self.matrices
        rpm = float(rpm)
        if (not self.speed_dependent or not (math.isfinite(rpm) and rpm > 0) or mat.get("at_speed") is not None
                or not (math.isfinite(mat["rpm"]) and mat["rpm"] > 0)):
            return self.at_speed(rpm).frequencies_hz  # speed 0, or at_speed's error naming the value
        x = rpm / mat["rpm"]
        lam, _ = _quadratic_modes(mat["M"], mat["K"], x * mat["G"], x * x * mat["Kc"], vectors=False)
        _, freq, order = _sorted_modes(lam)
        return freq[order]

    def at_speed(self, rpm: float) -> "Modes":
        """The modes at the reference speed `rpm` (r/min, >= 0): G scaled by `rpm / reference_rpm`,
        Kc by its square (speed 0: the symmetric problem). The modes themselves without
        speed-dependent terms."""
        rpm = float(rpm)
        if not (math.isfinite(rpm) and rpm >= 0):
            raise ParameterError(f"invalid speed {rpm!r} r/min: allowed a finite speed >= 0")
        if not self.speed_dependent:
            return self
        mat = self.matrices
        if mat.get("at_speed") is not None:  # speed-dependent bearings: the train linearized at that speed
            return mat["at_speed"](rpm)
        if not (math.isfinite(mat["rpm"]) and mat["rpm"] > 0):
            raise ParameterError(f"invalid reference_rpm = {mat['rpm']!r}: scaling the gyroscopic and centripetal "
                                 "matrices to another speed needs the positive speed (r/min) they belong to")
        kin = {"element_bodies": self.element_bodies, "reference": self.reference, "reference_rpm": rpm,
               "speed_ratios": self.speed_ratios, "senses": self.senses, "mesh_orders": self.mesh_orders,
               "lateral_dofs": self.lateral_dofs, "expansions": self.expansions}
        nominal = {"G": mat["G"], "Kc": mat["Kc"], "rpm": mat["rpm"]}
        return Modes._solve(mat["M"], mat["K"], self.dofs, mat["parts"], nominal, rpm / mat["rpm"], **kin)

    def dominant_element(self, i: int) -> str:
        """The element holding most of mode `i`'s strain energy ("rigid" for a rigid-body mode);
        elements with equal shares (to `TIE_RTOL`, e.g. mirror bearings) joined by "+"."""
        if self.rigid[i] or not self.elements:
            return "rigid"
        return "+".join(self.elements[k] for k in _ties(self.energy_shares[i]))

    def dominant_dof(self, i: int) -> str:
        """The DOF with the largest kinetic share of mode `i` (equal shares joined by "+")."""
        return "+".join(self.dofs[k] for k in _ties(self.kinetic_shares[i]))

    @property
    def labels(self) -> list[str]:
        """One label per mode: dominant element and dominant DOF, e.g. "mesh[0] gear1.th"."""
        return [f"{self.dominant_element(i)} {self.dominant_dof(i)}" for i in range(len(self))]

    @property
    def clusters(self) -> list[list[int]]:
        """The modes grouped by repeated frequency (ascending; rigid modes form one group)."""
        return _clusters(self.eigenvalues if self.lambdas is None else self.lambdas ** 2, self.rigid)

    def table(self) -> str:
        """A text table: frequency, dominant element (share), dominant DOF (kinetic share)."""
        whirl = self.gyroscopic and bool(np.any(self.whirl != ""))
        rows = [f"{'mode':>4}  {'frequency (Hz)':>14}  {'dominant element (strain-energy share)':<56}  "
                f"{'dominant DOF (kinetic share)':<32}{'  whirl (ratio)' if whirl else ''}".rstrip()]
        for i in range(len(self)):
            if self.rigid[i]:
                el = "rigid-body mode"
            else:
                es = _ties(self.energy_shares[i])
                bodies = ", ".join(self.element_bodies[e] for e in es if self.element_bodies[e])
                each = " each" if len(es) > 1 else ""
                el = (f"{compact_elements(self.elements[e] for e in es)}{f' ({bodies})' if bodies else ''} "
                      f"{self.energy_shares[i, es[0]]:.2f}{each}")
            ks = _ties(self.kinetic_shares[i])
            each = " each" if len(ks) > 1 else ""
            dof = f"{'+'.join(self.dofs[k] for k in ks)} {self.kinetic_shares[i, ks[0]]:.2f}{each}"
            # a planar orbit's ratio is round-off (-2.1e-15): not printed
            turn = (f"  {self.whirl[i]}" + ("" if self.whirl[i] == "planar" else f" ({self.whirl_ratios[i]:+.2g})")
                    if whirl and self.whirl[i] else "")
            rows.append(f"{i:>4}  {self.frequencies_hz[i]:>14.3f}  {el:<56}  {dof:<32}{turn}".rstrip())
        if self.gyroscopic:
            rows.append(self.stability_line())
        return "\n".join(rows)

    def stability_line(self) -> str:
        """One line on the gyroscopic modes' stability: the unstable modes with their growth rates,
        or the largest growth rate of a stable set."""
        at = f"gyroscopic modes at {self.reference_rpm:g} r/min of {self.reference or 'the reference'}"
        bad = np.flatnonzero(self.unstable)
        if bad.size == 0:
            g = float(np.max(np.abs(self.growth_rates[~self.rigid]), initial=0.0))
            return f"{at}: stable (largest |Re lambda| {g:.3g} 1/s, round-off)"
        kinds = [f"mode {i} {'divergence' if self.frequencies_hz[i] == 0 else 'flutter'} "
                 f"(growth rate {self.growth_rates[i]:.6g} 1/s)" for i in bad]
        return f"{at}: UNSTABLE, {len(bad)} mode{'s' if len(bad) > 1 else ''}: {'; '.join(kinds)}"

    def _repr_html_(self) -> str:
        """The modes in a notebook: frequency (Hz), the element holding the strain energy and
        the DOF that moves most, with their shares (the first 40 modes)."""
        HTML_ROWS = 40
        rows = []
        for i in range(min(len(self), HTML_ROWS)):
            el = "rigid-body mode" if self.rigid[i] else self.dominant_element(i)
            share = "" if self.rigid[i] or not self.elements else number(float(np.max(self.energy_shares[i])), 2)
            row = [i, number(float(self.frequencies_hz[i]), 6), el, share, self.dominant_dof(i),
                   number(float(np.max(self.kinetic_shares[i])), 2)]
            if self.gyroscopic:
                row += [number(float(self.growth_rates[i]), 3), str(self.whirl[i])]
            rows.append(row)
        header = ["mode", "frequency (Hz)", "dominant element", "strain-energy share", "dominant DOF", "kinetic share"]
        if self.gyroscopic:
            header += ["growth rate (1/s)", "whirl"]
        parts = [scrolled(table(header, rows))]
        if len(self) > HTML_ROWS:
            parts.append(paragraph(f"... and {len(self) - HTML_ROWS} more modes (all of them: str(modes))"))
        if self.gyroscopic:
            parts.append(paragraph(self.stability_line()))
        at = f" at {self.reference_rpm:g} r/min" if self.gyroscopic and math.isfinite(self.reference_rpm) else ""
        return block(f"Modes: {len(self)} modes of {len(self.dofs)} DOF{at}", *parts)

    def __str__(self) -> str:
        return self.table()

    def to_dict(self) -> dict[str, Any]:
        """A JSON-ready record: `frequencies_hz` (ascending), `labels`, `rigid`,
        `shapes` (DOF label -> one value per mode) with `shape_units`,
        `energy_shares` (element -> one share per mode), the kinematics; `gyroscopic`,
        and for gyroscopic modes `shapes` as real parts beside `shapes_imag`,
        `growth_rates_per_s` (Re lambda), `unstable` (per mode) and `stable`."""
        out = self._record(self.shapes.real if self.gyroscopic else self.shapes)
        if self.gyroscopic:
            out.update({
                "shapes_imag": {d: [float(v) for v in self.shapes[k].imag] for k, d in enumerate(self.dofs)},
                "growth_rates_per_s": [float(g) for g in self.growth_rates],
                "whirl": [str(w) for w in self.whirl],
                "whirl_ratios": [float(r) for r in self.whirl_ratios],
                "unstable": [bool(u) for u in self.unstable],
                "stable": self.stable,
            })
        return out

    def _record(self, shapes: np.ndarray) -> dict[str, Any]:
        return {
            "gyroscopic": self.gyroscopic,
            "frequencies_hz": [float(f) for f in self.frequencies_hz],
            "labels": self.labels,
            "rigid": [bool(r) for r in self.rigid],
            "dominant_element": [self.dominant_element(i) for i in range(len(self))],
            "dominant_dof": [self.dominant_dof(i) for i in range(len(self))],
            "shapes": {d: [float(v) for v in shapes[k]] for k, d in enumerate(self.dofs)},
            "shape_units": {d: _SHAPE_UNITS.get(d.rsplit(".", 1)[-1], "") for d in self.dofs},
            "energy_shares": {e: [float(v) for v in self.energy_shares[:, j]] for j, e in enumerate(self.elements)},
            "element_bodies": dict(zip(self.elements, self.element_bodies)),
            "reference": self.reference,
            "reference_rpm": self.reference_rpm,
            "speed_ratios": dict(self.speed_ratios or {}),
            **({"senses": dict(self.senses)} if self.senses and any(v < 0 for v in self.senses.values()) else {}),
            "mesh_orders": list(self.mesh_orders),
        }


@dataclass(frozen=True)
class Excitation:
    """A line of the Campbell diagram through the origin: frequency
    `order * (reference speed in r/min) / 60` Hz. `order` counts cycles per
    revolution of the reference body."""

    name: str
    order: float
    kind: str  # "mesh", "ball pass" (a rolling bearing's) or "shaft order"


@dataclass(frozen=True)
class Resonance:
    """Where an excitation line meets a natural frequency: the reference speed
    (r/min), the frequency (Hz), the modes at that frequency (one list for a
    repeated frequency) and the excitation."""

    speed_rpm: float
    frequency_hz: float
    modes: tuple[int, ...]
    excitation: str
    order: float
    #: the whirl of the modes at the crossing ('forward', 'backward', 'planar'; '' for modes that
    #: are not lateral; several joined by '+')
    whirl: str = ""
    #: the largest whirl ratio of those modes (`Modes.whirl_ratios`; 0 for modes that are not lateral)
    whirl_ratio: float = 0.0

    def to_dict(self) -> dict[str, Any]:
        return {"speed_rpm": self.speed_rpm, "frequency_hz": self.frequency_hz, "modes": list(self.modes),
                "excitation": self.excitation, "order": self.order, "whirl": self.whirl,
                "whirl_ratio": self.whirl_ratio}


@dataclass(frozen=True)
class Campbell:
    """The data of a Campbell diagram over the reference speeds `speeds_rpm`:
    the modes (at the train's reference speed), the excitation lines and the
    resonances inside the speed range, by speed.

    Without speed-dependent terms the natural frequencies are the same at every
    speed (see the module notes) and `curves_hz` is None. With carrier rotation
    (`modes.speed_dependent`) the modes are recomputed at every speed:
    `curves_hz` (n_speeds, n_modes) holds the frequencies at each speed
    (ascending at each speed, so curve `k` is the k-th frequency),
    `growth_rates` (n_speeds, n_modes) their `Re lambda` (1/s) and `unstable`
    (n_speeds,) marks the speeds where some mode is unstable, `whirl` (n_speeds, n_modes)
    each curve's whirl direction at each speed (`Modes.whirl`).

    `critical_speeds` are the resonances an unbalance or a mesh drives: the crossings of the
    1x lines (each body's rotation) with every mode but a circular backward one, and every
    mesh line's crossing."""

    modes: Modes
    speeds_rpm: np.ndarray
    excitations: tuple[Excitation, ...]
    resonances: tuple[Resonance, ...]
    curves_hz: np.ndarray | None = None
    growth_rates: np.ndarray | None = None
    unstable: np.ndarray | None = None
    fmax_hz: float | None = None
    whirl: np.ndarray | None = None

    def __post_init__(self):
        if self.fmax_hz is None:  # a Campbell made by hand gets the default range
            object.__setattr__(self, "fmax_hz", default_fmax(self.modes, self.speeds_rpm, self.excitations,
                                                             self.curves_hz))

    @property
    def critical_speeds(self) -> tuple[Resonance, ...]:
        """The resonances an unbalance or a mesh drives, by speed: the crossings of the 1x lines
        with every mode but a circular backward one (whirl ratio at most `UNDRIVEN_WHIRL`: a
        force turning forward has no part in it; an elliptic orbit, backward or not, has a
        forward part of `(1 + r) / 2` of its energy and is driven) and every mesh line's crossing."""
        def driven(r: Resonance) -> bool:
            kind = next((e.kind for e in self.excitations if e.name == r.excitation), "")
            if kind == "mesh":
                return True
            return (kind == "shaft order" and r.order > 0 and r.excitation.startswith("1x ")
                    and r.whirl_ratio > UNDRIVEN_WHIRL)
        return tuple(r for r in self.resonances if driven(r))

    @property
    def modes_above(self) -> int:
        """How many modes lie above the frequency range `fmax_hz` (counted with their
        multiplicity; with curves, those above it at every speed): not drawn in the diagram."""
        if self.curves_hz is not None:
            return int(np.sum(np.all(self.curves_hz > self.fmax_hz, axis=0)))
        m = self.modes
        return sum(len(g) for g in m.clusters
                   if not m.rigid[g[0]] and float(np.mean(m.frequencies_hz[g])) > self.fmax_hz)

    def table(self) -> str:
        """The resonances as text: speed, frequency, modes, excitation (and where the modes are unstable)."""
        lo, hi = self.speeds_rpm[0], self.speeds_rpm[-1]
        head = (f"resonances of {self.modes.reference} from {lo:g} to {hi:g} r/min: {len(self.resonances)} "
                f"(frequencies up to {self.fmax_hz:.6g} Hz; {self.modes_above} modes above)")
        rows = [head] + [f"  {r.speed_rpm:10.1f} r/min  {r.frequency_hz:10.3f} Hz  mode {','.join(map(str, r.modes))}"
                         f"  {r.excitation}{f'  ({r.whirl} whirl)' if r.whirl else ''}" for r in self.resonances]
        if self.unstable is not None:
            bad = self.speeds_rpm[self.unstable]
            rows.append("gyroscopic modes: stable at every speed" if bad.size == 0 else
                        f"gyroscopic modes: UNSTABLE at {bad.size} of {self.speeds_rpm.size} speeds, "
                        f"from {bad[0]:g} to {bad[-1]:g} r/min (largest growth rate "
                        f"{float(np.max(self.growth_rates[self.unstable])):.6g} 1/s)")
        return "\n".join(rows)

    def to_dict(self) -> dict[str, Any]:
        out = {"reference": self.modes.reference,
               "speeds_rpm": [float(self.speeds_rpm[0]), float(self.speeds_rpm[-1]), int(self.speeds_rpm.size)],
               "excitations": [{"name": e.name, "order": e.order, "kind": e.kind} for e in self.excitations],
               "resonances": [r.to_dict() for r in self.resonances],
               "critical_speeds": [r.to_dict() for r in self.critical_speeds],
               "fmax_hz": float(self.fmax_hz), "modes_above_fmax": self.modes_above}
        if self.curves_hz is not None:
            out.update({"speed_dependent": True, "speeds": [float(v) for v in self.speeds_rpm],
                        "curves_hz": [[float(f) for f in row] for row in self.curves_hz],
                        "growth_rates_per_s": [[float(g) for g in row] for row in self.growth_rates],
                        "unstable": [bool(u) for u in self.unstable]})
            if self.whirl is not None:
                out["whirl"] = [[str(w) for w in row] for row in self.whirl]
        return out


# -- public functions --------------------------------------------------------------
def modes(system: System) -> Modes:
    """The undamped modes of a gear train linearised at its mean mesh stiffness with
    every mesh in contact (see `Modes`): natural frequencies (Hz, ascending, rigid-body
    modes as 0), mass-normalised shapes by DOF, each element's strain-energy share.

    `system` is a `geardyn.System` (`geardyn.load_system(path)`); the hand-written
    presets are not trains (the seed system as one: examples/zhou2015.toml)."""
    if isinstance(system, ParamSet):
        raise ParameterError(
            f"invalid argument 'system': the preset model '{system.model}' is not a gear train; modal analysis "
            "takes a geardyn.System, e.g. geardyn.load_system('examples/zhou2015.toml') (the seed system as a train)")
    if not isinstance(system, System):
        raise ParameterError(f"invalid argument 'system' = {type(system).__name__}: allowed a gear train "
                             "(geardyn.System, e.g. geardyn.load_system(path))")
    return system._memo("modes", lambda: _modes_of(system))


def campbell(system: System | Modes, speeds_rpm: Any, orders: Sequence[int] = SHAFT_ORDERS, *,
             fmax: float | None = None) -> Campbell:
    """The Campbell diagram's data over the reference speeds `speeds_rpm` (r/min,
    ascending, >= 0) and the frequencies up to `fmax` (Hz): the modes, one excitation
    line per mesh and per shaft order (`orders` times each distinct body speed) and the
    resonance speeds in the range (closed form `60 f_n / order`, one per distinct elastic
    frequency and line, at most `fmax`).

    `fmax` None (the default) is `FMAX_MARGIN` (1.5) times the lower of the highest
    excitation line at the top speed and the highest natural frequency (`default_fmax`):
    every crossing is inside. A smaller `fmax` drops the modes and crossings above it
    (`Campbell.modes_above` counts those modes).

    With carrier rotation (`Modes.speed_dependent`) the modes are recomputed at
    every speed (at most `MAX_GYROSCOPIC_SPEEDS`) and a resonance is a root of
    `f_k(speed) - order speed / 60` bracketed between two speeds of the grid where
    it changes sign and solved to 1e-10 r/min relative (Brent's method on the modes
    recomputed at each trial speed); frequencies repeated at the root (to
    `REPEATED_RTOL`) give one resonance."""
    m = system if isinstance(system, Modes) else modes(system)
    s = np.asarray(speeds_rpm, dtype=float)
    if s.ndim != 1 or s.size < 2 or not np.all(np.isfinite(s)) or s[0] < 0 or np.any(np.diff(s) <= 0):
        raise ParameterError(f"invalid speeds_rpm (r/min): allowed at least 2 finite ascending speeds >= 0, got "
                             f"{np.array2string(s.ravel()[:5])}")
    if not m.speed_ratios:
        raise ParameterError("a Campbell diagram needs the train's kinematics: modes(system) of a geardyn.System")
    if fmax is not None:
        try:
            ok = (isinstance(fmax, numbers.Real) and not isinstance(fmax, (bool, np.bool_))
                  and math.isfinite(float(fmax)) and float(fmax) > 0)
        except (TypeError, ValueError):
            ok = False
        if not ok:
            raise ParameterError(f"invalid fmax = {fmax!r} (Hz): allowed a finite frequency > 0, or None for the "
                                 f"default range ({FMAX_MARGIN:g} x the lower of the highest excitation line at the "
                                 "top speed and the highest natural frequency)")
        fmax = float(fmax)
    ex = excitations(m, orders)
    if m.speed_dependent:
        return _campbell_speed_dependent(m, s, ex, fmax)
    fmax = default_fmax(m, s, ex) if fmax is None else fmax
    lo, hi = float(s[0]), float(s[-1])
    res = []
    for group in m.clusters:
        if m.rigid[group[0]]:
            continue
        f = float(np.mean(m.frequencies_hz[group]))
        if f > fmax:
            continue
        for e in ex:
            v = 60.0 * f / e.order
            if lo <= v <= hi:
                # real (non-gyroscopic) modes are all planar: no whirl to name
                whirl = _joined(m.whirl[group]) if m.gyroscopic else ""
                res.append(Resonance(v, f, tuple(group), e.name, e.order, whirl, float(np.max(m.whirl_ratios[group]))))
    res.sort(key=lambda r: (r.speed_rpm, r.frequency_hz, r.excitation))
    return Campbell(m, s, tuple(ex), tuple(res), fmax_hz=fmax)


def default_fmax(m: Modes, speeds_rpm: Any, ex: Sequence[Excitation], curves_hz: np.ndarray | None = None) -> float:
    """The default top of the Campbell diagram's frequency range (Hz): `FMAX_MARGIN` times
    the lower of the highest excitation line at the top speed (`order * speed / 60`, the
    highest mesh frequency there) and the highest elastic natural frequency (over the speeds
    with `curves_hz`). A crossing lies on a line and at a natural frequency, so below both:
    all of them are inside."""
    line = max([e.order for e in ex] + [0.0]) * float(np.asarray(speeds_rpm)[-1]) / 60.0
    f = np.asarray(curves_hz if curves_hz is not None else m.frequencies_hz, dtype=float)
    top = float(np.max(f, initial=0.0))
    reach = min(line, top) if line > 0 and top > 0 else max(line, top)
    return FMAX_MARGIN * reach if reach > 0 else 1.0


def _campbell_speed_dependent(m: Modes, s: np.ndarray, ex: list[Excitation], fmax: float | None) -> Campbell:
    if s.size > MAX_GYROSCOPIC_SPEEDS:
        raise ParameterError(f"invalid speeds_rpm: {s.size} speeds; allowed at most {MAX_GYROSCOPIC_SPEEDS} when the "
                             "modes depend on speed (carrier rotation: one eigenproblem per speed)")
    import scipy.optimize  # heavy: imported on first use

    at = [m.at_speed(v) for v in s]
    curves = np.array([a.frequencies_hz for a in at])
    whirl = np.array([a.whirl for a in at])
    growth = np.array([a.growth_rates for a in at])
    rigid = np.array([a.rigid for a in at])
    unstable = np.array([not a.stable for a in at])
    fmax = default_fmax(m, s, ex, curves) if fmax is None else fmax
    res: list[Resonance] = []
    for e in ex:
        for k in range(curves.shape[1]):
            g = curves[:, k] - e.order * s / 60.0
            for j in range(s.size - 1):
                if rigid[j, k] or rigid[j + 1, k] or e.order * float(s[j]) / 60.0 > fmax:
                    continue  # (the line is above fmax from s[j] on: so is a crossing)
                if g[j] == 0.0 or (g[j] > 0) != (g[j + 1] > 0) and g[j + 1] != 0.0:
                    if g[j] == 0.0:
                        v = float(s[j])
                    else:
                        v = scipy.optimize.brentq(lambda x: m.frequencies_at(x)[k] - e.order * x / 60.0,
                                                  float(s[j]), float(s[j + 1]), xtol=1e-10 * float(s[j + 1]),
                                                  rtol=1e-14)
                    f = e.order * v / 60.0
                    res.append(Resonance(v, f, (k,), e.name, e.order))
            if g[-1] == 0.0 and not rigid[-1, k]:
                res.append(Resonance(float(s[-1]), e.order * float(s[-1]) / 60.0, (k,), e.name, e.order))
    merged: list[Resonance] = []
    for r in sorted((r for r in res if r.frequency_hz <= fmax), key=lambda r: (r.excitation, r.speed_rpm, r.modes)):
        last = merged[-1] if merged else None
        if (last is not None and last.excitation == r.excitation
                and abs(last.speed_rpm - r.speed_rpm) <= 1e-8 * max(abs(r.speed_rpm), 1.0)
                and abs(last.frequency_hz ** 2 - r.frequency_hz ** 2) <= REPEATED_RTOL * r.frequency_hz ** 2):
            merged[-1] = Resonance(last.speed_rpm, last.frequency_hz, last.modes + r.modes, r.excitation, r.order)
        else:
            merged.append(r)
    merged.sort(key=lambda r: (r.speed_rpm, r.frequency_hz, r.excitation))
    merged = [_with_whirl(r, m.at_speed(r.speed_rpm)) for r in merged]
    for a in (curves, growth, unstable, whirl):
        a.setflags(write=False)
    return Campbell(m, s, tuple(ex), tuple(merged), curves, growth, unstable, fmax, whirl)


def excitations(m: Modes, orders: Sequence[int] = SHAFT_ORDERS) -> list[Excitation]:
    """The excitation lines: each mesh's frequency, each rolling bearing's ball pass over its
    fixed ring (the varying compliance), then `orders` of each distinct body speed (bodies
    turning at one speed share a line, named by all of them)."""
    out: list[Excitation] = []
    stages: set[str] = set()
    for e, b, c in zip([x for x in m.elements if _is_mesh(x)],
                       [b for x, b in zip(m.elements, m.element_bodies) if _is_mesh(x)], m.mesh_orders):
        if e.startswith("planetary["):  # every mesh of a stage has its one mesh frequency: one line
            stage = e.split(".", 1)[0]
            if stage not in stages:
                stages.add(stage)
                out.append(Excitation(f"{stage} meshes ({b.split('-')[0].rsplit('_', 1)[0]})", float(c), "mesh"))
            continue
        out.append(Excitation(f"{e} ({b})", float(c), "mesh"))
    out += [Excitation(f"ball pass {name}", float(order), "ball pass") for name, order in m.bearing_orders]
    speeds: dict[float, list[str]] = {}
    for name, r in (m.speed_ratios or {}).items():
        if r > 0:  # a beam shaft's nodes turn together: the shaft's name once
            node = _BEAM_NODE.fullmatch(name)
            name = node.group(1) if node else name
            if name not in speeds.setdefault(r, []):
                speeds[r].append(name)
    for k in orders:
        if not (isinstance(k, (int, np.integer)) and k >= 1):
            raise ParameterError(f"invalid orders entry {k!r}: allowed whole numbers >= 1")
        for r, names in sorted(speeds.items(), reverse=True):
            out.append(Excitation(f"{k}x {_names(names)}", float(k * r), "shaft order"))
    return out


# -- internals ---------------------------------------------------------------------
def _names(names: list[str]) -> str:
    return ", ".join(names) if len(names) <= 3 else f"{', '.join(names[:3])} +{len(names) - 3}"


def _refuse_circulatory(d: dict, lin: Mapping[str, Any]) -> None:
    """A ParameterError naming the first bearing whose stiffness is not symmetric (kxy != kyx: a
    circulatory force, which the undamped modes of a conservative system cannot hold)."""
    for name, k in lin["elements"].items():
        if not name.startswith("bearing["):
            continue
        k = np.asarray(k)
        off = np.max(np.abs(k - k.T), initial=0.0)
        if off > 1e-12 * np.max(np.abs(k), initial=0.0):
            i = int(name[len("bearing["):-1])
            e = d["bearing"][i]
            r, c = np.unravel_index(int(np.argmax(np.abs(k - k.T))), k.shape)
            table = e.get("speed_table") or {}
            key, value = next(((f"speed_table.{n}", list(table[n])) for n in ("kxy", "kyx") if n in table),
                              ("kxy" if e.get("kxy") is not None else "kyx", e.get("kxy") if e.get("kxy") is not None
                               else e.get("kyx")))
            raise ParameterError(f"invalid key 'bearing[{i}].{key}' = {value!r}: the undamped modes (geardyn.modes, "
                                 "and the natural frequencies of a run-up) "
                                 f"need a conservative stiffness, and bearing[{i}] has kxy = {k[r, c]:.6g} != kyx = "
                                 f"{k[c, r]:.6g} N/m at the operating point (a circulatory force); allowed kxy = kyx "
                                 "here, or geardyn.analysis.damped.damped_modes(system) for the whirl frequencies and growth "
                                 "rates of the non-conservative, damped system (geardyn.analysis.damped.damped_campbell"
                                 "(system, speeds_rpm) for its Campbell diagram and critical speeds; at the "
                                 "command line: geardyn modes --damped)")


def _speed_tables(system: System, d: dict, out: Modes) -> Modes:
    """With a bearing's coefficients over speed (`speed_table`): the modes recomputed at each
    speed from the train linearized there (`Modes.at_speed`, a speed-dependent Campbell diagram)."""
    if not any(e.get("speed_table") is not None for e in d["bearing"]):
        return out
    ref = system.speed_rpm

    def at(rpm: float) -> Modes:
        return out if rpm == ref else modes(system.replace({"speed.rpm": rpm}))

    return _replace(out, matrices={**(out.matrices or {"G": 0.0, "Kc": 0.0, "rpm": ref}), "at_speed": at})


def _modes_of(system: System) -> Modes:
    lin = compiled(system).linearization()
    d = system.to_dict()
    _refuse_circulatory(d, lin)
    bodies = []
    for name in lin["elements"]:
        if name.startswith("planetary["):
            bodies.append(_stage_element_bodies(d, name))
            continue
        kind, j = name[:-1].split("[")
        el = d[kind][int(j)]  # the element names are the description's key paths (bearing[0], mesh[1])
        # a beam shaft is named by its name (its nodes carry the bodies), a torsional one by its two bodies
        bodies.append({"bearing": lambda: el["body"] or el["at"], "coupling": lambda: f"{el['a']}-{el['b']}",
                       "shaft": lambda: el["name"] if el.get("kind") == "beam" else f"{el['body_a']}-{el['body_b']}",
                       "mesh": lambda: f"{el['gear_a']}-{el['gear_b']}"}[kind]())
    # carrier rotation: G and Kc at the nominal speed (zero without it: the symmetric problem);
    # the circulatory term of the supports' damping is damping, not used for undamped modes
    rotation = {k: lin[v] for k, v in (("gyroscopic", "gyroscopic"), ("centripetal", "centripetal")) if v in lin}
    # a rolling bearing's varying compliance excites at the balls' pass over its fixed ring
    passes = tuple((f"{name} ({d['bearing'][int(name[len('bearing['):-1])]['body']})",
                    fr["BPFI" if d["bearing"][int(name[len("bearing["):-1])]["rotating"] == "outer" else "BPFO"]
                    / system.f_r) for name, fr in system.bearing_frequencies().items())
    # a reference body at a beam node is named by the body (the node is its DOF group)
    reference = next((b["name"] for b in d["body"] if b.get("at") == lin["reference"]), lin["reference"])
    return _speed_tables(system, d, Modes.from_matrices(
        lin["M"], lin["K"], lin["labels"], lin["elements"], element_bodies=tuple(bodies), reference=reference,
        reference_rpm=system.speed_rpm, speed_ratios=dict(lin["speed_ratios"]), senses=dict(lin.get("senses", ())),
        mesh_orders=tuple(lin["mesh_orders"]), bearing_orders=passes, lateral_dofs=lateral_modal_dofs(system), expansions=shaft_expansions(system),
        **rotation))


def _with_whirl(r: Resonance, at: Modes) -> Resonance:
    """The resonance with the whirl of its modes in `at` (the modes at its speed)."""
    k = list(r.modes)
    return dataclasses.replace(r, whirl=_joined(at.whirl[k]), whirl_ratio=float(np.max(at.whirl_ratios[k])))


def _joined(whirls: Any) -> str:
    """The distinct whirl directions of some modes, in order, joined by '+' ('' for none)."""
    return "+".join(dict.fromkeys(str(w) for w in whirls if w))


def _lateral(m: "Modes") -> np.ndarray:
    """Which modes are lateral: their `x, y, rx, ry` (a stage member's radial, tangential; a reduced
    beam shaft's modal coordinates of its bending fixed-interface modes, `lateral_dofs`) hold at
    least half the kinetic energy."""
    extra = set(getattr(m, "lateral_dofs", ()) or ())
    cols = [k for k, d in enumerate(m.dofs) if d.rsplit(".", 1)[-1] in _LATERAL or d in extra]
    if not cols:
        return np.zeros(len(m), dtype=bool)
    return np.sum(m.kinetic_shares[:, cols], axis=1) >= 0.5


def _whirl_ratios(m: "Modes") -> np.ndarray:
    """The whirl ratio of every mode at its body or node of largest |X|^2 + |Y|^2 (see `Modes.whirl_ratios`)."""
    where = {d: k for k, d in enumerate(m.dofs)}
    pairs = [(k, where[d[:-2] + ".y"]) for k, d in enumerate(m.dofs) if d.endswith(".x") and d[:-2] + ".y" in where]
    reduced = [e for e in (getattr(m, "expansions", None) or {}).values() if e.reduced and {"x", "y"} <= set(e.dofs)]
    if reduced and len(m):
        # a reduced shaft's nodes all of them, from the kept ones and its modal coordinates
        own = {f"{e.name}.node{j}" for e in reduced for j in e.kept}
        pairs = [(a, b) for a, b in pairs if m.dofs[a][:-2] not in own]
        sense = point_senses(m, [m.dofs[a][:-2] for a, _ in pairs])[:, None]
        X, Y = [m.shapes[[a for a, _ in pairs]]], [sense * m.shapes[[b for _, b in pairs]]]
        for e in reduced:
            q = e.expand(m.shapes.T, m.dofs, absent=set(e.block) - set(where))
            X.append(q[:, :, e.dofs.index("x")].T)
            Y.append(point_senses(m, [f"{e.name}.node0"])[0] * q[:, :, e.dofs.index("y")].T)
        out = _orbit_ratios(np.concatenate(X), np.concatenate(Y))
    else:
        out = _pair_ratios(m, pairs)
    # a spatial body's tilts (rx, ry): the axis' tip (ry, -rx) turns as (rx, ry) do, so the same
    # ratio of (RX, RY); read there for the modes whose spatial tilts hold more kinetic energy
    # than every x, y (a beam node's tilts follow its x, y, which are read)
    tilts = [(where[d[:-2] + ".rx"], where[d[:-2] + ".ry"]) for d in m.dofs
             if d.endswith(".z") and d[:-2] + ".rx" in where and d[:-2] + ".ry" in where]
    if tilts and len(m):
        xy = [k for k, d in enumerate(m.dofs) if d.rsplit(".", 1)[-1] in ("x", "y")]
        tilt_share = np.sum(m.kinetic_shares[:, [k for pair in tilts for k in pair]], axis=1)
        out = np.where(tilt_share > np.sum(m.kinetic_shares[:, xy], axis=1), _pair_ratios(m, tilts), out)
    out = np.where(_lateral(m) & ~m.rigid, out, 0.0)
    out.setflags(write=False)
    return out


def _pair_ratios(m: "Modes", pairs: list) -> np.ndarray:
    """Each mode's whirl ratio `-2 Im(conj(X) Y) / (|X|^2 + |Y|^2)` at the pair `(X, Y)` of DOF
    indices of largest `|X|^2 + |Y|^2` (0 where every pair is still), relative to the spin of
    the pair's body (`point_senses`)."""
    if not pairs or not len(m):
        return np.zeros(len(m))
    ix, iy = (np.array(v) for v in zip(*pairs))
    sense = point_senses(m, [m.dofs[a].rsplit(".", 1)[0] for a, _ in pairs])[:, None]
    return _orbit_ratios(m.shapes[ix], sense * m.shapes[iy])


def point_senses(m: Any, points: Sequence[str]) -> np.ndarray:
    """The sense of rotation (+1 counter-clockwise seen from +z, -1 clockwise; `[speed] senses`)
    of each body or beam node `points` names (`NAME.nodeK` of a shaft: the shaft's, its condensed
    nodes too), from `m.senses`; +1 where it has none (the common convention). An orbit's ratio
    read with its `y` times this sense counts positive turning with the body's own spin: a
    clockwise body's orbit mirrored across x."""
    senses = getattr(m, "senses", None) or {}
    out = np.ones(len(points))
    if not senses:
        return out
    for k, p in enumerate(points):
        if p in senses:
            out[k] = float(senses[p])
        elif ".node" in p:
            shaft = p.rsplit(".node", 1)[0] + ".node"
            out[k] = next((float(v) for b, v in senses.items() if b.startswith(shaft)), 1.0)
    return out


def _orbit_ratios(X: np.ndarray, Y: np.ndarray) -> np.ndarray:
    """Each mode's (column's) whirl ratio at the row of `X`, `Y` (the points' complex amplitudes
    of x and y) of largest `|X|^2 + |Y|^2` (0 where every point is still)."""
    if not X.size:
        return np.zeros(X.shape[1] if X.ndim == 2 else 0)
    amp = np.abs(X) ** 2 + np.abs(Y) ** 2
    at = np.argmax(amp, axis=0)
    cols = np.arange(X.shape[1])
    a = amp[at, cols]
    return np.where(a > 0, -2.0 * np.imag(np.conj(X[at, cols]) * Y[at, cols]) / np.where(a > 0, a, 1.0), 0.0)


def _stage_element_bodies(d: dict, name: str) -> str:
    """The bodies of a planetary stage's element (`planetary[0].sun_planet[1]` -> `st_sun-st_planet1`)."""
    head, el = name.split(".", 1)
    stage = d["planetary"][int(head[len("planetary["):-1])]["name"]
    if el.endswith("_support"):
        return f"{stage}_{el[:-len('_support')]}"
    kind, n = el[:-1].split("[")
    other = {"sun_planet": "sun", "ring_planet": "ring", "planet_bearing": "carrier"}[kind]
    return f"{stage}_{other}-{stage}_planet{n}"


def _is_mesh(element: str) -> bool:
    """A mesh element: `mesh[j]`, or a planetary stage's sun-planet or ring-planet mesh."""
    return element.startswith("mesh[") or ".sun_planet[" in element or ".ring_planet[" in element


def _ties(row: np.ndarray) -> list[int]:
    top = float(np.max(row))
    return [int(k) for k in np.flatnonzero(row >= top - TIE_RTOL * abs(top))]


def _matrix(name: str, a: Any, n: int, sign: float = 1.0) -> np.ndarray:
    """`a` as a finite n x n matrix with `a = sign a^T` to 1e-12 of its largest entry (sign 1:
    symmetric, -1: skew-symmetric), made exactly so."""
    a = np.array(a, dtype=float)
    if a.shape != (n, n):
        raise ParameterError(f"invalid matrix {name}: shape {a.shape}, allowed ({n}, {n}) (one row per DOF)")
    if not np.all(np.isfinite(a)):
        raise ParameterError(f"invalid matrix {name}: non-finite entries, allowed finite numbers")
    off = a - sign * a.T
    scale = float(np.max(np.abs(a))) if a.size else 0.0
    if a.size and float(np.max(np.abs(off))) > 1e-12 * scale:
        i, j = np.unravel_index(int(np.argmax(np.abs(off))), a.shape)
        what, allowed = ("symmetric", "a symmetric matrix") if sign > 0 else ("skew-symmetric", "G = -G^T")
        raise ParameterError(f"invalid matrix {name}: not {what} ({name}[{i},{j}] = {a[i, j]:.6g}, "
                             f"{name}[{j},{i}] = {a[j, i]:.6g}); allowed {allowed}")
    return 0.5 * (a + sign * a.T)


def _skew(name: str, a: Any, n: int) -> np.ndarray:
    return _matrix(name, a, n, sign=-1.0)


def _replace(m: "Modes", **changes: Any) -> "Modes":
    return dataclasses.replace(m, **changes)


def _sorted_modes(lam: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Rigid flags, frequencies (Hz) and the ascending order of the eigenvalues `lam` (ties: the
    growing one of a flutter pair first)."""
    top = float(np.max(np.abs(lam))) if lam.size else 0.0
    rigid = np.abs(lam) ** 2 <= RIGID_RTOL * top ** 2
    freq = np.where(rigid, 0.0, lam.imag / (2.0 * math.pi))
    return rigid, freq, np.lexsort((-lam.real, freq))


def _quadratic_modes(M: np.ndarray, K: np.ndarray, G: np.ndarray, Kc: np.ndarray,
                     vectors: bool = True) -> tuple[np.ndarray, np.ndarray | None]:
    """One eigenvalue lambda (Im >= 0) and shape per mode of `(lambda^2 M + lambda G + K - Kc) phi = 0`,
    `phi^H M phi = 1`: the state-space problem of the mass-normalised coordinates `u = L^T q`
    (`M = L L^T`), `u'' + Gt u' + Kt u = 0`, with the velocity scaled by w (the largest of
    sqrt(|Kt|), |Gt|) so that both blocks of the state matrix are of order 1."""
    import scipy.linalg  # heavy: imported on first use

    n = M.shape[0]
    L = scipy.linalg.cholesky(M, lower=True)
    Li = np.linalg.inv(L)  # lower triangular, as L
    Kt = Li @ (K - Kc) @ Li.T
    Kt = 0.5 * (Kt + Kt.T)
    Gt = Li @ G @ Li.T
    Gt = 0.5 * (Gt - Gt.T)
    w = max(math.sqrt(np.linalg.norm(Kt, 2)), float(np.linalg.norm(Gt, 2))) or 1.0
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Kt / w ** 2, -Gt / w]])
    if vectors:
        mu, V = scipy.linalg.eig(A)
    else:
        mu, V = scipy.linalg.eigvals(A), None
    # the spectrum is symmetric about both axes; LAPACK returns complex conjugate pairs exactly:
    # one of each pair with Im > 0, and the upper half of the real ones (a pair +-sigma, or the
    # round-off of a double zero) so that every mode is counted once
    cplx = np.flatnonzero(mu.imag > 0)
    real = np.flatnonzero(mu.imag == 0)
    real = real[np.argsort(-mu.real[real], kind="stable")][: real.size // 2]
    pick = np.concatenate([cplx, real])
    lam = mu[pick] * w
    if V is None:
        return lam, None
    phi = Li.T @ V[:n, pick]
    phi = phi / np.sqrt(np.real(np.einsum("ki,kl,li->i", np.conj(phi), M, phi)))
    return lam, phi


def _localised_complex(phi: np.ndarray, M: np.ndarray, Ke: list[np.ndarray]) -> np.ndarray:
    """`_localised` for complex shapes: an M-orthonormal basis of their span (Cholesky of the
    Gram matrix) that diagonalises the Hermitian energy matrix of the element whose energy
    varies most over it."""
    gram = np.conj(phi.T) @ M @ phi
    try:  # shapes that are nearly parallel (two modes about to coalesce) are left as they are
        R = np.linalg.cholesky(0.5 * (gram + np.conj(gram.T)))
    except np.linalg.LinAlgError:
        return phi
    if np.linalg.cond(R) > 1e6:
        return phi
    phi = phi @ np.linalg.inv(np.conj(R.T))
    best, spread = None, 0.0
    for k in Ke:
        E = np.conj(phi.T) @ k @ phi
        w, q = np.linalg.eigh(0.5 * (E + np.conj(E.T)))
        if w[-1] - w[0] > spread:
            best, spread = q[:, ::-1], w[-1] - w[0]
    return phi if best is None else phi @ best


def _fix_phases(phi: np.ndarray, M: np.ndarray) -> np.ndarray:
    """Each complex shape turned so that the first DOF whose kinetic share is at least half the
    largest is real and positive (the real shapes' sign rule)."""
    share = np.abs(np.conj(phi) * (M @ phi))
    for i in range(phi.shape[1]):
        k = int(np.flatnonzero(share[:, i] >= 0.5 * share[:, i].max())[0])
        if abs(phi[k, i]) > 0:
            phi[:, i] = phi[:, i] * (np.conj(phi[k, i]) / abs(phi[k, i]))
    return phi


def _check_mass(M: np.ndarray, dofs: Sequence[str]) -> None:
    d = np.diag(M)
    if np.any(d <= 0):
        k = int(np.argmin(d))
        raise ParameterError(f"invalid mass matrix M: M[{k},{k}] = {d[k]:.6g} for DOF '{dofs[k]}'; allowed a "
                             "symmetric positive-definite M (every DOF with a positive mass or inertia)")
    import scipy.linalg  # heavy: imported on first use

    try:
        scipy.linalg.cholesky(M)
    except np.linalg.LinAlgError:
        raise ParameterError("invalid mass matrix M: not positive definite (Cholesky factorisation failed); "
                             "allowed a symmetric positive-definite M") from None


def _clusters(lam: np.ndarray, rigid: np.ndarray) -> list[list[int]]:
    groups: list[list[int]] = []
    for i in range(lam.size):
        if groups:
            j = groups[-1][-1]
            same = (rigid[i] and rigid[j]) or (not rigid[i] and not rigid[j]
                                              and abs(lam[i] - lam[j]) <= REPEATED_RTOL * max(abs(lam[i]), abs(lam[j])))
            if same:
                groups[-1].append(i)
                continue
        groups.append([i])
    return groups


def _localised(phi: np.ndarray, Ke: list[np.ndarray]) -> np.ndarray:
    """An M-orthonormal basis of the eigenspace spanned by `phi` that diagonalises the
    energy matrix `phi^T K_e phi` of the element whose energy varies most over it
    (shapes ordered by that element's share, largest first)."""
    best, spread = None, 0.0
    for k in Ke:
        E = phi.T @ k @ phi
        w, q = np.linalg.eigh(0.5 * (E + E.T))
        if w[-1] - w[0] > spread:
            best, spread = q[:, ::-1], w[-1] - w[0]
    return phi if best is None else phi @ best


def _fix_signs(phi: np.ndarray, M: np.ndarray) -> np.ndarray:
    share = np.abs(phi * (M @ phi))
    for i in range(phi.shape[1]):
        k = int(np.flatnonzero(share[:, i] >= 0.5 * share[:, i].max())[0])
        if phi[k, i] < 0:
            phi[:, i] = -phi[:, i]
    return phi


__all__ = ["Modes", "Campbell", "Excitation", "Resonance", "modes", "campbell", "excitations", "default_fmax",
           "FMAX_MARGIN", "RIGID_RTOL",
           "REPEATED_RTOL", "TIE_RTOL", "SHAFT_ORDERS", "GROWTH_RTOL", "MAX_GYROSCOPIC_SPEEDS"]
