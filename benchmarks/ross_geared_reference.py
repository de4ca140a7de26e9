"""The reference numbers of tests/test_ross_geared.py's comparison with ROSS, an
independent finite-element rotordynamics code (ross-rotordynamics on PyPI), for a
geared two-shaft rotor.

ROSS is not a dependency of geardyn: this script runs in an environment of its
own, once, and stores what ROSS computed in tests/data/ross_geared_reference.json
(with the ROSS version and this script's command); the test reads that file and
never imports ROSS. To regenerate it:

    python3 -m venv ross-env
    ross-env/bin/pip install ross-rotordynamics==2.3.0 "plotly<6"
    ross-env/bin/python benchmarks/ross_geared_reference.py

(ROSS 2.3.0 imports plotly's `scattermapbox`, which plotly 6 removed; hence the
pin.) The rotor: two stepped steel shafts of Timoshenko elements (Cowper's shear
coefficient, rotary inertia, gyroscopic terms; the driven shaft hollow over two
elements), a spur gear on each (ROSS's GearElement: mass, diametral and polar
inertia, tooth count, pitch diameter, 20 deg pressure angle), an overhung disc on
each, two isotropic damped bearings per shaft, and ROSS's MultiRotor joining the
gears by a constant mesh stiffness. Isotropic bearings make the driven shaft's
sense of rotation immaterial to the eigenvalues (a reflection of that shaft across
the line of action leaves its supports and the mesh unchanged).

How ROSS 2.3.0 couples the mesh (ross/multi_rotor.py, MultiRotor.coupling_matrix
and K): each node has x, y, z, alpha (about x), beta (about y), theta (about z);
the mesh adds k v v^T on the two gears' 12 DOFs, v = (v_1, -v_2) with, for a spur
gear (helix 0; ROSS uses helix - pi) at orientation angle phi of the line of
centres from x,

    v_i = (sin(phi) cx + cos(phi) cy, sin(phi) cy - cos(phi) cx, cz,
           sin(phi) cz r_i, -cos(phi) cz r_i, -cx r_i),
    cx = -cos(a), cy = sin(a), cz = -sin(a) sin(pi) (about 1e-16, i.e. 0),

a the pressure angle and r_i the PITCH radius: the mesh deflection is
delta = n . (p_1 - p_2) + cos(a) (r_1 theta_1 - r_2 theta_2), n = (sin a, cos a) at
phi = 0, so the torsional lever is r_i cos(a), the base radius. The two thetas
enter with opposite signs, as in geardyn's external mesh, whose th counts each
body's own sense; two gears turning about +z in one frame would enter with the
same sign, so the mesh row counts the driven gear's theta in its own (clockwise)
sense, against ROSS's +z rotation elsewhere: a sign change of the driven shaft's
torsional DOFs alone, which a straight shaft's matrices do not couple to anything
else, so the eigenvalues are those of the physical pair. The driven shaft turns at -(N_1 / N_2) times the
driving speed (MultiRotor.G: -gear_ratio G_2; gear_ratio = n_teeth ratio): its
true, opposite sense. No mesh damping. The speed ROSS is given is the driving
shaft's. ROSS's whirl labels (Forward, Backward, Mixed) are read in the global
frame at every node of both shafts (ross/results.py, Shape: 'Forward' only if
every node's orbit turns counter-clockwise seen from +z): relative to the driven
shaft's own (clockwise) spin its 'Forward' is backward. Beside ROSS's label each
mode stores each shaft's orbits as ROSS computes them (ross.results.Orbit.kappa,
>0 counter-clockwise in the global frame) at the node of that shaft with the
largest orbit, with the amplitude relative to the mode's largest.

Stored: the modes at 0, 3000, 6000 and 12000 r/min of the driving shaft
(run_modal(speed, sparse=False): natural and damped frequencies in Hz, damping
ratios, ROSS's mode type and whirl), the same rotor without bearing damping
(natural frequencies), ROSS's damped Campbell diagram (run_campbell over
SPEEDS_CAMPBELL: damped frequencies, ROSS's whirl values, its MAC-followed
curves) and its critical speeds (run_critical_speed: where a damped frequency
equals the driving shaft's spin frequency). A second case puts the same rotor on
anisotropic bearings (ANISOTROPIC), where the driven shaft's sense does matter:
its modes at the same speeds.
"""

