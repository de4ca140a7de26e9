"""The NREL 5 MW reference gearbox at rated speed and torque (docs/gearboxes.md): a dynamic run
with the force of every mesh, then a sweep of one mesh's transmission error amplitude with its
bifurcation diagram and the dynamic factor (peak / static mesh force) of every mesh.

    python examples/wind_gearbox_study.py --out wind_study            # 100 points (docs/benchmarks.md)
    python examples/wind_gearbox_study.py --out wind_ring --mesh ring --er-max 1e-4 --transient 2
    python examples/wind_gearbox_study.py --out wind_spur --system examples/nrel_5mw_spur_equivalent.toml

`--mesh hs` (default) sweeps the high-speed parallel mesh's `mesh.0.er`, `--mesh ring` the
stage-1 ring-planet meshes' `planetary.0.ring_planet.er` (each planet's phased by Parker & Lin's
mesh phase, docs/systems.md). That transmission error `er sin(w_m t + phi_m)` is the only
excitation: the preset's mesh stiffnesses are constant and no other mesh has a transmission
error, so the excitation period is the swept mesh's period (60 / (12.1 x 2312.5) s for the
high-speed mesh, 60 / (12.1 x 56) s for stage 1), which the study sets as the Poincare period
(the preset's common period of all mesh frequencies is 38 rotor revolutions). Writes into --out
(a new folder, or an existing one with --overwrite): mesh_forces.png, bifurcation.png,
dynamic_factor.png, sweep.zarr, and prints the time each part took. `--system FILE` runs the
study on another description of the same gearbox (the same bodies and meshes), such as
examples/nrel_5mw_spur_equivalent.toml, the parallel stage as a spur-equivalent planar pair. The
default transient is the gearbox's own (`geardyn.sweep`'s: 14 decay times of its slowest damped
mode, wheel3's axial mode on its bearings' dampers, 36 s or 7.3 rotor revolutions): one
revolution would leave the lightly damped axial and tilting modes of the helical stage ringing,
and the points classed quasi-periodic.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import geardyn  # noqa: E402
from geardyn.model import compiled  # noqa: E402
from geardyn.plot.style import plain_ticks, scale  # noqa: E402
from geardyn.plot.sweep import bifurcation  # noqa: E402
from geardyn.sweep.spec import swept_dims  # noqa: E402

RATED_RPM = 12.1  # rotor, r/min (docs/gearboxes.md)
#: The sweepable meshes: key path of e_r, the mesh's cycles per rotor revolution (teeth times the
#: speed ratio: 95 (1 + 56/19)(1 + 93/18) for the high-speed mesh, 56 for stage 1 with its ring
#: held), the channel of the bifurcation diagram and its name in the figures.
MESHES = {
    "hs": ("mesh.0.er", 95 * (1 + 56 / 19) * (1 + 93 / 18), "mesh_force[0]", "high-speed (stage 3) mesh"),
    "ring": ("planetary.0.ring_planet.er", 56.0, "mesh_force[planetary[0].ring_planet[0]]", "stage-1 ring-planet"),
}


def gearbox(mesh: str, er: float = 0.0, system: Path | None = None) -> geardyn.System:
    """The preset (or the description in `system`) at rated speed with `er` on `mesh`, its
    Poincare period that mesh's period."""
    param, per_rev, _, _ = MESHES[mesh]
    s = geardyn.presets.nrel_5mw_gearbox() if system is None else geardyn.load_system(system)
    return s.replace({"poincare_period": 60.0 / (RATED_RPM * per_rev), param: er})


def mesh_forces_at_rest(s: geardyn.System) -> dict[str, float]:
    """The static mesh forces (N) of every mesh at rated torque: the static operating point
    with the transmission errors off (their fluctuation would enter the forces at t = 0)."""
    s = s.replace({param: 0.0 for param, _, _, _ in MESHES.values()})
    m = compiled(s)
    names = list(m.info()["observable_names"])
    x = geardyn.static_equilibrium(s)
    obs = m.observe(np.array([0.0]), np.asarray(x)[None, :])[0]
    return {n: float(obs[i]) for i, n in enumerate(names) if n.startswith("mesh_force[")}


def short(name: str) -> str:
    """`mesh_force[planetary[0].ring_planet[2]]` -> `stage 1 ring-planet 2`; `mesh_force[0]` -> `stage 3`."""
    inner = name[len("mesh_force["):-1]
    if inner.startswith("planetary["):
        stage = int(inner[len("planetary["):].split("]")[0]) + 1
        kind, k = inner.split(".")[1].split("[")
        return f"stage {stage} {kind.replace('_', '-')} {k.rstrip(']')}"
    return "stage 3 (parallel)"


