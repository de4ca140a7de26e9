"""Harmonic balance (geardyn.harmonic_balance, continuation(method="hb")) against
independent answers: a linear pair's analytic response, and the shooting orbits
and branches of the Kahraman-Singh pair, the seed at 800 r/min and a two-stage
train; the difference to shooting falls with the number of harmonics H."""

from __future__ import annotations

import importlib
import itertools

import numpy as np
import pytest

import geardyn
from geardyn import ParameterError
from geardyn.analysis.periodic import continuation, periodic_orbit
from geardyn.analysis.periodic.reduced import reduced_coordinates


def _reduced_difference(p, hb, orbit):
    """Largest difference of the HB series to the shooting orbit over the period, in
    reduced coordinates and state scales (all of them, and the positions only)."""
    red = reduced_coordinates(p)
    ys = (orbit.states @ red.P.T)[:, red.free] / red.scale[red.free]
    yh = (hb.at(orbit.t) @ red.P.T)[:, red.free] / red.scale[red.free]
    e = np.abs(yh - ys)
    return e.max(), e[:, : e.shape[1] // 2].max()


def _order(H, err):
    return -np.polyfit(np.log(H), np.log(err), 1)[0]


def test_a_linear_pair_matches_its_analytic_response_to_round_off():
    zeta, fm, w = 0.05, 0.5, 0.7
    p = geardyn.SdofParams(b=0.0, k_cos=(), ft=(0.01,), zeta=zeta, fm=fm, omega=w)
    hb = geardyn.harmonic_balance(p, harmonics=3, tol=1e-14)
    amp = 0.01 * w**2 / (1 - w**2 + 2j * zeta * w)
    tau = np.linspace(0.0, hb.period, 50)
    exact = fm + (amp * np.exp(1j * w * tau)).real
    err = np.max(np.abs(hb.at(tau)[:, 0] - exact)) / abs(amp)
    assert err < 1e-13, err  # measured 1.2e-14 of the amplitude
    assert np.all(hb.amplitudes()[:, 2:] < 3e-14 * abs(amp))  # no harmonics above the first: measured 3.0e-15
    # stability: the free oscillator's multipliers exp((-zeta +- i sqrt(1 - zeta^2)) T)
    mu = np.exp(-zeta * hb.period)
    assert np.allclose(np.abs(hb.multipliers), mu, rtol=2e-10), (hb.multipliers, mu)  # measured 3.3e-11 (DOP853 at rtol 1e-10)


def test_the_kahraman_singh_pair_with_impacts_converges_algebraically_to_the_shooting_orbit():
    p = geardyn.SdofParams(omega=0.5)  # contact loss: 4 events per period
    o = periodic_orbit(p, rtol=1e-12, tol=1e-12, samples_per_period=2000)
    assert o.events["t"].size == 4
    H = np.array([10, 20, 40, 80])
    err = []
    for h in H:
        hb = geardyn.harmonic_balance(p, o, harmonics=int(h), tol=1e-12)
        err.append(_reduced_difference(p, hb, o)[0])
        assert hb.stable == o.stable and hb.events["t"].size == 4
        assert np.max(np.abs(hb.multipliers - o.multipliers)) < 4e-3  # measured 2.1e-3 (H = 10) to 8.9e-6 (H = 80)
    err = np.array(err)
    assert np.all(np.diff(err) < 0), err  # measured 1.4e-3, 2.4e-4, 7.0e-5, 1.8e-5
    assert 1.6 < _order(H, err) < 2.5, err  # algebraic: measured order 2.07, not spectral


def test_a_smooth_orbit_converges_spectrally():
    p = geardyn.SdofParams(omega=1.3)  # no contact loss, smooth k(tau)
    o = periodic_orbit(p, rtol=1e-12, tol=1e-12, samples_per_period=400)
    err = [_reduced_difference(p, geardyn.harmonic_balance(p, o, harmonics=h, tol=1e-13), o)[0] for h in (2, 4, 8)]
    assert err[0] > 1e-3 and err[1] < 1e-4 and err[2] < 5e-9, err  # measured 7.1e-3, 3.4e-5, 1.4e-9


def test_the_seed_at_800_rpm_against_shooting():
    p = geardyn.presets.zhou2015().replace(er=1.5e-5)  # the rectangular mesh stiffness: 20 mesh periods a period
    o = periodic_orbit(p, rtol=1e-11, tol=1e-11, samples_per_period=2000)
    H = np.array([80, 160, 320])
    out = [geardyn.harmonic_balance(p, o, harmonics=int(h), tol=1e-10) for h in H]
    err = np.array([_reduced_difference(p, hb, o) for hb in out])
    # in state scales, all states: measured 0.056, 0.022, 0.013 (order 1.08); positions 0.014, 0.0048, 0.0028
    assert np.all(np.diff(err, axis=0) < 0), err
    assert 0.7 < _order(H, err[:, 0]) < 1.5 and err[-1, 1] < 0.006, err
    for hb in out:
        assert hb.stable and np.max(np.abs(hb.multipliers - o.multipliers)) < 3e-8  # measured 2.5e-9 to 9.9e-9
        assert np.all(np.abs(hb.rigid_drift) < 1e-7)  # rad, rad/s per period: measured 3.1e-8 (shooting's 3.4e-8)


def test_a_two_stage_train_against_shooting():
    s = geardyn.load_system("examples/two_stage.toml")  # 12 states, common period 8 first-stage mesh periods
    o = periodic_orbit(s, rtol=1e-11, tol=1e-11, samples_per_period=1000)
    H = np.array([64, 128, 256])
    out = [geardyn.harmonic_balance(s, o, harmonics=int(h), tol=1e-10) for h in H]
    err = np.array([_reduced_difference(s, hb, o) for hb in out])
    assert np.all(np.diff(err, axis=0) < 0), err  # measured positions 5.2e-2, 1.1e-2, 4.9e-3; all 0.57, 0.19, 0.089
    assert _order(H, err[:, 1]) > 1.3 and _order(H, err[:, 0]) > 1.0, err  # measured 1.70 and 1.34
    for hb in out:
        assert hb.stable == o.stable and np.max(np.abs(hb.multipliers - o.multipliers)) < 3e-9  # measured 5.6e-10
        assert np.all(np.abs(hb.rigid_drift) < 5e-8)  # rad per period: measured 2.2e-8 (H = 64) to 1.3e-9 (H = 256)


def test_a_hb_branch_finds_the_shooting_branchs_folds_and_grazings():
    p = geardyn.SdofParams(omega=0.5)
    a = continuation(p, "omega", 0.5, 1.0, ds_max=0.1)
    b = continuation(p, "omega", 0.5, 1.0, ds_max=0.1, method="hb", harmonics=40)
    assert b.attrs["method"] == "hb" and b.attrs["harmonics"] == 40
    ka, kb = a.bifurcation_kind.values, b.bifurcation_kind.values
    assert sorted(ka) == sorted(kb) == ["fold", "fold", "grazing", "grazing"], (ka, kb)
    for kind in ("fold", "grazing"):
        pa = np.sort(a.bifurcation_param.values[ka == kind])
        pb = np.sort(b.bifurcation_param.values[kb == kind])
        assert np.max(np.abs(pa - pb)) < 2e-6, (kind, pa, pb)  # measured folds 3.5e-7, grazings 3.9e-7 (H = 40)
    # stability along the branch (HB: the monodromy of the flow from its x0): stable, unstable between the
    # folds, stable, on both
    runs = [[bool(k) for k, _ in itertools.groupby(d.stable.values)] for d in (a, b)]
    assert runs[0] == runs[1] == [True, False, True], runs
    lam = b.param.values[~b.stable.values]
    folds = np.sort(b.bifurcation_param.values[kb == "fold"])
    assert folds[0] - 1e-9 <= lam.min() and lam.max() <= folds[1] + 1e-9


def test_bad_arguments_name_the_field():
    p = geardyn.SdofParams()
    with pytest.raises(ParameterError, match="harmonics"):
        geardyn.harmonic_balance(p, harmonics=0)
    with pytest.raises(ParameterError, match="stability"):
        geardyn.harmonic_balance(p, stability="hill")
    with pytest.raises(ParameterError, match="method"):
        continuation(p, "omega", 0.5, 1.0, method="hbb")
    with pytest.raises(ParameterError, match="store"):
        continuation(p, "omega", 0.5, 1.0, method="hb", store="x.zarr")


def test_both_branch_methods_step_by_one_rule():
    # one copy of the step rules (periodic/steps.py) drives the shooting and the HB branch
    C = importlib.import_module("geardyn.analysis.periodic.continuation")  # the name in geardyn.analysis.periodic is the function
    HC = importlib.import_module("geardyn.analysis.periodic.hb_continuation")
    S = importlib.import_module("geardyn.analysis.periodic.steps")
    assert C.march is HC.march is S.march and C.Point is HC.Point is S.Point
    # the rule itself: longer after a quick convergence, shorter after a slow one, within bounds
    assert S.next_step(0.02, 2, 1e-5, 0.1) == pytest.approx(0.03) and S.next_step(0.09, 1, 1e-5, 0.1) == 0.1
    assert S.next_step(0.02, 3, 1e-5, 0.1) == 0.02 and S.next_step(0.02, 5, 1e-5, 0.1) == pytest.approx(0.014)
    assert S.next_step(1.2e-5, 9, 1e-5, 0.1) == 1e-5
