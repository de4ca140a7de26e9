"""The finite-element rotor (geardyn.rotor, crates/geardyn-core/src/rotor) against independent
references: closed-form beam frequencies (Euler-Bernoulli pinned-pinned and free-free, Timoshenko
free-free by its frequency determinant, the
Timoshenko frequency equation of a simply supported beam, the Rayleigh beam and the shear beam)
with the element's convergence rate; the Jeffcott rotor and the overhung disc on a cantilever
(forward and backward whirl over speed, the synchronous critical speed) in closed form; and an
independent FE code, ROSS 2.3.0, whose modes of a stepped rotor with discs and damped anisotropic
bearings are stored in tests/data/ross_reference.json (benchmarks/ross_reference.py made them).

The closed forms used here:

- Euler-Bernoulli, pinned-pinned: omega_n = (n pi / L)^2 sqrt(E I / (rho A));
  free-free: omega_n = (beta_n L)^2 / L^2 sqrt(E I / (rho A)), cos(bL) cosh(bL) = 1.
- Timoshenko, simply supported, w = W sin(kappa z), psi = P cos(kappa z), kappa = n pi / L:
  (kGA kappa^2 - rho A w^2)(E I kappa^2 + kGA - rho I w^2) - (kGA kappa)^2 = 0, lower root
  (the flexural branch). Without rotary inertia (rho I = 0) and without shear (kGA -> inf) it
  reduces to the shear beam w^2 = E I kappa^4 / (rho A (1 + E I kappa^2 / kGA)), the Rayleigh
  beam w^2 = E I kappa^4 / (rho A + rho I kappa^2) and Euler-Bernoulli.
- A disc (m, I_d, J_p) on a massless elastic support with stiffness [[k11, k12], [k12, k22]] on
  (deflection, slope) in each plane, spinning at Omega: with r = x + i y, s = dx/dz + i dy/dz and
  r, s ~ e^(i w t), w > 0 forward and w < 0 backward whirl,
      (k11 - m w^2)(k22 - I_d w^2 + J_p Omega w) - k12^2 = 0
  (a quartic in w), and the synchronous forward whirl w = Omega gives the critical speeds
      m (I_d - J_p) W^2 - (k11 (I_d - J_p) + m k22) W + k11 k22 - k12^2 = 0,  W = Omega^2.
  The support of a cantilever's tip is the inverse of its Timoshenko flexibility
  [[L^3/(3EI) + L/(kGA), L^2/(2EI)], [L^2/(2EI), L/(EI)]]; the Jeffcott rotor's midspan
  k = 1 / (L^3 / (48 E I) + L / (4 k G A)).

The shaft under a disc is made nearly massless by a density 1e-4 of steel's and the result
extrapolated to zero density from two densities (f0 = 2 f(rho/2) - f(rho), error O(rho^2)).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.linalg import eigh
from scipy.optimize import brentq

from geardyn import _core
from geardyn.errors import ParameterError
from geardyn.rotor import Bearing, BeamOptions, BeamShaft, Disc, Element, Material

DATA = Path(__file__).resolve().parent / "data" / "ross_reference.json"
E, NU, RHO = 2.1e11, 0.3, 7800.0
G = E / (2 * (1 + NU))
EB = BeamOptions(shear=False, rotary_inertia=False, gyroscopic=False)


def cowper(od: float, id_: float, nu: float = NU) -> float:
    m2 = (id_ / od) ** 2
    return 6 * (1 + nu) * (1 + m2) ** 2 / ((7 + 6 * nu) * (1 + m2) ** 2 + (20 + 12 * nu) * m2)


def section(od: float, id_: float = 0.0) -> tuple[float, float]:
    """Area and second moment of a hollow circle."""
    return math.pi * (od ** 2 - id_ ** 2) / 4, math.pi * (od ** 4 - id_ ** 4) / 64


def pinned(n_el: int, L: float, od: float, id_: float = 0.0, options: BeamOptions = BeamOptions(), rho: float = RHO,
           discs=(), extra_fixed=()) -> BeamShaft:
    return BeamShaft(Material(E, rho, nu=NU), [Element(L / n_el, od, id_)] * n_el, discs=discs, options=options,
                     fixed=("node0.x", "node0.y", f"node{n_el}.x", f"node{n_el}.y") + tuple(extra_fixed))


def lateral_hz(s: BeamShaft, count: int) -> np.ndarray:
    """The lowest `count` lateral frequencies at rest, one per degenerate x/y pair (Hz)."""
    m = s.whirl_modes(0.0)
    f = m.frequency_hz[m.kind == "lateral"]
    # the pairs of an axisymmetric shaft: equal to the state-space solver's accuracy (measured: up to 2e-10)
    assert np.allclose(f[0:2 * count:2], f[1:2 * count:2], rtol=2e-9, atol=0)
    return f[0:2 * count:2]


def timoshenko_ss(L: float, od: float, id_: float, n: int, shear: bool = True, rotary: bool = True) -> float:
    """The flexural frequency (Hz) of mode n of a simply supported Timoshenko beam (the module's equation)."""
    A, I = section(od, id_)
    kap = n * math.pi / L
    ra, ri = RHO * A, (RHO * I if rotary else 0.0)
    if not shear:
        return math.sqrt(E * I * kap ** 4 / (ra + ri * kap ** 2)) / (2 * math.pi)
    kga = cowper(od, id_) * G * A
    # (kga kap^2 - ra w2)(E I kap^2 + kga - ri w2) - (kga kap)^2 = a w2^2 + b w2 + c
    a = ra * ri
    b = -(ra * (E * I * kap ** 2 + kga) + ri * kga * kap ** 2)
    c = kga * kap ** 2 * (E * I * kap ** 2 + kga) - (kga * kap) ** 2
    w2 = -c / b if a == 0 else (-b - math.sqrt(b * b - 4 * a * c)) / (2 * a)
    return math.sqrt(w2) / (2 * math.pi)


# ---------------------------------------------------------------- beams, closed forms, convergence


def test_euler_bernoulli_pinned_pinned_converges_at_fourth_order():
    L, od = 1.0, 0.05
    A, I = section(od)
    exact = np.array([(n * math.pi / L) ** 2 * math.sqrt(E * I / (RHO * A)) / (2 * math.pi) for n in (1, 2, 3)])
    err = {n: lateral_hz(pinned(n, L, od, options=EB), 3) / exact - 1 for n in (4, 8, 16, 32)}
    # the consistent-mass Hermite element overestimates (an upper bound, Rayleigh-Ritz)
    assert all(np.all(e > 0) for e in err.values())
    order = np.log2(err[16] / err[32])
    # measured: error ratios 15.98, 15.95, 15.88 (modes 1-3) on 16 -> 32 elements: order 3.989 ... 3.998
    assert np.all(np.abs(order - 4) < 0.05), order
    # measured: 6.5e-8, 1.03e-6, 5.2e-6 with 32 elements
    assert np.all(err[32] < [1e-7, 2e-6, 1e-5]), err[32]


def test_euler_bernoulli_free_free_converges_at_fourth_order():
    L, od = 0.8, 0.04
    A, I = section(od)
    bl = np.array([brentq(lambda b: math.cos(b) * math.cosh(b) - 1, lo, hi) for lo, hi in ((4, 5), (7, 8), (10.5, 11.5))])
    assert abs(bl[0] - 4.730040744862704) < 1e-12
    exact = bl ** 2 / L ** 2 * math.sqrt(E * I / (RHO * A)) / (2 * math.pi)
    err = {}
    for n in (8, 16, 32):
        s = BeamShaft(Material(E, RHO, nu=NU), [Element(L / n, od)] * n, options=EB)
        m = s.whirl_modes(0.0)
        # six rigid-body motions: 12 zero eigenvalues of the state-space problem
        assert m.rigid == 12, m.rigid
        err[n] = lateral_hz(s, 3) / exact - 1
    order = np.log2(err[16] / err[32])
    # measured: error ratios 15.85, 15.71, 15.55 (modes 1-3): order 3.96 ... 3.99
    assert np.all(np.abs(order - 4) < 0.08), order
    # measured: 3.3e-7, 2.5e-6, 9.6e-6 with 32 elements
    assert np.all(np.abs(err[32]) < 2e-5), err[32]


@pytest.mark.parametrize("shear,rotary", [(True, True), (False, True), (True, False), (False, False)])
def test_timoshenko_pinned_pinned_against_the_frequency_equation(shear, rotary):
    """A thick hollow shaft (L / od = 5), where shear and rotary inertia lower the frequencies by
    percent; each switch reproduces its closed form, both off Euler-Bernoulli.

    Without shear the element converges at fourth order (error ratio 16 on doubling). With shear
    it converges at second order (ratio 4): the interdependent interpolation holds the shear
    strain w' - psi constant over an element, exact in statics but not in a mode, whose shear
    strain varies along the shaft; the best piecewise-constant approximation of it is O(h) off,
    its energy O(h^2), with a coefficient proportional to the shear flexibility
    (E I kappa^2 / (k G A)). The closed form is the limit: Richardson's extrapolation of the
    last two meshes for that order, (2^p f_2n - f_n) / (2^p - 1), lands within 3.1e-7."""
    L, od, id_ = 0.5, 0.1, 0.04
    opts = BeamOptions(shear=shear, rotary_inertia=rotary, gyroscopic=False)
    exact = np.array([timoshenko_ss(L, od, id_, n, shear, rotary) for n in (1, 2, 3)])
    # fourth order reaches the solver's accuracy sooner: coarser meshes without shear
    a, b, c = (16, 32, 64) if shear else (8, 16, 32)
    f = {n: lateral_hz(pinned(n, L, od, id_, opts), 3) for n in (a, b, c)}
    err = {n: f[n] / exact - 1 for n in f}
    assert all(np.all(e > 0) for e in err.values())  # Rayleigh-Ritz: upper bounds
    order = 2 if shear else 4
    observed = np.log2(err[b] / err[c])
    # measured: error ratios 4.002 ... 4.004 with shear (32 -> 64 elements), 15.86 ... 16.01 without
    # (16 -> 32): observed orders within 0.013 of 2 and 4
    assert np.all(np.abs(observed - order) < 0.03), observed
    rich = (2 ** order * f[c] - f[b]) / (2 ** order - 1)
    # measured: Richardson's value within 3.1e-7 (mode 3) of the closed form with shear, 4.8e-8 without
    assert np.all(np.abs(rich / exact - 1) < (1e-6 if shear else 2e-7)), rich / exact - 1
    if shear and rotary:
        eb = np.array([timoshenko_ss(L, od, id_, n, False, False) for n in (1, 2, 3)])
        # the effects are large here: measured 6, 19 and 32 percent below Euler-Bernoulli
        assert np.all(exact / eb < [0.98, 0.9, 0.8]), exact / eb


def timoshenko_ff_determinant(w: float, L: float, od: float, id_: float) -> float:
    """The free-free Timoshenko beam's frequency determinant at `w` (rad/s, below the shear cut-off
    sqrt(k G A / (rho I))): `W = e^{s x}`, `psi = (s^2 + q) / s W` in `k G A (W'' - psi') + rho A w^2 W = 0`
    and `E I psi'' + k G A (W' - psi) + rho I w^2 psi = 0` give `E I u^2 + u (rho I w^2 + E I q) + q (rho I
    w^2 - k G A) = 0` in `u = s^2` (`q = rho A w^2 / (k G A)`), one root positive, one negative; the
    four solutions cosh, sinh, cos, sin and the free ends' shear `W' - psi = 0` and moment `psi' = 0`."""
    A, I = section(od, id_)
    kga = cowper(od, id_) * G * A
    q = RHO * A * w * w / kga
    a, b, c = E * I, RHO * I * w * w + E * I * q, q * (RHO * I * w * w - kga)
    root = math.sqrt(b * b - 4 * a * c)
    u1, u2 = (-b + root) / (2 * a), (-b - root) / (2 * a)
    l1, l2, g1, g2 = math.sqrt(u1), math.sqrt(-u2), u1 + q, u2 + q

    def rows(x: float) -> list[list[float]]:
        ch, sh, co, si = math.cosh(l1 * x), math.sinh(l1 * x), math.cos(l2 * x), math.sin(l2 * x)
        dw = (l1 * sh, l1 * ch, -l2 * si, l2 * co)
        psi = (g1 / l1 * sh, g1 / l1 * ch, g2 / l2 * si, -g2 / l2 * co)
        dpsi = (g1 * ch, g1 * sh, g2 * co, g2 * si)
        return [[dw[k] - psi[k] for k in range(4)], list(dpsi)]

    return float(np.linalg.det(np.array(rows(0.0) + rows(L))))


def test_timoshenko_free_free_against_the_frequency_determinant():
    """The thick hollow shaft of the pinned-pinned test free at both ends (shear and rotary inertia
    on): its three lowest flexural frequencies converge to the roots of the frequency determinant at
    second order (the shear strain's interpolation, as pinned-pinned), Richardson's value within
    about 1e-6; the six rigid motions stay at zero; shear and rotary inertia lower the frequencies
    far below Euler-Bernoulli's (cos(bL) cosh(bL) = 1)."""
    L, od, id_ = 0.5, 0.1, 0.04
    grid = np.linspace(50.0, 2 * math.pi * 8000.0, 4000)
    det = [timoshenko_ff_determinant(w, L, od, id_) for w in grid]
    roots = [brentq(timoshenko_ff_determinant, grid[i], grid[i + 1], args=(L, od, id_), xtol=1e-10)
             for i in range(len(grid) - 1) if det[i] * det[i + 1] < 0]
    exact = np.array(roots[:3]) / (2 * math.pi)
    opts = BeamOptions(shear=True, rotary_inertia=True, gyroscopic=False)
    f = {}
    for n in (16, 32, 64):
        s = BeamShaft(Material(E, RHO, nu=NU), [Element(L / n, od, id_)] * n, options=opts)
        m = s.whirl_modes(0.0)
        assert m.rigid == 12, m.rigid
        f[n] = lateral_hz(s, 3)
    err = {n: f[n] / exact - 1 for n in f}
    assert all(np.all(e > 0) for e in err.values())  # Rayleigh-Ritz: upper bounds
    observed = np.log2(err[32] / err[64])
    # measured: the roots 1768.26, 4122.25, 6830.08 Hz; errors with 64 elements 4.2e-5, 2.2e-4,
    # 5.9e-4; observed orders 1.9992, 1.9980, 1.9971 (32 -> 64)
    assert np.all(np.abs(observed - 2) < 0.03), observed
    rich = (4 * f[64] - f[32]) / 3
    # measured: Richardson's value within 3.1e-8, 4.1e-7, 1.6e-6
    assert np.all(np.abs(rich / exact - 1) < 5e-6), rich / exact - 1
    A, I = section(od, id_)
    bl = np.array([brentq(lambda b: math.cos(b) * math.cosh(b) - 1, lo, hi) for lo, hi in ((4, 5), (7, 8), (10.5, 11.5))])
    eb = bl ** 2 / L ** 2 * math.sqrt(E * I / (RHO * A)) / (2 * math.pi)
    # measured 11, 25 and 36 percent below Euler-Bernoulli
    assert np.all(exact / eb < [0.92, 0.78, 0.67]), exact / eb


# ---------------------------------------------------------------- discs on (nearly) massless shafts


def massless(build, quantity, rho=1e-4 * RHO):
    """`quantity(build(rho))` extrapolated to a massless shaft from rho and rho / 2."""
    return 2 * quantity(build(rho / 2)) - quantity(build(rho))


@pytest.mark.parametrize("shear", [False, True])
def test_jeffcott_rotor_whirls_at_sqrt_k_over_m_at_every_speed(shear):
    L, od, mass, n = 1.0, 0.05, 10.0, 8
    A, I = section(od)
    k = 1 / (L ** 3 / (48 * E * I) + (L / (4 * cowper(od, 0) * G * A) if shear else 0.0))
    opts = BeamOptions(shear=shear)
    axial_torsion = [f"node{i}.{d}" for i in range(n + 1) for d in ("z", "rz")]
    for rpm in (0.0, 3000.0, 20000.0):
        def build(rho):
            # J_p = 0: the disc's tilt (I_d) does not couple to its translation at midspan
            return pinned(n, L, od, options=opts, rho=rho, discs=[Disc(n // 2, mass, Jp=0.0, Id=0.05)],
                          extra_fixed=axial_torsion)

        f = massless(build, lambda s: s.whirl_modes(rpm).frequency_hz[:2])
        # measured: 7.9e-10 ... 1.1e-9 relative (both modes, every speed, both shear settings)
        assert np.all(np.abs(2 * math.pi * f / math.sqrt(k / mass) - 1) < 5e-9), (rpm, f)


@pytest.mark.parametrize("shear", [False, True])
def test_overhung_disc_forward_and_backward_whirl_against_the_closed_form(shear):
    L, od, n = 0.4, 0.04, 4
    mass, Id, Jp = 5.0, 0.02, 0.04
    A, I = section(od)
    flex = [[L ** 3 / (3 * E * I) + (L / (cowper(od, 0) * G * A) if shear else 0.0), L ** 2 / (2 * E * I)],
            [L ** 2 / (2 * E * I), L / (E * I)]]
    (k11, k12), (_, k22) = np.linalg.inv(flex)

    def build(rho):
        return BeamShaft(Material(E, rho, nu=NU), [Element(L / n, od)] * n, discs=[Disc(n, mass, Jp=Jp, Id=Id)],
                         options=BeamOptions(shear=shear),
                         fixed=("node0",) + tuple(f"node{i}.{d}" for i in range(n + 1) for d in ("z", "rz")))

    prev = None
    for rpm in (0.0, 5000.0, 10000.0, 30000.0):
        om = rpm * math.pi / 30
        roots = np.roots([mass * Id, -mass * Jp * om, -(k11 * Id + mass * k22), k11 * Jp * om, k11 * k22 - k12 ** 2])
        assert np.all(np.abs(roots.imag) < 1e-9 * np.abs(roots))
        fw, bw = np.sort(roots.real[roots.real > 0]), np.sort(-roots.real[roots.real < 0])
        modes = build(1e-4 * RHO).whirl_modes(rpm)
        f = massless(build, lambda s: s.whirl_modes(rpm).frequency_hz[:4]) * 2 * math.pi
        if rpm == 0.0:
            want = np.sort(np.concatenate([fw, bw]))
        else:
            assert list(modes.whirl[:4]) == ["backward", "forward", "backward", "forward"], modes.whirl[:4]
            assert np.all(np.abs(modes.whirl_ratio[:4]) > 0.99)  # circular orbits: an isotropic rotor
            want = np.array([bw[0], fw[0], bw[1], fw[1]])
        # measured: 2.3e-10 ... 8.0e-10 relative (every mode, both shear settings)
        assert np.all(np.abs(f / want - 1) < 5e-9), (rpm, f, want)
        if prev is not None:
            # forward whirl stiffens with speed, backward softens
            assert fw[0] > prev[0][0] and fw[1] > prev[0][1] and bw[0] < prev[1][0] and bw[1] < prev[1][1]
        prev = (fw, bw)


def test_campbell_finds_the_overhung_rotors_critical_speed():
    L, od, n = 0.4, 0.04, 4
    mass, Id, Jp = 5.0, 0.02, 0.04
    A, I = section(od)
    (k11, k12), (_, k22) = np.linalg.inv([[L ** 3 / (3 * E * I), L ** 2 / (2 * E * I)], [L ** 2 / (2 * E * I), L / (E * I)]])
    a, b, c = mass * (Id - Jp), -(k11 * (Id - Jp) + mass * k22), k11 * k22 - k12 ** 2
    W = np.roots([a, b, c]).real
    crit_rpm = math.sqrt(W[W > 0][0]) * 30 / math.pi  # J_p > I_d: one synchronous forward critical speed

    def build(rho):
        return BeamShaft(Material(E, rho, nu=NU), [Element(L / n, od)] * n, discs=[Disc(n, mass, Jp=Jp, Id=Id)],
                         options=BeamOptions(shear=False),
                         fixed=("node0",) + tuple(f"node{i}.{d}" for i in range(n + 1) for d in ("z", "rz")))

    speeds = np.linspace(0.0, 20000.0, 11)
    c = build(1e-4 * RHO).campbell(speeds, n_modes=4)
    assert [cs.order for cs in c.critical_speeds] == [0]
    # the shaft's residual mass (density 1e-4 of steel's) lowers it by 9.8e-6; massless: measured 6.7e-11
    crit = massless(build, lambda s: s.campbell(speeds, n_modes=4).critical_speeds[0].speed_rpm)
    assert abs(crit / crit_rpm - 1) < 5e-10, (crit, crit_rpm)
    fw, bw = c.forward(), c.backward()
    assert fw.shape == (11, 2) and bw.shape == (11, 2)
    assert np.all(np.diff(fw, axis=0) > 0) and np.all(np.diff(bw, axis=0) < 0)


def test_short_thick_rotor_on_soft_bearings_whirls_as_a_rigid_gyroscopic_body():
    """The shaft's own gyroscopic and rotary-inertia matrices, no disc: a short thick cylinder
    (L = 0.1 m, od = 0.3 m, J_p = 2 rho I L > I_d = rho (A L^3 / 12 + I L)) on two isotropic
    bearings kb at its ends. As a rigid body: the cylindrical mode sqrt(2 kb / m) at every speed
    and the conical modes of I_d w^2 -+ J_p Omega w - kb L^2 / 2 = 0 (backward falling, forward
    rising); the shaft's elasticity extrapolated away from E and 2 E (error O(1/E^2))."""
    L, od, kb, n = 0.1, 0.3, 1e6, 2
    A, I = section(od)
    m, Id, Jp = RHO * A * L, RHO * (A * L ** 3 / 12 + I * L), 2 * RHO * I * L
    kt = 2 * kb * (L / 2) ** 2

    def build(e):
        return BeamShaft(Material(e, RHO, nu=NU), [Element(L / n, od)] * n, bearings=[Bearing(0, kxx=kb), Bearing(n, kxx=kb)],
                         fixed=tuple(f"node{i}.{d}" for i in range(n + 1) for d in ("z", "rz")))

    for rpm in (0.0, 1000.0, 5000.0):
        om = rpm * math.pi / 30
        root = math.sqrt(Jp ** 2 * om ** 2 + 4 * Id * kt)
        fw, bw, cyl = (Jp * om + root) / (2 * Id), (-Jp * om + root) / (2 * Id), math.sqrt(2 * kb / m)
        want = np.sort([cyl, cyl, fw, bw])
        a, b = build(E).whirl_modes(rpm), build(2 * E).whirl_modes(rpm)
        got = (2 * b.frequency_hz[:4] - a.frequency_hz[:4]) * 2 * math.pi
        # measured: 2e-10 ... 9e-10 relative
        assert np.all(np.abs(got / want - 1) < 5e-9), (rpm, got, want)
        if rpm > 0:
            w = 2 * math.pi * b.frequency_hz[:4]
            assert b.whirl[np.argmin(np.abs(w - bw))] == "backward" and b.whirl[np.argmin(np.abs(w - fw))] == "forward"


# ---------------------------------------------------------------- an independent FE code


def ross_shaft(rotor: dict) -> BeamShaft:
    mat = rotor["material"]
    return BeamShaft(Material(mat["E"], mat["rho"], G=mat["G"]), [Element(L, od, id_) for L, od, id_ in rotor["elements"]],
                     discs=[Disc(n, m, Jp=Ip, Id=Id) for n, m, Id, Ip in rotor["discs"]],
                     bearings=[Bearing(**b) for b in rotor["bearings"]])


def test_stepped_rotor_agrees_with_ross_per_mode():
    """ROSS's lowest 12 modes at 0, 3000, 6000 and 12000 r/min: the same stepped rotor (Cowper's
    shear coefficient in both), mode by mode in frequency order."""
    ref = json.loads(DATA.read_text())
    assert ref["ross_version"] == "2.3.0"
    shaft = ross_shaft(ref["rotor"])
    worst_f = worst_z = 0.0
    for run in ref["modes"]:
        m = shaft.whirl_modes(run["speed_rpm"])
        k = len(run["damped_hz"])
        assert k == 12
        worst_f = max(worst_f, np.max(np.abs(m.frequency_hz[:k] / run["damped_hz"] - 1)),
                      np.max(np.abs(m.natural_hz[:k] / run["natural_hz"] - 1)))
        lateral = m.kind[:k] == "lateral"
        worst_z = max(worst_z, np.max(np.abs(m.damping_ratio[:k][lateral] - np.array(run["damping_ratio"])[lateral])))
        for i, w in enumerate(run["whirl"]):
            # ROSS: 'None' for the torsional/axial modes, 'Mixed' where the sense differs along the shaft
            if w == "None":
                assert m.kind[i] != "lateral"
            elif w in ("Forward", "Backward"):
                assert m.whirl[i] == w.lower(), (run["speed_rpm"], i, w, m.whirl[i])
            else:
                assert m.kind[i] == "lateral"
    # measured: frequencies (damped and natural) within 2.8e-13 relative, damping ratios within 4e-14
    assert worst_f < 3e-12, worst_f
    assert worst_z < 4e-13, worst_z


def test_stepped_rotor_critical_speeds_agree_with_ross():
    """ROSS's six crossings of the damped frequencies with 1x (forward and backward, its whirl
    label each; 'Mixed' where the sense changes along the shaft): geardyn's forward critical
    speeds (`campbell`, 0 to 20000 r/min) are three of them, including both that ROSS calls
    forward, none that it calls backward; and at each of ROSS's crossings geardyn has a mode at
    1x with the whirl direction ROSS names."""
    ref = json.loads(DATA.read_text())
    shaft = ross_shaft(ref["rotor"])
    crit = ref["critical_speeds"]
    ours = [c.speed_rpm for c in shaft.campbell(np.linspace(0.0, 20000.0, 41), n_modes=12).critical_speeds]
    theirs = np.array(crit["damped_rpm"])
    match = [int(np.argmin(np.abs(theirs - v))) for v in ours]
    assert len(ours) == 3 and len(theirs) == 6
    # measured: 2.7e-13 relative
    assert np.all(np.abs(np.array(ours) / theirs[match] - 1) < 3e-12), (ours, theirs)
    labels = [crit["whirl"][j] for j in match]
    assert "Backward" not in labels and labels.count("Forward") == crit["whirl"].count("Forward") == 2, labels
    for v, w in zip(crit["damped_rpm"], crit["whirl"]):
        m = shaft.whirl_modes(v)
        i = np.argmin(np.abs(m.frequency_hz - v / 60))
        # measured: within 7.4e-13 of 1x
        assert abs(m.frequency_hz[i] * 60 / v - 1) < 5e-12, (v, m.frequency_hz[i] * 60)
        if w in ("Forward", "Backward"):
            assert m.whirl[i] == w.lower(), (v, w, m.whirl[i])


# ---------------------------------------------------------------- inputs


@pytest.mark.parametrize("make,field", [
    (lambda: BeamShaft(Material(E, RHO, nu=NU), [Element(0.1, 0.05, 0.06)]).matrices(), "elements[0].id"),
    (lambda: BeamShaft(Material(E, RHO, nu=NU), [Element(-0.1, 0.05)]).matrices(), "elements[0].L"),
    (lambda: BeamShaft(Material(E, RHO, nu=0.7), [Element(0.1, 0.05)]).matrices(), "material.nu"),
    (lambda: BeamShaft(Material(E, RHO, G=G, nu=NU), [Element(0.1, 0.05)]).matrices(), "material.nu"),
    (lambda: BeamShaft(Material(E, RHO, nu=NU), [Element(0.1, 0.05)], discs=[Disc(2, 1.0)]).matrices(), "discs[0].node"),
    (lambda: BeamShaft(Material(E, RHO, nu=NU), [Element(0.1, 0.05)], bearings=[Bearing(0, kxx=-1.0)]).matrices(), "bearings[0].kxx"),
    (lambda: BeamShaft(Material(E, RHO, nu=NU), [Element(0.1, 0.05)], fixed=("node2.x",)), "node2.x"),
    (lambda: BeamShaft(Material(E, RHO, nu=NU), [Element(0.1, 0.05)]).campbell([100.0, 0.0]), "speeds_rpm"),
    (lambda: BeamShaft(Material(E, RHO, nu=NU), [Element("long", 0.05)]).matrices(), "elements[0].L"),
    (lambda: BeamShaft(Material(E, RHO, nu=NU), [Element(0.1, 0.05)], discs=[Disc(-1, 1.0)]).matrices(), "discs[0].node"),
    (lambda: BeamShaft(Material(E, RHO), [Element(0.1, 0.05)]).matrices(), "material.G"),
    (lambda: BeamShaft(Material(E, RHO, nu=NU), [Element(0.1, 0.05)]).whirl_modes(float("nan")), "speed_rpm"),
    (lambda: BeamShaft(Material(E, RHO, nu=NU), [Element(0.1, 0.05)], bearings=[{"node": 0, "kxx": 1e6}]), "bearings[0]"),
    (lambda: _core.rotor_matrices({"elements": [{"L": 0.1, "od": 0.05}]}), "material"),
    (lambda: _core.rotor_matrices({"material": {"E": E, "rho": RHO, "nu": NU}, "elements": {"L": 0.1}}), "elements"),
    (lambda: _core.rotor_matrices({"material": {"E": E, "rho": RHO, "nu": NU}, "elements": [{"L": 0.1, "od": 0.05}],
                                   "options": {"shear": "yes"}}), "options.shear"),
])
def test_bad_input_names_the_field(make, field):
    with pytest.raises(ParameterError, match=field.replace("[", r"\[").replace("]", r"\]")):
        make()


def test_matrices_are_symmetric_and_free_free_has_six_zero_modes():
    shaft = ross_shaft(json.loads(DATA.read_text())["rotor"])
    free = BeamShaft(shaft.material, shaft.elements, discs=shaft.discs)
    mats = free.matrices()
    assert np.array_equal(mats.M, mats.M.T) or np.allclose(mats.M, mats.M.T, rtol=1e-14, atol=0)
    assert np.allclose(mats.K, mats.K.T, rtol=1e-14, atol=1e-14 * np.abs(mats.K).max())
    assert np.array_equal(mats.G, -mats.G.T)
    w2 = eigh(mats.K, mats.M, eigvals_only=True)
    # measured: six |omega^2| below 1.4e-6 (1/s^2), the seventh 2.2e6
    assert np.sum(np.abs(w2) < 1e-6 * w2[6]) == 6 and w2[6] > 1e5, w2[:8]
