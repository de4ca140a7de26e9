"""Pseudo-arclength continuation of periodic orbits (geardyn.continuation) on the
single-DOF gear pair: the linear case against its closed-form response, the
softening jump of the backlash pair (folds against the jumps of brute-force up
and down sweeps and against a harmonic-balance estimate, coexisting branches),
grazing, period doubling, and the errors."""

from __future__ import annotations

import numpy as np
import pytest

import geardyn
from geardyn.analysis.periodic import continuation, doubled_orbit, periodic_orbit
from geardyn.analysis.periodic.shooting import plain_flow

ZETA, FM, FT = 0.05, 0.1, 0.1


def _pair(**kw):
    # constant stiffness, one transmission-error harmonic: a softening jump near Omega = 0.6 .. 0.73
    return geardyn.presets.kahraman_singh1991().replace(k_cos=(), ft=(FT,), b=1.0, fm=FM, zeta=ZETA, **kw)


@pytest.fixture(scope="module")
def branch():
    return continuation(_pair(), "omega", 0.5, 1.0, ds_max=0.1)


def _bifs(ds, kind):
    return ds.bifurcation_param.values[ds.bifurcation_kind.values == kind]


def test_the_linear_response_is_the_closed_form_one():
    # b = 0 (f(x) = x) and a mean load F_m = 0.5 above the largest amplitude (0.1): x never reaches the
    # zero-width "gap" (no formal crossings of x = 0, no grazing)
    fm = 0.5
    p = geardyn.SdofParams(b=0.0, k_cos=(), ft=(0.01,), zeta=ZETA, fm=fm, omega=0.5)
    ds = continuation(p, "omega", 0.5, 1.5, rtol=1e-12, tol=1e-11, ds_max=0.2)
    w = ds.param.values
    amp = 0.01 * w**2 / (1 - w**2 + 2j * ZETA * w)
    x0 = fm + amp.real  # the section state at tau = 0 (mod the period)
    v0 = (1j * w * amp).real
    scale = np.abs(amp)
    err = max(np.max(np.abs(ds.x0.sel(state="x").values - x0) / scale), np.max(np.abs(ds.x0.sel(state="dx").values - v0) / scale))
    assert err < 2e-9, err  # measured 3.2e-10 of the amplitude (the issue asks 1e-8)
    pp = 2 * np.abs(amp)
    assert np.max(np.abs(ds.delta_pp.values - pp) / pp) < 1e-3  # sampled peak (128 per period): measured 2.9e-4
    assert w[0] == 0.5 and w[-1] > 1.5 and np.all(np.diff(w) > 0), w  # no fold: the parameter only grows
    assert ds.stable.all() and ds.sizes["bifurcation"] == 0 and not ds.events_per_orbit.any()
    assert ds.attrs["end_reason"].startswith("omega left the range")


def _brute_force(p, omegas, x, periods=300):
    """Up or down in omega, each value from the previous one's final section state at tau = 0 (the excitation
    phase carried over); the peak-to-peak response over the last period."""
    out = []
    for w in omegas:
        q = p.replace(omega=float(w))
        T = 2 * np.pi / w
        x = plain_flow(q, x, 0.0, periods * T, 1e-9)
        tr = geardyn.simulate(q, x0=x, revolutions=1, t_eval=np.linspace(0, T, 257), method="dop853")
        out.append(np.ptp(tr["x"]))
    return np.array(out)


