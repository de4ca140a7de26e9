"""What is kept of each point of a branch of periodic orbits (norms of the
dynamic transmission error and mesh force, multipliers, stability, contact
margins), the branch as an `xarray.Dataset` (every variable and coordinate with
`units` and `long_name`), and the orbits of a branch at a parameter value
(`orbits_at`)."""

from __future__ import annotations

import numpy as np

from ... import _rules as R
from .. import response
from ...errors import ParameterError
from ...model import DIMENSIONLESS, compiled, facts, joint_unit, model_info
from ...varied import parameter_unit
from .orbit import STABILITY_MARGIN

#: Observables whose norms are kept per point (those the model has).
NORMED = ("delta", "mesh_force")


def orbit_samples(pt) -> tuple[np.ndarray, np.ndarray]:
    """The times and states of the point's orbit over one period (the last sample, at the period, left out)."""
    t = np.concatenate([np.asarray(d["t"]) for d in pt.ev.maps])
    x = np.vstack([np.asarray(d["states"]) for d in pt.ev.maps])
    return t, x


def _cached(pt, key, make):
    cache = pt.__dict__.setdefault("_cache", {})
    if key not in cache:
        cache[key] = make()
    return cache[key]


def _periodic_extremum(g: np.ndarray, largest: bool) -> float:
    """The smallest (largest) value of periodic samples, refined by the parabola through the extreme sample's neighbours."""
    s = -g if largest else g
    j = int(np.argmin(s))
    a, b, c = s[j - 1], s[j], s[(j + 1) % s.size]
    curv = a - 2 * b + c
    v = b - (c - a) ** 2 / (8 * curv) if curv > 0 else b
    return float(-v if largest else v)


def switching_margins(cont, pt) -> np.ndarray:
    """Per switching function, its smallest and largest value along the orbit (n_switch x 2)."""
    def make():
        t, x = orbit_samples(pt)
        g = np.asarray(compiled(cont.params_at(pt.param)).switching(t, np.ascontiguousarray(x)))
        return np.array([[_periodic_extremum(g[:, i], False), _periodic_extremum(g[:, i], True)]
                         for i in range(g.shape[1])]).reshape(-1, 2)
    return _cached(pt, "margins", make)


def summary(cont, pt) -> dict:
    """The kept quantities of one point."""
    q = cont.params_at(pt.param)
    t, x = orbit_samples(pt)
    obs = np.asarray(compiled(q).observe(t, np.ascontiguousarray(x)))
    names = list(model_info(q)["observable_names"])
    out = {"param": pt.param, "arclength": pt.s, "iterations": pt.iterations,
           "residual": cont.residual_norm(pt.ev), "x0": cont.red.state(pt.ev.ys[0], pt.ev.cs[0]),
           "events": sum(len(d["event_t"]) for d in pt.ev.maps)}
    for name in NORMED:
        if name in names:
            v = obs[:, names.index(name)]
            out[f"{name}_mean"] = float(np.mean(v))
            out[f"{name}_rms"] = float(np.sqrt(np.mean((v - np.mean(v)) ** 2)))
            out[f"{name}_pp"] = float(np.max(v) - np.min(v))
    out["response"] = orbit_measures(q, t, x, obs)
    M = pt.ev.monodromy()
    mu = np.linalg.eigvals(M) if M.size else np.zeros(0, complex)
    mu = mu[np.argsort(-np.abs(mu), kind="stable")]
    out["multipliers"] = mu
    out["max_multiplier"] = float(np.max(np.abs(mu))) if mu.size else 0.0
    out["stable"] = bool(out["max_multiplier"] < 1.0 - STABILITY_MARGIN)
    out["margins"] = switching_margins(cont, pt)
    return out


def orbit_measures(q, t: np.ndarray, x: np.ndarray, obs: np.ndarray) -> dict[str, np.ndarray]:
    """The response measures (`geardyn.analysis.response`) of one period of an orbit sampled at `t`
    (uniform, the end left out) with states `x` and observables `obs`: extremes refined
    across the period's ends as well."""
    lay = response.layout(q)
    states = list(model_info(q)["state_names"])
    names = list(model_info(q)["observable_names"])
    cols = [x[:, states.index(c)] if c in states else obs[:, names.index(c)] for c in lay.channels]
    dt = float(t[1] - t[0]) if t.size > 1 else 0.0
    if dt <= 0:
        return response.empty(lay)
    period = dt * t.size
    breaks = compiled(q).time_breaks(float(t[0]), float(t[0]) + period, 4 * t.size + 1000)
    return response.measures(lay, np.column_stack(cols) if cols else np.zeros((t.size, 0)),
                             response.static_mesh_forces(q, lay), t0=float(t[0]), dt=dt, breaks=breaks, periodic=True)


