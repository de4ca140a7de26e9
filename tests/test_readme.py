"""Every snippet of README.md, of docs/getting-started.md and of the user guide
(docs/guide/*.md) runs as written, with its sizes shrunk.

The ```python blocks of each page run in order, each in a fresh namespace (so each block
must start with its imports); the ```toml blocks parse, and a gear train among them loads;
the `geardyn ...` lines of the ```sh blocks are tests/test_readme_cli.py's. SHRINK_PY maps
the pages' sizes to tiny ones; a snippet whose text changes so that a substitution no longer
applies fails here, so the list stays in step with the pages. `make`, `git` and `.`
(activate) lines are what CI and a reader run."""

import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest


ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
#: The pages whose code blocks run: the README, Getting started and the user guide.
PAGES = [README, ROOT / "docs" / "getting-started.md", *sorted((ROOT / "docs" / "guide").glob("*.md"))]

# (text in the README, what the test runs instead): sizes only, never behaviour
SHRINK_PY = [
    ("revolutions=50, transient_revolutions=200", "revolutions=2, transient_revolutions=2"),
    ("geardyn.analyze(p)", "geardyn.analyze(p, transient_revolutions=2, samples=10, lyapunov_periods=10)"),
    ('np.linspace(0, 5e-5, 201), store="fig5.zarr"',
     'np.linspace(0, 5e-5, 3), store="fig5.zarr", transient_revolutions=2, samples=4'),
    ('geardyn.simulate(s, t_end=20)  ', 'geardyn.simulate(s, t_end=0.2)  '),
    ('geardyn.reproduce("out", quick=True)', 'geardyn.reproduce("out", sizes=__import__("geardyn.reproduce.studies", '
                                             'fromlist=["TEST"]).TEST, quiet=True)'),
]
def _blocks(lang: str, page: Path = README) -> list[str]:
    return re.findall(rf"```{lang}\n(.*?)```", page.read_text(), re.S)


def _shrink(text: str, table) -> tuple[str, set]:
    used = set()
    for old, new in table:
        if old in text:
            text = text.replace(old, new)
            used.add(old)
    return text, used


def test_python_snippets_run(tmp_path, monkeypatch, tiny_reproduction):
    monkeypatch.chdir(tmp_path)
    shutil.copytree(tiny_reproduction, tmp_path / "out")  # reproduce("out") then resumes from these stores
    shutil.copytree(ROOT / "examples", tmp_path / "examples")  # the pages' paths are from the repository root
    used, ran = set(), 0
    for page in PAGES:
        for block in _blocks("python", page):
            assert "import geardyn" in block, f"{page.name}: each Python snippet starts with its imports"
            code, u = _shrink(block, SHRINK_PY)
            used |= u
            exec(compile(code, page.name, "exec"), {"__name__": "readme"})  # a fresh namespace: runs alone
            ran += 1
    assert len(_blocks("python")) >= 1 and ran >= 6
    assert used == {old for old, _ in SHRINK_PY}, f"the pages no longer have: {set(o for o, _ in SHRINK_PY) - used}"


def test_toml_snippets_parse(tmp_path):
    import tomllib

    import geardyn

    n = 0
    for page in PAGES:
        for k, block in enumerate(_blocks("toml", page)):
            data = tomllib.loads(block)
            if "body" in data or "planetary" in data:  # a whole gear train: it loads and checks
                path = tmp_path / f"{page.stem}_{k}.toml"
                path.write_text(block)
                geardyn.load_system(path)
            n += 1
    assert n >= 1


def test_readme_is_short_and_starts_a_newcomer():
    text = README.read_text()
    assert len(text.splitlines()) <= 100, "the README is read in a minute: the long parts belong in docs/"
    sh = "\n".join(_blocks("sh"))
    for line in ("git clone", "make install", "make demo", "make test", ". .venv/bin/activate"):
        assert line in sh, f"the README's commands lack {line!r}"
    for target in re.findall(r"\]\(([^)#]+)(?:#[^)]*)?\)", text):  # its links into the docs and its figure
        if "://" not in target:
            assert (ROOT / target).exists(), f"README link {target} does not resolve"
    assert re.search(r"!\[[^\]]{20,}\]\(docs/images/[^)]+\.png\)", text), "one figure, with alt text"


def test_readme_and_help_agree_on_run_times():
    text = " ".join(README.read_text().split())
    r = subprocess.run([sys.executable, "-m", "geardyn.cli", "reproduce", "--help"], capture_output=True, text=True)
    helptext = " ".join(r.stdout.split())
    quick = re.search(r"about (\d+) minutes on 2 cores \(without it the full grids: about (\d+) minutes\)", helptext)
    assert quick, helptext
    assert f"quick grids, about {quick.group(1)} minutes on 2 cores" in text
    assert f"`make reproduce-full`, about {quick.group(2)} minutes on 2 cores" in text


def test_makefile_rebuilds_rust_only_for_rust_changes():
    root = README.parent
    if not (root / ".venv" / ".geardyn-built").exists():
        pytest.skip("no make install in this checkout")

    def up_to_date(*touched):
        args = ["make", "-q", "install"] + [f"-W{t}" for t in touched]
        return subprocess.run(args, cwd=root, capture_output=True).returncode == 0

    if not up_to_date():
        pytest.skip("the build is not up to date (make install first)")
    assert up_to_date("python/geardyn/plots.py")  # a Python edit: used in place, no rebuild
    assert not up_to_date("crates/geardyn-core/src/lib.rs")  # a Rust edit: rebuild
