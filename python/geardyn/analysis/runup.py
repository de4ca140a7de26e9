"""Run-up and run-down of a gear train with order maps (docs/analysis.md, "Run-up and run-down").

`runup(system, rpm=(start, end), duration=T)` integrates the train once with the speed of its
reference body prescribed by a profile (a speed-controlled drive: the reference body's angle is
`theta(t) = int_0^t w`, `w` rising or falling linearly from `start` to `end` r/min over `T` s),
with every mesh stiffness, transmission error, eccentric mass and fluctuating torque following the
actual angle (mesh phase `z theta(t)`, not `w_m t`) and the stiffness switches, no longer uniform
in time, located exactly (the core's `train::runup`). The trajectory is analysed by short-time
spectra:

- the window: Hann (periodic), `window` seconds long (default `1 / sqrt(c)`, `c` the sweep rate of
  the first mesh order in Hz/s, which balances the spectral resolution `1 / window` against the
  frequency the order moves within one window; at most a quarter of the run, at least 16 samples),
  consecutive windows overlapping by `overlap` (default 0.75); in each window the window-weighted
  mean of the channel is removed, so the mean load does not leak into the lowest bins;
- `order_map[speed_rpm, frequency]`: the amplitude spectrum `2 |sum w x e^(-2 pi i f t)| / sum w`
  of each window (the amplitude of a sinusoid at a bin's frequency, in the channel's unit), the FFT
  zero-padded to at least four times the window length, frequencies in Hz up to the Nyquist
  frequency, the speed the reference speed at the window's centre;
- `order_amplitude[speed_rpm, order]`: the same windowed coefficient taken on each order line
  itself: `2 |sum w x e^(-i k theta(t))| / sum w` with the order's own phase `k theta(t)` (`k` in
  cycles per revolution of the reference body), so a component that follows the order is read at
  its full amplitude, without the scalloping of the bins and without the smear of the frequency
  change within the window (order tracking with the prescribed angle). The orders: the harmonics
  1 ... `mesh_harmonics` of each mesh frequency and the shaft orders 1x, 2x of each body speed
  (the lines of `geardyn.campbell`). NaN where the order is above the Nyquist frequency or
  turns less than `MIN_CYCLES` (2) times within the window.

The natural frequencies marked beside the map are those of the train with the reference body's
rotation held (`held_modes`): under a prescribed speed the reference body does not take part in
the vibration, so the train's modes are those of `geardyn.modes` with the reference rotation's
row and column removed (at a beam node too: the shaft's block is solved with that rotation
held). A resonance is where an order line `k speed / 60` meets one of them.

The run starts from the static equilibrium (`geardyn.static_equilibrium`) with every body turning
rigidly at the start speed; the step of the inertial load at the start of the ramp and the
transmission error excite a start transient that decays with the train's damping.
"""

from __future__ import annotations

import json
import math
from typing import Any

import numpy as np

from .. import _core
from .. import _rules as R
from .._core import __version__
from ..errors import ParameterError
from ..model import compiled, facts
from .modes import SHAFT_ORDERS, Modes, excitations, modes
from ..params import ParamSet
from ..progress import check_enabled, timed
from .simulate import DEFAULT_MAX_OUTPUT_BYTES, OUTPUT_BYTES, RTOL, check_output_size, static_equilibrium
from ..system.system import System

#: The speed profiles: "linear" (constant acceleration).
PROFILES = ("linear",)
PROFILE = R.choice(*PROFILES)
#: Speeds (r/min) and durations (s) a run-up takes.
RPM = R.Rule("real", lo=0.0, hi=1e7, lo_open=False, hi_open=False)
DURATION = R.upto(1e6)
SAMPLES_PER_MESH = R.integer(4, 10_000)
OVERLAP = R.interval(0.0, 0.95, lo_open=False, hi_open=False)
WINDOW = R.Rule("real", lo=0.0)
MESH_HARMONICS = R.integer(1, 50)
MAX_STEPS = R.integer(1, 10**12)
#: Least samples in one window.
MIN_WINDOW_SAMPLES = 16
#: Zero padding of each window's FFT: at least this many times the window length.
PAD = 4
#: Least cycles of an order within one window for its amplitude to be read (else NaN).
MIN_CYCLES = 2.0