def _switch_unit(f) -> str:
    """The unit of the switching functions (a mesh's delta minus or plus its backlash): that of delta."""
    u = f.unit("delta")
    if u is None:
        u = next((unit for name, unit in f.observables if name.startswith("delta[")), None)
    return u or DIMENSIONLESS


def to_dataset(cont, points: list, bifurcations: list, reason: str, **attrs):
    """The branch as a Dataset: dimension `point` (the branch in order) with the
    continuation parameter `param` and the `arclength` as its coordinates,
    `multiplier`, `state`, `switch` and `bifurcation` (the located ones, in branch
    order). Every variable and coordinate carries `units` and `long_name`; `param`
    also its key (`key`). `orbits_at(ds, value)` picks the orbits at a parameter value."""
    import xarray as xr  # heavy: imported on first use

    rows = [summary(cont, pt) for pt in points]
    q = cont.p
    f = facts(q)
    unit = parameter_unit(q, cont.param)
    one = DIMENSIONLESS
    state_names = [n for n, _ in f.states]
    param_attrs = {"long_name": f"continuation parameter {cont.param}", "units": unit, "key": cont.param}
    coords = {
        "param": ("point", np.array([r["param"] for r in rows]), param_attrs),
        "arclength": ("point", np.array([r["arclength"] for r in rows]),
                      {"long_name": "scaled arclength along the branch", "units": one}),
        "state": ("state", np.array(state_names), {"long_name": "state component", "units": one}),
    }
    sw = _switch_unit(f)
    data = {
        "stable": ("point", np.array([r["stable"] for r in rows]),
                   {"long_name": "orbit stable (every multiplier inside the unit circle)", "units": one}),
        "max_multiplier": ("point", np.array([r["max_multiplier"] for r in rows]),
                           {"long_name": "largest Floquet multiplier modulus", "units": one}),
        "multiplier_real": (("point", "multiplier"), np.array([r["multipliers"].real for r in rows]),
                            {"long_name": "real part of the Floquet multipliers (largest modulus first)", "units": one}),
        "multiplier_imag": (("point", "multiplier"), np.array([r["multipliers"].imag for r in rows]),
                            {"long_name": "imaginary part of the Floquet multipliers (largest modulus first)",
                             "units": one}),
        "events_per_orbit": ("point", np.array([r["events"] for r in rows], dtype=np.int64),
                             {"long_name": "contact events per orbit", "units": one}),
        "iterations": ("point", np.array([r["iterations"] for r in rows], dtype=np.int64),
                       {"long_name": "corrector iterations", "units": one}),
        "residual": ("point", np.array([r["residual"] for r in rows]),
                     {"long_name": "Newton residual norm, in state scales", "units": one}),
        "x0": (("point", "state"), np.array([r["x0"] for r in rows]),
               {"long_name": "section state at the start of the orbit", "units": joint_unit(state_names, f.unit)}),
        "switch_min": (("point", "switch"), np.array([r["margins"][:, 0] for r in rows]).reshape(len(rows), -1),
                       {"long_name": "smallest value of each switching function along the orbit", "units": sw}),
        "switch_max": (("point", "switch"), np.array([r["margins"][:, 1] for r in rows]).reshape(len(rows), -1),
                       {"long_name": "largest value of each switching function along the orbit", "units": sw}),
    }
    words = {"mean": "mean of {}", "rms": "RMS of {} about its mean", "pp": "peak-to-peak {}"}
    for name in NORMED:
        if f"{name}_rms" in rows[0]:
            u = f.unit(name) or one
            for stat, word in words.items():
                data[f"{name}_{stat}"] = ("point", np.array([r[f"{name}_{stat}"] for r in rows]),
                                          {"long_name": word.format(name) + " over the orbit", "units": u})
    lay = response.layout(q)
    coords.update(
        mesh=("mesh", np.array(lay.meshes, dtype=str), {"long_name": response.labels(q)["mesh"][0], "units": one}),
        mesh_bodies=("mesh", np.array(lay.mesh_bodies, dtype=str), {"long_name": "the gears of the mesh", "units": one}),
        bearing=("bearing", np.array(lay.bearing_names, dtype=str),
                 {"long_name": response.labels(q)["bearing"][0], "units": one}),
        stage=("stage", np.array(lay.stages, dtype=str), {"long_name": response.labels(q)["stage"][0], "units": one}))
    for k in response.MEASURES:
        data[k] = (("point", response.DEFINITIONS[k][0]), np.array([r["response"][k] for r in rows]).reshape(len(rows), -1),
                   {"long_name": response.DEFINITIONS[k][1] + " over the orbit", "units": response.units(q, k)})
    kinds = [b.kind for b in bifurcations]
    data["bifurcation_kind"] = ("bifurcation", np.array(kinds, dtype="<U24"),
                                {"long_name": "kind of the located bifurcation", "units": one})
    data["bifurcation_param"] = ("bifurcation", np.array([b.param for b in bifurcations], dtype=float),
                                 {"long_name": f"{cont.param} at the bifurcation", "units": unit, "key": cont.param})
    data["bifurcation_after"] = ("bifurcation", np.array([b.after for b in bifurcations], dtype=np.int64),
                                 {"long_name": "index of the branch point before the bifurcation", "units": one})
    data["bifurcation_detail"] = ("bifurcation", np.array([b.detail for b in bifurcations], dtype="<U48"),
                                  {"long_name": "what located the bifurcation", "units": one})
    bif_rows = [summary(cont, b.point) for b in bifurcations]
    for name in NORMED:
        key = f"{name}_rms"
        if key in rows[0]:
            for stat in ("rms", "pp"):
                data[f"bifurcation_{name}_{stat}"] = (
                    "bifurcation", np.array([r[f"{name}_{stat}"] for r in bif_rows], dtype=float),
                    {"long_name": words[stat].format(name) + " over the orbit at the bifurcation",
                     "units": f.unit(name) or one})
    data["bifurcation_max_multiplier"] = ("bifurcation", np.array([r["max_multiplier"] for r in bif_rows], dtype=float),
                                          {"long_name": "largest Floquet multiplier modulus at the bifurcation",
                                           "units": one})
    ds = xr.Dataset(
        {k: xr.Variable(*v) for k, v in data.items()},
        coords={k: xr.Variable(*v) for k, v in coords.items()},
    )
    ds.attrs.update({
        "kind": "continuation", "model": q.model, "param": cont.param, "param_unit": unit, "start": cont.start,
        "stop": cont.stop, "period_multiple": cont.period, "segments": cont.m, "rtol": cont.rtol, "tol": cont.tol,
        "time_unit": f.time_unit, "end_reason": reason, "params_toml": q.to_toml(), **attrs,
    })
    return ds