def run_at_rated(out: Path, mesh: str, er: float, revolutions: float, system: Path | None = None) -> float:
    """A dynamic run at rated torque: the force of every mesh against time (figure)."""
    s = gearbox(mesh, er, system)
    t0 = time.perf_counter()
    r = geardyn.simulate(s, revolutions=revolutions)
    took = time.perf_counter() - t0
    names = [n for n in r.observable_names if n.startswith("mesh_force[")]
    static = mesh_forces_at_rest(s)
    fig, axes = plt.subplots(3, 1, figsize=(10.0, 8.5), sharex=True)
    groups = [("stage 1 (planetary)", "planetary[0]"), ("stage 2 (planetary)", "planetary[1]"), ("stage 3 (parallel)", "")]
    for ax, (title, key) in zip(axes, groups):
        for j, n in enumerate(names):
            if (key and key in n) or (not key and not n.startswith("mesh_force[planetary")):
                ax.plot(r.t, -r.mesh_force[:, j] / 1e3 if key else r.mesh_force[:, j] / 1e3, lw=0.7, label=short(n))
        ax.set_ylabel("mesh force (kN)")
        ax.set_title(title, fontsize=9)
        ax.ticklabel_format(axis="y", useOffset=False)
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
    axes[-1].set_xlabel("time (s)")
    fig.suptitle(f"NREL 5 MW gearbox at rated torque, {RATED_RPM} r/min; {MESHES[mesh][3]} e_r = {er * 1e6:g} um\n"
                 "(the planetary meshes' forces with the sign that makes the loaded side positive; "
                 "equally loaded planets' curves coincide)", fontsize=9)
    fig.tight_layout()
    fig.savefig(out / "mesh_forces.png", dpi=120)
    plt.close(fig)
    print(f"dynamic run: {revolutions:g} rotor revolutions ({r.t[-1]:.2f} s simulated) in {took:.1f} s; "
          "static mesh forces (kN): " + ", ".join(f"{short(n)} {static[n] / 1e3:.0f}" for n in names))
    return took


def sweep(out: Path, mesh: str, values: np.ndarray, transient: float | None, samples: int, workers: int,
          overwrite: bool, system: Path | None = None) -> float:
    """The sweep of `mesh`'s e_r: bifurcation diagram and dynamic factors (figures)."""
    param, _, watch, what = MESHES[mesh]
    s = gearbox(mesh, system=system)
    static = mesh_forces_at_rest(s)
    coords = list(static)
    t0 = time.perf_counter()
    ds = geardyn.sweep(s, param, values, transient_revolutions=transient, samples=samples, coords=coords,
                       spectrum=False, workers=workers, store=out / "sweep.zarr", overwrite=overwrite, progress=True)
    took = time.perf_counter() - t0
    errors = [e for e in ds["error"].values if e]
    if errors:
        print(f"{len(errors)} points failed, e.g.: {errors[0]}", file=sys.stderr)
    ax = bifurcation(ds, watch)
    mark_settling(ax, ds, param, watch)
    ax.figure.savefig(out / "bifurcation.png", dpi=120, bbox_inches="tight")
    plt.close(ax.figure)
    er_um = np.asarray(values) * 1e6
    fig, axes = plt.subplots(3, 1, figsize=(10.0, 8.5), sharex=True)
    for ax, key in zip(axes, ("planetary[0]", "planetary[1]", "")):
        for n in coords:
            if (key and key in n) or (not key and not n.startswith("mesh_force[planetary")):
                c = coords.index(n)
                peak = np.maximum(np.abs(ds["maximum"].values[:, c]), np.abs(ds["minimum"].values[:, c]))
                ax.plot(er_um, peak / abs(static[n]), lw=1.0, marker=".", ms=3, label=short(n))
        ax.set_ylabel("dynamic factor\npeak / static force (1)")
        ax.axhline(1.0, color="0.6", lw=0.6, ls=":")
        plain_ticks(ax, "y")  # plain values, no "+1" offset (the stage-1 factors differ from 1 by 2e-4)
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
    axes[-1].set_xlabel(f"{what} transmission error amplitude e_r (um)")
    fig.suptitle(f"NREL 5 MW gearbox at rated torque and speed ({RATED_RPM} r/min): dynamic factor of every mesh\n"
                 "(equally loaded planets' curves coincide)", fontsize=9)
    fig.tight_layout()
    fig.savefig(out / "dynamic_factor.png", dpi=120)
    plt.close(fig)
    steps = int(np.sum(ds["steps"].values[ds["steps"].values > 0]))
    told = "the gearbox's own transient (14 decay times of its slowest mode)" if transient is None else \
        f"{transient:g} rotor revolutions of transient"
    print(f"sweep: {len(values)} points of {param} from {values[0]:g} to {values[-1]:g} m, {told} and {samples} periods of that mesh each, {workers} workers: {took:.1f} s "
          f"({took / len(values):.2f} s per point, {steps} steps; load average {os.getloadavg()[0]:.1f})")
    print(classes(ds, param))
    return took


