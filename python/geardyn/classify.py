"""Motion classification from numbers a reviewer can check.

The decision, in order (thresholds in docs/analysis.md):

1. **period-n** (n <= 64): the stroboscopic Poincare points repeat with period
   n: ``max_k |P[k+n] - P[k]| <= tol`` over the sampled points, with
   ``tol = rel_tol * attractor size`` (the size is the range of each coordinate
   over the samples, at least ``abs_floor``).
2. Otherwise, with a largest Lyapunov exponent: **chaotic** if ``lambda T`` (per
   section period) exceeds ``max(lyap_min, 3 stderr T)``; else
   **quasi-periodic** (a bounded, non-repeating, non-diverging motion).
3. Without an exponent, the 0-1 test decides: **chaotic** if ``K > k_chaos``,
   else **quasi-periodic**.

Contact regime (gear-rattle vocabulary), from the located events per period:
**no-impact** (contact never lost), **single-sided impact** (contact lost and
regained on the drive side only), **double-sided impact** (back-side impacts).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any, Sequence

import numpy as np

from .errors import ParameterError

MAX_PERIOD = 64


@dataclass(frozen=True)
class Classification:
    """A motion type with its evidence."""

    kind: str  # "period-n", "quasi-periodic", "chaotic"
    period: int | None  # n for period-n motion
    distinct_points: int  # distinct Poincare points at the tolerance
    tolerance: float  # relative tolerance used
    lyapunov: float | None = None  # largest exponent (1/s)
    lyapunov_stderr: float | None = None
    lyapunov_per_period: float | None = None  # lambda * T
    K: float | None = None  # 0-1 test
    contact: str | None = None  # no-impact / single-sided impact / double-sided impact
    impacts_per_period: float | None = None
    contact_losses_per_period: float | None = None
    notes: tuple[str, ...] = field(default_factory=tuple)

    @property
    def label(self) -> str:
        return self.kind if self.period is None else f"period-{self.period}"

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["label"] = self.label
        d["notes"] = list(self.notes)
        return d


def _tolerance(pts: np.ndarray, scale, rel_tol: float, abs_floor: float) -> float:
    size = np.ptp(pts, axis=0) if scale is None else np.broadcast_to(np.asarray(scale, dtype=float), pts.shape[1:])
    return max(rel_tol * float(np.max(size)), abs_floor)


def find_period(points: np.ndarray, rel_tol: float = 1e-4, abs_floor: float = 0.0, max_period: int = MAX_PERIOD,
                scale=None) -> int | None:
    """Smallest n such that the section points repeat with period n, or None.

    `scale` is the attractor size per coordinate (e.g. the range of the sampled
    series); default: the range of the section points themselves."""
    pts = _as_points(points)
    m = len(pts)
    tol = _tolerance(pts, scale, rel_tol, abs_floor)
    if np.all(np.ptp(pts, axis=0) <= tol):
        return 1
    for n in range(1, min(max_period, m // 2) + 1):
        if np.all(np.abs(pts[n:] - pts[:-n]) <= tol):
            return n
    return None


def distinct_points(points: np.ndarray, rel_tol: float = 1e-4, abs_floor: float = 0.0, scale=None) -> int:
    """Number of distinct section points (greedy clustering at the tolerance)."""
    pts = _as_points(points)
    tol = _tolerance(pts, scale, rel_tol, abs_floor)
    centres: list[np.ndarray] = []
    for p in pts:
        if not any(np.all(np.abs(p - c) <= tol) for c in centres):
            centres.append(p)
            if len(centres) > 4 * MAX_PERIOD:
                break
    return len(centres)


def contact_regime(contact_losses: float, back_impacts: float) -> str:
    """Gear-rattle regime from event counts."""
    if contact_losses <= 0:
        return "no-impact"
    return "double-sided impact" if back_impacts > 0 else "single-sided impact"


def classify(
    points: np.ndarray,
    *,
    period: float = 1.0,
    lyapunov: float | None = None,
    lyapunov_stderr: float | None = None,
    K: float | None = None,
    contact_losses: float | None = None,
    impacts: float | None = None,
    back_impacts: float | None = None,
    samples: int | None = None,
    scale=None,
    rel_tol: float = 1e-4,
    abs_floor: float = 0.0,
    lyap_min: float = 0.01,
    k_chaos: float = 0.5,
) -> Classification:
    """Classifies a steady motion from its Poincare points (samples x coords) and,
    where given, its largest Lyapunov exponent (with standard error), its 0-1 test
    K, and the event counts over the `samples` sampled periods. `scale`: the
    attractor size per coordinate for the tolerance (default: the points' range)."""
    if not (0 < rel_tol < 1):
        raise ParameterError(f"invalid argument 'rel_tol' = {rel_tol!r}: allowed 0 < rel_tol < 1")
    pts = _as_points(points)
    n = find_period(pts, rel_tol, abs_floor, scale=scale)
    nd = distinct_points(pts, rel_tol, abs_floor, scale=scale)
    notes: list[str] = []
    lam_T = None if lyapunov is None or not np.isfinite(lyapunov) else lyapunov * period
    se_T = None if lyapunov_stderr is None or not np.isfinite(lyapunov_stderr) else lyapunov_stderr * period
    if n is not None:
        kind = "period-n"
        if lam_T is not None and lam_T > max(lyap_min, 3 * (se_T or 0.0)):
            notes.append("repeating section points but a positive exponent: check the transient")
    elif lam_T is not None:
        kind = "chaotic" if lam_T > max(lyap_min, 3 * (se_T or 0.0)) else "quasi-periodic"
        if K is not None and (K > k_chaos) != (kind == "chaotic"):
            notes.append(f"the 0-1 test (K = {K:.2f}) disagrees with the Lyapunov exponent")
    elif K is not None:
        kind = "chaotic" if K > k_chaos else "quasi-periodic"
    else:
        kind = "quasi-periodic"
        notes.append("no exponent or 0-1 test given: non-repeating motion reported as quasi-periodic")
    regime = None
    per_imp = per_loss = None
    if contact_losses is not None and back_impacts is not None:
        regime = contact_regime(contact_losses, back_impacts)
        if samples:
            per_loss = contact_losses / samples
            per_imp = (impacts if impacts is not None else contact_losses) / samples
    return Classification(
        kind=kind if kind != "period-n" else "period-n",
        period=n,
        distinct_points=nd,
        tolerance=rel_tol,
        lyapunov=None if lyapunov is None else float(lyapunov),
        lyapunov_stderr=None if lyapunov_stderr is None else float(lyapunov_stderr),
        lyapunov_per_period=lam_T,
        K=None if K is None else float(K),
        contact=regime,
        impacts_per_period=per_imp,
        contact_losses_per_period=per_loss,
        notes=tuple(notes),
    )


def _as_points(points: Sequence | np.ndarray) -> np.ndarray:
    pts = np.asarray(points, dtype=float)
    if pts.ndim == 1:
        pts = pts[:, None]
    if pts.ndim != 2 or len(pts) < 2:
        raise ParameterError(f"invalid argument 'points': need at least 2 section points (samples x coords), got shape {pts.shape}")
    if not np.all(np.isfinite(pts)):
        raise ParameterError("invalid argument 'points': non-finite section points (the integration failed?)")
    return pts
