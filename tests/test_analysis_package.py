"""The package `geardyn.analysis` holds the runs and their analysis; the public names stay
at the root, and the function names (`geardyn.simulate`, `modes`, `spectrum`, `runup`) are
functions, with no module of the same name beside them."""

from __future__ import annotations

import importlib
import subprocess
import sys
import types

import pytest

import geardyn

#: The modules that moved into geardyn.analysis (their old paths are gone: no compatibility modules).
MOVED = ("simulate", "analyze", "modes", "periodic", "spectrum", "classify", "chaos01", "portrait", "timescales",
         "drift", "response", "runup", "damped", "unbalance", "trajectory")
#: Public names bound to functions whose module shared the name before the move.
FUNCTIONS = ("simulate", "modes", "spectrum", "runup")


@pytest.mark.parametrize("name", MOVED)
def test_each_moved_module_is_in_the_analysis_package_and_not_at_its_old_path(name):
    mod = importlib.import_module(f"geardyn.analysis.{name}")
    assert isinstance(mod, types.ModuleType) and mod.__name__ == f"geardyn.analysis.{name}"
    assert getattr(geardyn.analysis, name) is mod  # the package re-exports nothing over its modules
    if name != "analyze":  # geardyn.analyze is the function; geardyn/analysis.py is gone
        with pytest.raises(ModuleNotFoundError):
            importlib.import_module(f"geardyn.{name}")


def test_the_public_names_are_the_analysis_modules_objects():
    for name in FUNCTIONS:
        fn = getattr(geardyn, name)
        assert isinstance(fn, types.FunctionType), (name, fn)
        assert fn is getattr(importlib.import_module(f"geardyn.analysis.{name}"), name)
    assert geardyn.analyze is importlib.import_module("geardyn.analysis.analyze").analyze
    for name in ("periodic_orbit", "continuation", "open_continuation", "PeriodicOrbit", "harmonic_balance"):
        assert getattr(geardyn, name).__module__.startswith("geardyn.analysis.periodic."), name
    for name in ("Trajectory", "Spectrum", "Modes", "Campbell", "UnbalanceResponse", "zero_one_test"):
        assert getattr(geardyn, name).__module__.startswith("geardyn.analysis."), name
    # the warnings live beside the errors (one filter path, `-W ignore::geardyn.errors.DriftWarning`)
    for name in ("DriftWarning", "GeardynWarning"):
        assert getattr(geardyn, name).__module__ == "geardyn.errors", name


def test_a_submodule_imported_first_leaves_the_function_names_functions():
    """Importing a module of the package before (or after) `geardyn` rebinds no public name."""
    code = ("import types\nimport geardyn.analysis.runup, geardyn.analysis.modes, geardyn.analysis.spectrum\n"
            "import geardyn\nfrom geardyn.analysis.simulate import simulate\n"
            "assert all(isinstance(getattr(geardyn, n), types.FunctionType) for n in "
            f"{FUNCTIONS!r}), [getattr(geardyn, n) for n in {FUNCTIONS!r}]\n"
            "assert geardyn.simulate is simulate\nprint('ok')\n")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0 and r.stdout.strip() == "ok", r.stderr[-2000:]