def classes(ds, param: str) -> str:
    """The classes of the sweep's points in words, the settling ones (docs/analysis.md,
    "Classification": settled within the run, or not settled) listed with their decay and the
    further transient they need."""
    motion, period = ds["motion"].values, ds["period"].values
    decay, need = ds["settling_decay"].values, ds["settling_periods"].values
    names = {0: "periodic", 1: "quasi-periodic", 2: "chaotic", 3: "not settled", -1: "failed"}
    counts = ", ".join(f"{np.sum(motion == c)} {n}" for c, n in names.items() if np.any(motion == c))
    lines = [f"classes: {counts}; {np.sum(np.isfinite(need))} of them settling onto their orbit "
             f"({np.sum(need == 0)} settled within the sampled periods)"]
    for i in np.flatnonzero(np.isfinite(need)):
        d = "" if not np.isfinite(decay[i]) else f", decay {decay[i]:.4g} per period"
        state = ("settled within the sampled periods" if need[i] == 0 else
                 f"not settled; the transient is {need[i]:.0f} periods too short")
        lines.append(f"  e_r = {ds[swept_dims(ds)[0]].values[i] * 1e6:7.2f} um: period-{period[i]}, {state}{d}")
    return "\n".join(lines)


def mark_settling(ax, ds, param: str, watch: str) -> None:
    """Rings the section points of the points still settling (not within the tolerance by the
    end of the run) on the bifurcation diagram, and names them in its legend."""
    need = ds["settling_periods"].values
    sel = np.isfinite(need) & (need > 0)
    if not np.any(sel):
        return
    kx, ky = scale(ds, param)[0], scale(ds, watch)[0]  # the diagram's display units
    pts = ds["poincare"].sel(coord=watch).values[sel]
    xs = np.repeat(ds[swept_dims(ds)[0]].values[sel], pts.shape[1])  # the key path's dimension (mesh_0_er)
    ax.plot(kx * xs, ky * pts.ravel(), ls="none", marker="o", mfc="none", mec="k", ms=5, mew=0.6,
            label="not settled (ringed)")
    handles, labels = ax.get_legend_handles_labels()
    old = ax.get_legend()
    old_handles, old_labels = old.legend_handles, [t.get_text() for t in old.get_texts()]
    ax.legend(old_handles + handles[-1:], old_labels + labels[-1:], markerscale=1.5, fontsize=8, loc="upper left",
              bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, title="motion")


def main(argv: list[str] | None = None) -> int:
    a = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    a.add_argument("--out", required=True, help="output folder (new, or existing with --overwrite)")
    a.add_argument("--mesh", choices=list(MESHES), default="hs", help="the mesh whose e_r is swept (default hs)")
    a.add_argument("--points", type=int, default=100, help="sweep points (default 100)")
    a.add_argument("--er-max", type=float, default=4e-4, help="largest e_r of the sweep, m (default 4e-4)")
    a.add_argument("--transient", type=float, default=None, help="rotor revolutions discarded per point (default: "
                   "the gearbox's own, 14 decay times of its slowest damped mode)")
    a.add_argument("--samples", type=int, default=40, help="Poincare points per value (default 40)")
    a.add_argument("--run-revolutions", type=float, default=0.05, help="rotor revolutions of the dynamic run")
    a.add_argument("--run-er", type=float, default=1e-5, help="e_r of the dynamic run, m (default 1e-5)")
    a.add_argument("--workers", type=int, default=min(2, os.cpu_count() or 1), help="sweep threads (default 2)")
    a.add_argument("--overwrite", action="store_true", help="replace the outputs in an existing --out")
    a.add_argument("--system", type=Path, default=None,
                   help="a description of this gearbox to study instead of the preset (TOML)")
    args = a.parse_args(argv)
    out = Path(args.out)
    if out.exists() and not args.overwrite:
        print(f"error: {out} exists: give a new folder or --overwrite", file=sys.stderr)
        return 2
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    run_at_rated(out, args.mesh, args.run_er, args.run_revolutions, args.system)
    sweep(out, args.mesh, np.linspace(0.0, args.er_max, args.points), args.transient, args.samples, args.workers,
          args.overwrite, args.system)
    print(f"total {time.perf_counter() - t0:.1f} s; figures in {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
