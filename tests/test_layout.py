"""The package layout: imports flow one way through the layers, and the name
`geardyn.sweep` (the function) lives beside the package `geardyn/sweep/`."""

from __future__ import annotations

import ast
import bisect
import functools
import re
import subprocess
import sys
from pathlib import Path

import pytest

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
                    "geardyn.system.supports", "geardyn.system.axial", "geardyn.system.unbalance_record", "geardyn.system.node_rule", "geardyn.system.from_params",
                    "geardyn.series_reader", "geardyn.varied"}),
    ("simulation and analysis", {"geardyn.analysis.trajectory", "geardyn.analysis.spectrum", "geardyn.analysis.chaos01", "geardyn.analysis.classify",
                                 "geardyn.analysis.drift", "geardyn.analysis.timescales", "geardyn.analysis.portrait", "geardyn.analysis.response",
                                 "geardyn.analysis.runup", "geardyn.rotor", "geardyn.rotor.expansion", "geardyn.analysis.damped", "geardyn.analysis.unbalance",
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
    ("command line and public API", {"geardyn.cli", "geardyn.cli.__main__", "geardyn.__main__", "geardyn.cli.app", "geardyn.cli.common",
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


# --- the Rust crates: no module cycle between files -------------------------------------------
#
# The rule (docs/architecture.md, "The Rust modules"): each file of a crate is a node; file A
# depends on file B when A's code names an item that B defines: a `use` path or a path written in
# the code (`crate::`, `super::`, `self::`, a child module's or an imported module's name),
# followed through `pub use` re-exports to the file that defines the item. A parent's `mod x;`
# and its `pub use x::...` re-exports of its own descendants present its children and are no
# dependency; a parent that uses a child's items in its own code depends on it. Test code
# (`#[cfg(test)]` modules and files) is left out: a unit test sits beside the code it checks
# and may use anything of its crate. The graph must have no cycle.

RUST_CRATES = {name: ROOT.parents[1] / "crates" / name / "src" for name in ("geardyn-core", "geardyn-py")}
_IDENT = r"[A-Za-z_][A-Za-z0-9_]*"
_RS_LEXEMES = re.compile(r"""(?=[/"'br])(?://[^\n]*|/\*[\s\S]*?\*/|(?<!\w)b?r(\#*)"[\s\S]*?"\1|(?<!\w)b?"(?:\\[\s\S]|[^"\\])*"|'(?:\\(?:x[0-9a-fA-F]{2}|u\{[0-9a-fA-F]+\}|.)|[^\\'\n])')""")
_RS_ITEM = re.compile(r"\b(?:fn|struct|enum|trait|type|const|static|union|mod)\s+(" + _IDENT + r")|\bmacro_rules!\s*(" + _IDENT + r")")
_RS_USE = re.compile(r"\b(pub(?:\s*\([^)]*\))?\s+)?use\s+([^;]+);")
_RS_MOD = re.compile(r"\bmod\s+(" + _IDENT + r")\s*([;{])")
_RS_ATTRS = re.compile(r"(?:#\[[^\]]*\]\s*)*(?:pub(?:\s*\([^)]*\))?\s+)?$")
_RS_PATH = re.compile(r"(?<![:$])\b(" + _IDENT + r")((?:\s*::\s*" + _IDENT + r")+)")
_RS_BRACE = re.compile(r"[{}]")


def rust_code(src: str) -> str:
    """Rust source with comments, string and char literals blanked (its lines kept)."""
    return _RS_LEXEMES.sub(lambda m: " " + "\n" * m.group(0).count("\n"), src)


def use_paths(tree: str) -> list[tuple[list[str], str | None]]:
    """The paths of a `use` tree (`a::{b, c::{self, D as E}, f::*}`): (segments, the name it
    binds, None for a glob)."""
    out = []

    def parse(s: str, prefix: list[str]) -> None:
        s = s.strip().removeprefix("::").strip()
        if not s:
            return
        brace = s.find("{")
        if brace >= 0:
            base = prefix + [p.strip() for p in s[:brace].split("::") if p.strip()]
            inner, depth, start = s[brace + 1:s.rfind("}")] + ",", 0, 0
            for k, ch in enumerate(inner):
                depth += (ch == "{") - (ch == "}")
                if ch == "," and depth == 0:
                    parse(inner[start:k], base)
                    start = k + 1
            return
        alias = None
        if re.search(r"\sas\s", s):
            s, alias = (x.strip() for x in re.split(r"\sas\s", s, maxsplit=1))
        segs = prefix + [p.strip() for p in s.split("::") if p.strip()]
        if segs and segs[-1] == "self":
            segs = segs[:-1]
        if segs:
            out.append((segs, alias if alias is not None else (None if segs[-1] == "*" else segs[-1])))

    parse(tree, [])
    return out


class RustCrate:
    """The files of a crate's source tree as modules, and what each file's code names."""

    def __init__(self, sources: dict[str, str]):
        """`sources`: each file's path relative to the crate's `src/` and its text."""
        self.files: dict[tuple, str] = {}
        self.code: dict[str, str] = {}  # each file's code, comments and strings blanked
        for rel, text in sources.items():
            parts = list(Path(rel).with_suffix("").parts)
            if parts[-1] in ("mod", "lib", "main"):
                parts = parts[:-1]
            self.files[tuple(parts)] = rel
            self.code[rel] = rust_code(text)
        self.module_of = {f: m for m, f in self.files.items()}
        self.items: dict[tuple, set] = {m: set() for m in self.files}
        self.reexports: dict[tuple, dict] = {m: {} for m in self.files}
        self.globs: dict[tuple, list] = {m: [] for m in self.files}
        self.refs: list = []  # (file, line, absolute path, in test code, a public re-export)
        test_children = {m: self._scan(m, f, self.code[f]) for m, f in self.files.items()}
        self.test_files = set()
        for m in sorted(self.files, key=len):
            parent = m[:-1]
            if m and (self.files.get(parent) in self.test_files or m[-1] in test_children.get(parent, ())):
                self.test_files.add(self.files[m])

    def _absolute(self, scope: tuple, segs: list[str], local: dict) -> list[str] | None:
        """The path from the crate root of a path written in module `scope` (None: another crate's)."""
        first = segs[0]
        if first == "crate":
            return segs[1:]
        if first in ("self", "super"):
            p, rest = list(scope), segs[1:] if first == "self" else segs
            while rest and rest[0] == "super":
                p, rest = p[:-1], rest[1:]
            return p + rest
        if first in local:
            return local[first] + segs[1:]
        if scope + (first,) in self.files or first in self.items.get(scope, ()):
            return list(scope) + segs
        return None

    def _scan(self, m: tuple, f: str, src: str) -> set[str]:
        """Reads one file's code; returns the names of its child modules declared `#[cfg(test)]`."""
        newlines = [k.start() for k in re.finditer("\n", src)]
        spans, test_children = [], set()  # inline modules: (start, end, name, is test code)
        for mt in _RS_MOD.finditer(src):
            attrs = _RS_ATTRS.search(src[max(0, mt.start() - 300):mt.start()])
            test = "#[cfg(test)]" in attrs.group(0)
            if mt.group(2) == ";":
                if test:
                    test_children.add(mt.group(1))
                continue
            depth, end = 0, len(src)
            for br in _RS_BRACE.finditer(src, mt.end() - 1):
                depth += 1 if br.group(0) == "{" else -1
                if depth == 0:
                    end = br.start()
                    break
            spans.append((mt.end(), end, mt.group(1), test))

        def at(pos: int) -> tuple[int, tuple, bool]:
            inside = [s for s in spans if s[0] <= pos <= s[1]]
            return bisect.bisect(newlines, pos) + 1, m + tuple(s[2] for s in inside), any(s[3] for s in inside)

        self.items[m] = {mt.group(1) or mt.group(2) for mt in _RS_ITEM.finditer(src)}
        local, uses = {}, []
        for mt in _RS_USE.finditer(src):
            uses.append((mt.start(), mt.end()))
            line, scope, test = at(mt.start())
            public = bool(mt.group(1)) and scope == m
            for segs, bound in use_paths(mt.group(2)):
                path = self._absolute(scope, segs, {})
                if path is None:
                    continue
                self.refs.append((f, line, path, test, public))
                if scope == m and bound:
                    local[bound] = path
                    if public:
                        self.reexports[m][bound] = path
                elif scope == m and public:
                    self.globs[m].append(path[:-1])
        starts = [a for a, _ in uses]
        for mt in _RS_PATH.finditer(src):
            k = bisect.bisect(starts, mt.start()) - 1
            if k >= 0 and mt.start() < uses[k][1]:
                continue
            segs = [mt.group(1)] + [s.strip() for s in mt.group(2).split("::") if s.strip()]
            line, scope, test = at(mt.start())
            path = self._absolute(scope, segs, local if scope == m else {})
            if path is not None:
                self.refs.append((f, line, path, test, False))
        return test_children

    def defining(self, path: list[str], seen: set | None = None) -> tuple | None:
        """The module whose file defines what `path` (from the crate root) names, through
        `pub use` re-exports (None: nothing of this crate)."""
        seen = set() if seen is None else seen
        path = [s for s in path if s != "*"]
        n = next((n for n in range(len(path), -1, -1) if tuple(path[:n]) in self.files), None)
        if n is None:
            return None
        mod = tuple(path[:n])
        if n < len(path) and path[n] not in self.items[mod] and (mod, path[n]) not in seen:
            seen.add((mod, path[n]))
            if path[n] in self.reexports[mod]:
                return self.defining(self.reexports[mod][path[n]] + path[n + 1:], seen)
            for g in self.globs[mod]:
                t = self.defining(g + path[n:], seen)
                if t is not None and (t != tuple(g) or path[n] in self.items[t]):
                    return t
        return mod

    def edges(self, tests: bool = False) -> dict[tuple[str, str], list[tuple[int, str]]]:
        """{(file, file): [(line, path)]}: where each file's code names another's items (test
        code left out unless `tests`: the unit tests' dependencies do form cycles)."""
        out: dict = {}
        for f, line, path, test, public in self.refs:
            m, t = self.module_of[f], self.defining(path)
            if (not tests and (test or f in self.test_files)) or t is None or self.files[t] == f or (public and t[:len(m)] == m):
                continue
            out.setdefault((f, self.files[t]), []).append((line, "::".join(path)))
        return out


@functools.cache
def read_rust_crate(src: Path) -> RustCrate:
    """The crate whose sources are under `src` (read once per session)."""
    return RustCrate({p.relative_to(src).as_posix(): p.read_text() for p in sorted(src.rglob("*.rs"))})


def file_cycles(edges) -> list[list[str]]:
    """A shortest cycle (its files, the first repeated last) in each strongly connected
    component of the file graph with more than one file."""
    graph: dict[str, set[str]] = {}
    for a, b in edges:
        graph.setdefault(a, set()).add(b)
        graph.setdefault(b, set())
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    comps = []

    def strong(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        for w in sorted(graph[v]):
            if w not in index:
                strong(w)
                low[v] = min(low[v], low[w])
            elif w in stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = set()
            while v not in comp:
                comp.add(stack.pop())
            if len(comp) > 1:
                comps.append(comp)

    for v in sorted(graph):
        if v not in index:
            strong(v)
    found = []
    for comp in comps:
        best = None
        for s in sorted(comp):  # breadth first from each file back to itself
            prev, frontier, cycle = {s: None}, [s], None
            while frontier and cycle is None:
                nxt = []
                for v in frontier:
                    for w in sorted(graph[v] & comp):
                        if w == s and cycle is None:
                            cycle, u = [s], v
                            while u is not None:
                                cycle.append(u)
                                u = prev[u]
                            cycle.reverse()
                        elif w not in prev:
                            prev[w] = v
                            nxt.append(w)
                frontier = nxt
            if cycle and (best is None or len(cycle) < len(best)):
                best = cycle
        found.append(best)
    return sorted(found)


def _describe(crate: str, cycle: list[str], edges) -> str:
    steps = [f"{a} -> {b} ({', '.join(f'l. {ln}: {p}' for ln, p in edges[(a, b)][:3])})" for a, b in zip(cycle, cycle[1:])]
    return f"{crate}: " + " -> ".join(cycle) + "\n    " + "\n    ".join(steps)


@pytest.mark.parametrize("crate", sorted(RUST_CRATES))
def test_rust_files_import_without_a_cycle(crate):
    """No file of the crate reaches itself through the items the files' code names (tests left out)."""
    edges = read_rust_crate(RUST_CRATES[crate]).edges()
    assert len(edges) > 20, f"{crate}: only {len(edges)} dependencies read: the reader is broken"
    cycles = file_cycles(edges)
    assert not cycles, "module cycles between files:\n" + "\n".join(_describe(crate, c, edges) for c in cycles)


def test_the_rust_check_catches_a_planted_cycle(tmp_path):
    """The reader and the cycle search can fail: a planted cycle is found and named; re-exports
    resolve to the defining file; a parent presenting its children, comments, strings and tests
    are no dependencies."""
    files = {
        "lib.rs": "pub mod a;\npub mod b;\npub mod m;\n#[cfg(test)]\nmod tests;\n",
        "a.rs": "use crate::b::{self, Bee as B};\n// crate::m::Gone in a comment\npub struct A(B);\nfn f() -> usize { b::n() }\n",
        "b.rs": "pub struct Bee;\npub fn n() -> usize { let _s = \"crate::a::A\"; 0 }\n",
        "m/mod.rs": "mod child;\npub use child::Thing;\npub const K: u8 = 1;\n",
        "m/child.rs": "pub struct Thing(u8);\nimpl Thing { fn k() -> u8 { super::K } }\n"
                      "#[cfg(test)]\nmod tests {\n    use crate::a::A;\n}\n",
        "tests.rs": "use crate::a::A;\nuse crate::b::Bee;\n",
    }
    crate = RustCrate(files)
    edges = crate.edges()
    assert set(edges) == {("a.rs", "b.rs"), ("m/child.rs", "m/mod.rs")}, edges
    assert edges[("a.rs", "b.rs")] == [(1, "b"), (1, "b::Bee"), (4, "b::n")]
    assert crate.test_files == {"tests.rs"} and file_cycles(edges) == []
    assert {("tests.rs", "a.rs"), ("tests.rs", "b.rs"), ("m/child.rs", "a.rs")} <= set(crate.edges(tests=True))
    # b names m::Thing (re-exported: it is child.rs's) and a, and m's own code uses its child
    planted = dict(files, **{"b.rs": "use super::m::Thing;\npub struct Bee(Thing);\npub fn n() -> usize { crate::a::f2() }\n",
                             "m/child.rs": "use crate::a::A;\npub struct Thing(u8);\n",
                             "m/mod.rs": "mod child;\npub use child::Thing;\nfn make() -> child::Thing { todo!() }\n"})
    edges = RustCrate(planted).edges()
    assert ("b.rs", "m/child.rs") in edges and ("m/mod.rs", "m/child.rs") in edges, edges
    assert file_cycles(edges) == [["a.rs", "b.rs", "a.rs"]]
    assert "a.rs -> b.rs (l. 1: b, l. 1: b::Bee, l. 4: b::n)" in _describe("planted", ["a.rs", "b.rs", "a.rs"], edges)
    assert file_cycles({("x", "y"): [], ("y", "z"): [], ("z", "x"): [], ("z", "y"): []}) == [["y", "z", "y"]]


def test_the_core_code_leaks_nothing_and_only_the_bindings_use_the_catalogue():
    """No `Box::leak` in either crate (the facts own their names); the model catalogue
    (`models/any.rs`, the top of the core) is used by no file of the core outside tests."""
    for crate, src in RUST_CRATES.items():
        leaks = [f for f, code in read_rust_crate(src).code.items() if re.search(r"\.leak\(|Box::leak\b", code)]
        assert not leaks, f"{crate}: {leaks} leak memory (Box::leak)"
    users = sorted(a for a, b in read_rust_crate(RUST_CRATES["geardyn-core"]).edges() if b == "models/any.rs")
    assert users == [], f"the catalogue models/any.rs is used by {users}: take `M: Model` or `M: GearModel`"


if __name__ == "__main__":
    ARCHITECTURE.write_text(_page_with_table(ARCHITECTURE.read_text()))
    print(f"wrote the layer table of {ARCHITECTURE}")
