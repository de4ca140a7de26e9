"""`geardyn sweep`: one parameter (or a grid of two) to steady state at every value, into a
Zarr store."""

from __future__ import annotations

import argparse
from pathlib import Path
import sys
from typing import Sequence

from .._rules import closest, show
from ..atomic import check_distinct, check_output, check_writable, is_sweep_store, store_progress, write_netcdf
from ..errors import GeardynError, ParameterError
from ..export import check_csv, sweep_summary_csv
from ..system import System
from ..sweep.codes import FINISH_CODES
from ..sweep.run import failure_reasons, sweep
from ..varied import ALIASES
from .common import add_param_args, build_params, parse_range




def finish_summary(used) -> str:
    """How the points of a shoot or fast sweep were finished, in one line (`finish_used` codes)."""
    n = {name: int((used == code).sum()) for name, code in FINISH_CODES.items()}
    parts = [f"{n['shoot']} shot", f"{n['fallback']} by the full transient (the shooting fell back)"]
    if n["stationary"]:
        parts.append(f"{n['stationary']} recorded once stationary")
    if n["brute_force"]:
        parts.append(f"{n['brute_force']} by brute force")
    return "finish: " + ", ".join(parts)

def add_parser(sub) -> None:
    """Register the command's parser on the subparsers `sub`."""
    p = sub.add_parser("sweep", help="bifurcation diagram / waterfall data over a parameter range, into a Zarr store",
                       description="Sweep one parameter (or a grid of two) to steady state at every value.")
    add_param_args(p)
    p.add_argument("--param", required=True, help="field to sweep (e.g. er, speed_rpm; T_r sets Tdr = Tlr); two names a,b for a grid")
    p.add_argument("--range", required=True, action="append", help="START:STOP:N or a,b,c (once per swept parameter)")
    p.add_argument("--out", required=True, metavar="STORE.zarr", help="Zarr store, written chunk by chunk")
    p.add_argument("--netcdf", metavar="FILE.nc", help="also export the result as NetCDF")
    p.add_argument("--csv", metavar="FILE.csv", help="also export a summary as CSV: one row per value (class, period, K, "
                                                     "lambda_max, min/max/RMS of each channel)")
    p.add_argument("--resume", action="store_true", help="complete an interrupted sweep in STORE")
    p.add_argument("--overwrite", action="store_true",
                   help="replace an existing sweep store (and --netcdf file) made by geardyn")
    p.add_argument("--workers", type=int, help="threads (default: all cores)")
    p.add_argument("--follow", action="store_true", help="continuation: start each value from the previous state, up then down")
    p.add_argument("--lyapunov", action="store_true", help="largest Lyapunov exponent at every value")
    p.add_argument("--lyapunov-periods", type=int, default=50, help="periods averaged for lambda_max with --lyapunov (default 50)")
    p.add_argument("--dask", metavar="ADDRESS", help="run on Dask: tcp://HOST:PORT or local:N")
    p.add_argument("--dask-timeout", type=float, default=None, metavar="SECONDS",
                   help="give up when the Dask cluster has had no worker for this long (default 300)")
    p.add_argument("--transient", type=float, default=None,
                   help="transient revolutions of the reference body (default: a train's from its slowest damped mode, "
                        "docs/analysis.md; 200 for the seed's models; lengthened to whole section periods)")
    p.add_argument("--samples", type=int, default=100, help="sampled periods = Poincare points per value (default 100)")
    p.add_argument("--coords", help="channels, comma-separated (default: the model's default coordinate, y1 for the 8-DOF model)")
    p.add_argument("--method", default="dop853", choices=["dop853", "rk4"], help="integrator (default dop853)")
    p.add_argument("--steps-per-mesh", type=int, default=200, help="RK4 steps per mesh period (default 200)")
    p.add_argument("--series-per-mesh", type=int, default=None,
                   help="series samples per mesh period for spectra (default 16; with RK4 the largest divisor of "
                        "--steps-per-mesh up to 16)")
    p.add_argument("--rtol", type=float, default=1e-9, help="DOP853 relative tolerance (default 1e-9)")
    p.add_argument("--transient-rtol", type=float, default=None,
                   help="DOP853 tolerance of the transient only (default: max(--rtol, 1e-6))")
    p.add_argument("--finish", default="brute_force", choices=["brute_force", "shoot", "fast"],
                   help="brute_force (default): the full transient at every value; shoot: a short transient, then "
                        "Newton on the section map where a value settles on a stable periodic orbit (the full "
                        "transient elsewhere, with the brute-force result); fast: as shoot, and a chaotic or "
                        "quasi-periodic value recorded right after the short transient at --fast-rtol once its "
                        "section statistics are stationary (another sample of the same attractor, not the same "
                        "points; not with --follow)")
    p.add_argument("--fast-rtol", type=float, default=None,
                   help="DOP853 tolerance of a chaotic or quasi-periodic value's record with --finish fast "
                        "(default 1e-7)")
    p.add_argument("--no-measures", action="store_true",
                   help="leave out the response measures (dynamic factor K_v, transmission error, bearing forces, "
                        "load sharing; sampled up to 64 times a mesh period): nothing else changes, and a bifurcation "
                        "diagram needs none (the seed's Fig. 5 sweep about 1.2x faster with --finish fast)")
    p.add_argument("--quiet", action="store_true", help="no progress line")
    p.set_defaults(func=run)


