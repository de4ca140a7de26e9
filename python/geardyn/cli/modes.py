"""`geardyn modes`: natural frequencies, mode shapes and energy shares of a gear train; the
resonance list and Campbell diagram over --speed; with --damped the damped modes (growth
rates, whirl directions, cross-coupled bearings), their shapes along beam shafts and their
Campbell diagram."""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

from ..analysis import timescales
from .._rules import show
from ..atomic import check_output, check_writable, write_text
from ..errors import ParameterError
from ..analysis.modes import MAX_GYROSCOPIC_SPEEDS, campbell, modes
from ..analysis.damped import damped_campbell, damped_modes, excitation_lines
from ..plot.campbell import plot_campbell
from ..plot.damped_campbell import plot_damped_campbell
from ..plot.mode_shapes import (DEFAULT_SHAPES, MAX_SHAPES, _checked, beam_positions, plot_damped_mode_shapes,
                                plot_mode_shapes)
from ..system import load_system
from .common import add_train_args, assignments, parse_speeds


def add_parser(sub) -> None:
    """Register the command's parser on the subparsers `sub`."""
    p = sub.add_parser("modes", help="natural frequencies, mode shapes and strain-energy shares of a gear train; "
                                     "Campbell diagram",
                       description="Modal analysis of a gear train linearised at its mean mesh stiffness (every mesh "
                                   "in contact): natural frequencies, the element and DOF each mode lives in, and "
                                   "with --speed the resonance speeds (a Campbell diagram with --campbell). With "
                                   "carrier_rotation on a planetary stage the modes are gyroscopic (complex shapes, "
                                   "a stability line) and recomputed at every --speed (curves in the diagram).")
    add_train_args(p, "mesh.0.km=4e8")
    p.add_argument("--json", metavar="OUT.json", help="write frequencies, mode labels, shapes, energy shares "
                                                     "(and the resonances with --speed) as JSON")
    p.add_argument("--speed", metavar="START:STOP:N", help="speeds of the reference body ([speed] in the file, r/min) "
                                                          "for the resonance list and the Campbell diagram, e.g. "
                                                          "0:3000:61")
    p.add_argument("--campbell", metavar="FIG.png", help="draw the Campbell diagram over --speed")
    p.add_argument("--fmax", metavar="HZ", help="top of the frequency range (Hz) of the resonance list and the "
                                                "Campbell diagram; default 1.5 x the lower of the highest excitation "
                                                "line (mesh frequency) at the top speed and the highest natural "
                                                "frequency (every crossing inside)")
    p.add_argument("--log", action="store_true", help="logarithmic frequency axis in the Campbell diagram")
    p.add_argument("--shapes", metavar="FIG.png", help="draw mode shapes along the beam shafts (both lateral planes "
                                                      "and the torsion against the axial position; a train with "
                                                      "[[shaft]] kind = \"beam\"); with --damped the damped modes' "
                                                      "shapes, each node's whirl sense marked")
    p.add_argument("--shape-modes", metavar="I,J,...", help="the modes --shapes draws (indices of the mode table, "
                                                          f"at most {MAX_SHAPES}); default the lowest "
                                                          f"{DEFAULT_SHAPES} elastic modes")
    p.add_argument("--damped", action="store_true", help="the damped modes instead: whirl frequencies, growth rates "
                                                        "and damping ratios with the bearings' damping and "
                                                        "cross-coupled stiffness (kxy != kyx, which the undamped "
                                                        "modes refuse), each with its whirl direction; with --speed "
                                                        "the damped Campbell diagram and its critical speeds (speeds "
                                                        "> 0); with --shapes the damped mode shapes")
    p.add_argument("--overwrite", action="store_true", help="replace an existing geardyn result at --json / "
                                                           "--campbell / --shapes")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run the command; the exit status."""
    speeds = parse_speeds(args.speed) if args.speed is not None else None
    if args.campbell and speeds is None:
        raise ParameterError("--campbell needs --speed START:STOP:N (the reference speeds in r/min, e.g. 0:3000:61)")
    fmax = None
    if args.fmax is not None:
        try:
            fmax = float(args.fmax)
        except ValueError:
            fmax = float("nan")
        if not (math.isfinite(fmax) and fmax > 0):
            raise ParameterError(f"invalid --fmax {show(args.fmax)}: allowed a frequency > 0 in Hz (the top of the "
                                 "Campbell diagram and the resonance list), e.g. 500")
        if speeds is None:
            raise ParameterError("--fmax needs --speed START:STOP:N (it limits the resonance list and the Campbell "
                                 "diagram over those speeds)")
    if args.log and not args.campbell:
        raise ParameterError("--log needs --campbell FIG.png (it draws the diagram's frequency axis logarithmic)")
    if args.shape_modes is not None and not args.shapes:
        raise ParameterError("--shape-modes needs --shapes FIG.png (it picks the modes that figure draws)")
    if args.damped and speeds is not None and not speeds[0] > 0:
        raise ParameterError(f"invalid --speed {show(args.speed)} with --damped: allowed speeds > 0 r/min (the damped "
                             "Campbell diagram starts above standstill), e.g. 100:6000:60")
    shape_modes = _indices(args.shape_modes) if args.shape_modes is not None else None
    outs = [(o, getattr(args, o.lstrip("-"))) for o in ("--json", "--campbell", "--shapes") if getattr(args, o.lstrip("-"))]
    for a, (oa, pa) in enumerate(outs):
        for ob, pb in outs[a + 1:]:
            if Path(pa).resolve() == Path(pb).resolve():
                raise ParameterError(f"{oa} and {ob} name the same file '{pa}': give two paths")
    if args.json:
        check_output(args.json, "modes json", args.overwrite, option="--json")
        check_writable(args.json, "--json")
    if args.campbell:
        check_output(args.campbell, "figure", args.overwrite, option="--campbell")
        check_writable(args.campbell, "--campbell")
    if args.shapes:
        check_output(args.shapes, "figure", args.overwrite, option="--shapes")
        check_writable(args.shapes, "--shapes")
    s = load_system(args.system)
    changes = assignments(s, args.set)
    s = s.replace(changes) if changes else s
    if args.damped:
        return _damped(args, s, speeds, fmax, shape_modes)
    m = modes(s)
    if args.shapes:  # checked before the Campbell work: a train without beam shafts, a bad index
        if not beam_positions(s):
            raise ParameterError("--shapes draws mode shapes along beam shafts; this train has none ([[shaft]] "
                                 "kind = \"beam\"): the mode table lists the shapes by DOF (--json for all values)")
        shape_modes = _checked(m, shape_modes)
    if speeds is not None and m.speed_dependent and speeds.size > MAX_GYROSCOPIC_SPEEDS:
        raise ParameterError(f"invalid --speed {show(args.speed)}: {speeds.size} speeds; allowed at most "
                             f"{MAX_GYROSCOPIC_SPEEDS} with carrier rotation (the modes are recomputed at every speed)")
    print(m.table())
    record = m.to_dict()
    if speeds is not None and m.speed_dependent:  # the modes are recomputed at every speed: say what it costs
        t0 = time.perf_counter()
        m.frequencies_at(float(speeds[-1]))
        each = time.perf_counter() - t0
        print(f"estimated cost: {speeds.size} speeds x {each:.2g} s per eigenvalue problem ({len(m.dofs)} DOFs, "
              f"state space {2 * len(m.dofs)}), about {timescales.duration_text(speeds.size * each * 1.2)} with the "
              "crossings",
              file=sys.stderr, flush=True)
    if speeds is not None:
        c = campbell(m, speeds, fmax=fmax)
        print(c.table())
        record["campbell"] = c.to_dict()
        record["resonances"] = record["campbell"]["resonances"]
    if args.json:
        write_text(args.json, json.dumps({"system": str(args.system), **record}, indent=1) + "\n")
        print(f"wrote {args.json}")
    if args.campbell:
        plot_campbell(c, args.campbell, log=args.log, overwrite=args.overwrite)
        print(f"wrote {args.campbell}")
    if args.shapes:
        plot_mode_shapes(m, s, args.shapes, shape_modes, overwrite=args.overwrite)
        print(f"wrote {args.shapes}")
    return 0


def _damped(args: argparse.Namespace, s, speeds, fmax: float | None, shape_modes) -> int:
    """`--damped`: the damped modes, and over --speed the damped Campbell diagram (options checked)."""
    if args.shapes and not beam_positions(s):  # before any work
        raise ParameterError("--shapes draws mode shapes along beam shafts; this train has none ([[shaft]] "
                             "kind = \"beam\"): the damped mode table lists the whirl and the dominant DOF (--json "
                             "for every shape)")
    d = damped_modes(s)
    if args.shapes:  # checked before the Campbell work: a bad index
        shape_modes = _checked(d, shape_modes)
    print(d.table())
    record: dict = {"damped": d.to_dict()}
    if speeds is not None:
        # every oscillating mode, the train's excitation lines (meshes, 1x each body speed)
        c = damped_campbell(s, speeds, n_curves=10**6, lines=excitation_lines(s))
        print(c.table())
        record["damped_campbell"] = c.to_dict()
    if args.json:
        write_text(args.json, json.dumps({"system": str(args.system), **record}, indent=1) + "\n")
        print(f"wrote {args.json}")
    if args.campbell:
        plot_damped_campbell(c, args.campbell, fmax=fmax, log=args.log, overwrite=args.overwrite)
        print(f"wrote {args.campbell}")
    if args.shapes:
        plot_damped_mode_shapes(d, s, args.shapes, shape_modes, overwrite=args.overwrite)
        print(f"wrote {args.shapes}")
    return 0


def _indices(text: str) -> list[int]:
    """`--shape-modes 1,2,5` as indices (a ParameterError names a bad entry)."""
    out = []
    for part in text.split(","):
        try:
            out.append(int(part.strip()))
        except ValueError:
            raise ParameterError(f"invalid --shape-modes {show(text)}: entry {show(part)} is not a whole number; "
                                 "allowed mode indices of the mode table separated by commas, e.g. 1,2,5") from None
    return out
