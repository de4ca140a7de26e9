"""The period-1 branch of the Fig. 5 operating point (800 r/min) continued in e_r:
where it starts to lose contact (grazing), where it first loses stability, and
how that compares with the onset of chaos in the brute-force Fig. 5 sweep.

Not a claim of the paper (it has no periodic-orbit analysis): a finding that
explains the sweep, reported beside the verdicts."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from .. import presets
from ..analysis.periodic.continuation import continuation
from ..analysis.periodic.store import open_continuation, save_continuation
from .studies import Sizes

#: The bifurcations at which a branch of orbits can lose (or regain) stability.
STABILITY_KINDS = ("fold", "period_doubling", "neimark_sacker", "branch_point")
#: How each kind is named in the report.
KIND_NAMES = {"fold": "fold (saddle-node)", "period_doubling": "period-doubling", "neimark_sacker": "Neimark-Sacker (torus)",
              "branch_point": "branch-point"}
#: Motion code of a chaotic sweep point (geardyn.analysis.classify).
CHAOTIC = 2


def _params(sizes: Sizes):
    lo, _ = sizes.continuation_range
    return presets.zhou2015().replace(speed_rpm=800.0, er=float(lo))


def run_branch(sizes: Sizes, data: Path, log, other_settings):
    """The branch, computed into `data/fig5_branch.zarr` or reused from there when
    its inputs match; None when the sizes ask for no continuation."""
    if sizes.continuation_range is None:
        return None
    p = _params(sizes)
    lo, hi = sizes.continuation_range
    path = data / "fig5_branch.zarr"
    key = json.dumps({"params": p.to_dict(), "range": [lo, hi], "points": sizes.continuation_points},
                     sort_keys=True, default=list)
    if path.exists():
        old = open_continuation(path)
        if old.attrs.get("reproduce_key") == key:
            return old
        other_settings(path)
    log(f"continuation in e_r from {lo:g} to {hi:g} m at 800 r/min (at most {sizes.continuation_points} points)")
    ds = continuation(p, "er", lo, hi, max_points=sizes.continuation_points, ds_max=0.2)
    ds.attrs["reproduce_key"] = key
    save_continuation(ds, path, overwrite=True)  # the reproduction's own store (same settings, or --overwrite)
    return ds


def first_loss_of_stability(ds) -> dict | None:
    """The first located bifurcation along the branch after which its orbits are unstable."""
    stable = ds["stable"].values
    kinds, after = ds["bifurcation_kind"].values, ds["bifurcation_after"].values
    for k in np.argsort(after, kind="stable"):
        i = int(after[k])
        if kinds[k] in STABILITY_KINDS and stable[i] and i + 1 < stable.size and not stable[i + 1]:
            return {"kind": str(kinds[k]), "er": float(ds["bifurcation_param"].values[k])}
    return None


def finding(ds, sweep) -> dict:
    """The numbers of the finding: grazing, first loss of stability, the sweep's onset of chaos."""
    kinds = ds["bifurcation_kind"].values
    graze = [float(v) for v, kd in zip(ds["bifurcation_param"].values, kinds) if kd == "grazing"]
    ers = sweep["er"].values
    chaotic = ers[sweep["motion"].values == CHAOTIC]
    return {
        "range": [float(ds.attrs["start"]), float(ds.attrs["stop"])],
        "points": int(ds.sizes["point"]),
        "end_reason": str(ds.attrs.get("end_reason", "")),
        "grazing_er": graze[0] if graze else None,
        "loss": first_loss_of_stability(ds),
        "sweep_onset_er": float(chaotic.min()) if chaotic.size else None,
        "sweep_step": float(np.diff(ers).min()) if ers.size > 1 else None,
    }


def _um(v: float | None) -> str:
    return "none in the range" if v is None else f"{v * 1e6:.4g} um"


def finding_lines(f: dict) -> list[str]:
    """The finding in sentences (Markdown, also used as plain text in the HTML report)."""
    lo, hi = f["range"]
    loss = f["loss"]
    lines = [
        f"The period-1 orbit of the Fig. 5 operating point (800 r/min) continued in e_r from {lo * 1e6:g} to "
        f"{hi * 1e6:g} um by shooting with Floquet multipliers (docs/analysis.md, \"Continuation\"); "
        f"{f['points']} points, ended because {f['end_reason'] or 'the point limit was reached'}.",
        "",
        f"- The orbit first touches the backlash boundary (grazing: contact loss begins) at e_r = {_um(f['grazing_er'])}.",
        (f"- It first loses stability at e_r = {_um(loss['er'])}, at a {KIND_NAMES[loss['kind']]} bifurcation."
         if loss else "- It stays stable over the continued range."),
        f"- The brute-force Fig. 5 sweep first classifies a point as chaotic at e_r = {_um(f['sweep_onset_er'])}"
        + (f" (grid step {f['sweep_step'] * 1e6:.3g} um)." if f["sweep_step"] else "."),
    ]
    if loss and f["sweep_onset_er"] is not None:
        gap = f["sweep_onset_er"] - loss["er"]
        lines.append(f"- Chaos in the sweep begins {abs(gap) * 1e6:.3g} um {'above' if gap >= 0 else 'below'} the first "
                     "loss of stability of the period-1 orbit: between them the motion leaves the period-1 orbit "
                     "(a torus after a Neimark-Sacker point, or a jump after a fold) before it becomes chaotic.")
    return lines


__all__ = ["run_branch", "finding", "finding_lines", "first_loss_of_stability"]
