"""Runs the benchmarks and writes docs/benchmarks.md.

Run: make bench   (or .venv/bin/python benchmarks/run.py [rk4] [work_precision] [sweep] [fast_sweep] [overhead] [train]
[geometry] [planetary] [nrel] [continuation] [beam_reduction])

With names, only those benchmarks run and only their sections of
docs/benchmarks.md (between `<!-- bench: NAME -->` markers) are replaced; the
others stay as they were measured, each section naming its own commit, date and
machine. The "Summary" section at the top is generated from the key numbers of
each benchmark (their `SUMMARY` lines); docs/numerics.md refers to it instead of
copying numbers. Timings are best-of-N wall times on this machine; compare
ratios within one section.
"""

from __future__ import annotations

import re
import subprocess
import sys
from datetime import date
from pathlib import Path

HERE = Path(__file__).resolve().parent
DOC = HERE.parent / "docs" / "benchmarks.md"
sys.path.insert(0, str(HERE))

from geardyn.reproduce.runinfo import machine  # noqa: E402  (one description of the machine)

#: name -> module, in the order of the document
BENCHMARKS = {"rk4": "bench_rk4", "work_precision": "bench_work_precision", "sweep": "bench_sweep",
              "fast_sweep": "bench_fast_sweep", "overhead": "bench_overhead", "train": "bench_train",
              "geometry": "bench_geometry", "planetary": "bench_planetary", "nrel": "bench_nrel",
              "continuation": "bench_continuation", "beam_reduction": "beam_reduction"}
TITLES = {"rk4": "RK4 cost per step"}


def block(text: str, key: str) -> str | None:
    """The text between `<!-- bench: key -->` and `<!-- /bench: key -->`, or None."""
    m = re.search(rf"<!-- bench: {re.escape(key)} -->\n(.*?)<!-- /bench: {re.escape(key)} -->\n", text, re.S)
    return m.group(1) if m else None


def marked(key: str, body: str) -> str:
    return f"<!-- bench: {key} -->\n{body.rstrip()}\n<!-- /bench: {key} -->\n"


def main(names: list[str]) -> None:
    unknown = [n for n in names if n not in BENCHMARKS]
    if unknown:
        sys.exit(f"unknown benchmark(s) {', '.join(unknown)}: allowed {', '.join(BENCHMARKS)}")
    names = names or list(BENCHMARKS)
    rev = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, cwd=HERE).stdout.strip()
    stamp = f"Measured at commit {rev}, {date.today().isoformat()}, on {machine()}."
    sections, summaries = {}, {}
    for key, modname in BENCHMARKS.items():
        if key in names:
            mod = __import__(modname)
            title = getattr(mod, "TITLE", TITLES.get(key, key))
            print(f"running: {title}", file=sys.stderr)
            body = mod.report()
            sections[key] = marked(key, f"## {title}\n\n{stamp}\n\n{body}")
            summaries[key] = marked(f"summary {key}", "\n".join(f"- {line}" for line in getattr(mod, "SUMMARY", [])))
    # the other sections as the file has them now, after the (long) runs: a section another run
    # wrote meanwhile is kept
    old = DOC.read_text() if DOC.exists() else ""
    for key in BENCHMARKS:
        prev, prev_sum = block(old, key), block(old, f"summary {key}")
        if key in names or prev is None:
            continue  # measured now, or never measured
        sections[key] = marked(key, prev)
        summaries[key] = marked(f"summary {key}", prev_sum or f"- {key}: no summary yet (`benchmarks/run.py {key}` writes it).")
    out = [
        "# Benchmarks",
        "",
        "Command: `make bench` (`.venv/bin/python benchmarks/run.py [NAME ...]`), which rewrites this file "
        "(with names, only those sections). Times are best-of-N wall times; the machine may be shared, so "
        "compare ratios within one section. Every number below is written by the benchmark scripts.",
        "",
        "## Summary",
        "",
        *[summaries[k] for k in BENCHMARKS if k in summaries],
        *[sections[k] for k in BENCHMARKS if k in sections],
        # sections other scripts write (compare.py's "compare") stay as they are
        *[marked(k, block(old, k)) for k in re.findall(r"<!-- bench: ([\w ]+) -->", old)
          if k not in BENCHMARKS and not k.startswith("summary ")],
    ]
    DOC.write_text("\n".join(out))
    print(DOC.read_text())


if __name__ == "__main__":
    main(sys.argv[1:])
