"""`geardyn analyze`: classify one operating point (Poincare map, spectrum, Lyapunov
exponent, 0-1 test) and write the analysis folder."""

from __future__ import annotations

import argparse
import sys

import numpy as np

from ..analysis.analyze import analyze, observe_at_section
from ..analysis.response import unloaded_note
from ..atomic import check_files_in, check_writable
from ..analysis.classify import lyapunov_interval, lyapunov_significance
from ..export import ANALYSIS_FILES, save_analysis
from ..model import DIMENSIONLESS, facts, model_info
from .common import add_param_args, build_params, check_coord


def add_parser(sub) -> None:
    """Register the command's parser on the subparsers `sub`."""
    p = sub.add_parser("analyze", help="classify one operating point: Poincare map, spectrum, Lyapunov, 0-1 test, four-panel figure",
                       description="Run to steady state and compute the paper's four views plus the numbers that decide the motion type.")
    add_param_args(p)
    p.add_argument("--transient", type=float, default=None,
                   help="transient revolutions of gear 1 (a train: of its reference body; default: a train's from its slowest "
                        "damped mode, docs/analysis.md; 200 for the seed's models; lengthened to whole section periods)")
    p.add_argument("--samples", type=int, default=100, help="sampled excitation periods = Poincare points (default 100)")
    p.add_argument("--lyapunov-periods", type=int, default=100, help="periods averaged for lambda_max (default 100; 0 = skip)")
    p.add_argument("--coord", help="response to show (default: the model's default coordinate, y1 for the 8-DOF model, "
                                           "for a train the y of its first lateral body, else delta[0])")
    p.add_argument("--rtol", type=float, default=1e-9, help="DOP853 relative tolerance, 1e-14 ... 1e-2 (default 1e-9)")
    p.add_argument("--out", required=True, metavar="DIR", help="output folder (four_panel.png, analysis.json, analysis.nc)")
    p.add_argument("--overwrite", action="store_true", help="replace an existing geardyn result of the same kind at the output path(s)")
    p.add_argument("--quiet", action="store_true", help="no plan lines and no progress bar (the bar shows only in a terminal)")
    p.set_defaults(func=run)


def _section_mesh_forces(an) -> np.ndarray:
    """Every mesh force of the analysed system at its section points (samples x meshes)."""
    st = an.steady
    names = list(model_info(st.params)["observable_names"])
    cols = [i for i, n in enumerate(names) if n.startswith("mesh_force[")]
    if not cols:
        return np.zeros(0)
    return np.asarray(observe_at_section(st.params, st.t_section, st.poincare))[:, cols]


def run(args: argparse.Namespace) -> int:
    """Run the command; the exit status."""
    p = build_params(args)
    coord = check_coord(p, args.coord)
    check_files_in(args.out, ANALYSIS_FILES, args.overwrite)
    check_writable(args.out, "--out")
    an = analyze(p, transient_revolutions=args.transient, samples=args.samples, coord=coord,
                 lyapunov_periods=args.lyapunov_periods, rtol=args.rtol, progress=False if args.quiet else None,
                 announce=None if args.quiet else (lambda line: print(line, file=sys.stderr, flush=True)))
    cl = an.classification
    print(f"motion: {cl.label} (from the whole state; distinct section points {cl.distinct_points}; contact: {cl.contact})")
    for name, est in (("tangent, saltation", an.lyapunov_tangent), ("two-trajectory", an.lyapunov_two_trajectory)):
        if est is not None:
            ci = lyapunov_interval(est.stderr)
            sig = lyapunov_significance(est.largest, est.stderr, est.period)
            print(f"lambda_max ({name}): {est.largest:.4g} +- {ci:.2g} 1/s (95 %; {est.per_period:.4g} per period; "
                  f"{sig})")
    if an.K is not None:
        print(f"0-1 test K = {an.K:.3f}")
    for name, c in an.bearing_contacts().items():
        print(f"{name}: {c['contact_losses']:.4g} rolling-element contact losses per period")
    unloaded = unloaded_note(an.steady.params, _section_mesh_forces(an)) if p.model == "train" else ""
    for note in list(cl.notes) + ([unloaded] if unloaded else []):
        print(f"note: {note}")
    unit = facts(p).unit(coord) or ""
    amp = f" {unit}" if unit and unit != DIMENSIONLESS else ""
    why = an.resolution_text()
    print(f"leading peaks of {coord}: " + (", ".join(f"{pk.label or '?'} {pk.frequency:.1f} Hz ({pk.amplitude:.3g}{amp})"
                                                   for pk in an.peaks[:5]) or ("none, " + why if why else "none")))
    for kind, path in save_analysis(an, args.out, overwrite=args.overwrite).items():
        print(f"wrote {path}")
    return 0
