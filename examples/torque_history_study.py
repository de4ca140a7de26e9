"""The NREL 5 MW gearbox driven by a measured rotor-torque history (docs/gearboxes.md): the
gearbox of examples/nrel_5mw_gearbox.toml with its rotor torque replaced by the series of
examples/rotor_torque.csv (a synthetic turbulent history at the rated point, made by
examples/make_rotor_torque.py), the force history of every mesh, and their load spectra counted
by rainflow (ASTM E1049-85, the `rainflow` package).

    python examples/torque_history_study.py --out torque_study                  # the whole 600 s
    python examples/torque_history_study.py --out torque_study --duration 60 --overwrite

The generator's mean torque is the series' mean over the ratio 96.354 (the static balance: the
mean torques balance through the meshes). About it the generator follows a speed law that keeps
the turbine near its rated speed, as a turbine's controller does (the NREL controller itself is
not modelled; driven by torques alone the rotor of this history would wander by -49 % to +72 %
of its speed): T = -c (w - w_0) - k (phi - phi_0) on the generator's deviation from its nominal
rotation, a proportional-integral law with c = J_g / tau (tau = 5 s) and k = J_g (2 pi 0.02 Hz)^2,
J_g = 6785 kg m^2 the train's inertia referred to the generator. In the system it is a torsional
spring-damper [[shaft]] from the generator to a flywheel 'grid' (J = 1e9 kg m^2, turning at the
generator's rated speed) that carries the generator's mean torque. Its integral part acts far
below the drivetrain's first torsional mode (1.96 Hz); its damping acts on that mode too. The run starts where the series crosses its mean upward (the static state at the mean
torque is then near the state of the moment) and discards --transient seconds.

Writes into --out (a new folder, or an existing one with --overwrite): mesh_forces.png (the rotor
torque and the mesh-force histories), load_spectra.png (range against cumulative cycles of each
mesh kind), load_spectra.csv (the rainflow counts: mesh, force range in N, cycles) and prints the
time each part took.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
import warnings
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import rainflow  # noqa: E402

import geardyn  # noqa: E402
from geardyn.analysis.drift import DriftWarning  # noqa: E402
from geardyn.model import compiled  # noqa: E402
from geardyn.system.series import mean_torque, samples  # noqa: E402

HERE = Path(__file__).resolve().parent
SYSTEM = HERE / "nrel_5mw_gearbox.toml"
SERIES = HERE / "rotor_torque.csv"
#: The speed ratio rotor to generator from the teeth (examples/nrel_5mw_gearbox.toml).
RATIO = (1 + 56 / 19) * (1 + 93 / 18) * (95 / 24)
#: The meshes shown: one planet of each stage's two meshes (the planets share the load
#: equally, no planet errors) and the parallel stage's mesh.
MESHES = {
    "mesh_force[planetary[0].sun_planet[0]]": "stage 1 sun-planet",
    "mesh_force[planetary[0].ring_planet[0]]": "stage 1 ring-planet",
    "mesh_force[planetary[1].sun_planet[0]]": "stage 2 sun-planet",
    "mesh_force[planetary[1].ring_planet[0]]": "stage 2 ring-planet",
    "mesh_force[0]": "stage 3 (parallel)",
}
#: The speed law (see the module docstring).
TAU = 5.0  # s
F_INTEGRAL = 0.02  # Hz
#: The flywheel that holds the rated generator speed (kg m^2): 1e9 at the generator's 1166 r/min
#: is 9.3e12 kg m^2 at the rotor, 1.5e5 times the train's 6.3e7.
GRID_INERTIA = 1e9


def gearbox(series: Path = SERIES, interpolation: str = "linear") -> geardyn.System:
    """The NREL gearbox with its rotor torque the series, the generator's mean torque balancing
    its mean, and the generator's speed law."""
    base = geardyn.load_system(SYSTEM)
    s = base.replace({"torque.0.series": str(series), "torque.0.mean": 0.0, "torque.0.interpolation": interpolation})
    d = s.to_dict()
    j_g = _inertia_at_generator(base)
    d["body"].append({"name": "grid", "kind": "rotor", "J": GRID_INERTIA})
    d["shaft"].append({"body_a": "generator", "body_b": "grid", "kt": j_g * (2 * math.pi * F_INTEGRAL) ** 2,
                       "ct": j_g / TAU})
    assert d["torque"][1]["body"] == "generator"
    d["torque"][1].update(body="grid", of="grid", mean=-mean_torque(s, 0) / RATIO)
    return geardyn.System.from_dict(d)