def _check_rpm(rpm: Any) -> tuple[float, float]:
    allowed = "a pair (start, end) of speeds in r/min, each >= 0 and at most 1e7, with start != end"
    if isinstance(rpm, (str, bytes)) or not hasattr(rpm, "__len__") or len(rpm) != 2:
        raise ParameterError(f"invalid argument 'rpm' = {R.show(rpm)}: allowed {allowed}")
    a, b = (RPM.check(name, v, "r/min") for name, v in (("rpm[0] (start)", rpm[0]), ("rpm[1] (end)", rpm[1])))
    if a == b:
        raise ParameterError(f"invalid argument 'rpm' = ({a:g}, {b:g}): start = end; allowed {allowed} "
                             "(a steady speed is geardyn.simulate or geardyn.sweep)")
    return a, b


def _check_system(model: Any) -> System:
    if isinstance(model, System):
        return model
    if isinstance(model, ParamSet):
        raise ParameterError(
            f"invalid argument 'model': the preset model '{model.model}' is not a gear train; a run-up takes a "
            "geardyn.System, e.g. geardyn.load_system('examples/zhou2015.toml') (the seed system as a train)")
    raise ParameterError(f"invalid argument 'model' = {R.show(model)}: allowed a gear train "
                         "(geardyn.System, e.g. geardyn.load_system(path))")


def held_modes(system: System) -> Modes:
    """The undamped modes of `system` with the rotation of its reference body held (the
    natural frequencies of a prescribed-speed run): `geardyn.modes(system)`'s linearization
    with the reference rotation's row and column removed. A reference at a beam shaft's node
    holds that node's rotation: the modes of the shaft's consistent mass and stiffness without
    it (`M_ff`, `K_ff`, the constraint the run integrates; docs/model.md, "Beam shafts")."""
    system = _check_system(system)
    full = modes(system)
    lin = compiled(system).linearization()
    ref = facts(system).drive_angle
    labels = list(lin["labels"])
    keep = [i for i, d in enumerate(labels) if d != ref]
    sub = np.ix_(keep, keep)
    elements = {k: np.asarray(v)[sub] for k, v in lin["elements"].items()}
    return Modes.from_matrices(np.asarray(lin["M"])[sub], np.asarray(lin["K"])[sub], [labels[i] for i in keep],
                               elements, element_bodies=full.element_bodies, reference=full.reference,
                               reference_rpm=full.reference_rpm, speed_ratios=full.speed_ratios,
                               mesh_orders=full.mesh_orders)


def orders_of(m: Modes, mesh_harmonics: int) -> list[tuple[str, float, str, int]]:
    """The order lines (name, order in cycles per revolution of the reference body, kind,
    harmonic): the harmonics 1 ... `mesh_harmonics` of each mesh line of `geardyn.campbell`,
    then its shaft orders (harmonic: the multiple of the body speed)."""
    out = []
    lines = excitations(m, SHAFT_ORDERS)
    for h in range(1, mesh_harmonics + 1):
        for e in lines:
            if e.kind == "mesh":
                out.append((e.name if h == 1 else f"{h}x {e.name}", h * e.order, "mesh", h))
    for k in SHAFT_ORDERS:
        out += [(e.name, e.order, "shaft order", k) for e in lines if e.kind != "mesh" and e.name.startswith(f"{k}x ")]
    return out


def default_window(orders_rpm_rate: float, duration: float, fs: float) -> float:
    """The default window (s): `1 / sqrt(c)` for a sweep rate `c` (Hz/s) of the first mesh
    order, at most a quarter of the run and at least `MIN_WINDOW_SAMPLES` samples at `fs`."""
    w = 1.0 / math.sqrt(orders_rpm_rate) if orders_rpm_rate > 0 else duration / 4
    return min(max(w, MIN_WINDOW_SAMPLES / fs), duration / 4)


