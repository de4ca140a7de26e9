"""`geardyn mesh`: mesh stiffness and transmission error of a spur or helical pair from its geometry file."""

from __future__ import annotations

import argparse
import json

from ..atomic import check_output, write_text
from ..errors import ParameterError
from ..geometry.keys import parse as parse_geometry
from ..geometry.summary import format_report, json_values, mesh_report
from ..plot.mesh import plot_mesh
from ..system.load import read_toml


def add_parser(sub) -> None:
    """Register the command's parser on the subparsers `sub`."""
    p = sub.add_parser("mesh", help="mesh stiffness (ISO 6336, potential energy) and transmission error from gear geometry",
                       description="Print the geometry, contact ratio, ISO 6336-1 and potential-energy stiffness and "
                                   "the loaded transmission error of a spur or helical pair given by a geometry file "
                                   "(docs/geometry.md; a helical pair: eps_alpha, eps_beta, eps_gamma and the sliced "
                                   "stiffness); optionally write them as JSON and plot them.")
    p.add_argument("--geometry", metavar="FILE.toml", required=True,
                   help="geometry file: module (m; helical: normal), teeth = [z1, z2], pressure_angle_deg, face_width (m), "
                        "profile_shift = [x1, x2], helix_angle_deg, hand, profile or root_radius, ... ([crack], "
                        "[spall], [tip_relief] tables optional)")
    p.add_argument("--json", metavar="OUT.json", help="write the numbers as JSON")
    p.add_argument("--plot", metavar="FILE.png", help="plot stiffness and TE over two mesh periods")
    p.add_argument("--overwrite", action="store_true", help="replace an existing geardyn result at --json / --plot")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Mesh stiffness and transmission error of a gear pair from its geometry file."""
    out_json = check_output(args.json, "mesh json", args.overwrite, option="--json") if args.json else None
    out_png = check_output(args.plot, "figure", args.overwrite, option="--plot") if args.plot else None
    if out_json is not None and out_png is not None and out_json.resolve() == out_png.resolve():
        raise ParameterError("--json and --plot name the same file: give two paths")
    data, _ = read_toml(args.geometry, what="geometry file")
    report = mesh_report(parse_geometry(data))
    print(format_report(report))
    if out_json is not None:
        write_text(out_json, json.dumps(json_values(report), indent=1) + "\n")
        print(f"wrote {out_json}")
    if out_png is not None:
        faults = [n for n, f in (("root crack", report.values.get("faulty", {}).get("crack")),
                                 ("spall", report.values.get("faulty", {}).get("spall"))) if f]
        relief = ["tip relief"] if report.values.get("tip_relief") else []
        plot_mesh(out_png, report.healthy, report.te_healthy, report.faulty, report.te_modified,
                  fault_label=" + ".join(faults) or "faulty", te_label=" + ".join(faults + relief) or None,
                  torque=report.values["torque"], te_series=(*report.te_series, report.te_series_of))
        print(f"wrote {out_png}")
    return 0