def _inertia_at_generator(s: geardyn.System) -> float:
    """The inertia of the train's rigid rotation referred to the generator, v^T M v / v_gen^2,
    v the rigid rotation (1 at the reference body, the rotor) from the core's neutral projection."""
    m = compiled(s)
    lin = m.linearization()
    labels = list(lin["labels"])
    n = len(labels)
    ref = labels.index("rotor.th")
    v = -np.asarray(m.neutral_projection())[:n, ref]
    v[ref] += 1.0
    return float(v @ np.asarray(lin["M"]) @ v) / v[labels.index("generator.th")] ** 2


def start_time(t: np.ndarray, v: np.ndarray) -> float:
    """The first sample where the series crosses its mean upward."""
    m = v.mean()
    i = int(np.flatnonzero((v[:-1] < m) & (v[1:] >= m))[0])
    return float(t[i + 1])


def run(s: geardyn.System, t0: float, duration: float, transient: float, rate: float):
    """The trajectory from t0, sampled at `rate` Hz over [t0 + transient, t0 + transient + duration],
    and the mask of its recorded samples (the start state comes first)."""
    t_rec = t0 + transient
    te = t_rec + np.arange(1, int(round(duration * rate)) + 1) / rate
    with warnings.catch_warnings():
        # the rotor's speed follows the turbulent torque about its rated value (the speed law holds
        # the mean, not each second): no drift of the model's nominal kinematics to report here
        warnings.simplefilter("ignore", DriftWarning)
        tr = geardyn.simulate(s, t0=t0, t_end=float(te[-1]), t_eval=te, rtol=1e-8)
    return tr, tr.t >= t_rec  # the start state is output too


