"""The program: the parser (one-line usage errors), the commands in the order `--help`
lists them, and the one place where errors become a message and an exit status.

Exit statuses: 0 success, 1 a damaged store (`geardyn verify`), 2 a user error (bad
option or input, one line `geardyn: error: ...`), 3 a numerical failure (`geardyn:
integration failed: ...`, or a sweep with failed points), 130 interrupted."""

from __future__ import annotations

import argparse
import logging
import sys
from typing import Sequence

from .._core import __version__
from .._rules import clip
from ..analysis.drift import one_line_warnings
from ..errors import GeardynError, IntegrationError, Interrupted
from ..plot import use_headless
from . import (analyze, continuation, mesh, modes, params, plot, reproduce, runup, simulate, sweep, system,
               unbalance, verify)

#: The command modules, in the order `geardyn --help` lists them. Each gives
#: `add_parser(sub)` (its subparser, with `func` set to its `run(args)`).
COMMANDS = (simulate, analyze, sweep, plot, runup, continuation, verify, reproduce, system, modes, unbalance, mesh,
            params)


class OneLineParser(argparse.ArgumentParser):
    """An argument parser whose usage errors are one line (no usage block),
    with long values cut (a 50 MB argument is not echoed)."""

    def error(self, message: str):  # type: ignore[override]

        self.exit(2, f"{self.prog}: error: {clip(message, 300)} (see {self.prog} --help)\n")


def make_parser() -> argparse.ArgumentParser:
    """The `geardyn` parser with every command's subparser (of the same one-line class).

    Returns
    -------
    parser : the parser; `parse_args` gives a namespace whose `func` runs the command
    """
    ap = OneLineParser(prog="geardyn", description="Nonlinear dynamics of geared rotor-bearing systems.")
    ap.add_argument("--version", action="version", version=f"geardyn {__version__}")
    sub = ap.add_subparsers(dest="command", metavar="COMMAND")
    for command in COMMANDS:
        command.add_parser(sub)
    return ap


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line `argv` (default: `sys.argv[1:]`).

    Parameters
    ----------
    argv : the arguments after the program name

    Returns
    -------
    status : the exit status (0 success, 1 a damaged store, 2 a user error, 3 a numerical failure,
        130 interrupted); errors are printed as one line on stderr, never as a traceback
    """
    ap = make_parser()
    args = ap.parse_args(argv)

    one_line_warnings()
    use_headless()  # figures are written to files, never shown
    if not getattr(args, "func", None):
        ap.print_help()
        return 2
    log = logging.getLogger("geardyn")  # store repairs, stale locks, retried points: one line each
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(logging.Formatter("geardyn: %(message)s"))
    log.addHandler(handler)
    try:
        return args.func(args)
    except Interrupted as e:
        print(f"geardyn: {getattr(e, 'cli_message', e)}", file=sys.stderr)
        return 130
    except IntegrationError as e:
        print(f"geardyn: integration failed: {e}", file=sys.stderr)
        return 3
    except (GeardynError, ValueError) as e:  # cli_message: the wording of an error for the command line
        print(f"geardyn: error: {getattr(e, 'cli_message', e)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("geardyn: interrupted", file=sys.stderr)
        return 130
    except OSError as e:
        print(f"geardyn: error: {e}", file=sys.stderr)
        return 2
    finally:
        log.removeHandler(handler)
