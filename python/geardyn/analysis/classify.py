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

Before 2 and 3 (unless the exponent says chaotic), the **settling test**
(`settling`): points that do not repeat, but whose distances
``d_k = max |P[k+n] - P[k]|`` fall geometrically onto a period-n orbit, are a
period-n motion still settling, not quasi-periodic or chaotic motion: either the
second half of the points repeats (settled within the run), or a log-linear fit
of the distances' envelope falls clearly, steadily to the end, and says how many
more periods it needs to reach the tolerance.

A settling sequence that has not reached the tolerance within the run is **not
settled**, a class of its own (never periodic): it names the period it is settling
onto, the decay per period and about how many more periods it needs.

The whole state decides (`state_section`): the section points of every state, in the
model's state scales, the neutral rigid-body motion removed, so every plotted channel
of one run gets the same class.

The largest Lyapunov exponent is reported with its 95 % confidence interval
(`LYAP_T95` standard errors, Student's t for the 10 windows of the estimate); an
interval that contains 0, or two methods that disagree beyond their combined error,
is **not significant**. A significant positive exponent with repeating section
points, or a significant negative one with points that do not repeat, is a
**contradiction**, reported with its likely cause.

Contact regime (gear-rattle vocabulary), from the located events per period:
**no-impact** (contact never lost), **single-sided impact** (contact lost and
regained on the drive side only), **double-sided impact** (back-side impacts).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any, Sequence

import numpy as np

from ..errors import ParameterError

MAX_PERIOD = 64
#: The settling test (docs/analysis.md, "Classification"): the periods n tried, the fewest
#: distances it decides on, the envelope's window (the largest of this many consecutive
#: distances, so that an oscillating decay has no zeros), the least fall of the fitted
#: envelope over the samples, its largest scatter about the fit (RMS of the natural log),
#: and the least ratio of the second half's own slope to the whole fit's (no levelling off).
SETTLE_MAX_PERIOD = 8
SETTLE_MIN_DISTANCES = 12
SETTLE_WINDOW = 4
SETTLE_MAX_FALL = 0.1
SETTLE_MAX_SCATTER = 0.25
SETTLE_MIN_TAIL_SLOPE = 0.5
#: The integration's noise in section points, per unit of rtol and of the points' magnitude
#: (the NREL 5 MW gearbox's mesh forces at rtol 1e-9 scatter by 3.4e-8 and 6.2e-8 of their
#: size once the transient is gone, 34 and 62 rtol: five times the larger).
NOISE_PER_RTOL = 300.0
#: Student's t quantile for a two-sided 95 % interval with 9 degrees of freedom: the
#: exponent's standard error is that of its mean over 10 consecutive windows.
LYAP_T95 = 2.262
#: The smallest exponent per section period that counts as non-zero (as the chaos threshold).
LYAP_MIN_PER_PERIOD = 0.01


def lyapunov_interval(stderr: float | None) -> float | None:
    """Half-width of the 95 % confidence interval of an exponent with standard error `stderr`."""
    return None if stderr is None or not np.isfinite(stderr) else LYAP_T95 * float(stderr)


def lyapunov_significance(lam: float | None, stderr: float | None, period: float = 1.0,
                          other: float | None = None, other_stderr: float | None = None) -> str | None:
    """"positive", "negative" or "not significant" (the 95 % interval contains 0, the exponent
    per section period is below LYAP_MIN_PER_PERIOD in size, or a second estimate `other`
    differs by more than the combined 95 % interval); None without an exponent."""
    if lam is None or not np.isfinite(lam):
        return None
    ci = lyapunov_interval(stderr) or 0.0
    if other is not None and np.isfinite(other):
        ci2 = lyapunov_interval(other_stderr) or 0.0
        if abs(lam - other) > float(np.hypot(ci, ci2)):
            return "not significant"
    if abs(lam) <= ci or abs(lam * period) <= LYAP_MIN_PER_PERIOD:
        return "not significant"
    return "positive" if lam > 0 else "negative"


def state_section(poincare: np.ndarray, state_scale, projection=None, state_range=None):
    """The whole state's section points in the model's state scales, with the neutral
    rigid-body motion removed (`projection`, n x n, applied to each point), and the
    attractor size per state in the same units (`state_range`: the range of each state over
    the sampled run, neutral motion removed; None: the points' own range). Returns
    (points, size) for `classify(points, scale=size)`."""
    pts = np.asarray(poincare, dtype=float)
    scale = np.asarray(state_scale, dtype=float)
    if projection is not None:
        pts = pts @ np.asarray(projection, dtype=float).T
    pts = pts / scale
    size = np.ptp(pts, axis=0) if state_range is None else np.asarray(state_range, dtype=float) / scale
    if projection is not None:  # a coordinate the projection pins (the reference rotation) has no size
        size = np.where(np.all(np.asarray(projection) == 0, axis=1), 0.0, size)
    return pts, size


@dataclass(frozen=True)
class Classification:
    """A motion type with its evidence."""

    kind: str  # "period-n", "not settled", "quasi-periodic", "chaotic"
    period: int | None  # n for period-n motion (and the period a not-settled motion settles onto)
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
    settling_decay: float | None = None  # fitted decay of |P[k+n] - P[k]| per section period (settling test)
    settling_periods: float | None = None  # further transient periods for all points to repeat (0: settled)
    settled_after: int | None = None  # the sample from which the points repeat (settled within the run)
    lyapunov_ci: float | None = None  # half-width of the exponent's 95 % confidence interval (1/s)
    lyapunov_significance: str | None = None  # "positive", "negative", "not significant"
    contradiction: str | None = None  # the section and the exponent disagree: what and the likely cause

    @property
    def label(self) -> str:
        if self.kind == "not settled":
            decay = "" if self.settling_decay is None else f"decay {self.settling_decay:.4g} per period, "
            more = max(float(self.settling_periods or 0.0), 1.0)
            return f"not settled ({decay}about {more:.0f} more periods needed; settling onto period-{self.period})"
        if self.period is None:
            return self.kind
        base = f"period-{self.period}"
        if self.settling_periods is None:
            return base
        decay = "" if self.settling_decay is None else f", decay {self.settling_decay:.4g} per period"
        return f"{base} (settled after {self.settled_after} periods{decay})"

    @property
    def lyapunov_text(self) -> str | None:
        """"lambda_max = 52.0 +- 8.6 1/s (95 %)", with "not significant" where it is; None without one."""
        if self.lyapunov is None or not np.isfinite(self.lyapunov):
            return None
        ci = "" if self.lyapunov_ci is None else f" +- {self.lyapunov_ci:.2g}"
        sig = ", not significant" if self.lyapunov_significance == "not significant" else ""
        return f"lambda_max = {self.lyapunov:.3g}{ci} 1/s (95 %{sig})"

    @property
    def headline(self) -> str:
        """The class with the exponent and its interval, and a contradiction flag where there is one."""
        parts = [self.label]
        if self.lyapunov_text:
            parts.append(self.lyapunov_text)
        if self.K is not None:
            parts.append(f"K = {self.K:.2f}")
        head = ", ".join(parts)
        return head + ("; CONTRADICTION: see notes" if self.contradiction else "")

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
    limit = 4 * MAX_PERIOD + 1  # more centres than any periodic orbit has: stop counting
    centres = np.empty((limit,) + pts.shape[1:])
    k = 0
    for p in pts:
        # p is a new centre unless it lies within the tolerance of one found before (in order)
        if k == 0 or not np.any(np.all(np.abs(p - centres[:k]) <= tol, axis=tuple(range(1, pts.ndim)))):
            centres[k] = p
            k += 1
            if k >= limit:
                break
    return k


@dataclass(frozen=True)
class Settling:
    """The evidence of the settling test for one period n."""

    period: int
    decay: float | None  # fitted decay of the distances per section period
    periods_needed: float  # further transient periods for all points to repeat (0: they do from `settled_after` on)
    settled_after: int | None
    slope: float | None = None  # fitted ln(distance) per section period
    scatter: float | None = None  # RMS of ln(envelope) about the fit
    tail_slope: float | None = None  # the second half's own fitted slope


def noise_floor(points: np.ndarray, rtol: float) -> float:
    """The settling test's noise floor for section points integrated at `rtol`:
    NOISE_PER_RTOL x rtol x the largest magnitude of the points (absolute)."""
    pts = np.asarray(points, dtype=float)
    finite = pts[np.isfinite(pts)]
    return float(NOISE_PER_RTOL * rtol * np.max(np.abs(finite))) if finite.size else 0.0


def _line(k: np.ndarray, y: np.ndarray) -> tuple[float, float, float]:
    """Least-squares line y = a + b k: (a, b, RMS residual)."""
    b, a = np.polyfit(k, y, 1)
    return float(a), float(b), float(np.sqrt(np.mean((y - a - b * k) ** 2)))


def settling(points: np.ndarray, tol: float, max_period: int = SETTLE_MAX_PERIOD,
             noise_floor: float = 0.0) -> Settling | None:
    """The settling test: is a non-repeating sequence of section points a period-n motion
    still settling? `tol` is the absolute tolerance of `find_period`, raised here to
    `noise_floor` (the integration's noise in the points, absolute) where that is larger:
    a transient that has decayed into the noise has settled. For the smallest
    n = 1..max_period that passes, with ``d_k = max_c |P[k+n] - P[k]|``:

    (``k`` counts section periods, so the fitted slope is per period for every n.)

    * **settled within the run**: the points repeat (``d_k <= tol``) from some sample
      ``k0`` on, with at least half of the distances in that tail; the decay is the
      log-linear fit of the distances before it (two or more), which must fall
      (decay below 1);
    * **still settling**: the envelope ``E_k = max(d_k .. d_{k+w-1})`` (``w`` =
      SETTLE_WINDOW) fitted by ``ln E_k = a + b k`` falls clearly (``b + 3 se(b) < 0``
      and by SETTLE_MAX_FALL or more over the samples), steadily (RMS scatter at most
      SETTLE_MAX_SCATTER) and to the end (the second half's own slope at least
      SETTLE_MIN_TAIL_SLOPE of ``b``); the periods still needed are where the fitted
      line reaches ``tol``, ``k* = (ln tol - a) / b``: a transient that much longer
      makes every sampled point repeat.

    A quasi-periodic orbit's distances do not decay, nor do a chaotic one's: both fail.
    None where no n passes."""
    pts = _as_points(points)
    tol = max(tol, noise_floor)
    for n in range(1, max_period + 1):
        d = np.max(np.abs(pts[n:] - pts[:-n]), axis=1)
        M = len(d)
        if M < SETTLE_MIN_DISTANCES:
            break
        above = np.flatnonzero(d > tol)
        k0 = int(above[-1]) + 1 if len(above) else 0
        if 0 < k0 <= M // 2:
            decay = slope = None
            pos = np.flatnonzero(d[:k0] > 0)
            if len(pos) >= 2:
                _, slope, _ = _line(pos.astype(float), np.log(d[pos]))
                decay = float(np.exp(slope))
            if decay is None or decay < 1:
                return Settling(n, decay, 0.0, k0, slope)
    for n in range(1, max_period + 1):
        d = np.max(np.abs(pts[n:] - pts[:-n]), axis=1)
        M = len(d)
        w = SETTLE_WINDOW
        if M - w + 1 < SETTLE_MIN_DISTANCES:
            break
        if np.any(d <= 0):
            continue
        env = np.lib.stride_tricks.sliding_window_view(d, w).max(axis=1)
        k = np.arange(len(env), dtype=float)
        y = np.log(env)
        a, b, rms = _line(k, y)
        se = rms * np.sqrt(len(k) / max(len(k) - 2, 1)) / np.sqrt(np.sum((k - k.mean()) ** 2))
        half = len(k) // 2
        _, b2, _ = _line(k[half:], y[half:])
        if not (b + 3 * se < 0 and np.exp(b * k[-1]) <= SETTLE_MAX_FALL and rms <= SETTLE_MAX_SCATTER
                and b2 <= SETTLE_MIN_TAIL_SLOPE * b):
            continue
        # the fitted distance reaches tol at sample k* = (ln tol - a) / b: a transient k* periods
        # longer starts the sampled run there, and all its points repeat
        need = max((np.log(tol) - a) / b, 0.0) if tol > 0 else np.inf
        return Settling(n, float(np.exp(b)), float(np.ceil(need)), None, b, rms, b2)
    return None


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
    noise_floor: float = 0.0,
    lyapunov_check: float | None = None,
    lyapunov_check_stderr: float | None = None,
    aliasing: str | None = None,
    lyapunov_periods: int | None = None,
) -> Classification:
    """Classifies a steady motion from its Poincare points (samples x coords) and,
    where given, its largest Lyapunov exponent (with standard error), its 0-1 test
    K, and the event counts over the `samples` sampled periods. `scale`: the
    attractor size per coordinate for the tolerance (default: the points' range).
    Points that do not repeat but settle onto a period-n orbit (`settling`) are
    period-n with `settling_decay` (per period) and `settling_periods` (further
    periods needed; 0 when they repeat from `settled_after` on), unless the
    exponent says chaotic; those that have not reached the tolerance within the run are
    "not settled". `noise_floor`: the integration's noise in the points (absolute), the
    least tolerance of the settling test. `lyapunov_check` (with its stderr): a second
    estimate of the exponent (two-trajectory), which must agree for the exponent to be
    significant. `aliasing`: why the section may alias the motion (e.g. it is not a
    common period of the excitations), named as the likely cause of a contradiction;
    `lyapunov_periods`: the exponent's record length, named likewise."""
    if not (0 < rel_tol < 1):
        raise ParameterError(f"invalid argument 'rel_tol' = {rel_tol!r}: allowed 0 < rel_tol < 1")
    pts = _as_points(points)
    # distances below the integration's noise are no evidence of anything: the noise floor is
    # the least tolerance of the period test too (a static equilibrium's points scatter at it)
    abs_floor = max(abs_floor, noise_floor)
    n = find_period(pts, rel_tol, abs_floor, scale=scale)
    nd = distinct_points(pts, rel_tol, abs_floor, scale=scale)
    notes: list[str] = []
    lam_T = None if lyapunov is None or not np.isfinite(lyapunov) else lyapunov * period
    se_T = None if lyapunov_stderr is None or not np.isfinite(lyapunov_stderr) else lyapunov_stderr * period
    chaotic_exponent = lam_T is not None and lam_T > max(lyap_min, 3 * (se_T or 0.0))
    settle = None if n is not None or chaotic_exponent else settling(pts, _tolerance(pts, scale, rel_tol, abs_floor),
                                                                   noise_floor=noise_floor)
    if n is not None:
        kind = "period-n"
    elif settle is not None:
        kind, n = ("period-n" if settle.settled_after is not None else "not settled"), settle.period
        if settle.settled_after is not None:
            notes.append(f"settled: the section points repeat from sample {settle.settled_after} on")
        else:
            notes.append(f"not settled: the distances |P[k+{n}] - P[k]| fall by {settle.decay:.4g} per period "
                         f"(log-linear fit of their envelope, RMS scatter {settle.scatter:.2f} in ln); "
                         + f"a transient {settle.periods_needed:.0f} periods longer would make every sampled point "
                         "repeat")
        if K is not None and K > k_chaos:
            notes.append(f"the 0-1 test (K = {K:.2f}) reads the decaying transient as chaos")
    elif lam_T is not None:
        kind = "chaotic" if lam_T > max(lyap_min, 3 * (se_T or 0.0)) else "quasi-periodic"
        if K is not None and (K > k_chaos) != (kind == "chaotic"):
            notes.append(f"the 0-1 test (K = {K:.2f}) disagrees with the Lyapunov exponent")
    elif K is not None:
        kind = "chaotic" if K > k_chaos else "quasi-periodic"
    else:
        kind = "quasi-periodic"
        notes.append("no exponent or 0-1 test given: non-repeating motion reported as quasi-periodic")
    sig = lyapunov_significance(lyapunov, lyapunov_stderr, period, lyapunov_check, lyapunov_check_stderr)
    ci = lyapunov_interval(lyapunov_stderr) if lyapunov is not None and np.isfinite(lyapunov) else None
    if sig == "not significant" and lyapunov_check is not None and np.isfinite(lyapunov_check):
        ci2 = lyapunov_interval(lyapunov_check_stderr) or 0.0
        if abs(lyapunov - lyapunov_check) > float(np.hypot(ci or 0.0, ci2)):
            notes.append(f"the two Lyapunov estimates disagree ({lyapunov:.3g} and {lyapunov_check:.3g} 1/s, beyond "
                         "their combined 95 % interval): the exponent is not significant; a longer record decides")
    contradiction = None
    record = f" ({lyapunov_periods} periods)" if lyapunov_periods else ""
    if sig == "positive" and kind == "period-n":
        contradiction = (f"the section points repeat (period-{n}) but lambda_max = {lyapunov:.3g} +- {ci:.2g} 1/s is "
                         f"significantly positive; likely causes: the exponent's record is too short{record} or still "
                         "in the transient, or the section aliases a longer period")
    elif sig == "negative" and kind in ("quasi-periodic", "chaotic"):
        cause = aliasing or "the section period is not a period of the motion"
        contradiction = (f"the section points do not repeat but lambda_max = {lyapunov:.3g} +- {ci:.2g} 1/s is "
                         f"significantly negative (a stable orbit); likely causes: section aliasing ({cause}), or a "
                         "transient too short to settle")
    if contradiction:
        notes.append("contradiction: " + contradiction)
    regime = None
    per_imp = per_loss = None
    if contact_losses is not None and back_impacts is not None:
        regime = contact_regime(contact_losses, back_impacts)
        if samples:
            per_loss = contact_losses / samples
            per_imp = (impacts if impacts is not None else contact_losses) / samples
    return Classification(
        kind=kind,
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
        settling_decay=None if settle is None else settle.decay,
        settling_periods=None if settle is None else settle.periods_needed,
        settled_after=None if settle is None else settle.settled_after,
        lyapunov_ci=ci,
        lyapunov_significance=sig,
        contradiction=contradiction,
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
