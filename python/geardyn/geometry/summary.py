"""Everything `geardyn mesh` reports about a geometry: the derived geometry, ISO 6336 and
potential-energy stiffness, the rectangular-wave equivalent, the loaded TE, healthy and with
the geometry's faults and tip relief (plain numbers, SI unless named)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from .iso6336 import FULL_LOAD_N_PER_MM, iso6336
from .keys import Geometry
from .potential_energy import StiffnessCurve
from .transmission_error import TransmissionError, series_value


@dataclass(frozen=True)
class MeshReport:
    """The numbers (`values`) and the curves of the figure."""

    values: dict[str, Any]
    healthy: StiffnessCurve
    faulty: StiffnessCurve | None
    te_healthy: TransmissionError
    te_modified: TransmissionError | None
    te_series: tuple[np.ndarray, np.ndarray] | None = None
    te_series_of: TransmissionError | None = None


def reference_torque(g: Geometry) -> float:
    """The torque on gear 1 (N m): given, or the one of ISO's full line load 100 N/mm."""
    if g.torque is not None:
        return g.torque
    return FULL_LOAD_N_PER_MM * g.pair.face_width * 1e3 * g.pair.pitch_radius[0]


def mesh_report(g: Geometry) -> MeshReport:
    """Computes the report of a parsed geometry."""
    pair = g.pair
    torque = reference_torque(g)
    internal = getattr(pair, "internal", False)
    iso = None if internal else iso6336(pair, torque=torque)  # ISO 6336-1's formulas here: external pairs
    healthy = g.stiffness(healthy=True)
    faulty = g.stiffness() if g.faulty else None
    helical = pair.helix_angle_deg != 0.0
    te = g.transmission_error(torque)
    modified = g.faulty or g.tip_relief is not None
    te_mod = g.transmission_error(torque, relief=g.tip_relief, faults=True) if modified else None
    (amp, phase), *_ = te.harmonics(1)
    # the series a mesh's e(t) takes with te = "loaded": the healthy pair, tip relief included
    te_src = te if g.tip_relief is None else g.transmission_error(torque, relief=g.tip_relief)
    c, s = te_src.fourier_series(g.te_harmonics)
    series_err = float(np.max(np.abs(series_value(c, s, 2 * np.pi * te_src.position) - (te_src.te - te_src.mean))))
    v: dict[str, Any] = {
        "geometry": pair.summary(),
        "contact_ratio": pair.contact_ratio,
        "eps_alpha": pair.contact_ratio,
        "eps_beta": 0.0 if internal else pair.overlap_ratio,
        "eps_gamma": pair.contact_ratio if internal else pair.total_contact_ratio,
        "helix_angle_deg": pair.helix_angle_deg,
        "internal": internal,
        "iso6336_c_prime": None if iso is None else iso.c_prime,
        "iso6336_c_gamma_alpha": None if iso is None else iso.c_gamma_alpha,
        "iso6336_c_prime_n_per_m": None if iso is None else iso.c_prime_n_per_m,
        "iso6336_c_gamma_alpha_n_per_m": None if iso is None else iso.c_gamma_alpha_n_per_m,
        "iso6336_load_factor": None if iso is None else iso.load_factor,
        "iso6336_c_gamma_beta": None if iso is None else iso.c_gamma_beta,
        "iso6336_virtual_teeth": None if iso is None else list(iso.virtual_teeth),
        "mean_stiffness": healthy.mean,
        "mean_stiffness_over_iso6336": None if iso is None else healthy.mean / iso.c_gamma_alpha_n_per_m,
        "min_stiffness": float(healthy.stiffness.min()),
        "max_stiffness": float(healthy.stiffness.max()),
        "rectangular_equivalent": None if helical else healthy.rectangular_equivalent(),
        "torque": torque,
        "te_mean": te.mean,
        "te_peak_to_peak": te.peak_to_peak,
        "te_first_harmonic": {"er": amp, "phi_m": phase},
        "stiffness_curve": {"position": healthy.position.tolist(), "stiffness": healthy.stiffness.tolist()},
        "te_series": {"harmonics": g.te_harmonics, "tip_relief": g.tip_relief is not None,
                      "te_cos": c.tolist(), "te_sin": s.tolist(), "amplitude": np.hypot(c, s).tolist(),
                      "max_error": series_err, "peak_to_peak": te_src.peak_to_peak},
    }
    if not internal:
        v["undercut"] = [None if pair.undercut_section(i) is None else
                         {"radius": pair.undercut_section(i)[0], "neck_thickness": 2 * pair.undercut_section(i)[1],
                          "x_min": pair.undercut_limit(i)} for i in (0, 1)]
        v["warnings"] = pair.undercut_warnings()
    if helical:
        cb2 = math.cos(pair.base_helix_angle) ** 2
        v["helical"] = {"slices": healthy.slices, "stiffness_line": "transverse", "fluctuation": healthy.fluctuation,
                        "mean_normal_stiffness": healthy.mean / cb2, "base_helix_angle_deg": math.degrees(pair.base_helix_angle),
                        "eps_beta": pair.overlap_ratio, "eps_gamma": pair.total_contact_ratio}
    if faulty is not None:
        v["faulty"] = {"mean_stiffness": faulty.mean, "min_stiffness": float(faulty.stiffness.min()),
                       "periods": faulty.periods,
                       "crack": None if g.crack is None else {"depth": g.crack.depth, "angle_deg": g.crack.angle_deg},
                       "spall": None if g.spall is None else vars(g.spall).copy()}
    if te_mod is not None:
        v["te_modified_peak_to_peak"] = te_mod.peak_to_peak
        v["te_modified_mean"] = te_mod.mean
        if g.tip_relief is not None:
            v["tip_relief"] = vars(g.tip_relief).copy()
    return MeshReport(v, healthy, faulty, te, te_mod, (c, s), te_src)


