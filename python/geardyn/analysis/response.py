"""Response measures of a steady state: what a gear engineer reads off a run.

Per mesh: the dynamic factor (ISO 6336-1's K_v: the largest mesh force over the static
mesh force of the same operating point), the dynamic transmission error's RMS about its
mean and its peak-to-peak value, the largest mesh force and the fraction of the time
without tooth contact. Per bearing: the RMS and the largest value of the bearing force's
magnitude (and of each direction's component). Per planetary stage and mesh kind: the
load-sharing factor K_gamma (the largest planet's mean mesh force over the mean of the
planets). Definitions: docs/analysis.md, "Response measures".

The measures come from a uniform series of the mesh observables (`delta[j]`,
`mesh_force[j]`), of the bearing bodies' displacements and velocities (a bearing's force is
`k q + c q'` per direction; a rolling-element bearing's adds its contact force observables
`bearing_force_x[i]`, `bearing_force_y[i]` to its dampers') over whole
section periods: means and RMS values are exact for a periodic steady state sampled
this way (the rectangle rule over whole periods); each extreme is the largest sample,
refined by the quartic through it and its two neighbours on each side where that
stretch is smooth (no known time break, no change of contact, and a fourth difference
below 0.3 of the second). A sweep samples these
channels at least `MEASURE_PER_MESH` times per period of the fastest mesh
(`refinement`).

`layout(p)` names the meshes, bearings and stages (as the system file does) and lists
the channels; `static_mesh_forces(p)` gives the static mesh forces; `measures(...)`
computes the measures of one run; `DEFINITIONS` holds each variable's long name and unit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..model import compiled, facts, model_info
from .simulate import static_equilibrium
from ..system import System
from ..system.supports import lateral_coefficients

#: Least series samples per period of the fastest mesh for the measures of a sweep.
MEASURE_PER_MESH = 64
#: Most values (samples x channels) of one point's measure series (32 MiB of float64):
#: above it the sweep samples the measures more coarsely (at least at its own series rate).
MAX_MEASURE_VALUES = 1 << 22

#: The per-mesh, per-bearing and per-stage variables: name -> (dimension, long name, unit
#: kind: "force", "length", "1").
DEFINITIONS: dict[str, tuple[str, str, str]] = {
    "dynamic_factor": ("mesh", "dynamic factor K_v: largest mesh force over the static mesh force", "1"),
    "dte_rms": ("mesh", "RMS of the dynamic transmission error delta about its mean", "length"),
    "dte_pp": ("mesh", "peak-to-peak dynamic transmission error delta", "length"),
    "mesh_force_max": ("mesh", "largest mesh force on the statically loaded flank", "force"),
    "static_mesh_force": ("mesh", "static mesh force of the operating point (mean loads, mean stiffness)", "force"),
    "contact_loss_fraction": ("mesh", "fraction of the time without tooth contact (|delta| < b)", "1"),
    "bearing_force_rms": ("bearing", "RMS of the bearing force magnitude (mean load included)", "force"),
    "bearing_force_max": ("bearing", "largest bearing force magnitude", "force"),
    "bearing_force_x_max": ("bearing", "largest |bearing force| along x (radial for a planet bearing)", "force"),
    "bearing_force_y_max": ("bearing", "largest |bearing force| along y (tangential for a planet bearing)", "force"),
    "load_sharing": ("stage", "load-sharing factor K_gamma: largest planet mean mesh force over the planets' mean",
                     "1"),
}
#: The measures a response curve can draw (`geardyn plot --kind response --measure NAME`).
MEASURES = tuple(DEFINITIONS)


@dataclass(frozen=True)
class Bearing:
    """A bearing: its name and per direction (stiffness, damping, gradient over the DOFs q);
    a rolling-element bearing (`kind = "ball"`, `"roller"`) also the observables of its contact
    force along x and y (`bearing_force_x[i]`, `bearing_force_y[i]`), added to its dampers' force."""

    name: str
    key: str
    #: per direction (k, c, g) with the force k g . q + c g . q', or (k, c, g, g_v) with c g_v . q' (cross-coupled)
    directions: tuple[tuple[Any, ...], ...]
    contact: tuple[str, ...] = ()