from __future__ import annotations

import json
import math
import platform
import sys
import warnings
from pathlib import Path

PRESSURE_ANGLE_DEG = 20.0
ROTOR = {
    "material": {"E": 211e9, "G": 81.2e9, "rho": 7810.0},
    "driving": {
        # L, od, id (m); nodes 0 ... 6
        "elements": [[0.08, 0.04, 0.0], [0.10, 0.05, 0.0], [0.10, 0.06, 0.0], [0.10, 0.06, 0.0],
                     [0.10, 0.05, 0.0], [0.08, 0.04, 0.0]],
        # node, mass (kg), Id (kg m^2), Ip (kg m^2), teeth, pitch diameter (m)
        "gear": [3, 2.5, 1.7e-3, 3.1e-3, 25, 0.10],
        # node, mass (kg), Id (kg m^2), Ip (kg m^2): an overhung coupling hub
        "discs": [[0, 4.0, 0.010, 0.015]],
        # node, k (N/m, kxx = kyy), c (N s/m, cxx = cyy)
        "bearings": [[1, 8.0e7, 600.0], [5, 8.0e7, 600.0]],
    },
    "driven": {
        # nodes 0 ... 5, hollow over elements 1 and 2
        "elements": [[0.08, 0.05, 0.0], [0.12, 0.07, 0.02], [0.12, 0.07, 0.02], [0.12, 0.06, 0.0],
                     [0.10, 0.05, 0.0]],
        "gear": [2, 9.0, 0.0235, 0.045, 50, 0.20],
        "discs": [[5, 8.0, 0.040, 0.070]],
        "bearings": [[0, 1.2e8, 900.0], [4, 1.2e8, 900.0]],
    },
    "mesh": {"k": 3.0e8, "orientation_angle": 0.0, "pressure_angle_deg": PRESSURE_ANGLE_DEG},
}
# the second case: the same rotor on anisotropic bearings, (node, kxx, kyy, c) per bearing, where
# the driven shaft's true sense of rotation matters (geardyn's [speed] senses = "physical")
ANISOTROPIC = {"driving": [[1, 8.0e7, 5.0e7, 600.0], [5, 8.0e7, 5.0e7, 600.0]],
               "driven": [[0, 1.2e8, 0.6e8, 900.0], [4, 1.2e8, 0.6e8, 900.0]]}
SPEEDS_RPM = [0.0, 3000.0, 6000.0, 12000.0]
SPEEDS_CAMPBELL = [0.0, 1000.0, 2000.0, 3000.0, 4000.0, 5000.0, 6000.0, 7000.0, 8000.0, 9000.0, 10000.0,
                   11000.0, 12000.0]
NUM_MODES = 24
CAMPBELL_FREQUENCIES = 8
CRITICAL_MODES = 12
OUT = Path(__file__).resolve().parents[1] / "tests" / "data" / "ross_geared_reference.json"


