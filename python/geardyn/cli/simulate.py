"""`geardyn simulate`: integrate a model and write the trajectory (NetCDF, CSV) and figures."""

from __future__ import annotations

import argparse

from ..atomic import check_distinct, check_files_in, check_output, check_writable, write_netcdf
from ..errors import ParameterError
from ..export import check_csv, trajectory_csv
from ..analysis import timescales
from ..analysis.response import unloaded_note
from ..model import facts, model_info
from ..plot.trajectory import save_trajectory_figures
from ..analysis.simulate import DEFAULT_MAX_OUTPUT_BYTES, SAMPLES_PER_MESH, SAVE_EVERY, STEPS_PER_MESH, simulate
from .common import add_param_args, build_params, check_coord, only_with_method, parse_bytes


def add_parser(sub) -> None:
    """Register the command's parser on the subparsers `sub`."""
    p = sub.add_parser("simulate", help="integrate a model and write the trajectory (NetCDF) and figures",
                       description="Integrate a model from its static equilibrium and write the trajectory.")
    add_param_args(p)
    p.add_argument("--revolutions", type=float,
                   help="revolutions of gear 1 (a train: of its reference body) to record (default 50; a train whose "
                        "50 revolutions would record over a million outputs, as a slow wind rotor's: 50 of its section "
                        "periods, 4.4 s instead of 248 s of the NREL 5 MW gearbox)")
    p.add_argument("--transient", type=float, default=0.0, help="revolutions to discard first (default 0)")
    p.add_argument("--t-end", type=float, help="absolute end time in s (instead of --revolutions)")
    p.add_argument("--method", default="auto", choices=["auto", "dop853", "rodas", "rk4"],
                   help="integrator (default auto: DOP853, switching to RODAS while the fast modes of a rigid housing "
                        "or a stiff mesh bound its step by stability, and back; rodas alone: a linearly implicit, "
                        "L-stable method; rk4: fixed step)")
    p.add_argument("--rtol", type=float, help="relative tolerance of auto, DOP853 and RODAS, 1e-14 ... 1e-2 (default 1e-9)")
    p.add_argument("--samples-per-mesh", type=int, help="outputs per mesh period of auto, DOP853 and RODAS (default 50)")
    p.add_argument("--steps-per-mesh", type=int, help="RK4 steps per mesh period (default 200)")
    p.add_argument("--save-every", type=int, help="RK4: record every N-th step (default 1)")
    p.add_argument("--max-output", metavar="SIZE", help="memory budget of the recorded trajectory, e.g. 4GiB (default 2GiB)")
    p.add_argument("--out", metavar="FILE.nc", help="write the trajectory as NetCDF")
    p.add_argument("--plot", metavar="DIR", help="write waveform.png and phase_portrait.png into DIR")
    p.add_argument("--csv", metavar="FILE.csv", help="also write the trajectory as CSV (time, every state and observable, SI units)")
    p.add_argument("--coord", help="coordinate to plot (default: the model's default coordinate, y1 for the 8-DOF model, "
                                           "for a train the y of its first lateral body, else delta[0])")
    p.add_argument("--overwrite", action="store_true", help="replace an existing geardyn result of the same kind at the output path(s)")
    p.add_argument("--quiet", action="store_true", help="no progress bar (shown in a terminal only)")
    p.set_defaults(func=run)


def method_summary(method: str, stats: dict) -> str:
    """What `--method auto` did in the recorded part (whose steps the summary line counts), for
    the summary line ('' for the other methods)."""
    if method != "auto":
        return ""
    switches, implicit = stats.get("method_switches", 0), stats.get("implicit_steps", 0)
    if switches == 0:
        return " (auto: every step by DOP853)"
    return (f" (auto: {implicit} by RODAS, {stats['steps'] - implicit} by DOP853, {switches} "
            f"switch{'es' if switches > 1 else ''} of method)")


#: Revolutions recorded by default, or for a slow train section periods (`default_revolutions`).
DEFAULT_PERIODS = 50
#: The outputs (at 50 per mesh period) above which a train's default is section periods.
DEFAULT_MAX_OUTPUTS = 1_000_000


