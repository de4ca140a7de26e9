"""Onset of chaos at 800 r/min: the seed system (examples/zhou2015.toml) on the rectangular
wave the seed model assumes (eps = 1.557, kd_ks = 1.5) and on the mesh stiffness computed from
a gear geometry with the seed's tooth counts and base radius (z = 20/20, alpha = 20 deg, module
0.2 m / (20 cos 20 deg) = 10.64 mm, standard basic rack, steel), both with the seed's mean
km = 5e8 N/m: only the shape of k(t) differs. For each e_r the largest Lyapunov exponent
(tangent method, saltation at impacts) after a transient; chaotic when lambda T exceeds
max(0.01, 3 stderr T) per excitation period T (the rule of geardyn.analysis.classify). Runs on the
core's train model directly (docs/geometry.md).

Run: .venv/bin/python examples/chaos_onset_geometry.py [N_VALUES [TRANSIENT [PERIODS]]]
     (defaults 11 values of e_r in [0, 5e-5] m, 100 revolutions, 60 periods)
"""

from __future__ import annotations

import math
import sys

import numpy as np

import geardyn
from geardyn import _core
from geardyn.geometry import GearPair, mesh_stiffness


def lyapunov(system, transient: float, periods: int) -> tuple[float, float, float]:
    """(lambda_max (1/s), stderr (1/s), T (s)) of a system from its static equilibrium."""
    m = _core.Model("train", system.core_dict())
    info = m.info()
    x = np.asarray(m.static_equilibrium())
    t_tr = transient * info["revolution_period"]
    _, xt, _ = m.integrate_dop853(x, 0.0, t_tr, rtol=1e-10, t_eval=np.array([t_tr]), max_outputs=4)
    T = info["excitation_period"]
    d = m.lyapunov_exponents(np.ascontiguousarray(xt[-1]), t_tr, T, periods, kind="tangent", rtol=1e-10)
    return float(d["exponents"][0]), float(d["stderr"]), T


def main(n: int = 11, transient: float = 100.0, periods: int = 60) -> None:
    base = geardyn.load_system("examples/zhou2015.toml")
    module = 0.2 / (20 * math.cos(math.radians(20.0)))
    geometry = {"module": module, "face_width": 0.033}
    shape = mesh_stiffness(GearPair(module=module, teeth=(20, 20), face_width=0.033), n_zone=16)
    eq = shape.rectangular_equivalent()
    print(f"geometry: eps = {eq['eps']:.4f}, kd_ks = {eq['kd_ks']:.3f} (its own mean {shape.mean:.3g} N/m, "
          f"scaled to km = 5e8 N/m)")
    systems = {"rectangular wave (eps 1.557, kd_ks 1.5)": base,
               "geometry table": base.replace({"mesh.0.stiffness": "table", "mesh.0.geometry": geometry})}
    ers = np.linspace(0.0, 5e-5, n)
    for name, s in systems.items():
        rows = []
        for er in ers:
            lam, se, T = lyapunov(s.replace({"mesh.0.er": float(er)}), transient, periods)
            rows.append((er, lam, lam * T > max(0.01, 3 * se * T)))
        chaotic = [er for er, _, c in rows if c]
        onset = f"{min(chaotic) * 1e6:.3g} um" if chaotic else "none"
        print(f"{name}: onset of chaos at e_r = {onset}")
        print("  e_r (um) : lambda_max (1/s) " + ", ".join(f"{er * 1e6:.1f}:{lam:.1f}{'*' if c else ''}"
                                                      for er, lam, c in rows) + "   (* chaotic)")


if __name__ == "__main__":
    a = sys.argv[1:]
    main(int(a[0]) if a else 11, float(a[1]) if len(a) > 1 else 100.0, int(a[2]) if len(a) > 2 else 60)