@dataclass(frozen=True)
class Layout:
    """The measured elements of a model and the channels their measures need."""

    meshes: tuple[str, ...]
    mesh_keys: tuple[str, ...]
    mesh_bodies: tuple[str, ...]
    delta: tuple[str, ...]  # observable names of each mesh's delta and force
    force: tuple[str, ...]
    backlash: np.ndarray
    stiffness: np.ndarray  # mean mesh stiffness
    mean_te: np.ndarray  # mean static transmission error em of each mesh
    bearings: tuple[Bearing, ...]
    stages: tuple[str, ...]
    stage_meshes: tuple[tuple[int, ...], ...]  # indices into meshes of each stage mesh kind's planets
    dim: int  # DOFs n (states 2 n)
    channels: tuple[str, ...] = field(default=())  # states and observables, in series order

    @property
    def bearing_names(self) -> tuple[str, ...]:
        return tuple(b.name for b in self.bearings)


def _mesh_label(core_label: str, stage_names: list[str]) -> str:
    """`mesh_0` for the system's mesh[0], `stage.sun_planet_1` for planet 1's sun-planet mesh of stage `stage`."""
    if core_label.isdigit():
        return f"mesh_{core_label}"
    head, el = core_label.split(".", 1)  # planetary[s].sun_planet[n]
    s = int(head[len("planetary["):-1])
    kind, n = el[:-1].split("[")
    return f"{stage_names[s]}.{kind}_{n}"


def layout(p) -> Layout:
    """The meshes, bearings and planetary stage mesh kinds of `p` with the series channels
    their measures need (the seed's models: one mesh, a bearing per lateral gear)."""
    info = model_info(p)
    states = list(info["state_names"])
    obs = list(info["observable_names"])
    n = len(states) // 2
    if p.model != "train":
        return _seed_layout(p, states, obs, n)
    d = p.core_dict()
    stage_names = [st["name"] for st in d["planetaries"]]
    deltas = [o for o in obs if o.startswith("delta[")]
    core_labels = [o[len("delta["):-1] for o in deltas]
    labels = [_mesh_label(c, stage_names) for c in core_labels]
    bodies = [b["name"] for b in d["bodies"]]
    km, b, em, between, keys = [], [], [], [], []
    for c in core_labels:
        if c.isdigit():
            m = d["meshes"][int(c)]
            km.append(m["km"]), b.append(m["b"]), em.append(m["em"])
            between.append(f"{bodies[m['gear_a']]}-{bodies[m['gear_b']]}")
            keys.append(f"mesh[{c}]")
            continue
        head, el = c.split(".", 1)
        s = int(head[len("planetary["):-1])
        st = d["planetaries"][s]
        kind, k = el[:-1].split("[")
        k = int(k)
        m = st[kind]
        km.append(m["km"]), b.append(m["b"]), em.append(m["em"] + _stage_error(st, kind, k))
        between.append(f"{st['name']}_{'sun' if kind == 'sun_planet' else 'ring'}-{st['name']}_planet{k}")
        keys.append(c)
    bearings = []
    ix = {name: i for i, name in enumerate(states[:n])}
    # a body on several [[bearing]]s names each by its place among them (wheel3_0, wheel3_1, ...)
    on_body = [bodies[br["body"]] for br in d["bearings"]]
    for i, br in enumerate(d["bearings"]):
        body = bodies[br["body"]]
        name = body if on_body.count(body) == 1 else f"{body}_{on_body[:i].count(body)}"
        rolling = (f"bearing_force_x[{i}]", f"bearing_force_y[{i}]") if br.get("kind", "linear") != "linear" else ()
        gx, gy = _unit_row(n, ix[f"{body}.x"]), _unit_row(n, ix[f"{body}.y"])
        if rolling or not any(k in br for k in ("kxy", "kyx", "cxy", "cyx", "speed_table")):
            directions = ((br["kx"], br["cx"], gx), (br["ky"], br["cy"], gy))
        else:  # cross-coupled or over speed: each force's rows over q and q' (supports.lateral_coefficients)
            ratio = dict(compiled(p).linearization()["speed_ratios"])[body]
            c = lateral_coefficients(br, abs(ratio) * d["reference"]["speed_rpm"])
            directions = ((1.0, 1.0, c["kx"] * gx + c["kxy"] * gy, c["cx"] * gx + c["cxy"] * gy),
                          (1.0, 1.0, c["kyx"] * gx + c["ky"] * gy, c["cyx"] * gx + c["cy"] * gy))
        bearings.append(Bearing(name, f"bearing[{i}]", directions, rolling))
    stages, stage_meshes = [], []
    for s, st in enumerate(d["planetaries"]):
        name = st["name"]
        for member in ("sun", "ring", "carrier"):
            c = st[member]
            if c["kx"] or c["ky"] or c["cx"] or c["cy"]:
                bearings.append(Bearing(f"{name}_{member}", f"planetary[{s}].{member}_support", (
                    (c["kx"], c["cx"], _unit_row(n, ix[f"{name}_{member}.x"])),
                    (c["ky"], c["cy"], _unit_row(n, ix[f"{name}_{member}.y"])))))
        pl, rc = st["planet"], st["carrier"]["radius"]
        cx, cy, cth = (ix[f"{name}_carrier.{q}"] for q in ("x", "y", "th"))
        for k, psi in enumerate(st["planet_angles"]):
            gr, gt = np.zeros(n), np.zeros(n)
            gr[[cx, cy, ix[f"{name}_planet{k}.radial"]]] = [math.cos(psi), math.sin(psi), -1.0]
            gt[[cx, cy, cth, ix[f"{name}_planet{k}.tangential"]]] = [-math.sin(psi), math.cos(psi), rc, -1.0]
            bearings.append(Bearing(f"{name}_planet{k}", f"planetary[{s}].planet_bearing[{k}]",
                                    ((pl["kr"], pl["cr"], gr), (pl["kt"], pl["ct"], gt))))
        for kind in ("sun_planet", "ring_planet"):
            stages.append(f"{name}.{kind}")
            stage_meshes.append(tuple(j for j, c in enumerate(core_labels) if c.startswith(f"planetary[{s}].{kind}[")))
    return _with_channels(Layout(tuple(labels), tuple(keys), tuple(between), tuple(deltas),
                                 tuple(f"mesh_force[{c}]" for c in core_labels), np.array(b, float), np.array(km, float),
                                 np.array(em, float), tuple(bearings), tuple(stages), tuple(stage_meshes), n), states)


