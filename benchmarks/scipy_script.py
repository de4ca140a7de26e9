"""What users write today: the 8-DOF model as a plain Python right-hand side for
scipy.integrate.solve_ivp, with the force law evaluated from the state (no events).

Written independently of geardyn's Rust core from docs/model.md; used by the
benchmarks (cost of the SciPy approach) and by the tests (a second
implementation of the equations).
"""

from __future__ import annotations

import math

import numpy as np


def make_rhs(p, contact=None, stiffness_piece=None):
    """Returns f(t, X) for a `geardyn.GearParams` (model gear8), numpy only.

    `contact` (+1, 0, -1) freezes the force law instead of reading it from the
    sign of delta, and `stiffness_piece` (0 double, 1 single) freezes the
    rectangular stiffness: used to restart a solver at every contact event and
    stiffness switch."""
    a = math.radians(p.alpha_deg)
    sa, ca = math.sin(a), math.cos(a)
    w1 = 2 * math.pi * p.speed_rpm / 60
    w2 = w1 * p.z1 / p.z2
    wm = p.z1 * w1
    tm = 2 * math.pi / wm
    eps, r = p.eps, p.kd_ks
    ks = p.km / ((eps - 1) * r + 2 - eps)
    kd = r * ks

    def stiffness(t):
        if stiffness_piece is not None:
            return kd if stiffness_piece == 0 else ks
        if p.stiffness == "constant":
            return p.km
        if p.stiffness == "harmonic":
            return p.km * (1 + p.k_amp * math.cos(wm * t + p.phi_k))
        if p.stiffness == "fourier":
            th = wm * t + p.phi_k
            return p.km * (1.0 + sum(a * math.cos(n * th) for n, a in enumerate(p.k_cos, start=1))
                           + sum(b * math.sin(n * th) for n, b in enumerate(p.k_sin, start=1)))
        if p.stiffness != "rectangular":
            raise NotImplementedError(p.stiffness)
        s = (t - p.phi_k / wm) % tm
        return kd if s < (eps - 1) * tm else ks

    def f(t, X):
        thd, x1, y1, th1, x2, y2, th2, thl = X[:8]
        vd, vx1, vy1, v1, vx2, vy2, v2, vl = X[8:]
        phi1, phi2 = w1 * t + th1, w2 * t + th2
        s1, c1, s2, c2 = math.sin(phi1), math.cos(phi1), math.sin(phi2), math.cos(phi2)
        d1, d2 = w1 + v1, w2 + v2
        e = p.em + p.er * math.sin(wm * t + p.phi_m)
        de = p.er * wm * math.cos(wm * t + p.phi_m)
        delta = (p.rb1 * th1 - p.rb2 * th2 + (x1 + p.rho1 * c1 - x2 - p.rho2 * c2) * sa
                 + (y1 + p.rho1 * s1 - y2 - p.rho2 * s2) * ca - e)
        ddelta = (p.rb1 * v1 - p.rb2 * v2 + (vx1 - p.rho1 * d1 * s1 - vx2 + p.rho2 * d2 * s2) * sa
                  + (vy1 + p.rho1 * d1 * c1 - vy2 - p.rho2 * d2 * c2) * ca - de)
        k = stiffness(t)
        mode = contact if contact is not None else (1 if delta > p.b else -1 if delta < -p.b else 0)
        if mode == 1:
            F = p.cm * ddelta + k * (delta - p.b)
        elif mode == -1:
            F = p.cm * ddelta + k * (delta + p.b)
        else:
            F = p.cm * ddelta if p.mesh_damping == "always" else 0.0
        Td = p.Tdm + p.Tdr * math.sin(w1 * t + p.phi_d)
        Tl = p.Tlm + p.Tlr * math.sin(w2 * t + p.phi_l)
        # gear blocks: solve the 3x3 mass matrix numerically (independent of the closed form)
        out = np.empty(16)
        out[:8] = X[8:]
        out[8] = (Td - p.ct1 * (vd - v1) - p.kt1 * (thd - th1)) / p.Jd
        out[15] = (-Tl - p.ct2 * (vl - v2) - p.kt2 * (thl - th2)) / p.Jl
        for (m, rho, J, s, c, dphi, vx, vy, v, xx, yy, th, other, vother, kx, ky, cx, cy, kt, ct, sign, rb, idx) in (
            (p.m1, p.rho1, p.J1, s1, c1, d1, vx1, vy1, v1, x1, y1, th1, thd, vd, p.kx1, p.ky1, p.cx1, p.cy1, p.kt1, p.ct1, -1.0, p.rb1, 9),
            (p.m2, p.rho2, p.J2, s2, c2, d2, vx2, vy2, v2, x2, y2, th2, thl, vl, p.kx2, p.ky2, p.cx2, p.cy2, p.kt2, p.ct2, 1.0, p.rb2, 12),
        ):
            M = np.array([[m, 0.0, -m * rho * s], [0.0, m, m * rho * c], [-m * rho * s, m * rho * c, J + m * rho * rho]])
            rhs = np.array([
                m * rho * dphi * dphi * c + sign * F * sa - cx * vx - kx * xx,
                m * rho * dphi * dphi * s + sign * F * ca - m * p.g - cy * vy - ky * yy,
                -ct * (v - vother) - kt * (th - other) + sign * F * rb,
            ])
            out[idx:idx + 3] = np.linalg.solve(M, rhs)
        return out

    return f


def run(p, x0, t0, t_end, method="DOP853", rtol=1e-9, atol=None):
    """Integrates with scipy.integrate.solve_ivp; returns (final state, number of RHS calls)."""
    from scipy.integrate import solve_ivp

    f = make_rhs(p)
    sol = solve_ivp(f, (t0, t_end), np.asarray(x0, float), method=method, rtol=rtol,
                    atol=atol if atol is not None else 1e-12, dense_output=False)
    if not sol.success:
        raise RuntimeError(sol.message)
    return sol.y[:, -1], sol.nfev
