"""The paper's figure layouts, drawn from the stored data."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..atomic import save_figure  # noqa: E402
from ..sweep_figures import bifurcation, waterfall  # noqa: E402


def fig_sweep(ds, title: str, path: Path) -> Path:
    """3-D waterfall spectrum (a) beside the bifurcation diagram (b), as Figs. 5, 7-9, 11, 12."""
    fig = plt.figure(figsize=(13, 5))
    ax1 = fig.add_subplot(1, 2, 1, projection="3d")
    waterfall(ds, "y1", ax=ax1)
    ax1.set_title("(a) 3-D frequency spectrum of y1")
    ax2 = fig.add_subplot(1, 2, 2)
    bifurcation(ds, "y1", ax=ax2)
    ax2.set_title("(b) bifurcation diagram")
    fig.suptitle(title)
    fig.tight_layout()
    save_figure(fig, path, dpi=100)
    plt.close(fig)
    return path


def fig_compare(ds, title: str, path: Path, mesh_periods: float = 6.0) -> Path:
    """Fig. 4: dynamic transmission error of the 2-DOF (blue) and 8-DOF (red) models."""
    t = ds["time"].values
    f_m = 20 * float(ds.attrs["speed_rpm"]) / 60.0
    sel = t <= t[0] + mesh_periods / f_m
    fig, axs = plt.subplots(1, 2, figsize=(12, 4))
    axs[0].plot(t[sel], ds["delta_2dof"].values[sel], color="tab:blue", lw=1, label="2-DOF (Eq. 8)")
    axs[0].plot(t[sel], ds["delta_8dof"].values[sel], color="tab:red", lw=1, label="8-DOF")
    axs[0].set_xlabel("t (s)")
    axs[0].set_ylabel("dynamic transmission error delta (m)")
    axs[0].legend(fontsize=8)
    axs[0].set_title("(a) waveforms")
    for name, color in (("delta_2dof", "tab:blue"), ("delta_8dof", "tab:red")):
        x = ds[name].values
        x = x[: len(x) - 1] - np.mean(x[: len(x) - 1])
        dt = t[1] - t[0]
        amp = 2 * np.abs(np.fft.rfft(x)) / len(x)
        f = np.fft.rfftfreq(len(x), dt)
        keep = f <= 4 * f_m
        axs[1].semilogy(f[keep], amp[keep] + 1e-16, color=color, lw=0.8, label=name.split("_")[1])
    axs[1].set_xlabel("frequency (Hz)")
    axs[1].set_ylabel("amplitude (m)")
    axs[1].legend(fontsize=8)
    axs[1].set_title("(b) spectra")
    for ax in axs:
        ax.grid(alpha=0.3)
    fig.suptitle(title)
    fig.tight_layout()
    save_figure(fig, path, dpi=100)
    plt.close(fig)
    return path


def fig_sensitivity(sens: dict, path: Path) -> Path:
    """Onset of chaos (smallest chaotic e_r) over the (eps, kd_ks) grid."""
    rows = sens["rows"]
    eps = sorted({r["eps"] for r in rows})
    kd = sorted({r["kd_ks"] for r in rows})
    grid = np.full((len(eps), len(kd)), np.nan)
    for r in rows:
        if r["onset_er"] is not None:
            grid[eps.index(r["eps"]), kd.index(r["kd_ks"])] = r["onset_er"]
    fig, ax = plt.subplots(figsize=(6, 4.5))
    im = ax.imshow(grid * 1e5, origin="lower", cmap="magma_r", aspect="auto",
                   extent=(-0.5, len(kd) - 0.5, -0.5, len(eps) - 0.5))
    ax.set_xticks(range(len(kd)), [f"{v:g}" for v in kd])
    ax.set_yticks(range(len(eps)), [f"{v:g}" for v in eps])
    for i in range(len(eps)):
        for j in range(len(kd)):
            txt = "none" if np.isnan(grid[i, j]) else f"{grid[i, j]:.2f}"
            ax.text(j, i, txt, ha="center", va="center", fontsize=8, color="tab:blue")
    ax.set_xlabel("k_d / k_s")
    ax.set_ylabel("contact ratio eps")
    fig.colorbar(im, ax=ax, label="onset of chaos, e_r (1e-5 m)")
    ax.set_title("Fig. 5 sweep: onset of chaos vs the undetermined stiffness shape")
    fig.tight_layout()
    save_figure(fig, path, dpi=100)
    plt.close(fig)
    return path
