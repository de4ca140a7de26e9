"""Every `geardyn ...` line of the ```sh blocks of README.md, of docs/getting-started.md and
of the user guide (docs/guide/*.md) runs through the CLI as written, with its sizes shrunk:
each block in a fresh folder with a copy of examples/. SHRINK_SH maps the pages' sizes to tiny
ones; a line whose text changes so that a substitution no longer applies fails here, so the
list stays in step with the pages. `geardyn reproduce` is parsed, not run (tested at a tiny
size by tests/test_reproduce.py). The Python and TOML blocks are tests/test_readme.py's; this
file is apart from it so that a parallel run need not run both on one worker (test_readme.py
shares the session's tiny reproduction with test_reproduce.py)."""

import shlex
import shutil
from pathlib import Path

import pytest

from geardyn.cli import main, make_parser
from test_readme import PAGES, README, ROOT, _blocks, _shrink

# (text in the pages, what the test runs instead): sizes only, never behaviour
SHRINK_SH = [
    ("--transient 200 --revolutions 50", "--transient 2 --revolutions 2"),
    ("--t-end 20 --out nrel.nc", "--t-end 0.2 --out nrel.nc"),
    ("--range 0:5e-5:201", "--range 0:5e-5:3 --transient 2 --samples 4"),
    ("analyze --preset zhou2015 --set er=4.8e-5 --out fig6",
     "analyze --preset zhou2015 --set er=4.8e-5 --transient 2 --samples 10 --lyapunov-periods 10 --out fig6"),
    ("--revolutions 10", "--revolutions 1"),
    ("--revolutions 20", "--revolutions 1"),
    ("--out uz/", "--transient 2 --samples 10 --lyapunov-periods 10 --out uz/"),
    ("--transient 100 --samples 40 --out box_an/", "--transient 2 --samples 10 --lyapunov-periods 10 --out box_an/"),
    ("--out rb_an/", "--transient 2 --samples 10 --lyapunov-periods 10 --out rb_an/"),
    ("--out rb_defect/", "--transient 2 --samples 10 --lyapunov-periods 0 --out rb_defect/"),
    ("--range 0:2e-5:5 --transient 100 --samples 40", "--range 0:2e-5:2 --transient 2 --samples 4 --workers 1"),
    ("--range 1000:6000:21 --samples 20", "--range 2000:4000:2 --samples 4 --transient 20 --workers 1"),
    ("--set er=4.8e-5 --out seed/", "--set er=4.8e-5 --transient 2 --samples 10 --lyapunov-periods 10 --out seed/"),
    ("--set er=4.8e-5 --out first/", "--set er=4.8e-5 --transient 2 --samples 10 --lyapunov-periods 10 --out first/"),
    ("--range 0:5e-5:51", "--range 0:5e-5:3 --transient 2 --samples 4"),
]



def _sh_blocks(page: Path = README) -> list[list[str]]:
    """The `geardyn ...` lines of each ```sh block (continuations joined, comments dropped)."""
    blocks = []
    for block in _blocks("sh", page):
        lines = []
        for line in block.replace("\\\n", " ").splitlines():
            line = line.split("  #")[0].split(" # ")[0].strip()
            if line.startswith("geardyn "):
                lines.append(line)
        if lines:
            blocks.append(lines)
    return blocks


def test_cli_lines_run(tmp_path, capsys, monkeypatch):
    used, folders = set(), {}
    for page in PAGES:
        for k, lines in enumerate(_sh_blocks(page)):  # each block is its own example, run in a fresh folder
            here = tmp_path / f"{page.stem}_block{k}"
            here.mkdir()
            folders[page.stem, k] = here
            shutil.copytree(ROOT / "examples", here / "examples")  # the pages' paths are from the repository root
            monkeypatch.chdir(here)
            for line in lines:
                cmd, u = _shrink(line, SHRINK_SH)
                used |= u
                argv = shlex.split(cmd)[1:]
                if argv[0] == "reproduce":
                    make_parser().parse_args(argv)  # the options exist; the run itself is tested at a tiny size elsewhere
                    continue
                if "--help" in argv:  # argparse prints and exits 0
                    with pytest.raises(SystemExit) as stop:
                        main(argv)
                    assert stop.value.code == 0, line
                    continue
                rc = main(argv)
                assert rc == 0, f"{page.name} line failed: {line}\n{capsys.readouterr().err}"
    assert len(_sh_blocks()) >= 1 and sum(1 for _ in folders) >= 8
    assert used == {old for old, _ in SHRINK_SH}, f"the pages no longer have: {set(o for o, _ in SHRINK_SH) - used}"
    for path in ("run.nc", "run.csv", "figs/waveform.png", "fig6/four_panel.png", "sweep.zarr", "sweep.csv", "bif.png",
                 "my.toml", "my.nc"):  # the main commands of the command-line page
        assert (folders["cli", 0] / path).exists(), path
    for path in ("seed/four_panel.png", "seed_bif.png", "box_campbell.png", "box_kv.png"):  # the README's tour
        assert (folders["README", 0] / path).exists(), path