def _stage_error(st: dict, kind: str, k: int) -> float:
    """The constant transmission error that planet k's pin position and tooth-spacing errors add to
    its `kind` mesh (docs/systems.md, "Planetary stages")."""
    def at(name):
        v = st.get(name) or []
        return float(v[k]) if k < len(v) else 0.0
    er, et = at("pin_error_radial"), at("pin_error_tangential")
    if kind == "sun_planet":
        a = math.radians(st["sun_planet"]["pressure_angle_deg"])
        return at("spacing_error_sun") + math.sin(a) * er + math.cos(a) * et
    a = math.radians(st["ring_planet"]["pressure_angle_deg"])
    return at("spacing_error_ring") - math.sin(a) * er + math.cos(a) * et


def _unit_row(n: int, i: int) -> np.ndarray:
    g = np.zeros(n)
    g[i] = 1.0
    return g


def _seed_layout(p, states: list[str], obs: list[str], n: int) -> Layout:
    bearings = []
    for g in ("1", "2"):
        if f"x{g}" in states:
            bearings.append(Bearing(f"gear{g}", f"bearing of gear {g}", (
                (getattr(p, f"kx{g}"), getattr(p, f"cx{g}"), _unit_row(n, states.index(f"x{g}"))),
                (getattr(p, f"ky{g}"), getattr(p, f"cy{g}"), _unit_row(n, states.index(f"y{g}"))))))
    km = getattr(p, "km", 1.0)
    em = getattr(p, "em", 0.0)
    pair = "gear1-gear2" if p.model in ("gear8", "torsional2") else "pair"
    return _with_channels(Layout(("mesh_0",), ("mesh",), (pair,), ("delta",), ("mesh_force",),
                                 np.array([float(getattr(p, "b", 0.0))]), np.array([float(km)]), np.array([float(em)]),
                                 tuple(bearings), (), (), n), states)


def _with_channels(lay: Layout, states: list[str]) -> Layout:
    n = lay.dim
    used = sorted({i for br in lay.bearings for d in br.directions for g in d[2:] for i in np.flatnonzero(g)})
    contact = tuple(c for br in lay.bearings for c in br.contact)
    chans = (tuple(lay.delta) + tuple(lay.force) + tuple(states[i] for i in used) + tuple(states[n + i] for i in used)
             + contact)
    return Layout(**{**lay.__dict__, "channels": chans})