def runup(model: System, rpm: Any, duration: float, profile: str = "linear", *, channel: str | None = None,
          samples_per_mesh: int = 16, window: float | None = None, overlap: float = 0.75, mesh_harmonics: int = 3,
          rtol: float = 1e-8, max_steps: int = 50_000_000, max_output_bytes: float = DEFAULT_MAX_OUTPUT_BYTES,
          progress: bool | None = None):
    """Runs the gear train `model` up (or down) from `rpm[0]` to `rpm[1]` r/min of its reference
    body in `duration` s along `profile` and returns an xarray Dataset (see the module
    documentation): the trajectory over `time` (every state and observable, the reference speed
    `reference_speed_rpm`), `order_map` (speed_rpm, frequency) and `order_amplitude`
    (speed_rpm, order) of `channel` (default the first mesh's force `mesh_force[0]`), the
    natural frequencies with the reference held `natural_frequency` (mode) and the resonance
    speeds `resonance_speed_rpm` (order, mode).

    samples_per_mesh : uniform outputs per period of the highest mesh frequency at the top speed
        (4 ... 10000; the map reaches `samples_per_mesh / 2` times that frequency).
    window, overlap : the short-time spectra's window length (s; default from the sweep rate) and
        the overlap of consecutive windows (0 ... 0.95).
    mesh_harmonics : mesh orders analysed (1x ... this many times each mesh frequency).
    rtol, max_steps : DOP853 relative tolerance and step limit.
    max_output_bytes : memory budget of the recorded trajectory (default 2 GiB); a longer run is
        refused with `OutputTooLarge` before it starts.
    progress : a progress bar on stderr over the run's time (`runup: 45%, run-up`): None
        (default) in a terminal or a Jupyter notebook only, True or False to decide.

    Ctrl-C stops the run with `geardyn.Interrupted`.
    """
    s = _check_system(model)
    start, end = _check_rpm(rpm)
    duration = DURATION.check("duration", duration, "s")
    profile = PROFILE.check("profile", profile)
    samples_per_mesh = SAMPLES_PER_MESH.check("samples_per_mesh", samples_per_mesh)
    overlap = OVERLAP.check("overlap", overlap)
    mesh_harmonics = MESH_HARMONICS.check("mesh_harmonics", mesh_harmonics)
    rtol = RTOL.check("rtol", rtol)
    max_steps = MAX_STEPS.check("max_steps", max_steps)
    budget = OUTPUT_BYTES.check("max_output_bytes", max_output_bytes)
    progress = check_enabled(progress)
    top = max(start, end)
    # the train at its top speed: the excitation time tau = theta / w_top, its periods the shortest
    s_top = s.replace({"speed.rpm": top}) if s.speed_rpm != top else s
    f = facts(s_top)
    names = tuple(n for n, _ in f.states) + tuple(n for n, _ in f.observables)
    if channel is None:
        channel = next((n for n, _ in f.observables if n.startswith("mesh_force[")), f.default_coordinate)
    if channel not in names:
        hint = R.closest(channel, names) if isinstance(channel, str) else None
        raise ParameterError(f"invalid argument 'channel' = {R.show(channel)}"
                             + (f" (did you mean '{hint}'?)" if hint else "") + f": allowed one of {', '.join(names)}")
    held = held_modes(s_top)
    mesh_orders = [o for o in held.mesh_orders if o > 0] or [1.0]
    f_top = max(mesh_orders) * top / 60.0
    fs = samples_per_mesh * f_top
    n = max(int(math.ceil(duration * fs)), 2 * MIN_WINDOW_SAMPLES)
    dim = len(f.states)
    nobs = len(f.observables)
    # the core's outputs (t, state, observables, the time asked for) and the Dataset's copies
    check_output_size(n + 2, 2 * (1 + dim + nobs) + 1, budget,
                      "a shorter duration, lower samples_per_mesh or a larger max_output_bytes",
                      what="the run-up")
    rate = abs(end - start) / 60.0 * min(mesh_orders) / duration
    if window is None:
        window = default_window(rate, duration, fs)
    else:
        window = WINDOW.check("window", window, "s")
        if not (MIN_WINDOW_SAMPLES / fs <= window <= duration):
            raise ParameterError(f"invalid argument 'window' = {window!r} (s): allowed a window from "
                                 f"{MIN_WINDOW_SAMPLES / fs:.4g} s ({MIN_WINDOW_SAMPLES} samples) to the run's "
                                 f"duration {duration:g} s")
    record = {**s_top.core_dict(), "runup": {"start_rpm": start, "end_rpm": end, "duration": duration,
                                             "profile": profile}}
    m = _core.Model("train", record)  # its errors name the description's keys (docs/systems.md)
    x0 = static_equilibrium(s_top)
    x0[dim // 2:] = 0.0  # every body turning rigidly at the start speed
    dt = duration / n
    te = dt * np.arange(1, n)
    stage = "run-up" if end > start else "run-down"
    with timed("runup", [(stage, duration)], progress) as bar, bar.counting() as counter:
        t, xs, stats = m.record_after_transient(x0, 0.0, 0.0, duration, method="dop853", rtol=rtol, t_eval=te,
                                                max_steps=max_steps, max_outputs=n + 4, progress=counter)
    obs = m.observe(np.ascontiguousarray(t), np.ascontiguousarray(xs))
    return _dataset(s, s_top, f, held, t, xs, obs, stats, channel, start, end, duration, profile, window, overlap,
                    mesh_harmonics, samples_per_mesh, fs, rtol)


def profile_angle_speed(start: float, end: float, duration: float, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The reference angle theta(t) (rad, 0 at t = 0) and speed (r/min) of the linear profile."""
    w0, w1 = start * math.pi / 30.0, end * math.pi / 30.0
    a = (w1 - w0) / duration
    t = np.asarray(t, dtype=float)
    tc = np.clip(t, 0.0, duration)
    theta = w0 * np.minimum(t, 0.0) + tc * (w0 + 0.5 * a * tc) + w1 * np.maximum(t - duration, 0.0)
    speed = w0 + a * tc
    return theta, speed * 30.0 / math.pi


def short_time_spectra(x: np.ndarray, t: np.ndarray, theta: np.ndarray, window_samples: int, hop: int,
                       orders: np.ndarray, fs: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(window start indices, frequencies in Hz, amplitude spectra (window, frequency), order
    amplitudes (window, order)) of the series `x` sampled uniformly at `fs` (see the module
    documentation: Hann, weighted mean removed, amplitude scaling 2 / sum w)."""
    from scipy.signal import get_window  # heavy: imported on first use

    w = get_window("hann", window_samples)
    sw = w.sum()
    nfft = 1 << int(math.ceil(math.log2(PAD * window_samples)))
    starts = np.arange(0, len(x) - window_samples + 1, hop)
    freqs = np.fft.rfftfreq(nfft, 1.0 / fs)
    spec = np.empty((len(starts), len(freqs)))
    amp = np.empty((len(starts), len(orders)))
    block = max(1, (1 << 22) // max(nfft, 1))
    idx = np.arange(window_samples)
    for b0 in range(0, len(starts), block):
        rows = starts[b0:b0 + block][:, None] + idx
        seg = x[rows]
        seg = seg - (seg @ w / sw)[:, None]
        spec[b0:b0 + block] = 2.0 * np.abs(np.fft.rfft(seg * w, nfft, axis=1)) / sw
        phase = theta[rows][:, :, None] * orders[None, None, :]
        amp[b0:b0 + block] = 2.0 * np.abs(np.einsum("wn,n,wno->wo", seg, w, np.exp(-1j * phase))) / sw
    return starts, freqs, spec, amp


def _dataset(s, s_top, f, held, t, xs, obs, stats, channel, start, end, duration, profile, window, overlap,
             mesh_harmonics, samples_per_mesh, fs, rtol):
    import xarray as xr  # heavy: imported on first use

    theta, speed_t = profile_angle_speed(start, end, duration, t)
    state_names = [n for n, _ in f.states]
    obs_names = [n for n, _ in f.observables]
    unit = dict(f.states + f.observables)
    col = {n: xs[:, i] for i, n in enumerate(state_names)}
    col.update({n: obs[:, i] for i, n in enumerate(obs_names)})
    # the uniform samples (the first output is the start state at t = 0)
    x = np.ascontiguousarray(col[channel])
    fs_actual = (len(t) - 1) / (t[-1] - t[0])
    L = max(MIN_WINDOW_SAMPLES, int(round(window * fs_actual)))
    L = min(L, len(t))
    hop = max(1, int(round(L * (1.0 - overlap))))
    lines = orders_of(held, mesh_harmonics)
    order_values = np.array([o for _, o, _, _ in lines])
    starts, freqs, spec, amp = short_time_spectra(x, t, theta, L, hop, order_values, fs_actual)
    tc = t[starts] + 0.5 * (L - 1) / fs_actual
    _, speed_c = profile_angle_speed(start, end, duration, tc)
    # an order above the Nyquist frequency at a window's speed is not resolved, nor one that
    # turns less than MIN_CYCLES times in a window (a slow trend, not the order, would be read)
    f_order = order_values[None, :] * speed_c[:, None] / 60.0
    amp[(f_order > 0.5 * fs_actual) | (f_order * L / fs_actual < MIN_CYCLES)] = np.nan
    fn = np.asarray(held.frequencies_hz, dtype=float)
    res = 60.0 * fn[None, :] / order_values[:, None]
    cu = unit[channel]
    data = {}
    for n in state_names:
        data[n] = ("time", col[n], {"units": unit[n], "long_name": _state_long_name(n)})
    for n in obs_names:
        data[n] = ("time", col[n], {"units": unit[n], "long_name": _observable_long_name(n)})
    data["reference_speed_rpm"] = ("time", speed_t, {"units": "r/min", "long_name": f"prescribed speed of the reference body '{held.reference}'"})
    data["reference_angle"] = ("time", theta, {"units": "rad", "long_name": "prescribed rotation of the reference body since t = 0"})
    data["order_map"] = (("speed_rpm", "frequency"), spec,
                         {"units": cu, "long_name": f"short-time amplitude spectrum of {channel} (Hann window)"})
    data["order_amplitude"] = (("speed_rpm", "order"), amp,
                               {"units": cu, "long_name": f"amplitude of {channel} along each order"})
    data["natural_frequency"] = ("mode", fn, {"units": "Hz", "long_name": "natural frequency with the reference body's rotation held"})
    data["resonance_speed_rpm"] = (("order", "mode"), res,
                                   {"units": "r/min", "long_name": "reference speed where the order meets the natural frequency"})
    coords = {
        "time": ("time", t, {"units": "s", "long_name": "time"}),
        "speed_rpm": ("speed_rpm", speed_c, {"units": "r/min", "long_name": f"speed of the reference body '{held.reference}' at the window centre"}),
        "window_time": ("speed_rpm", tc, {"units": "s", "long_name": "time of the window centre"}),
        "frequency": ("frequency", freqs, {"units": "Hz", "long_name": "frequency"}),
        "order": ("order", np.arange(len(lines)), {"units": "1", "long_name": "order line index"}),
        "order_name": ("order", np.array([nm for nm, _, _, _ in lines]), {"units": "1", "long_name": "order line"}),
        "order_value": ("order", order_values, {"units": "1", "long_name": "order: cycles per revolution of the reference body"}),
        "order_kind": ("order", np.array([k for _, _, k, _ in lines]), {"units": "1", "long_name": "kind of order line (mesh or shaft order)"}),
        "order_harmonic": ("order", np.array([h for _, _, _, h in lines]),
                           {"units": "1", "long_name": "harmonic of the mesh frequency (mesh lines) or multiple of the body speed (shaft orders)"}),
        "mode": ("mode", np.arange(len(fn)), {"units": "1", "long_name": "mode index (ascending frequency)"}),
    }
    spec_attrs = {"profile": profile, "start_rpm": start, "end_rpm": end, "duration_s": duration, "channel": channel,
                  "window": "hann", "window_s": L / fs_actual, "window_samples": int(L), "overlap": 1.0 - hop / L,
                  "nfft": int(2 * (len(freqs) - 1)), "sampling_rate_hz": fs_actual,
                  "frequency_resolution_hz": fs_actual / L, "samples_per_mesh": samples_per_mesh,
                  "mesh_harmonics": mesh_harmonics, "rtol": rtol, "reference": held.reference}
    ds = xr.Dataset(data, coords=coords)
    ds.attrs.update({
        "geardyn_version": __version__,
        "model": "train",
        "method": "dop853",
        "params_toml": s.to_toml(),
        "runup_json": json.dumps(spec_attrs),
        **{f"stats_{k}": int(v) for k, v in stats.items()},
    })
    return ds


_OBSERVABLE_WORDS = {"delta": "dynamic transmission error (mesh deflection)", "delta_dot": "rate of the mesh deflection",
                     "mesh_force": "mesh force", "stiffness": "mesh stiffness", "ste": "static transmission error"}


def _observable_long_name(name: str) -> str:
    q, _, label = name.partition("[")
    return f"{_OBSERVABLE_WORDS.get(q, q)} of mesh {label.rstrip(']')}"


def _state_long_name(name: str) -> str:
    body, _, q = name.rpartition(".")
    rate = q.startswith("d") and q[1:] in ("x", "y", "th", "radial", "tangential")
    coord = q[1:] if rate else q
    what = {"th": "rotation from the prescribed rigid rotation", "x": "displacement x", "y": "displacement y",
            "radial": "radial displacement", "tangential": "tangential displacement"}.get(coord, coord)
    return f"{'rate of ' if rate else ''}{what} of {body}"


def spec_of(ds) -> dict:
    """The run-up's settings stored in a run-up Dataset (its `runup_json` attribute)."""
    text = ds.attrs.get("runup_json")
    if not text:
        raise ParameterError("the dataset is not a geardyn run-up (no 'runup_json' attribute): make one with "
                             "geardyn runup --system F --rpm A:B --duration T --out R.nc")
    return json.loads(text)


__all__ = ["runup", "held_modes", "orders_of", "short_time_spectra", "profile_angle_speed", "spec_of", "PROFILES"]