def check_sweep_names(p, names: Sequence[str]) -> None:
    """Each --param must be a numeric field of the model (or an alias such as T_r):
    otherwise the error lists the sweepable names and suggests the nearest."""
    if isinstance(p, System):
        return  # key paths (mesh.0.er, body.gear1.J), checked with did-you-mean by the sweep itself
    cls = type(p)
    sweepable = [f for f in cls.field_names() if cls.field_info(f)["rule"].kind in ("real", "int")]
    sweepable += [a for a, fields in ALIASES.items() if all(f in sweepable for f in fields)]
    for name in names:
        if name not in sweepable:
            hint = closest(name, sweepable)
            raise ParameterError(
                f"invalid --param {show(name)}" + (f" (did you mean '{hint}'?)" if hint else "")
                + f": sweepable parameters of the model '{p.model}' are {', '.join(sweepable)}"
            )


def _series_per_mesh(args: argparse.Namespace) -> int:
    """--series-per-mesh, by default 16; with RK4 the largest divisor of --steps-per-mesh up to 16
    (the series samples lie on the RK4 step grid)."""
    if args.series_per_mesh is not None:
        return args.series_per_mesh
    if args.method != "rk4" or args.steps_per_mesh < 1:
        return 16
    return max(d for d in range(1, 17) if args.steps_per_mesh % d == 0)


def run(args: argparse.Namespace) -> int:
    """Run the command; the exit status."""
    p = build_params(args)
    if args.dask_timeout is not None and not args.dask:
        raise ParameterError("--dask-timeout applies to --dask runs only")
    # every output is checked before any work (the store's own checks follow in the sweep)
    check_distinct({"--out": args.out, "--netcdf": args.netcdf, "--csv": args.csv})
    check_writable(args.out, "--out")
    if args.netcdf:
        check_output(args.netcdf, "sweep netcdf", args.overwrite, option="--netcdf")
    if args.csv:
        check_csv(args.csv, args.overwrite)
        check_writable(args.csv, "--csv")
    params = args.param.split(",")
    check_sweep_names(p, params)
    ranges = [parse_range(r) for r in args.range]
    if len(ranges) != len(params):
        raise GeardynError(f"--param names {len(params)} parameter(s) but --range was given {len(ranges)} time(s)")
    # a store to resume that is complete already: nothing is computed, and the last line says so
    before = store_progress(args.out) if args.resume and is_sweep_store(Path(args.out)) else (0, 0)
    ds = sweep(p, params[0] if len(params) == 1 else params, ranges[0] if len(params) == 1 else ranges,
               transient_revolutions=args.transient, samples=args.samples, coords=args.coords.split(",") if args.coords else None,
               lyapunov=args.lyapunov, lyapunov_periods=args.lyapunov_periods, workers=args.workers, store=args.out,
               resume=args.resume, overwrite=args.overwrite, follow=args.follow,
               dask=args.dask, method=args.method, rtol=args.rtol, steps_per_mesh=args.steps_per_mesh,
               series_per_mesh=_series_per_mesh(args), progress=not args.quiet,
               transient_rtol="auto" if args.transient_rtol is None else args.transient_rtol,
               dask_timeout=300.0 if args.dask_timeout is None else args.dask_timeout, finish=args.finish, fast_rtol=args.fast_rtol,
               measures=not args.no_measures,
               announce=None if args.quiet else (lambda line: print(line, file=sys.stderr, flush=True)))
    failed = int((ds["error"] != "").sum())
    done = int(ds["done"].sum())
    if before[1] and before[0] == before[1] == done and not args.overwrite:
        print(f"{args.out} was complete ({done} point{'s' if done != 1 else ''}): nothing computed")
    else:
        print(f"wrote {args.out} ({done} point{'s' if done != 1 else ''}" + (f", {failed} failed" if failed else "") + ")")
    if "finish_used" in ds:
        print(finish_summary(ds["finish_used"].values))
    if failed:
        print("failed points by reason (geardyn sweep ... --resume retries them):", file=sys.stderr)
        for line in failure_reasons(ds):
            print(f"  {line}", file=sys.stderr)
    if args.netcdf:
        write_netcdf(ds, args.netcdf)
        print(f"wrote {args.netcdf}")
    if args.csv:
        print(f"wrote {sweep_summary_csv(ds, args.csv, overwrite=args.overwrite)} (one row per value)")
    return 0 if not failed else 3