def load_spectrum(force: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Rainflow cycles of a force history (ASTM E1049-85): ranges (N) in decreasing order and
    the cumulative count of cycles of at least that range (half cycles count 0.5)."""
    cycles = np.array(rainflow.count_cycles(force), dtype=float).reshape(-1, 2)
    order = np.argsort(cycles[:, 0])[::-1]
    return cycles[order, 0], np.cumsum(cycles[order, 1])


def plot_histories(path: Path, tr, rec: np.ndarray, series: tuple[np.ndarray, np.ndarray], names: list[str]) -> None:
    t = tr.t[rec]
    t_s, v_s = series
    keep = (t_s >= t[0]) & (t_s <= t[-1])
    fig, axes = plt.subplots(3, 1, figsize=(8, 8), sharex=True, constrained_layout=True)
    axes[0].plot(t_s[keep], v_s[keep] / 1e6, "k-", lw=0.8)
    axes[0].set_ylabel("rotor torque (MN m)")
    axes[0].set_title("NREL 5 MW gearbox under a turbulent rotor torque (Kaimal, I = 6 %, rated point)")
    for name in names:
        ax = axes[1] if name.startswith("mesh_force[planetary") else axes[2]
        dashed = "ring" in name  # a stage's sun-planet and ring-planet forces nearly coincide
        ax.plot(t, np.abs(tr[name][rec]) / 1e3, "--" if dashed else "-", lw=0.8, label=MESHES[name])
    axes[1].set_ylabel("mesh force of one planet (kN)")
    axes[1].legend(fontsize=8, ncol=2)
    axes[2].set_ylabel("mesh force (kN)")
    axes[2].legend(fontsize=8)
    axes[2].set_xlabel("time (s)")
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_spectra(path: Path, spectra: dict[str, tuple[np.ndarray, np.ndarray, float]], span: float) -> None:
    fig, (a, b) = plt.subplots(1, 2, figsize=(10, 4.4), constrained_layout=True)
    for name, (ranges, cum, mean) in spectra.items():
        style = "--" if "ring" in name else "-"
        a.step(cum, ranges / 1e3, style, where="post", lw=1, label=MESHES[name])
        b.step(cum, 100 * ranges / mean, style, where="post", lw=1, label=MESHES[name])
    for ax in (a, b):
        ax.set_xscale("log")
        ax.set_xlabel(f"cycles of at least the range in {span:g} s (rainflow, ASTM E1049)")
        ax.grid(True, which="both", lw=0.3)
    a.set_ylabel("mesh force range (kN)")
    b.set_ylabel("mesh force range / mean mesh force (%)")
    a.set_title("Load spectra of the meshes")
    b.set_title("relative to each mesh's mean force")
    b.legend(fontsize=8)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--out", type=Path, required=True, help="output folder")
    ap.add_argument("--overwrite", action="store_true", help="write into an existing folder")
    ap.add_argument("--series", type=Path, default=SERIES, help="the rotor-torque history (default examples/rotor_torque.csv)")
    ap.add_argument("--interpolation", choices=("linear", "cubic"), default="linear")
    ap.add_argument("--duration", type=float, default=None, help="recorded seconds (default: to the series' end)")
    ap.add_argument("--transient", type=float, default=5.0, help="seconds discarded first (default 5)")
    ap.add_argument("--rate", type=float, default=100.0, help="output samples per second (default 100)")
    a = ap.parse_args(argv)
    if a.out.exists() and not a.overwrite:
        print(f"--out {a.out} exists: give a new folder or --overwrite", file=sys.stderr)
        return 2
    a.out.mkdir(parents=True, exist_ok=True)
    t_start = time.perf_counter()
    s = gearbox(a.series, a.interpolation)
    ts, vs = samples("torque[0]", s.to_dict()["torque"][0])
    t0 = start_time(ts, vs)
    duration = a.duration if a.duration is not None else float(ts[-1]) - t0 - a.transient
    print(f"series {a.series.name}: {ts.size} samples, {ts[0]:g} to {ts[-1]:g} s, mean {mean_torque(s, 0):.6g} N m; "
          f"the generator's mean {s.value('torque.1.mean'):.6g} N m; run from {t0:g} s, {a.transient:g} s transient, "
          f"{duration:g} s recorded")
    tr, rec = run(s, t0, duration, a.transient, a.rate)
    t_run = time.perf_counter() - t_start
    print(f"run: {t_run:.1f} s ({tr.stats['steps']} steps), rotor speed {tr.mean_speed_rpm:.4g} r/min on average")
    names = list(MESHES)
    plot_histories(a.out / "mesh_forces.png", tr, rec, (ts, vs), names)
    spectra = {}
    rows = ["mesh,range_N,cycles"]
    for name in names:
        force = np.asarray(tr[name], dtype=float)[rec]
        ranges, cum = load_spectrum(force)
        spectra[name] = (ranges, cum, float(np.mean(np.abs(force))))
        cycles = np.diff(np.concatenate([[0.0], cum]))
        rows += [f"{MESHES[name]},{r:.6g},{c:g}" for r, c in zip(ranges, cycles)]
        print(f"{MESHES[name]:>20}: mean {np.mean(np.abs(force)) / 1e3:9.1f} kN, {cum[-1]:7.1f} cycles, "
              f"largest range {ranges[0] / 1e3:8.1f} kN ({100 * ranges[0] / np.mean(np.abs(force)):.1f} %)")
    plot_spectra(a.out / "load_spectra.png", spectra, duration)
    (a.out / "load_spectra.csv").write_text("\n".join(rows) + "\n")
    print(f"figures and counts: {a.out} ({time.perf_counter() - t_start:.1f} s in all)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
