"""The facts a reader of a report needs to trust it: which run (quick or full,
with its sizes), which code (version and commit), when, and on what machine."""

from __future__ import annotations

import datetime
import os
import platform
import subprocess
from pathlib import Path

from .._core import __version__


def commit() -> str:
    """The git commit of the geardyn sources ("+ local changes" when the tree differs), or "unknown"."""
    src = Path(__file__).resolve().parents[3]
    try:
        head = subprocess.run(["git", "-C", str(src), "rev-parse", "--short=12", "HEAD"], capture_output=True, text=True,
                              timeout=10)
        if head.returncode != 0:
            return "unknown (not a git checkout)"
        dirty = subprocess.run(["git", "-C", str(src), "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True, timeout=10)
        return head.stdout.strip() + (" + local changes" if dirty.stdout.strip() else "")
    except (OSError, subprocess.SubprocessError):
        return "unknown (git not available)"


def machine() -> str:
    """CPU model, core count, OS and Python version."""
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{cpu}, {os.cpu_count()} cores, {platform.system()} {platform.release()}, Python {platform.python_version()}"


def run_info(mode: str, sizes, seconds: float, stored_before: list[str]) -> dict:
    label = {"quick": "QUICK run (coarse grids: geardyn reproduce --quick)",
             "full": "FULL run (the full grids: geardyn reproduce)"}.get(mode, "CUSTOM-size run")
    detail = (f"{sizes.er_values} values per e_r sweep, {sizes.tr_values} per T_r sweep, {sizes.transient:g} transient "
              f"revolutions, {sizes.samples} sampled periods per value, {sizes.point_samples} in the four-panel studies; "
              f"motion classes from Poincare periodicity{', Lyapunov exponents' if sizes.lyapunov else ''} and the 0-1 test")
    return {"mode": mode, "run": f"{label}: {detail}", "version": __version__, "commit": commit(),
            "date": datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC"), "machine": machine(),
            "seconds": seconds, "stored_before": list(stored_before)}