def build(rs, damped: bool = True, anisotropic: bool = False):
    """ROSS's MultiRotor of ROTOR (bearing damping as given, or none; the bearings of ANISOTROPIC)."""
    mat = ROTOR["material"]
    steel = rs.Material(name="geardyn_geared_steel", rho=mat["rho"], E=mat["E"], G_s=mat["G"])
    rotors = []
    for side in ("driving", "driven"):
        r = ROTOR[side]
        shaft = [rs.ShaftElement(L=L, idl=i, odl=o, material=steel, shear_effects=True, rotary_inertia=True,
                                 gyroscopic=True, shear_method_calc="cowper") for L, o, i in r["elements"]]
        n, m, Id, Ip, teeth, dp = r["gear"]
        gear = rs.GearElement(n=n, m=m, Id=Id, Ip=Ip, n_teeth=teeth, pitch_diameter=dp,
                              pr_angle=math.radians(PRESSURE_ANGLE_DEG))
        discs = [rs.DiskElement(n=n, m=m, Id=Id, Ip=Ip) for n, m, Id, Ip in r["discs"]]
        table = ANISOTROPIC[side] if anisotropic else [[n, k, k, c] for n, k, c in r["bearings"]]
        bearings = [rs.BearingElement(n=n, kxx=kx, kyy=ky, cxx=c if damped else 0.0, cyy=c if damped else 0.0)
                    for n, kx, ky, c in table]
        rotors.append(rs.Rotor(shaft, [gear, *discs], bearings))
    return rs.MultiRotor(rotors[0], rotors[1], coupled_nodes=(ROTOR["driving"]["gear"][0], ROTOR["driven"]["gear"][0]),
                         gear_mesh_stiffness=ROTOR["mesh"]["k"], orientation_angle=ROTOR["mesh"]["orientation_angle"],
                         position="below")


def shaft_orbits(multi, shape) -> dict:
    """Each shaft's orbit (ROSS's Orbit.kappa) at its node of largest orbit, and that orbit's size
    relative to the mode's largest (0 where ROSS computed no orbits: a torsional or axial mode)."""
    if not shape.orbits:
        return {}
    size = {o.node: abs(o.ru_e) ** 2 + abs(o.rv_e) ** 2 for o in shape.orbits}
    top = max(size.values())
    out = {}
    for side, nodes in (("driving", [n for n in multi.nodes if n not in multi.driven_nodes]),
                        ("driven", list(multi.driven_nodes))):
        o = max((o for o in shape.orbits if o.node in nodes), key=lambda o: size[o.node])
        out[side] = {"node": int(o.node - (multi.driven_nodes[0] if side == "driven" else 0)),
                     "kappa": float(o.kappa), "amplitude": float(math.sqrt(size[o.node] / top))}
    return out