def static_mesh_forces(p, lay: Layout | None = None) -> np.ndarray:
    """The static mesh force of each mesh (N; the sdof model's dimensionless F_m): the force
    k_m (d - b) of its mean stiffness k_m at the static equilibrium under the mean loads
    (`geardyn.static_equilibrium`), d = delta + e(t) - e_m the deflection the mean
    transmission error e_m leaves (d + b where d < -b, 0 inside the backlash; read without
    the mass eccentricities, whose whirl the static state does not hold: for the 8-DOF and
    2-DOF models and for a train's eccentric bodies, whose offsets would enter delta at t = 0).
    The idle rattle model: the contact force its drag torque holds."""
    lay = layout(p) if lay is None else lay
    if facts(p).dimensionless:  # the single-DOF pair: its static force is the mean load F_m itself
        return np.array([float(p.fm)])
    if p.model in ("gear8", "torsional2") and (p.rho1 or p.rho2):
        p = p.replace(rho1=0.0, rho2=0.0)  # delta read at the equilibrium holds no eccentric whirl
    elif isinstance(p, System) and any(b["rho"] for b in p.to_dict()["body"]):
        # a train's eccentric gears put their offset into delta (at t = 0, along the line of action):
        # the static state holds none of it, so delta is read without the eccentricities
        p = p.replace({f"body.{b['name']}.rho": 0.0 for b in p.to_dict()["body"] if b["rho"]})
    x = static_equilibrium(p)
    names = list(model_info(p)["observable_names"])
    o = np.asarray(compiled(p).observe(np.zeros(1), np.ascontiguousarray(x[None, :])))[0]
    ste = [names.index(d.replace("delta", "ste", 1)) for d in lay.delta] if all(
        d.replace("delta", "ste", 1) in names for d in lay.delta) else None
    out = np.zeros(len(lay.meshes))
    for j, dname in enumerate(lay.delta):
        e = o[ste[j]] if ste is not None else 0.0
        dj = o[names.index(dname)] + e - lay.mean_te[j]
        b = lay.backlash[j]
        out[j] = lay.stiffness[j] * (dj - b if dj > b else dj + b if dj < -b else 0.0)
    return out


def refinement(lay: Layout, spec, per_period: int, samples: int, period: float, fastest_mesh_period: float) -> int:
    """The factor R (a power of 2) by which a sweep samples its series finer than its own
    `per_period` samples per section period, so that the measures see at least
    MEASURE_PER_MESH samples per period of the fastest mesh (the coarser series is every
    R-th sample, at bit for bit the same times), within MAX_MEASURE_VALUES values per
    point; with RK4 the samples stay on its step grid."""
    per_mesh = per_period * fastest_mesh_period / period
    r = 1
    cols = len(lay.channels) + 2
    while per_mesh * r < MEASURE_PER_MESH and samples * per_period * 2 * r * cols <= MAX_MEASURE_VALUES:
        if spec.method == "rk4" and spec.steps_per_mesh % (spec.series_per_mesh * 2 * r):
            break
        r *= 2
    return r


def fastest_mesh_period(p) -> float:
    """The period of the fastest mesh of `p` (the seed's models: their one mesh)."""
    info = model_info(p)
    if p.model != "train":
        return float(info["mesh_period"])
    orders = compiled(p).linearization()["mesh_orders"]
    return float(info["revolution_period"]) / max(orders) if len(orders) else float(info["mesh_period"])


# -- the measures of one run -------------------------------------------------------------
_QUARTIC = np.linalg.inv(np.vander(np.arange(-2.0, 3.0), 5, increasing=True))  # values at -2..2 -> coefficients


def _refined_max(v: np.ndarray, smooth: np.ndarray | None, periodic: bool) -> float:
    """The largest value of samples `v`, refined by the quartic through the largest sample
    and its two neighbours on each side where those five are smooth (`smooth[j]`)."""
    j = int(np.argmax(v))
    top = float(v[j])
    n = v.size
    if n < 5 or (not periodic and not 2 <= j <= n - 3) or (smooth is not None and not smooth[j]):
        return top
    y = v[(j + np.arange(-2, 3)) % n]
    c = _QUARTIC @ y
    d2 = y[1] - 2 * y[2] + y[3]
    u = 0.5 * (y[1] - y[3]) / d2 if d2 < 0 else 0.0
    for _ in range(8):  # Newton on p'(u) = 0
        g = c[1] + 2 * c[2] * u + 3 * c[3] * u * u + 4 * c[4] * u ** 3
        h = 2 * c[2] + 6 * c[3] * u + 12 * c[4] * u * u
        if h >= 0:
            return top
        step = g / h
        u -= step
        if abs(step) < 1e-13:
            break
    if abs(u) > 1.0:
        return top
    val = float(c[0] + c[1] * u + c[2] * u * u + c[3] * u ** 3 + c[4] * u ** 4)
    # smooth where the fourth difference is small beside the second: (h w)^2 for a harmonic of
    # frequency w sampled at h (0.15 at 16 samples a period); a jump makes them alike
    d4 = y[0] - 4 * y[1] + 6 * y[2] - 4 * y[3] + y[4]
    return val if top <= val and abs(d4) <= 0.3 * abs(d2) else top