def test_folds_bracket_the_hysteresis_of_up_and_down_sweeps(branch):
    folds = np.sort(_bifs(branch, "fold"))
    assert folds.size == 2, branch.bifurcation_kind.values
    lo, hi = folds  # measured 0.58533 and 0.73136
    w = np.round(np.arange(0.55, 0.7701, 0.01), 4)
    p = _pair()
    up = _brute_force(p, w, np.array([0.0, 0.0]))
    down = _brute_force(p, w[::-1], np.array([1.0, 0.0]))[::-1]
    jump_up = np.argmax(np.diff(up))  # the last small-amplitude value on the way up
    jump_down = np.argmax(np.diff(down))  # the last small-amplitude value on the way down
    assert w[jump_up] < hi < w[jump_up + 1], (w[jump_up], hi)
    assert w[jump_down] < lo < w[jump_down + 1], (w[jump_down], lo)
    # in between both brute-force branches coexist: the continued branch has three orbits there
    inside = (w > lo + 0.01) & (w < hi - 0.01)
    assert np.all(down[inside] > 3 * up[inside])
    # and the branch crosses each such value three times: small and large stable orbits, an unstable one between
    lam, pp, stable = branch.param.values, branch.delta_pp.values, branch.stable.values
    for wi in (0.62, 0.65, 0.70):
        k = np.flatnonzero(np.sign(lam[1:] - wi) != np.sign(lam[:-1] - wi))
        assert k.size == 3, (wi, k)
        at = [pp[j] + (pp[j + 1] - pp[j]) * (wi - lam[j]) / (lam[j + 1] - lam[j]) for j in k]
        assert [bool(stable[j] and stable[j + 1]) for j in k] == [True, False, True]
        i = int(np.flatnonzero(w == wi)[0])
        # the stable ones are the brute-force responses (interpolated along the branch: measured within 0.93 %)
        assert abs(at[0] - up[i]) < 0.05 * up[i] and abs(at[2] - down[i]) < 0.05 * down[i], (wi, at, up[i], down[i])
    # at the folds the largest multiplier is +1
    for f in folds:
        k = int(np.argmin(np.abs(branch.bifurcation_param.values - f)))
        # measured 1.4e-10, 2.3e-12 (Broyden's corrector; Newton's, newton="full": 2.8e-11, 4.7e-11)
        assert abs(branch.bifurcation_max_multiplier.values[k] - 1.0) < 1e-9


def _harmonic_balance_folds(p, amplitudes=np.linspace(0.05, 1.5, 1500)):
    """One harmonic and a mean: x = a0 + A cos(theta), forcing F_m + F_t Omega^2 cos(theta + phi),
    dead zone f of half-width b. The mean and first harmonic of f give a0(A) and the effective
    stiffness K(A); then (K - Omega^2)^2 + (2 zeta Omega)^2 = (F_t Omega^2 / A)^2 is a quadratic in
    Omega^2. Returns the folds: the turning points of Omega along both roots."""
    th = np.linspace(0, 2 * np.pi, 2048, endpoint=False)[None, :]
    b = p.b
    A = amplitudes[:, None]

    def f(x):
        return np.where(x > b, x - b, np.where(x < -b, x + b, 0.0))

    a0 = np.full_like(A, FM + b)
    for _ in range(40):  # mean balance <f(a0 + A cos)> = F_m by Newton with the fraction of time in contact
        x = a0 + A * np.cos(th)
        g = np.mean(f(x), axis=1, keepdims=True) - FM
        dg = np.mean(np.abs(x) > b, axis=1, keepdims=True)
        a0 = a0 - g / np.maximum(dg, 1e-3)
    K = (2 * np.mean(f(a0 + A * np.cos(th)) * np.cos(th), axis=1, keepdims=True) / A)[:, 0]
    r2 = (p.ft[0] / amplitudes) ** 2
    qa, qb, qc = 1 - r2, -(2 * K - 4 * ZETA**2), K**2
    disc = qb**2 - 4 * qa * qc
    ok = (disc >= 0) & (qa > 0)
    root = np.sqrt(np.where(ok, disc, 0.0))
    ws = np.column_stack([np.where(ok, np.sqrt(np.abs((-qb + s * root) / (2 * np.where(qa > 0, qa, 1.0)))), np.nan)
                          for s in (-1, 1)])
    folds = []
    for k in range(2):
        d = np.diff(ws[:, k])
        turn = np.flatnonzero(np.sign(d[1:]) * np.sign(d[:-1]) < 0)
        folds += list(ws[turn + 1, k])
    return np.sort(np.array(folds))


def test_folds_agree_with_a_harmonic_balance_estimate(branch):
    folds = np.sort(_bifs(branch, "fold"))
    hb = _harmonic_balance_folds(_pair())
    hb = hb[(hb > 0.5) & (hb < 1.0)]
    assert hb.size == 2, hb
    rel = np.abs(hb - folds) / folds
    # measured 5.8 % (the fold of the large, impacting orbit: one harmonic is a crude model of its
    # contact force) and 1.2 % (the fold just after grazing, nearly linear); the bounds are about twice that
    # because the estimate, not the continuation, carries the error
    assert rel[0] < 0.10 and rel[1] < 0.03, (hb, folds)