def default_revolutions(p, per_mesh: float = 50.0) -> float:
    """What `geardyn simulate` records without --revolutions or --t-end: 50 revolutions of gear 1
    (a train: of its reference body); for a train whose 50 revolutions would record more than
    DEFAULT_MAX_OUTPUTS outputs at `per_mesh` per mesh period (the run's output rate: 50 by default;
    a slow wind rotor: the NREL 5 MW gearbox's
    are 248 s, 7.2 GiB, refused), 50 section periods (`timescales.section`: the common period of
    its excitations, or the longest of them) where those are shorter (4.4 s there). Every shipped
    example but the NREL gearbox and its spur equivalent keeps its 50 revolutions."""
    n = float(DEFAULT_PERIODS)
    if not timescales.is_train(p):
        return n
    info = model_info(p)
    rev = float(info["revolution_period"])
    if n * rev / float(info["mesh_period"]) * per_mesh <= DEFAULT_MAX_OUTPUTS:
        return n
    return min(n, DEFAULT_PERIODS * timescales.section(p).period / rev)


def run(args: argparse.Namespace) -> int:
    """Run the command; the exit status."""
    p = build_params(args)
    if args.t_end is not None and args.revolutions is not None:
        raise ParameterError("--t-end and --revolutions contradict each other: give one (--t-end: absolute end time "
                             "in s; --revolutions: revolutions of gear 1, a train's reference body, recorded after --transient)")
    for name, rule in (("steps_per_mesh", STEPS_PER_MESH), ("save_every", SAVE_EVERY), ("samples_per_mesh", SAMPLES_PER_MESH)):
        if getattr(args, name) is not None:
            rule.check(name, getattr(args, name))
    adaptive = ("auto", "dop853", "rodas")
    only_with_method(args, {"steps_per_mesh": "rk4", "save_every": "rk4", "rtol": adaptive, "samples_per_mesh": adaptive})
    coord = check_coord(p, args.coord)
    if args.coord and not args.plot:
        raise ParameterError("--coord chooses the plotted coordinate: it needs --plot DIR")
    budget = parse_bytes(args.max_output) if args.max_output is not None else DEFAULT_MAX_OUTPUT_BYTES
    # every output is checked before the integration starts
    if args.out:
        check_output(args.out, "trajectory", args.overwrite)
    if args.plot:
        check_files_in(args.plot, {"waveform.png": "figure", "phase_portrait.png": "figure"}, args.overwrite,
                       option="--plot")
    check_writable(args.out, "--out")
    check_writable(args.plot, "--plot")
    if args.csv:
        check_csv(args.csv, args.overwrite)
        check_writable(args.csv, "--csv")
    check_distinct({"--out": args.out, "--csv": args.csv, "--plot": args.plot})
    kw = dict(samples_per_mesh=args.samples_per_mesh) if args.samples_per_mesh is not None else {}
    revolutions = args.revolutions
    if args.t_end is None and revolutions is None:
        # the run's own output rate: samples per mesh period, or RK4's recorded steps
        per_mesh = (((200 if args.steps_per_mesh is None else args.steps_per_mesh) /
                     (1 if args.save_every is None else args.save_every)) if args.method == "rk4"
                    else (50 if args.samples_per_mesh is None else args.samples_per_mesh))
        revolutions = default_revolutions(p, per_mesh)
    traj = simulate(
        p,
        t_end=args.t_end,
        revolutions=revolutions,
        transient_revolutions=args.transient,
        method=args.method,
        steps_per_mesh=200 if args.steps_per_mesh is None else args.steps_per_mesh,
        save_every=1 if args.save_every is None else args.save_every,
        rtol=1e-9 if args.rtol is None else args.rtol,
        max_output_bytes=budget,
        progress=False if args.quiet else None,
        **kw,
    )
    f = facts(p)
    t_unit = " (dimensionless time)" if f.dimensionless else f" {f.time_unit}"
    print(f"simulated {len(traj)} outputs of model '{p.model}' to t = {traj.t[-1]:.6g}{t_unit}; {traj.stats['steps']} steps"
          + method_summary(args.method, traj.stats))
    note = unloaded_note(p, traj.mesh_force) if p.model == "train" else ""
    if note:
        print(f"note: {note}")
    if args.out:
        out = write_netcdf(traj.to_xarray(), args.out)
        print(f"wrote {out}")
    if args.csv:
        print(f"wrote {trajectory_csv(traj, args.csv, overwrite=args.overwrite)}")
    if not (args.out or args.csv or args.plot):
        print("nothing saved: add --out FILE.nc (NetCDF), --csv FILE.csv or --plot DIR to keep the result")
    if args.plot:
        for path in save_trajectory_figures(traj, args.plot, coord, overwrite=args.overwrite):
            print(f"wrote {path}")
    return 0
