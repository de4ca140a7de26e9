"""`harmonic_balance`: a periodic orbit as a truncated Fourier series, the
second method beside shooting (docs/guide/harmonic-balance.md).

The orbit of the first-order model `dx/dt = f(t, x)` over the period `T`
(`period` section periods) is sought as

    x(t) = a_0 + sum_{k=1..H} a_k cos(k w t) + b_k sin(k w t),   w = 2 pi / T,

and the Galerkin residual of `dx/dt - f` on those `2H + 1` functions is
driven to zero by Newton's method. The projection of `f` is computed by
alternating frequency-time evaluation (AFT): the series is synthesised at
`N >= 4H` equally spaced times (an inverse real FFT), the model's plain
piecewise field (contact state read from each sample's state, the stiffness
of its time phase) is evaluated there in one call (`_core.rhs_batch`), and
its first `H` harmonics are taken back by a real FFT. The Newton matrix is
the same projection of the frozen-mode Jacobian at the samples
(`_core.jacobian_batch`): `J dX = k-derivative of dX - P_H[A(t) dx(t)] / w`.
Up to `DENSE_MAX` unknowns it is built and factorised; above (nearly always), each Newton
step is solved by GMRES on the matrix-free product (FFTs), preconditioned by
the per-harmonic blocks of the period-mean Jacobian.

Non-smooth forces (backlash, rectangular stiffness) have Fourier
coefficients that fall algebraically, so the truncation error of the orbit
falls algebraically in `H` (not spectrally as for smooth fields); the guide
shows the measured orders.

The neutral rigid-body directions (`reduced.py`) are handled as the
shooting handles them: the components that carry them (`Reduced.pinned`) keep
their period means from the guess (those coefficients are not unknowns) and
the mean rows of their equations are left out (the rigid motion's drift per
period, which shooting leaves free too, is reported as `rigid_drift`). Every
other component is periodic.

Stability: the HB orbit's state at t = 0 is handed to the shooting's flow
map with its variational equations (saltation at every contact event), whose
reduced monodromy gives the Floquet multipliers, exactly as
`periodic_orbit` reports them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ... import _core
from ... import _rules as R
from ...errors import ConvergenceError, IntegrationError, ParameterError
from ...model import check_params, compiled, facts, model_info
from ..simulate import RTOL, TRANSIENT, _start_state
from .orbit import MAX_ITER, PERIOD, STABILITY_MARGIN, TOL, PeriodicOrbit, section_period
from .reduced import reduced_coordinates
from .shooting import evaluate, plain_flow

HARMONICS = R.integer(1, 20_000)
OVERSAMPLING = R.integer(2, 64)
STABILITY = R.choice("shooting", "none")
#: Largest number of unknowns whose Newton matrix is built and factorised (above: GMRES). Kept small:
#: the Kahraman-Singh branch at H = 40 (162 unknowns) took 70 s with dense LU on a loaded 2-core
#: machine (threaded LAPACK) and 5.2 s with GMRES, the bifurcations equal to 2e-10.
DENSE_MAX = 100
#: GMRES: relative tolerance of an inexact Newton step (the seed at H = 160..640 converges in 2 Newton
#: iterations at 1e-5, in 3 at 1e-3), Krylov vectors per restart (20 took 3-5x the time of 60), restarts.
GMRES_RTOL, GMRES_RESTART, GMRES_MAXITER = 1e-6, 60, 20
#: Most halvings of one Newton step (the step is halved while the residual does not decrease).
MAX_HALVINGS = 8


def sample_count(H: int, oversampling: int) -> int:
    """The AFT time samples: the smallest power of two >= max(oversampling * H, 2H + 2, 16)."""
    need = max(oversampling * H, 2 * H + 2, 16)
    return 1 << int(np.ceil(np.log2(need)))


class Discretisation:
    """The harmonic-balance problem of one parameter set: `H` harmonics of the
    period `T`, `N` AFT samples. Coefficients `X` are arrays (n, 2H+1) laid out
    `[a_0, a_1..a_H, b_1..b_H]` per state component; the unknown vector holds
    the free ones (the pinned components' means left out), each divided by its
    state scale (a_0) or by scale / sqrt(2) (a_k, b_k), so that its Euclidean
    norm is the RMS over the period of the scaled state."""

    def __init__(self, p, H: int, N: int, period: int = 1):
        self.p, self.H, self.N, self.period = p, H, N, period
        self.model = compiled(p)
        self.T = period * section_period(p)
        self.w = 2.0 * np.pi / self.T
        # samples half a spacing off the period's start: a time break at a simple fraction of the
        # period (a mesh period's start, t = 0) then never falls on a sample, where round-off of t_j
        # would decide which side of the jump the sample sees (a residual that jumps with the parameter)
        self.t = self.T * (np.arange(N) + 0.5) / N
        self.shift = np.exp(1j * np.pi * np.arange(N // 2 + 1) / N)  # e^{i k w dt/2}
        red = reduced_coordinates(p)
        self.red = red
        self.n = int(model_info(p)["dim"])
        self.scale = red.scale
        self.mask = np.ones((self.n, 2 * H + 1), dtype=bool)
        self.mask[red.pinned, 0] = False
        wts = np.full(2 * H + 1, np.sqrt(0.5))
        wts[0] = 1.0
        self.unit = self.scale[:, None] * wts[None, :]  # coefficient per unit of the unknown vector
        self.k = np.arange(1, H + 1, dtype=float)
        self.size = int(self.mask.sum())

    # --- Fourier series <-> samples (a trailing batch axis of columns allowed after n, M)
    def synth(self, X: np.ndarray) -> np.ndarray:
        """Samples (N, n, ...) of the series with coefficients X (n, 2H+1, ...)."""
        H, N = self.H, self.N
        X = np.moveaxis(X, 1, -1)  # (n, ..., M)
        c = np.zeros(X.shape[:-1] + (N // 2 + 1,), dtype=complex)
        c[..., 0] = N * X[..., 0]
        c[..., 1:H + 1] = 0.5 * N * (X[..., 1:H + 1] - 1j * X[..., H + 1:])
        c *= self.shift
        x = np.fft.irfft(c, n=N, axis=-1)  # (n, ..., N)
        return np.moveaxis(x, -1, 0)

    def analyse(self, x: np.ndarray) -> np.ndarray:
        """The coefficients (n, 2H+1, ...) of the first H harmonics of samples x (N, n, ...)."""
        H, N = self.H, self.N
        C = np.fft.rfft(np.moveaxis(x, 0, -1), axis=-1) * (np.conj(self.shift) / N)  # (n, ..., N/2+1)
        X = np.concatenate([C[..., :1].real, 2.0 * C[..., 1:H + 1].real, -2.0 * C[..., 1:H + 1].imag], axis=-1)
        return np.moveaxis(X, -1, 1)

    def derivative(self, X: np.ndarray) -> np.ndarray:
        """d/d(w t) of the series: a_k -> k b_k, b_k -> -k a_k (the mean drops)."""
        H = self.H
        k = self.k.reshape((1, H) + (1,) * (X.ndim - 2))
        D = np.zeros_like(X)
        D[:, 1:H + 1] = k * X[:, H + 1:]
        D[:, H + 1:] = -k * X[:, 1:H + 1]
        return D

    # --- unknown vector <-> coefficients
    def pack(self, X: np.ndarray) -> np.ndarray:
        return (X / self.unit)[self.mask]

    def unpack(self, u: np.ndarray, fixed: np.ndarray) -> np.ndarray:
        """Coefficients from the unknowns `u`, the pinned means taken from `fixed`."""
        X = np.array(fixed, dtype=float)
        X[self.mask] = u * self.unit[self.mask]
        return X

    # --- residual and Jacobian
    def states(self, X: np.ndarray) -> np.ndarray:
        return np.ascontiguousarray(self.synth(X))

    def residual_full(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The Galerkin residual D X - P_H f / w (n, 2H+1) and the samples of x."""
        x = self.states(X)
        f = np.asarray(_core.rhs_batch(self.model, self.t, x))
        if not np.all(np.isfinite(f)):
            raise IntegrationError("harmonic balance: the right-hand side is not finite at the orbit's samples")
        return self.derivative(X) - self.analyse(f) / self.w, x

    def residual(self, X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The residual in the unknowns' units (the rows of the unknowns), and the samples."""
        Rf, x = self.residual_full(X)
        return (Rf / self.unit)[self.mask], x

    def jacobian_samples(self, x: np.ndarray) -> np.ndarray:
        return np.asarray(_core.jacobian_batch(self.model, self.t, x))

    def operator(self, A: np.ndarray):
        """The Newton matrix as (matvec on unknown vectors, the same on a block of columns)."""
        mask, unit = self.mask, self.unit

        def apply_cols(V: np.ndarray) -> np.ndarray:  # V (size, m)
            m = V.shape[1]
            dX = np.zeros((self.n, 2 * self.H + 1, m))
            dX[mask] = V * unit[mask][:, None]
            dx = self.synth(dX)  # (N, n, m)
            g = A @ dx  # (N, n, n) @ (N, n, m): batched matrix products
            out = (self.derivative(dX) - self.analyse(g) / self.w) / unit[:, :, None]
            return out[mask]

        return (lambda v: apply_cols(v[:, None])[:, 0]), apply_cols

    def preconditioner(self, A: np.ndarray):
        """The inverse of the per-harmonic blocks of the mean Jacobian (in the unknowns' units)."""
        n, H = self.n, self.H
        Abar = A.mean(axis=0) / self.w
        s = self.scale
        B0 = -(Abar * s[None, :] / s[:, None])  # a_0 block in units of the scales
        free0 = self.mask[:, 0]
        B0 = B0[np.ix_(free0, free0)]
        inv0 = np.linalg.inv(B0) if B0.size else B0
        As = -(Abar * s[None, :] / s[:, None])
        blocks = np.zeros((H, 2 * n, 2 * n))
        blocks[:, :n, :n] = As
        blocks[:, n:, n:] = As
        eye = np.eye(n)
        blocks[:, :n, n:] = self.k[:, None, None] * eye
        blocks[:, n:, :n] = -self.k[:, None, None] * eye
        invk = np.linalg.inv(blocks)
        mask = self.mask
        idx = np.full(mask.shape, -1)
        idx[mask] = np.arange(self.size)

        def apply(v: np.ndarray) -> np.ndarray:
            V = np.zeros(mask.shape)
            V[mask] = v
            out = np.zeros(mask.shape)
            out[free0, 0] = inv0 @ V[free0, 0]
            ab = np.concatenate([V[:, 1:H + 1].T, V[:, H + 1:].T], axis=1)  # (H, 2n)
            r = (invk @ ab[:, :, None])[:, :, 0]
            out[:, 1:H + 1] = r[:, :n].T
            out[:, H + 1:] = r[:, n:].T
            return out[mask]

        return apply

    def coefficients_of(self, x: np.ndarray) -> np.ndarray:
        """The coefficients of samples (N, n) at this discretisation's times."""
        return self.analyse(np.asarray(x, dtype=float))


def linear_solve(matvec, apply_cols, precond, size: int, b: np.ndarray, border=None) -> np.ndarray:
    """Solves the Newton system `J d = b`, or the bordered one `[[J, c], [r^T, 0]] d = b`
    (border = (c, r, corner)): dense LU up to DENSE_MAX unknowns, else preconditioned GMRES."""
    if border is None:
        full = matvec
        pre = precond
        m = size
    else:
        c, r, corner = border
        m = size + 1

        def full(v):
            return np.concatenate([matvec(v[:-1]) + c * v[-1], [r @ v[:-1] + corner * v[-1]]])

        def pre(v):
            return np.concatenate([precond(v[:-1]), [v[-1]]])

    if m <= DENSE_MAX:
        J = apply_cols(np.eye(size))
        if border is not None:
            J = np.block([[J, c[:, None]], [r[None, :], np.array([[corner]])]])
        return np.linalg.solve(J, b)
    from scipy.sparse.linalg import LinearOperator, gmres  # heavy: imported on first use

    op = LinearOperator((m, m), matvec=full, dtype=float)
    M = LinearOperator((m, m), matvec=pre, dtype=float)
    d, _info = gmres(op, b, M=M, rtol=GMRES_RTOL, atol=0.0, restart=GMRES_RESTART, maxiter=GMRES_MAXITER)
    return d


def newton(disc: Discretisation, X: np.ndarray, *, tol: float, max_iter: int) -> tuple[np.ndarray, int, float, tuple]:
    """Damped Newton on the Galerkin residual from coefficients X; returns
    (X, iterations, residual, history) or a ConvergenceError naming the residual."""
    u = disc.pack(X)
    r, x = disc.residual(X)
    norm = float(np.max(np.abs(r))) if r.size else 0.0
    history = [norm]
    it = 0
    while norm >= tol:
        if it >= max_iter:
            raise ConvergenceError(
                f"harmonic balance: Newton did not converge, residual {norm:.3g} state scales after {it} iterations "
                f"(tolerance {tol:g}); try more harmonics, another guess or a longer transient")
        it += 1
        A = disc.jacobian_samples(x)
        matvec, cols = disc.operator(A)
        try:
            du = linear_solve(matvec, cols, disc.preconditioner(A), disc.size, -r)
        except np.linalg.LinAlgError:
            raise ConvergenceError(
                f"harmonic balance: singular Newton matrix at iteration {it} (residual {norm:.3g} state scales)") from None
        alpha, best = 1.0, None
        for _ in range(MAX_HALVINGS + 1):
            Xt = disc.unpack(u + alpha * du, X)
            try:
                rt, xt = disc.residual(Xt)
            except IntegrationError:
                rt = None
            if rt is not None and np.max(np.abs(rt)) < norm:
                best = (Xt, rt, xt)
                break
            alpha /= 2
        if best is None:
            if rt is None:
                raise ConvergenceError(f"harmonic balance: the Newton step leaves the model's domain at iteration {it}")
            best = (Xt, rt, xt)
        X, r, x = best
        u = disc.pack(X)
        norm = float(np.max(np.abs(r)))
        history.append(norm)
    return X, it, norm, tuple(history)


def guess_samples(p, guess, disc: Discretisation, transient_periods: float, rtol: float) -> np.ndarray:
    """Samples (N, n) of the first guess at the discretisation's times."""
    dim = disc.n
    if isinstance(guess, HarmonicBalanceOrbit):
        return guess.at(disc.t)
    x0 = np.array(guess.x0, dtype=float) if isinstance(guess, PeriodicOrbit) else (
        None if guess is None else _start_state(p, guess, dim))
    if x0 is None:
        x0 = _start_state(p, None, dim)
        n_tr = int(np.ceil(transient_periods))
        if n_tr:
            x0 = plain_flow(p, x0, 0.0, n_tr * section_period(p), rtol)
    t_eval = disc.t
    _, x, _ = compiled(p).integrate_dop853(np.ascontiguousarray(x0), 0.0, disc.T, rtol=rtol, t_eval=t_eval,
                                           max_outputs=disc.N + 4)
    return np.asarray(x)[:disc.N]


def series_at(X: np.ndarray, H: int, T: float, t) -> np.ndarray:
    """The states (t.size x dim) of the series with coefficients X (period T) at the times t."""
    t = np.atleast_1d(np.asarray(t, dtype=float))
    ph = np.outer(t, np.arange(1, H + 1)) * (2.0 * np.pi / T)
    return X[:, 0][None, :] + np.cos(ph) @ X[:, 1:H + 1].T + np.sin(ph) @ X[:, H + 1:].T


def rigid_drift(disc: Discretisation, X: np.ndarray) -> np.ndarray:
    """The left-out mean rows of the pinned components times the period: the drift per
    period of the rigid motion (in each pinned component's unit)."""
    Rf, _ = disc.residual_full(X)
    return -Rf[disc.red.pinned, 0] * 2.0 * np.pi


def floquet(p, x0: np.ndarray, T: float, rtol: float):
    """Reduced monodromy, multipliers (largest first) and the flow-map dict from x0 over T."""
    red = reduced_coordinates(p)
    ev = evaluate(p, red, red.reduce(x0)[None, :], red.rigid_part(x0)[None, :], T, rtol)
    M = ev.monodromy()
    mu = np.linalg.eigvals(M) if M.size else np.zeros(0, complex)
    mu = mu[np.argsort(-np.abs(mu), kind="stable")].astype(complex)
    return M, mu, ev


@dataclass(frozen=True)
class HarmonicBalanceOrbit(PeriodicOrbit):
    """A periodic orbit by harmonic balance: a `PeriodicOrbit` (so it can be
    handed to `periodic_orbit` or `continuation` as a guess) whose `t`,
    `states` are the series at the AFT samples (half a spacing off t = 0; the
    start and end points added, as shooting's orbits have them), with

    harmonics : the number H of harmonics of the period kept.
    coefficients : the series (dim x 2H+1 per state component, `[a_0, a_1..a_H,
        b_1..b_H]`, in the state units): `x(t) = a_0 + sum a_k cos(k w t) + b_k
        sin(k w t)`, `w = 2 pi / period`.
    residual : the largest Galerkin residual in state scales (per unit of w t).
    rigid_drift : the rigid motion's drift over one period along the pinned
        components (their left-out mean rows; shooting leaves it free as well).
    history : the residual after each Newton iteration.
    The Floquet multipliers and `monodromy` are those of the flow from `x0` over
    one period (the shooting's variational equations); `events` are the contact
    events of that flow (empty when `stability="none"`, and then `multipliers`
    is empty and `stable` is None)."""

    harmonics: int = 0
    coefficients: np.ndarray = None
    rigid_drift: np.ndarray = None
    history: tuple = ()

    def at(self, t) -> np.ndarray:
        """The states (t.size x dim) of the series at the times `t`."""
        return series_at(self.coefficients, self.harmonics, self.period, t)

    def amplitudes(self) -> np.ndarray:
        """|X_k| = sqrt(a_k^2 + b_k^2) per state component (dim x H+1; column 0 is |a_0|)."""
        H = self.harmonics
        X = self.coefficients
        return np.column_stack([np.abs(X[:, 0]), np.hypot(X[:, 1:H + 1], X[:, H + 1:])])


def orbit_of(p, disc: Discretisation, X: np.ndarray, *, iterations: int, residual: float, history: tuple,
             stability: str, rtol: float) -> HarmonicBalanceOrbit:
    """The orbit object of converged coefficients."""
    x = disc.synth(X)
    x0 = series_at(X, disc.H, disc.T, np.zeros(1))[0]
    events = {"t": np.zeros(0), "mesh": np.zeros(0, dtype=np.int64), "kind": np.array([], dtype=object)}
    if stability == "shooting":
        M, mu, ev = floquet(p, x0, disc.T, rtol)
        d = ev.maps[0]
        events = {"t": np.asarray(d["event_t"], dtype=float), "mesh": np.asarray(d["event_mesh"], dtype=np.int64),
                  "kind": np.array(list(d["event_kind"]), dtype=object)}
        stable = bool(mu.size == 0 or np.max(np.abs(mu)) < 1.0 - STABILITY_MARGIN)
    else:
        M, mu, stable = np.zeros((0, 0)), np.zeros(0, complex), None
    info = model_info(p)
    return HarmonicBalanceOrbit(
        params=p, x0=x0, period=disc.T, period_multiple=disc.period, multipliers=mu, stable=stable,
        t=np.concatenate([[0.0], disc.t, [disc.T]]), states=np.vstack([x0[None, :], x, x0[None, :]]), events=events, iterations=iterations,
        residual=residual, segments=1, monodromy=M, state_names=tuple(info["state_names"]),
        time_unit=facts(p).time_unit, harmonics=disc.H, coefficients=X, rigid_drift=rigid_drift(disc, X),
        history=history)


def harmonic_balance(
    p,
    guess=None,
    period: int = 1,
    *,
    harmonics: int = 40,
    oversampling: int = 16,
    transient_periods: float = 100.0,
    tol: float = 1e-9,
    max_iter: int = 30,
    stability: str = "shooting",
    rtol: float = 1e-10,
) -> HarmonicBalanceOrbit:
    """The periodic orbit of period `period` section periods (the common period
    of the excitations) as a Fourier series of `harmonics` harmonics of that
    period, by harmonic balance with alternating frequency-time evaluation of
    the mesh forces (docs/guide/harmonic-balance.md).

    guess : a full state at t = 0 (the series is started from one period of the
        trajectory from it), a `PeriodicOrbit` (its `x0`) or a
        `HarmonicBalanceOrbit` (its series, at any number of harmonics); None:
        the model's start state after `transient_periods` section periods.
    harmonics : H, the harmonics of the period kept (a train whose common period
        spans many mesh periods needs H of several times that number).
    oversampling : the AFT samples per harmonic: N is the power of two >=
        oversampling * H (at least 2H + 2).
    tol : the Galerkin residual (largest, in state scales) below which Newton
        stops; `max_iter` iterations at most, else `geardyn.ConvergenceError`.
    stability : "shooting": the Floquet multipliers of the flow from the
        orbit's `x0` over one period (variational equations at DOP853 `rtol`);
        "none": no multipliers.
    rtol : DOP853 tolerance of the first guess's period and of the stability flow.
    Every argument is checked first."""
    check_params(p)
    period = PERIOD.check("period", period)
    H = HARMONICS.check("harmonics", harmonics)
    oversampling = OVERSAMPLING.check("oversampling", oversampling)
    transient_periods = TRANSIENT.check("transient_periods", transient_periods)
    tol = TOL.check("tol", tol)
    max_iter = MAX_ITER.check("max_iter", max_iter)
    stability = STABILITY.check("stability", stability)
    rtol = RTOL.check("rtol", rtol)
    if guess is not None and not isinstance(guess, PeriodicOrbit):
        guess = _start_state(p, guess, model_info(p)["dim"])
    disc = Discretisation(p, H, sample_count(H, oversampling), period)
    X0 = disc.coefficients_of(guess_samples(p, guess, disc, transient_periods, rtol))
    X, it, res, hist = newton(disc, X0, tol=tol, max_iter=max_iter)
    return orbit_of(p, disc, X, iterations=it, residual=res, history=hist, stability=stability, rtol=rtol)


__all__ = ["HarmonicBalanceOrbit", "harmonic_balance", "Discretisation", "sample_count", "DENSE_MAX"]