def test_grazing_is_located_where_contact_loss_starts(branch):
    g = _bifs(branch, "grazing")
    assert g.size >= 1
    first = g[0]  # measured 0.70884: on the small-amplitude branch, before the fold
    k = int(np.flatnonzero(branch.bifurcation_kind.values == "grazing")[0])
    assert branch.bifurcation_detail.values[k] == "switching function 0 (min)"  # delta - b: drive-side contact
    p = _pair()
    small = periodic_orbit(p.replace(omega=0.55))
    for d, events in ((-1e-4, False), (0.0, None), (1e-4, True)):
        o = periodic_orbit(p.replace(omega=first + d), guess=small, transient_periods=0, samples_per_period=20000,
                           rtol=1e-12, tol=1e-11)
        g_min = o.switching()[:, 0].min()  # smallest delta - b over the orbit, finely sampled
        if events is None:
            assert abs(g_min) < 1e-7, g_min  # the located orbit touches delta = b: measured -2.5e-9
        else:
            assert (o.events["t"].size > 0) == events and (g_min < 0) == events, (d, g_min)


def test_period_doubling_is_detected_and_is_brute_force_period_two():
    p = _pair()
    ds = continuation(p, "omega", 1.0, 1.5, ds_max=0.1)
    pd = _bifs(ds, "period_doubling")
    assert pd.size == 1, ds.bifurcation_kind.values  # measured 1.2267
    k = int(np.flatnonzero(ds.bifurcation_kind.values == "period_doubling")[0])
    assert abs(ds.bifurcation_max_multiplier.values[k] - 1.0) < 1e-10  # |mu| = 1 there: measured 3.1e-12
    mu = ds.multiplier_real.values[ds.bifurcation_after.values[k] + 1]
    assert np.min(mu) < -1  # past it a real multiplier is below -1
    # brute force from the period-1 orbit nudged by 1e-6: it stays below the point, doubles above it
    for w, n_distinct in ((pd[0] - 0.02, 1), (pd[0] + 0.02, 2)):
        q = p.replace(omega=w)
        o = periodic_orbit(q, guess=ds.x0.values[np.argmin(np.abs(ds.param.values - w))], transient_periods=0)
        st = geardyn.steady_state(q, x0=o.x0 + np.array([1e-6, 0.0]), transient_revolutions=800, samples=6, coords=["x"])
        pts = st.section("x")
        distinct = 1 + int(np.max(np.abs(pts - pts[0])) > 1e-4)
        assert distinct == n_distinct, (w, pts)


def test_branch_switching_gives_the_brute_force_period_two_orbit():
    # 0.033 past the period doubling (1.2267): the period-2 orbit born there, from the period-1 orbit
    p = _pair()
    o = periodic_orbit(p.replace(omega=1.0))
    for w in np.arange(1.02, 1.2601, 0.02):  # along the period-1 branch
        o = periodic_orbit(p.replace(omega=float(w)), guess=o, transient_periods=0)
    assert np.min(o.multipliers.real) < -1  # measured -1.105
    two = doubled_orbit(o)
    assert two.period_multiple == 2 and two.stable
    mid = two.states[np.searchsorted(two.t, two.period / 2)]
    # brute force from the nudged period-1 orbit: its Poincare points alternate between the doubled orbit's two
    st = geardyn.steady_state(p.replace(omega=1.26), x0=o.x0 + np.array([1e-6, 0.0]), transient_revolutions=3000,
                              samples=4)
    pts = st.poincare
    d = min(np.max(np.abs(pts[0::2] - two.x0)) + np.max(np.abs(pts[1::2] - mid)),
            np.max(np.abs(pts[1::2] - two.x0)) + np.max(np.abs(pts[0::2] - mid)))
    assert d < 1e-7 and np.max(np.abs(mid - two.x0)) > 0.1, (d, two.x0, mid)  # measured 1.2e-8; the split is 0.15


def test_bad_parameters_are_named():
    p = _pair()
    with pytest.raises(geardyn.ParameterError, match="omegaa"):
        continuation(p, "omegaa", 0.5, 1.0)
    with pytest.raises(geardyn.ParameterError, match="start"):
        continuation(p, "omega", 0.5, 0.5)
    with pytest.raises(geardyn.ParameterError, match="omega"):
        continuation(p, "omega", 0.5, 1000.0)
    with pytest.raises(geardyn.ParameterError, match="ds"):
        continuation(p, "omega", 0.5, 1.0, ds=5.0)
    with pytest.raises(geardyn.ParameterError, match="z1"):
        continuation(geardyn.presets.zhou2015(), "z1", 20, 30)
