"""`geardyn system`: the gear-train description format (--describe) and the check of a
file (--check)."""

from __future__ import annotations

import argparse

from ..errors import ParameterError
from ..analysis.simulate import static_equilibrium
from ..system import describe_keys, load_system


def add_parser(sub) -> None:
    """Register the command's parser on the subparsers `sub`."""
    p = sub.add_parser("system", help="the gear-train description format: every key, or check a file",
                       description="Print every key of the gear-train TOML format with its unit and meaning "
                                   "(--describe), or check a description (--check FILE.toml).")
    p.add_argument("--describe", action="store_true", help="print every key with unit, default and meaning")
    p.add_argument("--check", metavar="FILE.toml", help="validate a gear-train file (exit 0 valid, 2 with the first error)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run the command; the exit status."""
    if args.describe:
        if args.check:
            raise ParameterError("--describe and --check: give one")
        print(describe_keys(), end="")
        return 0
    if not args.check:
        raise ParameterError("geardyn system needs --describe (every key of the format) or --check FILE.toml")
    s = load_system(args.check)
    try:  # the core assembles it: kinematics (loops, tooth counts), the Poincare period, the static balance
        static_equilibrium(s)
        period = s.excitation_period
    except ParameterError as e:
        raise ParameterError(f"system file '{args.check}': {e}") from None
    d = s.to_dict()
    words = {"body": "bodies", "bearing": "bearings", "shaft": "shafts", "mesh": "meshes", "torque": "torques"}
    parts = [f"{len(d[k])} {k if len(d[k]) == 1 else w}" for k, w in words.items()]
    if d["planetary"]:  # each stage's sun-planet and ring-planet meshes beside the [[mesh]] list
        n_st, n_sm = len(d["planetary"]), s.n_meshes - len(d["mesh"])
        parts[3] += f" + {n_sm} stage meshes ({n_st} planetary stage{'' if n_st == 1 else 's'})"
    counts = ", ".join(parts)
    print(f"{args.check}: valid gear train ({counts}; speed of {d['speed']['body']} {d['speed']['rpm']:g} r/min; "
          f"{s.n_states} states; Poincare period {period:.6g} s; static equilibrium found)")
    return 0
