"""The package layout: imports flow one way through the layers, and the name
`geardyn.sweep` (the function) lives beside the package `geardyn/sweep/`."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import geardyn

ROOT = Path(geardyn.__file__).parent

#: The layers, lowest first: a module may import from its own layer and below,
#: never from above (not even inside a function). A new module is added here.
LAYERS = [
    ("foundations", {"geardyn._core", "geardyn.errors", "geardyn._rules", "geardyn.progress", "geardyn._html", "geardyn.atomic",
                     "geardyn.store_lock", "geardyn.store_verify"}),
    ("gear geometry", {"geardyn.geometry", "geardyn.geometry.involute", "geardyn.geometry.iso6336",
                       "geardyn.geometry.potential_energy", "geardyn.geometry.faults",
                       "geardyn.geometry.transmission_error", "geardyn.geometry.keys", "geardyn.geometry.summary",
                       "geardyn.geometry.foundation", "geardyn.geometry.internal", "geardyn.geometry.ring_tooth",
                       "geardyn.geometry.stage", "geardyn.geometry.helical"}),
    ("parameters", {"geardyn.params", "geardyn.presets", "geardyn.model", "geardyn.system", "geardyn.system.fields",
                    "geardyn.system.validate", "geardyn.system.paths", "geardyn.system.record", "geardyn.system.system",
                    "geardyn.system.load", "geardyn.system.describe",
                    "geardyn.system.planetary", "geardyn.system.series", "geardyn.system.element", "geardyn.system.bearing_contact",
                    "geardyn.system.supports", "geardyn.system.unbalance_record", "geardyn.system.node_rule", "geardyn.system.from_params",
                    "geardyn.series_reader", "geardyn.varied"}),
    ("simulation and analysis", {"geardyn.analysis.trajectory", "geardyn.analysis.spectrum", "geardyn.analysis.chaos01", "geardyn.analysis.classify",
                                 "geardyn.analysis.drift", "geardyn.analysis.timescales", "geardyn.analysis.portrait", "geardyn.analysis.response",
                                 "geardyn.analysis.runup", "geardyn.rotor", "geardyn.analysis.damped", "geardyn.analysis.unbalance",
                                 "geardyn.analysis", "geardyn.analysis.simulate", "geardyn.analysis.analyze",
                                 "geardyn.analysis.modes", "geardyn.analysis.periodic", "geardyn.analysis.periodic.reduced",
                                 "geardyn.analysis.periodic.shooting", "geardyn.analysis.periodic.orbit",
                                 "geardyn.analysis.periodic.continuation", "geardyn.analysis.periodic.bifurcations",
                                 "geardyn.analysis.periodic.branch", "geardyn.analysis.periodic.store",
                                 "geardyn.analysis.periodic.switching", "geardyn.analysis.periodic.harmonic_balance",
                                 "geardyn.analysis.periodic.hb_continuation", "geardyn.analysis.periodic.steps"}),
    ("sweep", {"geardyn.sweep", "geardyn.sweep.codes", "geardyn.sweep.spec", "geardyn.sweep.store", "geardyn.sweep.dask", "geardyn.sweep.run", "geardyn.sweep.agreement",
               "geardyn.sweep.verify"}),
    ("plot", {"geardyn.plot", "geardyn.plot.style", "geardyn.plot.trajectory", "geardyn.plot.analysis",
              "geardyn.plot.sweep", "geardyn.plot.campbell", "geardyn.plot.damped_campbell", "geardyn.plot.continuation", "geardyn.plot.mesh",
              "geardyn.plot.response", "geardyn.plot.order_map", "geardyn.plot.mode_shapes",
              "geardyn.plot.unbalance"}),
    ("reproduce and report", {"geardyn.export", "geardyn.reproduce", "geardyn.reproduce.branch", "geardyn.reproduce.claim_names",
                              "geardyn.reproduce.claims", "geardyn.reproduce.consistency", "geardyn.reproduce.figures",
                              "geardyn.reproduce.geometry_onset", "geardyn.reproduce.report", "geardyn.reproduce.run", "geardyn.reproduce.runinfo",
                              "geardyn.reproduce.studies"}),
    ("command line and public API", {"geardyn.cli", "geardyn.cli.__main__", "geardyn.cli.app", "geardyn.cli.common",
                                     "geardyn.cli.simulate", "geardyn.cli.analyze", "geardyn.cli.sweep", "geardyn.cli.plot",
                                     "geardyn.cli.runup", "geardyn.cli.continuation", "geardyn.cli.verify",
                                     "geardyn.cli.reproduce", "geardyn.cli.system", "geardyn.cli.modes", "geardyn.cli.mesh",
                                     "geardyn.cli.params", "geardyn.cli.unbalance", "geardyn"}),
]
LAYER = {m: i for i, (_, mods) in enumerate(LAYERS) for m in mods}


def _modules() -> dict[str, Path]:
    out = {}
    for path in ROOT.rglob("*.py"):
        parts = ("geardyn",) + path.relative_to(ROOT).with_suffix("").parts
        out[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return out


def _target(modules: set[str], base: str, name: str | None) -> str:
    """The geardyn module an import of `name` from `base` loads (the submodule if
    `name` is one, else `base` itself)."""
    if name and f"{base}.{name}" in modules | {"geardyn._core"}:
        return f"{base}.{name}"
    return base


def edges_in(mod: str, source: str, is_package: bool, names: set[str]) -> list[tuple[str, str, int, bool]]:
    """(importer, imported, line, inside a function) for every import of a geardyn
    module in the source of module `mod`: at module level, in functions and methods."""
    package = mod if is_package else mod.rsplit(".", 1)[0]
    tree = ast.parse(source)
    local = set()
    for fn in ast.walk(tree):
        if isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef)):
            local |= {id(n) for n in ast.walk(fn) if isinstance(n, (ast.Import, ast.ImportFrom))}
    edges = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                if a.name == "geardyn" or a.name.startswith("geardyn."):
                    edges.append((mod, a.name, node.lineno, id(node) in local))
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                parts = package.split(".")
                base = ".".join(parts[: len(parts) - node.level + 1] + ([node.module] if node.module else []))
            elif node.module and (node.module == "geardyn" or node.module.startswith("geardyn.")):
                base = node.module
            else:
                continue
            for a in node.names:
                edges.append((mod, _target(names, base, a.name), node.lineno, id(node) in local))
    return [e for e in edges if e[0] != e[1]]


def import_edges() -> list[tuple[str, str, int, bool]]:
    """The import edges of every module of the package."""
    mods = _modules()
    return [e for mod, path in mods.items() for e in edges_in(mod, path.read_text(), path.name == "__init__.py", set(mods))]


def test_every_module_has_a_layer():
    missing = sorted(set(_modules()) - set(LAYER))
    assert not missing, f"modules without a layer (add them to LAYERS in {Path(__file__).name}): {missing}"


def test_imports_never_point_upward():
    upward = [f"{a} (layer '{LAYERS[LAYER[a]][0]}', line {line}{', in a function' if inner else ''}) imports {b} "
              f"(layer '{LAYERS[LAYER[b]][0]}')"
              for a, b, line, inner in import_edges() if a in LAYER and b in LAYER and LAYER[b] > LAYER[a]]
    assert not upward, "\n".join(upward)


def _cycle(edges: list[tuple[str, str, int, bool]]) -> list[str] | None:
    graph: dict[str, set[str]] = {}
    for a, b, _, _ in edges:
        graph.setdefault(a, set()).add(b)
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(n: str) -> list[str] | None:
        state[n] = 1
        stack.append(n)
        for m in sorted(graph.get(n, ())):
            if state.get(m) == 1:
                return stack[stack.index(m):] + [m]
            if m not in state and (found := visit(m)):
                return found
        stack.pop()
        state[n] = 2
        return None

    for n in sorted(graph):
        if n not in state and (found := visit(n)):
            return found
    return None


def test_import_graph_has_no_cycle():
    """Module-level and function-level imports together: no module reaches itself."""
    cycle = _cycle(import_edges())
    assert cycle is None, " -> ".join(cycle)


def test_the_checks_catch_a_cycle_and_an_upward_import():
    """The checks above can fail: a cycle and an upward function-level import are found."""
    assert _cycle([("a", "b", 1, False), ("b", "c", 1, True), ("c", "a", 1, True)]) == ["a", "b", "c", "a"]
    assert _cycle([("a", "b", 1, False), ("b", "c", 1, True)]) is None
    # imports inside functions count, relative ones are resolved, `from . import X` names the submodule X
    src = ("from . import _core, drift\nfrom .plot import style\nimport numpy\n"
           "def f():\n    from . import __version__\n    from .sweep.run import sweep\n    import xarray\n")
    names = {"geardyn", "geardyn.drift", "geardyn.plot", "geardyn.plot.style", "geardyn.sweep", "geardyn.sweep.run"}
    assert sorted(edges_in("geardyn.simulate", src, False, names)) == [
        ("geardyn.simulate", "geardyn", 5, True), ("geardyn.simulate", "geardyn._core", 1, False),
        ("geardyn.simulate", "geardyn.drift", 1, False), ("geardyn.simulate", "geardyn.plot.style", 2, False),
        ("geardyn.simulate", "geardyn.sweep.run", 6, True)]
    edges = {(a, b) for a, b, *_ in import_edges()}
    assert ("geardyn.cli.sweep", "geardyn.sweep.run") in edges and ("geardyn.sweep.store", "geardyn.sweep.spec") in edges


def _fresh(code: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)


SWEEP_IS_THE_FUNCTION = """
import sys, types, pickle
import geardyn
run = sys.modules["geardyn.sweep.run"]
assert geardyn.sweep is run.sweep and isinstance(geardyn.sweep, types.FunctionType), geardyn.sweep
assert isinstance(sys.modules["geardyn.sweep.run"], types.ModuleType)
from geardyn import sweep
assert sweep is run.sweep
from geardyn.sweep.store import open_sweep, Target
from geardyn.sweep.spec import SweepSpec, make_spec
from geardyn.sweep import dask as dask_runner, store
assert open_sweep is geardyn.open_sweep and store.Target is Target and dask_runner.__name__ == "geardyn.sweep.dask"
import geardyn.sweep.run
assert geardyn.sweep is run.sweep
# a Dask task is pickled by reference to its module
assert pickle.loads(pickle.dumps(run.run_chunk)) is run.run_chunk
print("ok")
"""


def test_sweep_is_the_function_and_the_package_imports_in_either_order():
    orders = [
        "import geardyn\n",
        "from geardyn.sweep.store import open_sweep\n",
        "from geardyn.sweep.spec import SweepSpec\nfrom geardyn.sweep.dask import check_address\n",
        "import geardyn.sweep.store\n",
        "from geardyn import sweep\n",
        "import geardyn.plot.sweep\nimport geardyn.sweep.run\n",
    ]
    for first in orders:
        r = _fresh(first + SWEEP_IS_THE_FUNCTION)
        assert r.returncode == 0 and r.stdout.strip() == "ok", f"first {first!r}:\n{r.stderr[-2000:]}"


#: Libraries a function may import on first use (heavy, or optional extras).
HEAVY = ("xarray", "zarr", "scipy", "distributed", "matplotlib", "dask")


def test_function_level_imports_are_only_heavy_libraries_and_say_so():
    """Everything else is imported at module level, where the import graph shows it."""
    bad = []
    for mod, path in _modules().items():
        lines = path.read_text().splitlines()
        for fn in ast.walk(ast.parse(path.read_text())):
            if not isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef)):
                continue
            for node in ast.walk(fn):
                if isinstance(node, ast.Import):
                    roots = [a.name.split(".")[0] for a in node.names]
                elif isinstance(node, ast.ImportFrom):
                    roots = [(node.module or "").split(".")[0] if not node.level else "geardyn"]
                else:
                    continue
                line = lines[node.lineno - 1]
                if any(r not in HEAVY for r in roots) or "# heavy" not in line:
                    bad.append(f"{mod}:{node.lineno}: {line.strip()}")
    assert not bad, "function-level imports that are not a commented heavy library:\n" + "\n".join(bad)


#: The layer table of docs/architecture.md lies between these markers; `python tests/test_layout.py` writes it.
ARCHITECTURE = Path(__file__).resolve().parents[1] / "docs" / "architecture.md"
TABLE_START = "<!-- the layer table: generated from LAYERS in tests/test_layout.py (python tests/test_layout.py) -->"
TABLE_END = "<!-- end of the layer table -->"


def layer_table() -> str:
    """The layer table of LAYERS, lowest first: each layer's modules by name, a package's
    modules grouped under it (`sweep/` (`run`, `store`, ...))."""
    rows = ["| layer | modules |", "|---|---|"]
    for name, mods in LAYERS:
        groups: dict[str, list[str]] = {}
        for m in sorted(mods):
            if m == "geardyn":
                groups.setdefault("geardyn/__init__.py", [])
                continue
            head, _, rest = m.removeprefix("geardyn.").partition(".")
            groups.setdefault(head, [])
            if rest:
                groups[head].append(rest)
        cells = []
        for head in sorted(groups, key=lambda h: (h == "geardyn/__init__.py", h.lstrip("_"))):
            subs = groups[head]
            cells.append(f"`{head}/` ({', '.join(f'`{s}`' for s in subs)})" if subs else f"`{head}`")
        rows.append(f"| {name} | {', '.join(cells)} |")
    return "\n".join(rows)


def _page_with_table(text: str) -> str:
    head, found, rest = text.partition(TABLE_START)
    if not found or TABLE_END not in rest:
        raise ValueError(f"{ARCHITECTURE.name} has no layer-table markers")
    return head + TABLE_START + "\n" + layer_table() + "\n" + TABLE_END + rest.split(TABLE_END, 1)[1]


def test_the_architecture_page_shows_the_layer_list():
    """docs/architecture.md's table is the one this file enforces (rewrite it: python tests/test_layout.py)."""
    text = ARCHITECTURE.read_text()
    assert _page_with_table(text) == text, ("the layer table of docs/architecture.md differs from LAYERS: "
                                            "run `python tests/test_layout.py` to write it")
    assert "`sweep/` (" in layer_table() and "| foundations |" in layer_table()


if __name__ == "__main__":
    ARCHITECTURE.write_text(_page_with_table(ARCHITECTURE.read_text()))
    print(f"wrote the layer table of {ARCHITECTURE}")
