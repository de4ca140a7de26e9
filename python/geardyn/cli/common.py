"""What several commands share: the option groups (a parameter set; a gear train) and
the parsing of option values (ranges, sizes, speeds) into checked values, every
error naming the option, the value and what is allowed."""

from __future__ import annotations

import argparse
import math
import re

import numpy as np

from .. import presets
from .._rules import show
from ..analysis.analyze import _channels, default_coord
from ..errors import GeardynError, ParameterError
from ..params import load_params, parse_assignment
from ..system import load_system


def add_param_args(p: argparse.ArgumentParser) -> None:
    """The parameter-set group: --preset, --params, --set NAME=VALUE, --speed and --system."""
    p.add_argument("--preset", default="zhou2015", help=f"built-in parameter set: {', '.join(presets.PRESETS)} (default zhou2015)")
    p.add_argument("--params", metavar="FILE.toml", help="TOML parameter file (keys override the preset)")
    p.add_argument("--set", metavar="NAME=VALUE", action="append", default=[], help="set one parameter field (repeatable), e.g. --set er=4.8e-5")
    p.add_argument("--speed", metavar="RPM", type=float, help="input speed in r/min (short for --set speed_rpm=RPM)")
    p.add_argument("--system", metavar="FILE.toml", help="a gear train described in TOML (docs/systems.md) instead of "
                                                         "a preset; --set takes key paths such as mesh.0.er=1e-5")


def add_train_args(p: argparse.ArgumentParser, example: str) -> None:
    """The gear-train group of the commands that take a train only: --system FILE.toml
    (required) and --set PATH=VALUE, with `example` as the --set example."""
    p.add_argument("--system", required=True, metavar="FILE.toml", help="the gear train (docs/systems.md)")
    p.add_argument("--set", metavar="PATH=VALUE", action="append", default=[],
                   help=f"change one key of the train (repeatable), e.g. --set {example}")


def build_params(args: argparse.Namespace):
    """The parameter set described by --preset, --params, --set and --speed.

    A field set twice (two --set, or --set speed_rpm=... with --speed) is an error.
    With --system FILE the gear train of FILE, changed by --set KEY.PATH=VALUE."""
    if getattr(args, "system", None):
        return build_system(args)
    p = presets.get(args.preset)
    if args.params:
        p = load_params(args.params, base=p)
    changes: dict = {}
    for text in args.set:
        name, value = parse_assignment(text, type(p))
        if name in changes:
            raise ParameterError(f"--set {name} is given twice ({changes[name]!r} and {value!r}): give each field once")
        changes[name] = value
    if args.speed is not None:
        if "speed_rpm" not in type(p).field_names():
            raise ParameterError(f"--speed does not apply to the model '{p.model}'")
        if "speed_rpm" in changes:
            raise ParameterError("--speed and --set speed_rpm=... both set the speed: give one")
        changes["speed_rpm"] = args.speed
    return p.replace(**changes) if changes else p


def assignments(s, texts: list[str]) -> dict:
    """The --set KEY.PATH=VALUE texts as checked {path: value} changes of the system `s`."""
    changes: dict = {}
    for text in texts:
        path, value = s.parse_assignment(text)
        if path in changes:
            raise ParameterError(f"--set {path} is given twice ({changes[path]!r} and {value!r}): give each key once")
        changes[path] = value
    return changes


def build_system(args: argparse.Namespace):
    """The gear train of --system, with --set key paths and --speed applied."""
    if args.params or args.preset != "zhou2015":
        raise ParameterError("--system describes the whole train: give it without --preset and --params")
    s = load_system(args.system)
    changes = assignments(s, args.set)
    if args.speed is not None:
        if "speed.rpm" in changes:
            raise ParameterError("--speed and --set speed.rpm=... both set the speed: give one")
        changes["speed.rpm"] = args.speed
    return s.replace(changes) if changes else s


def only_with_method(args: argparse.Namespace, options: dict[str, str | tuple[str, ...]]) -> None:
    """Options that mean something for some methods only are errors with the others."""
    for dest, methods in options.items():
        methods = (methods,) if isinstance(methods, str) else methods
        if getattr(args, dest) is not None and args.method not in methods:
            flag = "--" + dest.replace("_", "-")
            raise ParameterError(f"{flag} applies to --method {' or '.join(methods)} only (this run uses --method {args.method})")


def check_coord(p, coord: str | None) -> str:
    """The coordinate --coord names (default: the model's default coordinate), checked."""
    coord = coord or default_coord(p)
    _channels(p, (coord,))
    return coord


def parse_speeds(text: str) -> np.ndarray:
    """--speed START:STOP:N of `geardyn modes`: N >= 2 reference speeds (r/min), 0 <= START < STOP."""
    try:
        a, b, n = text.split(":")
        lo, hi, n = float(a), float(b), int(n)
        if not (math.isfinite(lo) and math.isfinite(hi) and 0 <= lo < hi and 2 <= n <= 100_001):
            raise ValueError
    except ValueError:
        raise ParameterError(f"invalid --speed {show(text)}: allowed START:STOP:N in r/min with 0 <= START < STOP "
                             "and 2 <= N <= 100001 (e.g. 0:3000:61)") from None
    return np.linspace(lo, hi, n)


def parse_bytes(text: str) -> float:
    """A size such as 2GiB, 500MB, 1e9 (bytes) for --max-output."""
    m = re.fullmatch(r"\s*([0-9.eE+-]+)\s*([KMGT]i?B|B)?\s*", text or "")
    units = {None: 1, "B": 1, "KB": 1e3, "MB": 1e6, "GB": 1e9, "TB": 1e12,
             "KiB": 1 << 10, "MiB": 1 << 20, "GiB": 1 << 30, "TiB": 1 << 40}
    try:
        if m is None:
            raise ValueError
        n = float(m.group(1)) * units[m.group(2)]
        if not (n > 0 and n < float("inf")):
            raise ValueError
        return n
    except ValueError:
        raise ParameterError(f"invalid --max-output {show(text)}: allowed a size > 0 such as 2GiB, 500MB or 1e9 (bytes)") from None


def parse_range(text: str):
    """START:STOP:N (N values, both ends included) or a comma-separated list."""
    try:
        if ":" in text:
            a, b, n = text.split(":")
            n = int(n)
            if n < 1:
                raise ValueError
            lo, hi = float(a), float(b)
        else:
            vals = np.array([float(v) for v in text.split(",") if v.strip()])
    except ValueError:
        raise GeardynError(f"invalid --range {text[:80]!r}: allowed START:STOP:N (e.g. 0:5e-5:201) or a list a,b,c") from None
    if ":" in text:
        if n > MAX_RANGE_VALUES:
            raise GeardynError(f"invalid --range {text!r}: N = {n} values, allowed at most {MAX_RANGE_VALUES}")
        if n > 1 and not lo < hi:
            raise GeardynError(f"invalid --range {text!r}: START must be below STOP (a sweep runs upwards; --follow "
                               "also runs it back down)")
        return np.linspace(lo, hi, n)
    if len(vals) > MAX_RANGE_VALUES:
        raise GeardynError(f"invalid --range: {len(vals)} values, allowed at most {MAX_RANGE_VALUES}")
    return vals


#: The most values one --range may give (each is a steady-state run).
MAX_RANGE_VALUES = 1_000_000
