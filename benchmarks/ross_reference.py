"""The reference numbers of tests/test_rotor_beam.py's comparison with ROSS, an
independent finite-element rotordynamics code (ross-rotordynamics on PyPI).

ROSS is not a dependency of geardyn: this script runs in an environment of its
own, once, and stores what ROSS computed in tests/data/ross_reference.json
(with the ROSS version and this script's command); the test reads that file
and never imports ROSS. To regenerate it:

    python3 -m venv ross-env
    ross-env/bin/pip install ross-rotordynamics==2.3.0 "plotly<6"
    ross-env/bin/python benchmarks/ross_reference.py

(ROSS 2.3.0 imports plotly's `scattermapbox`, which plotly 6 removed; hence
the pin.) The rotor: a stepped steel shaft of 7 Timoshenko elements (one
stretch hollow), three rigid discs (one overhung beyond the second bearing)
and two anisotropic, damped bearings, one with cross-coupled stiffness. Its
modes at 0, 3000, 6000 and 12000 r/min: natural and damped frequencies (Hz),
damping ratios and ROSS's whirl direction per mode, the lowest NUM_MODES / 2;
and its critical speeds (run_critical_speed: where a damped frequency equals
the spin frequency, forward and backward, with ROSS's whirl direction).
"""

from __future__ import annotations

import json
import platform
import sys
import warnings
from pathlib import Path

ROTOR = {
    "material": {"E": 211e9, "G": 81.2e9, "rho": 7810.0},
    # L, od, id (m)
    "elements": [[0.10, 0.05, 0.0], [0.15, 0.06, 0.0], [0.20, 0.08, 0.03], [0.20, 0.08, 0.03],
                 [0.15, 0.07, 0.0], [0.15, 0.06, 0.0], [0.10, 0.05, 0.0]],
    # node, mass (kg), Id (kg m^2), Ip (kg m^2)
    "discs": [[2, 20.0, 0.12, 0.22], [5, 12.0, 0.06, 0.10], [7, 5.0, 0.02, 0.035]],
    "bearings": [
        {"node": 1, "kxx": 2.0e7, "kyy": 1.5e7, "kxy": 0.0, "kyx": 0.0, "cxx": 500.0, "cyy": 500.0},
        {"node": 6, "kxx": 3.0e7, "kyy": 2.5e7, "kxy": 5.0e5, "kyx": -5.0e5, "cxx": 800.0, "cyy": 600.0},
    ],
}
SPEEDS_RPM = [0.0, 3000.0, 6000.0, 12000.0]
NUM_MODES = 24
CRITICAL_MODES = 12
OUT = Path(__file__).resolve().parents[1] / "tests" / "data" / "ross_reference.json"


def main() -> None:
    warnings.filterwarnings("ignore")
    import numpy as np
    import ross as rs

    steel = rs.Material(name="geardyn_reference_steel", rho=ROTOR["material"]["rho"], E=ROTOR["material"]["E"],
                        G_s=ROTOR["material"]["G"])
    shaft = [rs.ShaftElement(L=L, idl=i, odl=o, material=steel, shear_effects=True, rotary_inertia=True, gyroscopic=True,
                             shear_method_calc="cowper") for L, o, i in ROTOR["elements"]]
    discs = [rs.DiskElement(n=n, m=m, Id=Id, Ip=Ip) for n, m, Id, Ip in ROTOR["discs"]]
    bearings = [rs.BearingElement(n=b["node"], kxx=b["kxx"], kyy=b["kyy"], kxy=b["kxy"], kyx=b["kyx"], cxx=b["cxx"],
                                  cyy=b["cyy"]) for b in ROTOR["bearings"]]
    rotor = rs.Rotor(shaft, discs, bearings)
    runs = []
    for rpm in SPEEDS_RPM:
        m = rotor.run_modal(rpm * np.pi / 30.0, num_modes=NUM_MODES, sparse=False)
        runs.append({
            "speed_rpm": rpm,
            "natural_hz": [float(v) for v in np.asarray(m.wn) / (2 * np.pi)],
            "damped_hz": [float(v) for v in np.asarray(m.wd) / (2 * np.pi)],
            "damping_ratio": [float(v) for v in np.asarray(m.damping_ratio)],
            "whirl": [str(v) for v in m.whirl_direction()],
        })
    crit = rotor.run_critical_speed(num_modes=CRITICAL_MODES, rtol=1e-10)
    critical = {"damped_rpm": [float(v) for v in np.asarray(crit.wd("rpm"))],
                "natural_rpm": [float(v) for v in np.asarray(crit.wn("rpm"))],
                "whirl": [str(v) for v in crit.whirl_direction]}
    doc = {
        "source": "ROSS (ross-rotordynamics) run_modal(speed, num_modes=%d, sparse=False) per speed" % NUM_MODES,
        "ross_version": rs.__version__,
        "numpy_version": np.__version__,
        "python_version": platform.python_version(),
        "command": "python benchmarks/ross_reference.py (in an environment with ross-rotordynamics==2.3.0, plotly<6)",
        "script": "benchmarks/ross_reference.py",
        "units": {"L, od, id": "m", "mass": "kg", "Id, Ip": "kg m^2", "E, G": "Pa", "rho": "kg/m^3", "k": "N/m",
                  "c": "N s/m", "speed_rpm": "r/min", "natural_hz, damped_hz": "Hz"},
        "rotor": ROTOR,
        "modes": runs,
        "critical_speeds_source": "ROSS run_critical_speed(num_modes=%d, rtol=1e-10): the crossings of the damped "
                                  "frequencies with 1x (forward and backward)" % CRITICAL_MODES,
        "critical_speeds": critical,
    }
    OUT.write_text(json.dumps(doc, indent=1) + "\n")
    print(f"wrote {OUT} (ROSS {rs.__version__}, Python {platform.python_version()} on {sys.platform})")


if __name__ == "__main__":
    main()
