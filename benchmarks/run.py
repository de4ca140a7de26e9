"""Runs every benchmark and writes docs/benchmarks.md.

Run: make bench   (or .venv/bin/python benchmarks/run.py)
Timings are best-of-N wall times on this machine; compare ratios within one run.
"""

from __future__ import annotations

import os
import platform
import subprocess
import sys
from datetime import date
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import bench_rk4  # noqa: E402


def machine() -> str:
    cpu = platform.processor() or ""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{cpu}, {os.cpu_count()} logical cores, {platform.system()} {platform.release()}, Python {platform.python_version()}"


def main() -> None:
    sections = [("RK4 cost per step", bench_rk4.report)]
    extra = [m for m in ("bench_work_precision", "bench_sweep") if (HERE / f"{m}.py").exists()]
    for name in extra:
        mod = __import__(name)
        sections.append((mod.TITLE, mod.report))
    rev = subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, cwd=HERE).stdout.strip()
    out = [
        "# Benchmarks",
        "",
        f"Machine: {machine()}. Commit {rev}, {date.today().isoformat()}.",
        "Command: `make bench` (`.venv/bin/python benchmarks/run.py`), which rewrites this file.",
        "Times are best-of-N wall times; this machine is shared, so compare ratios within one run.",
        "",
    ]
    for title, fn in sections:
        print(f"running: {title}", file=sys.stderr)
        out += [f"## {title}", "", fn(), ""]
    (HERE.parent / "docs" / "benchmarks.md").write_text("\n".join(out))
    print("\n".join(out))


if __name__ == "__main__":
    main()
