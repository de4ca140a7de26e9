"""`geardyn continue`: continue a branch of periodic orbits in a parameter into a Zarr store."""

from __future__ import annotations

import argparse
import time

import numpy as np

from ..analysis import timescales
from ..errors import GeardynError
from ..atomic import check_output
from ..analysis.periodic.continuation import check_param, continuation, cost_estimate
from ..analysis.periodic.store import save_continuation
from ..progress import RangeProgress
from .common import add_param_args, build_params


def add_parser(sub) -> None:
    """Register the command's parser on the subparsers `sub`."""
    p = sub.add_parser("continue", help="continue a branch of periodic orbits in a parameter: response curve, "
                                        "stability, bifurcations, into a Zarr store",
                       description="Shoot the periodic orbit at START, continue it (pseudo-arclength) towards STOP, "
                                   "locate folds, period doublings, Neimark-Sacker points and grazing contacts.")
    add_param_args(p)
    p.add_argument("--param", required=True, help="real parameter to continue in (e.g. speed_rpm, er, T_r; "
                                                  "a key path with --system)")
    p.add_argument("--range", required=True, help="START:STOP (either direction)")
    p.add_argument("--out", required=True, metavar="STORE.zarr", help="Zarr store of the branch")
    p.add_argument("--overwrite", action="store_true", help="replace an existing continuation store at --out")
    p.add_argument("--resume", action="store_true", help="go on with the partial continuation store at --out (same "
                                                        "settings): its verified points are kept")
    p.add_argument("--period", type=int, default=1, help="orbit period in section periods (default 1)")
    p.add_argument("--segments", type=int, default=1, help="multiple-shooting segments (default 1)")
    p.add_argument("--ds", type=float, default=0.02, help="first arclength step, scaled (default 0.02)")
    p.add_argument("--ds-max", type=float, default=None,
                   help="largest arclength step, scaled (default 0.1, or --ds if larger); at least --ds")
    p.add_argument("--max-points", type=int, default=300, help="most points on the branch (default 300)")
    p.add_argument("--transient", type=float, default=100.0, help="section periods before the first orbit (default 100)")
    p.add_argument("--rtol", type=float, default=1e-10, help="DOP853 relative tolerance (default 1e-10)")
    p.add_argument("--method", choices=("shooting", "hb"), default="shooting",
                   help="shooting (default) or hb: harmonic balance (the store is written when the branch is "
                        "complete, without a journal: no --resume)")
    p.add_argument("--harmonics", type=int, default=40, help="harmonics of the period with --method hb (default 40)")
    p.add_argument("--oversampling", type=int, default=16,
                   help="AFT time samples per harmonic with --method hb (default 16)")
    p.add_argument("--newton", choices=("broyden", "full"), default="broyden",
                   help="shooting corrector: broyden (default: the previous point's Jacobian, Broyden updates, plain "
                        "integrations) or full (Newton, the Jacobian by the variational equations at every iterate)")
    p.add_argument("--threads", type=int, default=0,
                   help="threads for the segments' flow maps (default 0: one per core; results the same on any number)")
    p.add_argument("--quiet", action="store_true", help="no progress (a bar over the range in a terminal, a line per point elsewhere)")
    p.set_defaults(func=run)


def parse_interval(text: str) -> tuple[float, float]:
    """START:STOP of a continuation (either direction)."""
    try:
        a, b = text.split(":")
        lo, hi = float(a), float(b)
    except ValueError:
        raise GeardynError(f"invalid --range {text[:80]!r}: allowed START:STOP (e.g. 200:4000)") from None
    if not (np.isfinite(lo) and np.isfinite(hi)) or lo == hi:
        raise GeardynError(f"invalid --range {text[:80]!r}: START and STOP must be finite and differ")
    return lo, hi


def run(args: argparse.Namespace) -> int:
    """Run the command; the exit status."""
    p = build_params(args)
    start, stop = parse_interval(args.range)
    check_param(p, args.param)

    if not 0 <= args.threads <= 1024:
        raise GeardynError(f"invalid --threads {args.threads}: allowed 0 (one per core) .. 1024")
    started = time.perf_counter()
    # a bar over the range in a terminal, a line per point on another stream
    bar = RangeProgress(args.param, start, stop, enabled=not args.quiet)

    def estimate() -> None:  # once the options are checked, before any orbit: what a point will cost
        c = cost_estimate(p, period=args.period, segments=args.segments, rtol=args.rtol)
        span = f"{c['period']:.3g} {c['time_unit']}" if c["time_unit"] != "1" else f"{c['period']:.3g} dimensionless"
        bar.write(f"cost estimate: an orbit of {c['mesh_periods']:.4g} mesh periods ({span}), {c['states']} states: a point is one flow map with {c['tangents']} tangent "
                  f"vectors and a few plain integrations, about {timescales.duration_text(c['point_s'])} (one plain "
                  f"integration of the period took {timescales.duration_text(c['plain_s'])}); {args.max_points} points "
                  f"at most: up to {timescales.duration_text(c['point_s'] * args.max_points)} besides the first "
                  "orbit's transient")

    def progress(i: int, value: float, stable: bool) -> None:
        bar.point(i, value, stable)
        if i == 0:  # the first orbit (with the transient) measures the cost of the rest
            took = time.perf_counter() - started
            bar.write(f"estimated cost: the first orbit took {took:.2g} s (with the transient of {args.transient:g} "
                      f"periods); at most {args.max_points} orbits, each of about that cost or less: up to "
                      f"{timescales.duration_text(took * args.max_points)}")

    hb = args.method == "hb"
    if hb:
        for name in ("harmonics", "oversampling"):
            if getattr(args, name) < 1:
                raise GeardynError(f"invalid --{name} {getattr(args, name)}: allowed an integer >= 1")
        if args.resume:
            raise GeardynError("invalid --resume with --method hb: a harmonic-balance branch is stored when it is "
                               "complete, without a journal to resume (rerun it, with --overwrite to replace the store)")
        check_output(args.out, "continuation store", args.overwrite)  # before any work
    elif args.harmonics != 40 or args.oversampling != 16:
        raise GeardynError("invalid --harmonics / --oversampling without --method hb: they set the harmonic balance")
    store = dict(method="hb", harmonics=args.harmonics, oversampling=args.oversampling) if hb else \
        dict(store=args.out, resume=args.resume, overwrite=args.overwrite,
             on_start=estimate if bar.enabled else None)
    try:
        ds = continuation(p, args.param, start, stop, period=args.period, segments=args.segments, ds=args.ds,
                          ds_max=max(0.1, args.ds) if args.ds_max is None else args.ds_max,
                          max_points=args.max_points, transient_periods=args.transient, rtol=args.rtol,
                          progress=progress if bar.enabled else False, newton=args.newton, threads=args.threads,
                          **store)
    finally:
        bar.close()
    if hb:
        save_continuation(ds, args.out, overwrite=args.overwrite)
    bifs = ", ".join(f"{k} at {v:.6g}" for k, v in zip(ds["bifurcation_kind"].values, ds["bifurcation_param"].values))
    print(f"wrote {args.out} ({ds.sizes['point']} points; {ds.attrs['end_reason']})" + (f"; {bifs}" if bifs else ""))
    return 0