def format_report(r: MeshReport) -> str:
    """The report as text lines (the command line's output)."""
    v, s = r.values, r.values["geometry"]
    mm = lambda x: f"{x * 1e3:.4f}"  # noqa: E731
    eq = v["rectangular_equivalent"]
    iso = (f"ISO 6336-1 method B: c' = {v['iso6336_c_prime']:.3f} N/(mm um), c_gamma_alpha = "
           f"{v['iso6336_c_gamma_alpha']:.3f} N/(mm um) = {v['iso6336_c_gamma_alpha_n_per_m']:.4g} N/m "
           f"(load factor {v['iso6336_load_factor']:.3f})"
           + (f", c_gamma_beta = {v['iso6336_c_gamma_beta']:.3f} N/(mm um), z_n = "
              f"{v['iso6336_virtual_teeth'][0]:.3f}/{v['iso6336_virtual_teeth'][1]:.3f}" if v["helix_angle_deg"] else "")
           ) if not v["internal"] else \
        "ISO 6336-1 method B: not evaluated for an internal pair"
    vs_iso = f" ({v['mean_stiffness_over_iso6336']:.3f} x ISO's c_gamma_alpha)" if not v["internal"] else ""
    helix = ""
    if v["helix_angle_deg"]:
        helix = (f"  helical: beta = {s['helix_angle_deg']:g} deg ({s['hand']} hand on gear 1), m_n = "
                 f"{s['module'] * 1e3:g} mm, m_t = {s['transverse_module'] * 1e3:.6g} mm, alpha_t = "
                 f"{s['transverse_pressure_angle_deg']:.4f} deg, beta_b = {s['base_helix_angle_deg']:.4f} deg")
    lines = [
        f"{'internal ' if v['internal'] else ''}gear pair: m = {s['module'] * 1e3:g} mm, z = {s['teeth'][0]}/{s['teeth'][1]}, alpha = {s['pressure_angle_deg']:g} "
        f"deg, b = {s['face_width'] * 1e3:g} mm, x = {s['profile_shift'][0]:g}/{s['profile_shift'][1]:g}",
        *([helix] if helix else []),
        f"  working pressure angle {s['working_pressure_angle_deg']:.4f} deg, centre distance {mm(s['centre_distance'])} mm",
        f"  radii (mm) pitch {mm(s['pitch_radius'][0])}/{mm(s['pitch_radius'][1])}, base {mm(s['base_radius'][0])}/"
        f"{mm(s['base_radius'][1])}, tip {mm(s['tip_radius'][0])}/{mm(s['tip_radius'][1])}, root "
        f"{mm(s['root_radius'][0])}/{mm(s['root_radius'][1])}",
        f"  base radii (m, for the [[body]] base_radius): {s['base_radius'][0]!r} / {s['base_radius'][1]!r}",
        f"  path of contact {mm(s['contact_length'])} mm, base pitch {mm(s['base_pitch'])} mm, backlash "
        f"{s['backlash'] * 1e6:.3f} um ({'along the transverse line of action' if v['helix_angle_deg'] else 'normal'})",
        f"contact ratio eps_alpha = {v['eps_alpha']:.4f}, eps_beta = {v['eps_beta']:.4f}, eps_gamma = "
        f"{v['eps_gamma']:.4f}",
        iso,
        f"potential energy: mean mesh stiffness {v['mean_stiffness']:.4g} N/m{vs_iso}, min {v['min_stiffness']:.4g}, "
        f"max {v['max_stiffness']:.4g} N/m",
        (f"rectangular-wave equivalent: km = {eq['km']:.4g} N/m, eps = {eq['eps']:.4f}, kd_ks = {eq['kd_ks']:.4f}"
         if eq is not None else
         f"helical: {v['helical']['slices'] or 'infinitely many'} slices; the stiffness above is the transverse one k_t = k_n cos^2(beta_b) "
         f"(along the transverse line of action, a planar mesh's); along the normal line of action k_n, mean "
         f"{v['helical']['mean_normal_stiffness']:.4g} N/m; fluctuation (max - min) / mean "
         f"{v['helical']['fluctuation']:.4f}"),
        f"loaded TE under {v['torque']:.4g} N m on gear 1: mean {v['te_mean'] * 1e6:.3f} um, peak to peak "
        f"{v['te_peak_to_peak'] * 1e6:.3f} um (first harmonic er = {v['te_first_harmonic']['er'] * 1e6:.3f} um, "
        f"phi_m = {v['te_first_harmonic']['phi_m']:.3f} rad)",
    ]
    ts = v["te_series"]
    amps = ", ".join(f"{a * 1e6:.3f}" for a in ts["amplitude"][:6]) + (", ..." if ts["harmonics"] > 6 else "")
    lines.append(f"TE series (a mesh's e(t) with te = 'loaded'{', tip relief included' if ts['tip_relief'] else ''}): "
                 f"{ts['harmonics']} mesh harmonics, amplitudes (um) {amps}; max error {ts['max_error'] * 1e9:.1f} nm "
                 f"of a peak to peak {ts['peak_to_peak'] * 1e6:.3f} um")
    for w in v.get("warnings", []):
        lines.append(f"warning: {w}")
    if "faulty" in v:
        f = v["faulty"]
        lines.append(f"with the fault on tooth 0 of gear 1: mean {f['mean_stiffness']:.4g} N/m, min "
                     f"{f['min_stiffness']:.4g} N/m (over one revolution, {f['periods']} mesh periods)")
    if "te_modified_peak_to_peak" in v:
        lines.append(f"TE with the faults and tip relief: peak to peak {v['te_modified_peak_to_peak'] * 1e6:.3f} um")
    return "\n".join(lines)


def json_values(r: MeshReport) -> dict[str, Any]:
    """The values with finite floats only (JSON)."""
    def clean(x):
        if isinstance(x, float) and not math.isfinite(x):
            return None
        if isinstance(x, dict):
            return {k: clean(y) for k, y in x.items()}
        if isinstance(x, list):
            return [clean(y) for y in x]
        return x
    return clean(r.values)
