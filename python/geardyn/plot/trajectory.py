"""Matplotlib figures of trajectories.

Displacements are shown in um, velocities in m/s, angles in rad; the
dimensionless SDOF model says "dimensionless" on its axes."""

from __future__ import annotations

from pathlib import Path

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from matplotlib.collections import LineCollection  # noqa: E402

from ..atomic import check_files_in, make_folder, save_figure  # noqa: E402
from ..errors import ParameterError  # noqa: E402
from ..analysis import portrait as PT  # noqa: E402
from ..analysis.analyze import default_coord, velocity_of  # noqa: E402
from ..analysis.trajectory import Trajectory  # noqa: E402
from . import style as S  # noqa: E402


def _velocity(traj: Trajectory, coord: str) -> str | None:
    """The recorded velocity paired with `coord`, or None (the portrait then shows the rate of `coord`)."""
    v = velocity_of(traj.params, coord)
    return v if v != coord and v in traj.names else None


def _coord(traj: Trajectory, coord: str | None) -> str:
    return default_coord(traj.params) if coord is None else coord


def waveform(traj: Trajectory, coord: str | None = None, ax=None):
    """Time waveform of one coordinate (default: the model's default coordinate)."""
    coord = _coord(traj, coord)
    ax = ax or plt.figure(figsize=(7, 3)).gca()
    p = traj.params
    k, _ = S.scale(p, coord)
    ax.plot(traj.t, k * np.asarray(traj[coord]), lw=0.7)
    ax.set_xlabel(S.time_label(p))
    ax.set_ylabel(S.label(p, coord))
    ax.set_title(f"Time waveform of {S.symbol(coord)}")
    S.plain_ticks(ax, "y")
    ax.grid(alpha=0.3)
    return ax


def phase_portrait(traj: Trajectory, coord: str | None = None, ax=None):
    """Phase portrait (coordinate vs. its velocity), coloured by time so the
    structure of a long record stays visible (default: the model's default coordinate).
    A channel without a velocity of its own (a train's mesh force) is drawn against its
    time derivative along the flow (`geardyn.analysis.portrait.rate`)."""
    coord = _coord(traj, coord)
    ax = ax or plt.figure(figsize=(5.2, 4)).gca()
    p = traj.params
    vel = _velocity(traj, coord)
    kx, _ = S.scale(p, coord)
    if vel is not None:
        kv, _ = S.scale(p, vel)
        v, v_label = np.asarray(traj[vel]), S.label(p, vel)
    else:
        kv, _ = S.rate_scale(p, coord)
        v, v_label = PT.rate(p, np.asarray(traj.t), np.asarray(traj.x), coord), S.rate_label(p, coord)
    draw_phase(ax, kx * np.asarray(traj[coord]), kv * v, np.asarray(traj.t), S.time_label(p))
    ax.set_xlabel(S.label(p, coord))
    ax.set_ylabel(v_label)
    ax.set_title(f"Phase portrait of {S.symbol(coord)}")
    S.plain_ticks(ax)
    ax.grid(alpha=0.3)
    return ax


#: Samples per drawn piece of a phase portrait, one colour each: a quarter of the fastest line's
#: period at `portrait.POINTS_PER_PERIOD` (64), so a piece does not overlap itself, while 120000
#: samples make 7500 paths instead of 120000 segments (the colour map has 256 colours anyway).
PHASE_PIECE = 16


def draw_phase(ax, x, v, t, t_label: str):
    """Thin lines coloured by time, with a colourbar: the curve in pieces of PHASE_PIECE
    segments, each coloured by its first sample's time (each piece shares its last
    sample with the next, so the curve is unbroken)."""
    x, v, t = np.asarray(x, float), np.asarray(v, float), np.asarray(t, float)
    if len(x) < 2:
        raise ParameterError(f"a phase portrait needs at least 2 samples, got {len(x)}")
    xy = np.column_stack([x, v])
    starts = np.arange(0, max(len(x) - 1, 1), PHASE_PIECE)
    pieces = [xy[a:a + PHASE_PIECE + 1] for a in starts]
    lc = LineCollection(pieces, array=t[starts], cmap="viridis", linewidths=0.3, alpha=0.5 if len(x) > 5000 else 0.8)
    if len(t) > 1 and t[-1] > t[0]:
        lc.set_clim(t[0], t[-1])
    ax.add_collection(lc)
    ax.autoscale_view()
    ax.figure.colorbar(lc, ax=ax, label=t_label, pad=0.02)
    return lc


def save_trajectory_figures(traj: Trajectory, out_dir: str | Path, coord: str | None = None, *,
                            overwrite: bool = False) -> list[Path]:
    """Writes waveform.png and phase_portrait.png into `out_dir` (created if only its last
    level is missing); an existing figure is replaced only with `overwrite=True`."""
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


__all__ = ["waveform", "phase_portrait", "draw_phase", "save_trajectory_figures", "PHASE_PIECE"]