def _smooth(n: int, t0: float, dt: float, breaks: np.ndarray, contact: np.ndarray | None, periodic: bool) -> np.ndarray:
    """Per sample j: no known time break and no change of contact among the samples j-2 .. j+2."""
    jump = np.zeros(n, bool)  # jump[k]: a break or a change of contact between samples k and k+1
    if breaks.size:
        k = np.floor((np.asarray(breaks) - t0) / dt).astype(np.int64)
        k = k % n if periodic else k[(k >= 0) & (k < n)]
        jump[k] = True
    if contact is not None and contact.shape[0] == n and n > 1:
        change = np.any(contact != np.roll(contact, -1, axis=0), axis=1)  # between k and k+1 (cyclic)
        if not periodic:
            change[-1] = False
        jump |= change
    bad = np.zeros(n, bool)
    for off in range(-2, 2):  # the stencil j-2 .. j+2 holds the gaps k = j-2 .. j+1
        if periodic:
            bad |= np.roll(jump, -off)
        elif off < 0:
            bad[-off:] |= jump[:n + off]
        else:
            bad[:n - off] |= jump[off:]
    return ~bad


def unloaded_note(p, mesh_forces) -> str:
    """A note for a gear train that nothing loads: no torque and no unbalance, every mesh's
    static force 0 (`static_mesh_forces`), and every mesh force of the run (`mesh_forces`, any
    shape: a trajectory's or the section points') 0 as well, so no excitation (an eccentricity,
    a transmission error, a defect) moves it either. Its motion is then the free rotation at the
    reference speed, with nothing for an analysis to show (`examples/planetary_stage.toml`, a
    file for `geardyn modes`). Empty for any other system or run."""
    if not isinstance(p, System):
        return ""
    d = p.to_dict()
    if d.get("torque") or d.get("unbalance"):
        return ""
    lay = layout(p)
    f = np.asarray(mesh_forces, dtype=float)
    if not lay.meshes or f.size == 0 or np.any(f != 0.0) or np.any(static_mesh_forces(p, lay) != 0.0):
        return ""
    return ("nothing loads this system: it has no torque, and every mesh force is 0 N, static and over the run; its "
            "motion is the free rotation at the reference speed, with no dynamics to show (add a [[torque]]; "
            "geardyn modes gives its natural frequencies)")


def empty(lay: Layout) -> dict[str, np.ndarray]:
    """The measures of a failed run (NaN)."""
    return {k: np.full(_size(lay, DEFINITIONS[k][0]), np.nan) for k in DEFINITIONS}


def _size(lay: Layout, dim: str) -> int:
    return {"mesh": len(lay.meshes), "bearing": len(lay.bearings), "stage": len(lay.stages)}[dim]


def _dot(g, used: list[int], rows: np.ndarray) -> np.ndarray:
    """g . x over the samples: `rows[k]` the samples of DOF `used[k]`, every entry of `g`
    outside `used` zero; summed over g's nonzero entries in order."""
    g = np.asarray(g, float)
    out = None
    for k, i in enumerate(used):
        if g[i] != 0.0:
            out = g[i] * rows[k] if out is None else out + g[i] * rows[k]
    return np.zeros(rows.shape[1]) if out is None else out