def orbits_at(ds, value: float):
    """The orbits of the branch `ds` at the parameter value `value`, by nearest point.

    A branch that folds runs back and forth in its parameter, so one value can hold
    several orbits, and no single index on `param` can answer `.sel(method="nearest")`.
    The branch is cut at its turning points into stretches on which the parameter runs
    one way; on each stretch whose range holds `value` the point nearest it is taken
    (one point where the branch does not fold back over `value`, two or three across
    a hysteresis region). Outside the branch's range: the point nearest `value` on
    the whole branch, as `.sel(method="nearest")` would. Returns `ds` at those
    points (dimension `point`, in branch order; the `bifurcation_*` table whole).
    A branch without folds also reads `ds.set_xindex("param").sel(param=value,
    method="nearest")`."""

    value = float(R.within(1e300).check("value", value))
    lam = np.asarray(ds["param"].values, dtype=float)
    if lam.size == 0:
        raise ParameterError("invalid argument 'ds': the branch has no points")
    cuts, way = [0], 0.0
    for i, step in enumerate(np.sign(np.diff(lam))):
        if step and way and step != way:
            cuts.append(i)  # point i turns the branch: it ends one stretch and starts the next
        way = step or way
    cuts.append(lam.size - 1)
    picks: list[int] = []
    for a, b in zip(cuts[:-1], cuts[1:]):
        part = lam[a:b + 1]
        if part.min() <= value <= part.max():
            j = a + int(np.argmin(np.abs(part - value)))
            if j not in picks:
                picks.append(j)
    if not picks:
        picks = [int(np.argmin(np.abs(lam - value)))]
    return ds.isel(point=picks)


__all__ = ["summary", "switching_margins", "to_dataset", "orbits_at", "orbit_samples", "NORMED"]
