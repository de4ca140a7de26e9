"""Matplotlib figures of trajectories (headless: the Agg backend)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from .trajectory import Trajectory  # noqa: E402


def _label(traj: Trajectory, name: str) -> str:
    units = traj.to_xarray()[name].attrs.get("units", "") if name in traj.names else ""
    return f"{name} ({units})" if units else name


def waveform(traj: Trajectory, coord: str = "y1", ax=None):
    """Time waveform of one coordinate."""
    ax = ax or plt.figure(figsize=(7, 3)).gca()
    ax.plot(traj.t, traj[coord], lw=0.7)
    ax.set_xlabel("t (s)" if traj.params.model != "sdof" else "tau")
    ax.set_ylabel(_label(traj, coord))
    ax.set_title(f"Time waveform of {coord}")
    ax.grid(alpha=0.3)
    return ax


def phase_portrait(traj: Trajectory, coord: str = "y1", ax=None):
    """Phase portrait (coordinate vs. its velocity)."""
    ax = ax or plt.figure(figsize=(4.5, 4)).gca()
    vel = "d" + coord if ("d" + coord) in traj.names else coord + "_dot"
    ax.plot(traj[coord], traj[vel], lw=0.5)
    ax.set_xlabel(_label(traj, coord))
    ax.set_ylabel(_label(traj, vel))
    ax.set_title(f"Phase portrait of {coord}")
    ax.grid(alpha=0.3)
    return ax


def save_trajectory_figures(traj: Trajectory, out_dir: str | Path, coord: str = "y1", *,
                            overwrite: bool = False) -> list[Path]:
    """Writes waveform.png and phase_portrait.png into `out_dir` (created if only its last
    level is missing); an existing figure is replaced only with `overwrite=True`."""
    from .atomic import check_files_in, make_folder, save_figure

    out = make_folder(check_files_in(out_dir, {"waveform.png": "figure", "phase_portrait.png": "figure"}, overwrite,
                                     option="--plot"), option="--plot")
    paths = []
    for name, fn in (("waveform", waveform), ("phase_portrait", phase_portrait)):
        ax = fn(traj, coord)
        fig = ax.figure
        fig.tight_layout()
        path = out / f"{name}.png"
        save_figure(fig, path, dpi=120)
        plt.close(fig)
        paths.append(path)
    return paths


__all__ = ["waveform", "phase_portrait", "save_trajectory_figures"]