def measures(lay: Layout, series: np.ndarray, static: np.ndarray, *, t0: float, dt: float,
             breaks: np.ndarray | None = None, periodic: bool = False) -> dict[str, np.ndarray]:
    """The measures of one run from `series` (samples x `lay.channels`, uniform at `dt` from
    `t0` over whole section periods, or over one period of an orbit with `periodic=True`),
    `static` the static mesh forces (`static_mesh_forces`) and `breaks` the model's known
    time discontinuities within the run (`compiled(p).time_breaks`)."""
    nm = len(lay.meshes)
    s = np.asarray(series, dtype=float)
    n = s.shape[0]
    # the series' columns, each contiguous (copied in one pass: a strided column costs a pass
    # over the whole series each time it is read)
    cols = np.ascontiguousarray(s.T)
    delta, force = cols[:nm], cols[nm:2 * nm]
    contact = (np.sign(delta - lay.backlash[:, None]) + np.sign(delta + lay.backlash[:, None])).T if nm else None
    smooth = _smooth(n, t0, dt, np.zeros(0) if breaks is None else np.asarray(breaks, float), contact, periodic)
    out = empty(lay)
    sign = np.where(static < 0, -1.0, 1.0)
    for j in range(nm):
        f = sign[j] * force[j]
        fmax = _refined_max(f, smooth, periodic)
        out["mesh_force_max"][j] = fmax
        out["static_mesh_force"][j] = static[j]
        out["dynamic_factor"][j] = fmax / abs(static[j]) if static[j] != 0 else np.nan
        d = delta[j]
        out["dte_rms"][j] = float(np.sqrt(np.mean((d - d.mean()) ** 2)))
        out["dte_pp"][j] = _refined_max(d, smooth, periodic) + _refined_max(-d, smooth, periodic)
        out["contact_loss_fraction"][j] = float(np.mean(np.abs(d) < lay.backlash[j]))
    used = sorted({i for br in lay.bearings for d in br.directions for g in d[2:] for i in np.flatnonzero(g)})
    # the displacements and velocities of the DOFs the bearings act on (every other gradient entry is 0)
    q = cols[2 * nm:2 * nm + len(used)]
    v = cols[2 * nm + len(used):2 * nm + 2 * len(used)]
    col = 2 * nm + 2 * len(used)  # the rolling bearings' contact forces follow, two columns each
    for i, br in enumerate(lay.bearings):
        # (k, c, g) or (k, c, g, g_v): the force k g . q + c g_v . q' (g_v = g but for a cross-coupled bearing)
        comps = [d[0] * _dot(d[2], used, q) + d[1] * _dot(d[-1], used, v) for d in br.directions]
        if br.contact:
            comps = [comps[0] + cols[col], comps[1] + cols[col + 1]]
            col += 2
        mag = np.hypot(comps[0], comps[1])
        out["bearing_force_rms"][i] = float(np.sqrt(np.mean(mag ** 2)))
        out["bearing_force_max"][i] = _refined_max(mag, smooth, periodic)
        for key, c in zip(("bearing_force_x_max", "bearing_force_y_max"), comps):
            out[key][i] = max(_refined_max(c, smooth, periodic), _refined_max(-c, smooth, periodic))
    for i, idx in enumerate(lay.stage_meshes):
        means = np.array([np.mean(sign[j] * force[j]) for j in idx])
        out["load_sharing"][i] = float(np.max(means) / np.mean(means)) if len(means) and np.mean(means) > 0 else np.nan
    return out


def units(p, name: str) -> str:
    """The unit of measure `name` for the model of `p` (the sdof model's forces and lengths are dimensionless)."""
    kind = DEFINITIONS[name][2]
    if kind == "1" or facts(p).dimensionless:
        return "1"
    return {"force": "N", "length": "m"}[kind]


def labels(p) -> dict[str, tuple[str, str]]:
    """(long name, unit) of every response variable and of the coordinates `mesh`, `bearing`, `stage`."""
    out = {k: (DEFINITIONS[k][1], units(p, k)) for k in DEFINITIONS}
    out.update(mesh=("mesh (mesh_J: the system's mesh[J]; STAGE.KIND_N: planet N's mesh of a planetary stage)", "1"),
               mesh_key=("the mesh's element in the model (mesh[J], planetary[S].KIND[N])", "1"),
               mesh_bodies=("the gears of the mesh (gear_a-gear_b)", "1"),
               bearing=("bearing, by the body it supports (STAGE_MEMBER for a stage's supports and planet bearings)",
                        "1"),
               bearing_key=("the bearing's element in the model", "1"),
               stage=("planetary stage and mesh kind (STAGE.sun_planet, STAGE.ring_planet)", "1"))
    return out


__all__ = ["labels", "unloaded_note", "Layout", "Bearing", "layout", "static_mesh_forces", "measures", "refinement", "fastest_mesh_period",
           "DEFINITIONS", "MEASURES", "MEASURE_PER_MESH", "units", "empty"]
