"""`geardyn runup`: run a gear train up or down in speed; the trajectory, order map and
order amplitudes (NetCDF)."""

from __future__ import annotations

import argparse
import json

import numpy as np

from ..atomic import check_output, check_writable, write_netcdf
from ..errors import ParameterError
from ..plot.order_map import plot_order_map
from ..analysis.runup import MIN_CYCLES, runup
from .common import add_train_args, build_system, parse_bytes


def add_parser(sub) -> None:
    """Register the command's parser on the subparsers `sub`."""
    p = sub.add_parser("runup", help="run a gear train up or down in speed: trajectory, order map, order amplitudes (NetCDF)",
                       description="Integrate the train once with the speed of its reference body prescribed along a "
                                   "profile (excitations following the actual angle, events exact) and analyse a "
                                   "channel by short-time spectra: the order map and the amplitude along each mesh "
                                   "and shaft order (docs/analysis.md, 'Run-up and run-down').")
    add_train_args(p, "mesh.0.er=1e-5")
    p.add_argument("--rpm", required=True, metavar="START:END", help="speeds of the reference body (r/min) at the start "
                                                                     "and the end, e.g. 500:3000 (a run-down: 3000:500)")
    p.add_argument("--duration", required=True, type=float, metavar="S", help="length of the run (s)")
    p.add_argument("--profile", default="linear", help="speed profile: linear (default: constant acceleration)")
    p.add_argument("--channel", help="analysed channel (default: the first mesh's force, mesh_force[0])")
    p.add_argument("--window", type=float, metavar="S", help="short-time window length (s; default 1/sqrt(sweep rate "
                                                             "of the first mesh order in Hz/s))")
    p.add_argument("--overlap", type=float, default=0.75, help="overlap of consecutive windows, 0 ... 0.95 (default 0.75)")
    p.add_argument("--samples-per-mesh", type=int, default=16,
                   help="outputs per period of the highest mesh frequency at the top speed (default 16)")
    p.add_argument("--mesh-harmonics", type=int, default=3, help="mesh orders analysed: 1x ... Nx (default 3)")
    p.add_argument("--rtol", type=float, default=1e-8, help="DOP853 relative tolerance (default 1e-8)")
    p.add_argument("--max-output", metavar="SIZE", help="memory budget of the trajectory, e.g. 4GiB (default 2GiB)")
    p.add_argument("--out", required=True, metavar="FILE.nc", help="write the run-up (trajectory, order map) as NetCDF")
    p.add_argument("--plot", metavar="FIG.png", help="also draw the order map (as geardyn plot --kind order-map)")
    p.add_argument("--overwrite", action="store_true", help="replace an existing geardyn result at --out / --plot")
    p.add_argument("--quiet", action="store_true", help="no progress bar (it shows only in a terminal)")
    p.set_defaults(func=run, preset="zhou2015", params=None, speed=None)


def parse_rpm_range(text: str) -> tuple[float, float]:
    """--rpm START:END of `geardyn runup`: two speeds in r/min (checked by geardyn.runup)."""
    try:
        a, b = text.split(":")
        return float(a), float(b)
    except (ValueError, AttributeError):
        raise ParameterError(f"--rpm {text!r}: allowed START:END in r/min, e.g. 500:3000 (a run-down: 3000:500)") from None


#: Orders whose resonance speeds are printed: the first, and those reaching this share of the strongest response.
RESONANCE_SHARE = 0.25


def _duration_text(s: float) -> str:
    """A window length: ms below a second, else s."""
    return f"{s * 1e3:.3g} ms" if s < 1.0 else f"{s:.3g} s"


def run(args: argparse.Namespace) -> int:
    """Run the command; the exit status."""
    s = build_system(args)
    start, end = parse_rpm_range(args.rpm)
    check_output(args.out, "trajectory", args.overwrite)
    check_writable(args.out, "--out")
    if args.plot:
        check_output(args.plot, "figure", args.overwrite, option="--plot")
        check_writable(args.plot, "--plot")
    kw = {} if args.max_output is None else {"max_output_bytes": parse_bytes(args.max_output)}
    ds = runup(s, rpm=(start, end), duration=args.duration, profile=args.profile, channel=args.channel,
               samples_per_mesh=args.samples_per_mesh, window=args.window, overlap=args.overlap,
               mesh_harmonics=args.mesh_harmonics, rtol=args.rtol, progress=False if args.quiet else None, **kw)
    sp = json.loads(ds.attrs["runup_json"])
    amp = ds["order_amplitude"].transpose("order", "speed_rpm").values
    names, unit, rpm = ds["order_name"].values, ds["order_amplitude"].attrs["units"], ds["speed_rpm"].values
    print(f"{'run-up' if end > start else 'run-down'} {start:g} -> {end:g} r/min in {args.duration:g} s: "
          f"{ds.sizes['time']} outputs, {ds.attrs.get('stats_steps', 0)} steps; order map of {sp['channel']} over "
          f"{ds.sizes['speed_rpm']} windows of {_duration_text(sp['window_s'])} ({sp['frequency_resolution_hz']:.3g} Hz)")
    read = [k for k in range(len(names)) if not np.all(np.isnan(amp[k]))]
    if not read:
        # every window too short for every order (fewer than MIN_CYCLES of it): nothing to rank
        print(f"no order amplitude read: each order turns fewer than {MIN_CYCLES:g} times within each window "
              "(a longer run, or a longer --window)")
    else:
        # every order's largest amplitude, largest first: the strongest response is never left out
        tops = sorted(((float(np.nanmax(amp[k])), k) for k in read), reverse=True)
        for top, k in tops:
            i = int(np.nanargmax(amp[k]))
            print(f"largest {names[k]} amplitude {top:.4g} {unit} at {float(rpm[i]):.5g} r/min")
        skipped = len(names) - len(read)
        if skipped:
            print(f"  ({skipped} order(s) not read: fewer than {MIN_CYCLES:g} cycles within each window)")
    lo, hi = sorted((start, end))
    res = ds["resonance_speed_rpm"].transpose("order", "mode").values
    # the resonances of the first order and of every order whose largest response is at least
    # RESONANCE_SHARE of the strongest one's
    strong = {0} | {k for top, k in tops if top >= RESONANCE_SHARE * tops[0][0]} if read else {0}
    for k, name in enumerate(names):
        if k not in strong:
            continue
        for j, r in enumerate(res[k]):
            if lo <= r <= hi:
                print(f"  resonance: {name} meets f{j + 1} = {float(ds['natural_frequency'][j]):.5g} Hz at {r:.5g} r/min")
    print(f"wrote {write_netcdf(ds, args.out)}")
    if args.plot:
        print(f"wrote {plot_order_map(ds, args.plot, overwrite=args.overwrite)}")
    return 0
