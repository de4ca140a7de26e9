"""Defaults from the system's own time scales, and the cost of a run before it starts.

A gear train's default transient is not a count of revolutions of its reference body
(200 revolutions of a 15 r/min rotor are 800 s): it is `DECAY_TIMES` decay times of the
slowest damped mode of the linearization (`Model.linearization`: M, C, K at the mean mesh
stiffness with every mesh in contact, with the carrier-rotation terms where a stage has
them), the rigid-body rotation left out, at least `MIN_SECTION_PERIODS` section periods
and at most `MAX_SECTION_PERIODS` of them (a train without any damped mode never decays:
its transient is the least, and the settling test says whether the run settled). A transient of
`DECAY_TIMES` = 14 decay times leaves exp(-14) = 8e-7 of the initial deviation, below the
classification's tolerance (1e-4 of the attractor size) with a margin for modes excited
more strongly than the attractor. The built-in models of the seed paper keep the paper's
procedure (200 revolutions of gear 1).

The default section of a train is its common excitation period (`poincare_period` in the
model's facts). Where that period holds more than `MAX_COMMON_PERIODS` of the longest
excitation period (the NREL 5 MW gearbox: 188 s, 2128 stage-1 mesh periods), the
section is stroboscopic at the longest excitation period instead, and says why: the
sampled record then resolves every excitation line in a few seconds of simulated time,
and a response at several excitation frequencies shows as a closed curve of points
(the classification names the section as the likely cause). A `poincare_period` set in
the system file is always kept.

`estimate` integrates a short pilot stretch from the start state and scales its steps
and wall time to the run's simulated time, so that every long command can print its cost
(simulated time, steps, memory, wall time) before it starts.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from ..model import compiled, facts, model_info
from .simulate import _start_state, format_bytes
from ..system.system import System

#: Decay times of the slowest damped mode in the default transient (exp(-14) = 8e-7).
DECAY_TIMES = 14.0
#: Bounds of the default transient, in section periods.
MIN_SECTION_PERIODS = 20
MAX_SECTION_PERIODS = 20_000
#: The longest common excitation period used as the default section, in longest excitation periods.
MAX_COMMON_PERIODS = 64
#: Eigenvalues of the linearization below this fraction of the largest are the rigid-body rotation.
RIGID_FRACTION = 1e-7
#: The pilot run of `estimate`: at least this many section periods, and this share of the run at most.
PILOT_PERIODS = 2
#: Cost of a Lyapunov period against a plain one at rtol 1e-9 (wall time; measured over 50 periods on
#: the seed at e_r = 4.8e-5, the two-stage reducer and a 4-planet stage: tangent 2.7 to 4.0, two-trajectory
#: at rtol 1e-12 4.1 to 4.7).
LYAPUNOV_COST = {"tangent": 4.0, "two_trajectory": 5.0}


@dataclass(frozen=True)
class Section:
    """The section period of a run and why it was chosen."""

    period: float
    reason: str
    common: bool  # True if it is a common period of all excitations (a period of every forced motion)
    common_period: float  # the common period of the excitations (the section of `common` runs)


@dataclass(frozen=True)
class Transient:
    """A default transient (model time units, and in revolutions of the reference body) and why."""

    time: float
    revolutions: float
    reason: str
    decay_rate: float | None  # of the slowest damped mode (1/s); None for the seed's models
    mode_frequency: float | None  # its damped frequency (Hz)


def is_train(p) -> bool:
    return isinstance(p, System)


def section(p) -> Section:
    """The default section period of `p` (see the module documentation)."""
    f = facts(p)
    common = float(model_info(p)["excitation_period"])
    if not is_train(p) or p.value("poincare_period") is not None:
        why = ("the poincare_period of the system file" if is_train(p) else "the common period of the excitations")
        return Section(common, why, True, common)
    longest = max(f.excitation_periods) if f.excitation_periods else common
    if common <= MAX_COMMON_PERIODS * longest * (1 + 1e-9):
        return Section(common, "the common period of the excitations", True, common)
    return Section(
        longest,
        f"the longest excitation period (a mesh period, {1 / longest:.4g} Hz): the common period of the "
        f"excitations, {common:.4g} s, is {common / longest:.0f} of them (set poincare_period to choose)",
        False, common)


def section_period(p, section_kind: str = "excitation") -> float:
    """The section period of `p` for a section kind: "mesh" the mesh period, "excitation" the
    default section (`section`)."""
    if section_kind == "mesh":
        return float(model_info(p)["mesh_period"])
    return section(p).period


def sectioned(p):
    """`p` at its default section (`with_section(p, section(p))`)."""
    return with_section(p, section(p))


def with_section(p, sec: Section):
    """`p` sampled at the section `sec` (a train with `poincare_period` set where it differs)."""
    if not is_train(p) or sec.common:
        return p
    return p.replace({"poincare_period": sec.period})


#: Series samples per mesh period of `analyze`: at least this many, and at most MAX_SERIES_PER_MESH.
MIN_SERIES_PER_MESH = 32
MAX_SERIES_PER_MESH = 2048
#: Samples per period of the highest natural frequency (Nyquist at 1.25 times it).
SAMPLES_PER_TOP_PERIOD = 2.5


def highest_frequency(p) -> float | None:
    """The highest natural frequency (Hz) of a train's linearization (undamped, every mesh in
    contact at its mean stiffness); None where it has no linearization."""
    try:
        L = compiled(p).linearization()
    except (ValueError, AttributeError):
        return None
    M, K = (np.asarray(L[k], dtype=float) for k in ("M", "K"))
    if not len(M):
        return None
    w2 = np.linalg.eigvals(np.linalg.solve(M, K)).real
    return float(np.sqrt(max(float(np.max(w2)), 0.0)) / (2 * np.pi))


def series_per_mesh(p) -> int:
    """The default series samples per mesh period of `analyze`: MIN_SERIES_PER_MESH (the seed's
    models), or for a gear train enough that the series' Nyquist frequency lies above its highest
    natural frequency (SAMPLES_PER_TOP_PERIOD samples per period of it), so that ringing of its
    fast modes does not fold onto the mesh harmonics; at most MAX_SERIES_PER_MESH."""
    if not is_train(p):
        return MIN_SERIES_PER_MESH
    top = highest_frequency(p)
    if top is None:
        return MIN_SERIES_PER_MESH
    need = int(np.ceil(SAMPLES_PER_TOP_PERIOD * top * float(model_info(p)["mesh_period"])))
    return int(min(max(need, MIN_SERIES_PER_MESH), MAX_SERIES_PER_MESH))


def slowest_decay(p) -> tuple[float, float] | None:
    """(decay rate 1/s, damped frequency Hz) of the slowest-decaying non-rigid mode of a train's
    linearization, or None where it has none (every mode undamped, or no linearization)."""
    try:
        L = compiled(p).linearization()
    except (ValueError, AttributeError):
        return None
    M, K, C = (np.asarray(L[k], dtype=float) for k in ("M", "K", "C"))
    n = len(M)
    if n == 0:
        return None
    for k, sign in (("gyroscopic", 1.0), ("circulatory", 1.0)):
        if L.get(k) is not None and np.size(L[k]):
            if k == "gyroscopic":
                C = C + np.asarray(L[k], dtype=float)
            else:
                K = K + np.asarray(L[k], dtype=float)
    if L.get("centripetal") is not None and np.size(L["centripetal"]):
        K = K - np.asarray(L["centripetal"], dtype=float)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    lam = np.linalg.eigvals(A)
    big = float(np.max(np.abs(lam))) if lam.size else 0.0
    lam = lam[np.abs(lam) > RIGID_FRACTION * big]
    # a mode with a damping ratio below 1e-9, or a decay within the eigenvalues' round-off
    # (10 eps ||A||_2: examples/ross_geared_rotor.toml's 13.5 kHz beam mode "decays" at 9.3e-5 1/s
    # against a round-off of 2.6e-3 1/s), is undamped
    floor = 10.0 * np.finfo(float).eps * float(np.linalg.norm(A, 2))
    damped = lam[lam.real < -np.maximum(1e-9 * np.abs(lam), floor)]
    if not damped.size:
        return None
    i = int(np.argmax(damped.real))  # the least negative real part: the slowest decay
    return float(-damped[i].real), float(abs(damped[i].imag) / (2 * np.pi))


def transient(p, period: float | None = None) -> Transient:
    """The default transient of `p` (see the module documentation); `period`: the section period
    (default: `section(p).period`)."""
    f = facts(p)
    rev = float(model_info(p)["revolution_period"])
    if not is_train(p):
        return Transient(200.0 * rev, 200.0, f"the seed paper's procedure: 200 {f.revolution_word}", None, None)
    period = section(p).period if period is None else float(period)
    body = p.value("speed.body") or "the reference body"
    sd = slowest_decay(p)
    lo, hi = MIN_SECTION_PERIODS * period, MAX_SECTION_PERIODS * period
    if sd is None:
        t, why, rate, fr = lo, "no damped mode: nothing decays, so the transient is the least", None, None
    else:
        rate, fr = sd
        t = DECAY_TIMES / rate
        why = (f"{DECAY_TIMES:g} decay times of the slowest damped mode ({fr:.4g} Hz, decay {rate:.4g} 1/s)")
        if t < lo:
            t, why = lo, why + f", at least {MIN_SECTION_PERIODS} section periods"
        elif t > hi:
            t, why = hi, why + f", capped at {MAX_SECTION_PERIODS} section periods"
    # a whole number of section periods: the sampled run starts at the section's phase of the
    # excitations (the same phase as any run of whole periods), and the same number wherever the
    # eigenvalues round differently (4 significant digits first)
    periods = max(int(np.ceil(float(f"{t / period:.4g}") - 1e-9)), 1)
    revs = periods * period / rev
    return Transient(periods * period, revs, why + f"; {periods} section periods, {revs:.4g} revolutions of {body}",
                     rate, fr)


def whole_periods(p, revolutions: float, period: float) -> float:
    """`revolutions` of the reference body of `p`, lengthened to a whole number of section
    periods `period` (unchanged within 1e-9 of one), so that the sampled run after such a
    transient starts at the section's phase of the excitations (phase 0), whatever transient
    is given: a period-1 orbit then gives the same section point after any transient."""
    rev = float(model_info(p)["revolution_period"])
    k = revolutions * rev / period
    n = round(k)
    if abs(k - n) <= 1e-9 * max(1.0, abs(k)):
        return revolutions
    return float(np.ceil(k)) * period / rev


def given_transient(p, revolutions: float, period: float, of: str = "") -> Transient:
    """A transient of `revolutions` given by the user, lengthened to whole section periods
    (`whole_periods`), with the reason saying so where it was (`of`: whose section periods,
    e.g. " of the base system")."""
    word = facts(p).revolution_word
    rev = float(model_info(p)["revolution_period"])
    whole = whole_periods(p, revolutions, period)
    why = f"given: {revolutions:g} {word}"
    if whole != revolutions:
        why += (f", lengthened to {round(whole * rev / period)} whole section periods{of} ({whole:.6g} {word}: the "
                "sampling starts at the section's phase)")
    return Transient(whole * rev, whole, why, None, None)


@dataclass(frozen=True)
class Cost:
    """What a run will take, estimated from a pilot stretch."""

    simulated: float  # model time units
    steps: float
    wall: float  # s
    memory: float  # bytes of results
    #: The pilot's steps per model time unit (NaN where the pilot failed).
    rate: float = float("nan")

    def text(self, unit: str = "s") -> str:
        return (f"{self.simulated:.4g} {unit} simulated, about {self.steps:.3g} steps, {format_bytes(self.memory)} of "
                f"results, about {_duration(self.wall)} of wall time for the integration")


def duration_text(s: float) -> str:
    """A wall time in words: seconds, minutes or hours."""
    return _duration(s)


def _duration(s: float) -> str:
    if s < 90:
        return f"{max(s, 0.1):.2g} s"
    if s < 5400:
        return f"{s / 60:.2g} min"
    return f"{s / 3600:.3g} h"


def estimate(p, simulated: float, memory: float, points: int = 1, workers: int = 1, rtol: float = 1e-9,
             x0=None, lyapunov_time: float = 0.0, lyapunov_kinds: tuple[str, ...] = ()) -> Cost:
    """The cost of integrating `simulated` time units (per point, `points` points on `workers`
    threads) at `rtol`, plus `lyapunov_time` of Lyapunov exponents of each of `lyapunov_kinds`
    (LYAPUNOV_COST times a plain stretch), from a pilot of PILOT_PERIODS section periods (at
    most 2 % of the run) started at the static equilibrium (or `x0`). The pilot's start is faster
    or slower than the steady state where contact changes differ; it is an estimate, printed as one."""
    info = model_info(p)
    period = float(info["excitation_period"])
    pilot = min(max(PILOT_PERIODS * period, 20 * float(info["mesh_period"])), max(0.02 * simulated, 1e-12))
    x = _start_state(p, x0, info["dim"])
    t0 = time.perf_counter()
    try:
        _, _, stats = compiled(p).integrate_dop853(x, 0.0, pilot, rtol=rtol, t_eval=np.array([pilot]), max_outputs=4,
                                                   max_steps=2_000_000)
        steps = float(stats["steps"])
    except Exception:  # noqa: BLE001 - an estimate only: the run itself reports any failure
        steps = float("nan")
    wall = time.perf_counter() - t0
    work = simulated + lyapunov_time * sum(LYAPUNOV_COST[k] for k in lyapunov_kinds)
    scale = work / pilot
    rounds = -(-int(points) // max(int(workers), 1))
    total = simulated + lyapunov_time * len(lyapunov_kinds)
    return Cost(total * points, steps * scale * points, wall * scale * rounds, float(memory), steps / pilot)
