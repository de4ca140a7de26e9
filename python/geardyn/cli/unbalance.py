"""`geardyn unbalance`: the steady unbalance response of a gear train against speed, its
critical speeds found from the response, and the figure."""

from __future__ import annotations

import argparse
import math

import numpy as np

from .._rules import show
from ..atomic import check_output, check_writable
from ..errors import ParameterError
from ..plot.unbalance import _checked, plot_unbalance_response
from ..system import load_system
from ..analysis.unbalance import MAX_SPEEDS, default_speeds, unbalance_response
from .common import assignments

#: Speeds of the default range.
DEFAULT_SPEED_COUNT = 401


def add_parser(sub) -> None:
    """Register the command's parser on the subparsers `sub`."""
    p = sub.add_parser("unbalance", help="steady unbalance response of a gear train against speed; critical speeds",
                       description="The steady response to the train's [[unbalance]] elements at each reference "
                                   "speed: the linearised train (mean mesh stiffness, damping, gyroscopic terms at "
                                   "the speed) driven by each unbalance's me W^2 at its body's speed; the orbit's "
                                   "major semi-axis of every body and beam node, the peaks (critical speeds), a "
                                   "figure with --out.")
    p.add_argument("file", nargs="?", metavar="FILE.toml", help="the gear train (docs/systems.md), or --system")
    p.add_argument("--system", metavar="FILE.toml", help="the gear train (as FILE)")
    p.add_argument("--set", metavar="PATH=VALUE", action="append", default=[],
                   help="change one key of the train (repeatable), e.g. --set unbalance.0.me=2e-4")
    p.add_argument("--speeds", metavar="LO:HI:N", help="reference speeds (r/min) of the response; default "
                                                       f"0 to 1.5 x the larger of the operating speed and the lowest "
                                                       f"critical speed the unbalances excite, {DEFAULT_SPEED_COUNT} "
                                                       "speeds")
    p.add_argument("--nodes", metavar="A,B,...", help="the bodies or beam nodes the figure draws (default the four "
                                                      "that move most)")
    p.add_argument("--phase", action="store_true", help="add the phase of the nodes' x displacement to the figure")
    p.add_argument("--out", metavar="FIG.png", help="write the figure")
    p.add_argument("--force", "--overwrite", dest="overwrite", action="store_true",
                   help="replace an existing geardyn figure at --out")
    p.set_defaults(func=run)


def _speeds(text: str) -> np.ndarray:
    try:
        a, b, n = text.split(":")
        lo, hi, n = float(a), float(b), int(n)
        if not (math.isfinite(lo) and math.isfinite(hi) and 0 <= lo < hi and 2 <= n <= MAX_SPEEDS):
            raise ValueError
    except ValueError:
        raise ParameterError(f"invalid --speeds {show(text)}: allowed LO:HI:N in r/min with 0 <= LO < HI and "
                             f"2 <= N <= {MAX_SPEEDS} (e.g. 0:6000:301)") from None
    return np.linspace(lo, hi, n)


def run(args: argparse.Namespace) -> int:
    """Run the command; the exit status."""
    if (args.file is None) == (args.system is None):
        raise ParameterError("geardyn unbalance needs the train: FILE.toml or --system FILE.toml (one of them)")
    path = args.file or args.system
    speeds = _speeds(args.speeds) if args.speeds is not None else None
    nodes = [n.strip() for n in args.nodes.split(",") if n.strip()] if args.nodes is not None else None
    if nodes is not None and not args.out:
        raise ParameterError("--nodes needs --out FIG.png (it picks the bodies or nodes the figure draws)")
    if args.phase and not args.out:
        raise ParameterError("--phase needs --out FIG.png (it adds a phase panel to the figure)")
    if args.out:
        check_output(args.out, "figure", args.overwrite, option="--out")
        check_writable(args.out, "--out")
    s = load_system(path)
    changes = assignments(s, args.set)
    s = s.replace(changes) if changes else s
    if speeds is None:
        speeds = default_speeds(s, DEFAULT_SPEED_COUNT)
    resp = unbalance_response(s, speeds)
    if nodes is not None:

        _checked(resp, nodes)
    print(resp.table())
    if args.out:

        plot_unbalance_response(resp, args.out, nodes, phase=args.phase, overwrite=args.overwrite)
        print(f"wrote {args.out}")
    return 0
