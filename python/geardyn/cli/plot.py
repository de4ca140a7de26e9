"""`geardyn plot`: draw a sweep store, a continuation store or a run-up without recomputing."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..atomic import check_output, is_continuation_store
from ..errors import ParameterError
from ..analysis.periodic.store import open_continuation
from ..plot.continuation import plot_continuation
from ..plot.order_map import plot_order_map
from ..plot.response import MEASURES, plot_response
from ..plot.sweep import plot_sweep
from ..sweep.store import open_sweep


def add_parser(sub) -> None:
    """Register the command's parser on the subparsers `sub`."""
    p = sub.add_parser("plot", help="draw a sweep store (bifurcation diagram, waterfall spectrum, classification map) "
                                   "or a continuation store (response curve)",
                       description="Draw a figure from a sweep store without recomputing.")
    p.add_argument("store", help="sweep store or continuation store (.zarr); a continuation store is drawn as its "
                                 "response curve")
    p.add_argument("--kind", default=None, choices=["bifurcation", "waterfall", "map", "response", "order-map"],
                   help="figure kind: bifurcation (default), waterfall (3-D spectrum) or map (two-parameter grids); "
                        "order-map for a run-up's NetCDF (geardyn runup)")
    p.add_argument("--coord", help="channel to draw (default: the first)")
    p.add_argument("--out", required=True, metavar="FIG.png", help="output image")
    p.add_argument("--overwrite", action="store_true", help="replace an existing geardyn figure at --out")
    p.add_argument("--measure", default=None, choices=["pp", "rms", *MEASURES], metavar="MEASURE",
                   help="continuation stores: pp (peak-to-peak, default) or rms response; --kind response: a "
                        f"response measure, one of {', '.join(MEASURES)} (default dynamic_factor)")
    p.add_argument("--select", metavar="NAME,...", help="--kind response: the meshes, bearings or stages to draw "
                                                         "(e.g. mesh_0; default: all)")
    p.add_argument("--sweep", action="append", default=[], metavar="STORE.zarr",
                   help="overlay the up/down branches of this sweep store (--kind response: or this continuation "
                        "store; repeatable)")
    p.set_defaults(func=run)


def _is_runup(path: str) -> bool:
    """Whether the file at `path` is a run-up's NetCDF (its attribute runup_json)."""
    import xarray as xr  # heavy: imported on first use

    try:
        with xr.open_dataset(path) as ds:
            return "runup_json" in ds.attrs
    except (OSError, ValueError):
        return False


def _checked_kind(args: argparse.Namespace) -> str:
    """The figure kind (default bifurcation; response when --measure names a response
    measure), every option checked against it: --select is the response curve's, a response
    measure draws a response curve."""
    kind = args.kind or ("response" if args.measure in MEASURES else "bifurcation")
    if args.select and kind != "response":
        raise ParameterError(f"--select {args.select} picks the elements of a response curve: allowed with --kind "
                             f"response, not --kind {kind}")
    if args.measure in MEASURES and kind != "response":
        raise ParameterError(f"--measure {args.measure} is a response measure: allowed with --kind response (or "
                             f"without --kind), not --kind {kind}")
    return kind


def run(args: argparse.Namespace) -> int:
    """Run the command; the exit status."""
    args.kind = _checked_kind(args)
    check_output(args.out, "figure", args.overwrite)
    if args.kind == "order-map":  # a run-up's NetCDF (geardyn runup)
        import xarray as xr  # heavy: imported on first use

        with xr.open_dataset(args.store) as ds:
            plot_order_map(ds.load(), args.out, overwrite=args.overwrite)
        print(f"wrote {args.out}")
        return 0
    if args.kind == "response" or args.measure in MEASURES:  # a response measure over sweeps and branches
        stores = [open_continuation(s) if is_continuation_store(Path(s)) else open_sweep(s) for s in [args.store, *args.sweep]]
        plot_response(stores, args.out, measure=args.measure if args.measure in MEASURES else "dynamic_factor",
                      select=args.select.split(",") if args.select else None, overwrite=args.overwrite)
        print(f"wrote {args.out}")
        return 0
    if Path(args.store).is_file() and _is_runup(args.store):
        raise ParameterError(f"'{args.store}' is a run-up result (geardyn runup), not a sweep store: plot it with "
                             "--kind order-map")
    if is_continuation_store(Path(args.store)):  # a branch of periodic orbits: its response curve
        sweeps = [open_sweep(s) for s in args.sweep]
        plot_continuation(open_continuation(args.store), args.out, measure=args.measure or "pp", sweeps=sweeps,
                          overwrite=args.overwrite)
        print(f"wrote {args.out}")
        return 0
    ds = open_sweep(args.store)
    plot_sweep(ds, args.kind, args.out, coord=args.coord, overwrite=args.overwrite)
    print(f"wrote {args.out}")
    return 0