def main() -> None:
    warnings.filterwarnings("ignore")
    import numpy as np
    import ross as rs

    rotor = build(rs)
    undamped = build(rs, damped=False)
    runs = []
    for rpm in SPEEDS_RPM:
        w = rpm * np.pi / 30.0
        m = rotor.run_modal(w, num_modes=NUM_MODES, sparse=False)
        u = undamped.run_modal(w, num_modes=NUM_MODES, sparse=False)
        runs.append({
            "speed_rpm": rpm,
            "natural_hz": [float(v) for v in np.asarray(m.wn) / (2 * np.pi)],
            "damped_hz": [float(v) for v in np.asarray(m.wd) / (2 * np.pi)],
            "damping_ratio": [float(v) for v in np.asarray(m.damping_ratio)],
            "mode_type": [str(s.mode_type) for s in m.shapes[:len(m.wd)]],
            "whirl": [str(v) for v in m.whirl_direction()],
            "shaft_orbits": [shaft_orbits(rotor, s) for s in m.shapes[:len(m.wd)]],
            "undamped_hz": [float(v) for v in np.asarray(u.wd) / (2 * np.pi)],
        })
    camp = rotor.run_campbell(np.array(SPEEDS_CAMPBELL) * np.pi / 30.0, frequencies=CAMPBELL_FREQUENCIES)
    aniso = build(rs, anisotropic=True)
    aniso_runs = []
    for rpm in SPEEDS_RPM:
        m = aniso.run_modal(rpm * np.pi / 30.0, num_modes=NUM_MODES, sparse=False)
        aniso_runs.append({
            "speed_rpm": rpm,
            "damped_hz": [float(v) for v in np.asarray(m.wd) / (2 * np.pi)],
            "damping_ratio": [float(v) for v in np.asarray(m.damping_ratio)],
            "mode_type": [str(s.mode_type) for s in m.shapes[:len(m.wd)]],
            "whirl": [str(v) for v in m.whirl_direction()],
            "shaft_orbits": [shaft_orbits(aniso, s) for s in m.shapes[:len(m.wd)]],
        })
    campbell = {"speed_rpm": SPEEDS_CAMPBELL,
                "damped_hz": (np.asarray(camp.wd) / (2 * np.pi)).tolist(),
                "whirl_values": np.asarray(camp.whirl_values).tolist()}
    crit = rotor.run_critical_speed(num_modes=CRITICAL_MODES, rtol=1e-10)
    critical = {"damped_rpm": [float(v) for v in np.asarray(crit.wd("rpm"))],
                "natural_rpm": [float(v) for v in np.asarray(crit.wn("rpm"))],
                "whirl": [str(v) for v in crit.whirl_direction]}
    gears = {side: {"pitch_radius": g.pitch_diameter / 2, "base_radius": g.base_radius, "teeth": g.n_teeth}
             for side, g in (("driving", rotor.mesh.driving_gear), ("driven", rotor.mesh.driven_gear))}
    doc = {
        "source": "ROSS (ross-rotordynamics) MultiRotor run_modal(speed, num_modes=%d, sparse=False) per speed of "
                  "the driving shaft" % NUM_MODES,
        "ross_version": rs.__version__,
        "numpy_version": np.__version__,
        "python_version": platform.python_version(),
        "command": "python benchmarks/ross_geared_reference.py (in an environment with ross-rotordynamics==2.3.0, "
                   "plotly<6)",
        "script": "benchmarks/ross_geared_reference.py",
        "units": {"L, od, id, pitch diameter": "m", "mass": "kg", "Id, Ip": "kg m^2", "E, G": "Pa",
                  "rho": "kg/m^3", "k": "N/m", "c": "N s/m", "speed_rpm": "r/min",
                  "natural_hz, damped_hz, undamped_hz": "Hz"},
        "conventions": {
            "dofs": "per node x, y, z, alpha (about x), beta (about y), theta (about z); axial z free (no kzz)",
            "mesh": "K += k v v^T, v = (v_driving, -v_driven), v_i = (sin a, cos a, 0, 0, 0, r_i cos a) at "
                    "orientation 0 (ross/multi_rotor.py coupling_matrix): line of action n = (sin a, cos a), "
                    "torsional lever the pitch radius times cos a (the base radius); no mesh damping",
            "driven_speed": "-(teeth_driving / teeth_driven) times the driving speed (MultiRotor.G: -gear_ratio G)",
            "speed": "the driving shaft's (rad/s given to ROSS, r/min stored)",
            "whirl": "ROSS's label in the global frame, 'Forward' only if every node's orbit turns "
                     "counter-clockwise seen from +z; shaft_orbits: per shaft the node of largest orbit, ROSS's "
                     "Orbit.kappa (> 0 counter-clockwise, global frame) and its size relative to the mode's largest",
            "gears": gears,
        },
        "rotor": ROTOR,
        "modes": runs,
        "anisotropic_bearings": ANISOTROPIC,
        "anisotropic_source": "the same rotor with the bearings of anisotropic_bearings (node, kxx, kyy, c with "
                              "cxx = cyy = c): run_modal(speed, num_modes=%d, sparse=False)" % NUM_MODES,
        "anisotropic_modes": aniso_runs,
        "campbell_source": "ROSS run_campbell(speeds, frequencies=%d): damped frequencies (Hz), ROSS's curves "
                           "followed by MAC; whirl_values 0 forward, 0.5 mixed, 1 backward" % CAMPBELL_FREQUENCIES,
        "campbell": campbell,
        "critical_speeds_source": "ROSS run_critical_speed(num_modes=%d, rtol=1e-10): the crossings of the damped "
                                  "frequencies with 1x of the driving shaft" % CRITICAL_MODES,
        "critical_speeds": critical,
    }
    OUT.write_text(json.dumps(doc, indent=1) + "\n")
    print(f"wrote {OUT} (ROSS {rs.__version__}, Python {platform.python_version()} on {sys.platform})")


if __name__ == "__main__":
    main()
