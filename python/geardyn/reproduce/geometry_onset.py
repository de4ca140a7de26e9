"""The onset of chaos of the Fig. 5 sweep (800 r/min) on the mesh stiffness computed
from a gear geometry, against the rectangular wave the seed model assumes.

The seed paper leaves the shape of k(t) open (eps and k_d/k_s are assumed, see the
sensitivity study). Here the same sweep runs on the seed system as a gear train
(`geardyn.presets.system("zhou2015_train")`) twice: once on the rectangular wave
(eps = 1.557, k_d/k_s = 1.5) and once on the potential-energy stiffness of a spur pair
with the seed's tooth counts and base radius (docs/geometry.md), scaled to the seed's
mean km so that only the shape of k(t) differs. Both runs use the same model, so the
difference is the stiffness shape alone. Not a claim of the paper: a finding reported
beside the verdicts."""

from __future__ import annotations

import math

import numpy as np

from .._rules import dim_name
from .. import presets
from ..geometry import GearPair, mesh_stiffness

#: Motion code of a chaotic sweep point (geardyn.analysis.classify).
CHAOTIC = 2
#: The swept key of the train description and the recorded coordinate.
PARAM, COORD = "mesh.0.er", "gear1.y"


def seed_geometry() -> dict:
    """A spur pair with the seed's teeth (20/20) and base radius (0.1 m): module
    2 r_b / (z cos 20 deg) = 10.64 mm, 20 deg standard basic rack, steel; face width
    33 mm (only the shape of k(t) is used: the table is scaled to the seed's km)."""
    return {"module": 2 * 0.1 / (20 * math.cos(math.radians(20.0))), "face_width": 0.033}


def systems() -> dict:
    """The two systems of the comparison: {"rectangular": ..., "geometry": ...}."""
    base = presets.system("zhou2015_train")
    return {"rectangular": base,
            "geometry": base.replace({"mesh.0.stiffness": "table", "mesh.0.geometry": seed_geometry()})}


def geometry_facts() -> dict:
    """The rectangular-wave equivalent (eps, k_d/k_s) and the mean of the geometry's stiffness."""
    g = seed_geometry()
    shape = mesh_stiffness(GearPair(module=g["module"], teeth=(20, 20), face_width=g["face_width"]))
    eq = shape.rectangular_equivalent()
    return {"module": g["module"], "face_width": g["face_width"], "eps": float(eq["eps"]), "kd_ks": float(eq["kd_ks"]),
            "mean_stiffness": float(shape.mean)}


def onset(ds) -> dict:
    """Smallest chaotic e_r of a sweep and its chaotic fraction."""
    ers, motion = ds[dim_name(PARAM)].values, ds["motion"].values
    chaotic = ers[motion == CHAOTIC]
    return {"onset_er": float(chaotic.min()) if chaotic.size else None,
            "chaotic_fraction": float(np.mean(motion == CHAOTIC))}


def _um(v: float | None) -> str:
    return "no chaos in the range" if v is None else f"{v * 1e6:.3g} um"


def finding_lines(f: dict) -> list[str]:
    """The comparison in sentences and a table (Markdown; plain text in the HTML report)."""
    g, rect, geo = f["geometry"], f["rectangular"], f["table"]
    ers = np.asarray(f["er_values"])
    step = float(np.diff(ers).min()) if ers.size > 1 else float("nan")
    lines = [
        "The Fig. 5 sweep (800 r/min, e_r from 0 to 50 um) on the seed system as a gear train, once on the rectangular "
        "wave the seed model assumes and once on the mesh stiffness computed by the potential energy method "
        f"(docs/geometry.md) for a spur pair with the seed's teeth (20/20) and base radius (0.1 m): module "
        f"{g['module'] * 1e3:.2f} mm, 20 deg standard rack, steel, scaled to the seed's mean km so that only the shape "
        f"of k(t) differs (the geometry's own mean stiffness: {g['mean_stiffness']:.3g} N/m; {ers.size} values of e_r, "
        f"grid step {step * 1e6:.3g} um).",
        "",
        "| mesh stiffness | eps | k_d/k_s | onset of chaos e_r | chaotic fraction of the sweep |",
        "|---|---|---|---|---|",
        f"| rectangular wave (assumed) | 1.557 | 1.5 | {_um(rect['onset_er'])} | {rect['chaotic_fraction']:.2f} |",
        f"| from the geometry (computed; rectangular equivalent) | {g['eps']:.3f} | {g['kd_ks']:.2f} | "
        f"{_um(geo['onset_er'])} | {geo['chaotic_fraction']:.2f} |",
        "",
    ]
    if rect["onset_er"] is not None and geo["onset_er"] is not None:
        d = geo["onset_er"] - rect["onset_er"]
        n = int(round(abs(d) / step)) if np.isfinite(step) and step > 0 else 0
        where = "at the same e_r as" if n == 0 else (f"{n} grid step{'s' if n != 1 else ''} ({abs(d) * 1e6:.3g} um) "
                                                     f"{'later' if d > 0 else 'earlier'} than")
        lines.append(f"With the computed stiffness chaos sets in {where} with the assumed rectangular wave; "
                     f"both onsets lie {'below' if max(geo['onset_er'], rect['onset_er']) < 3.2e-5 else 'around or above'} "
                     "the paper's 3.2e-5 m.")
    else:
        lines.append("At least one of the two sweeps shows no chaos in the range: the onset of chaos depends on the "
                     "shape of k(t).")
    return lines


__all__ = ["seed_geometry", "systems", "geometry_facts", "onset", "finding_lines", "PARAM", "COORD"]
