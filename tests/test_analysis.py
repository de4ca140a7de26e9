"""Steady-state analysis: Lyapunov exponents by two methods on the gear model,
Poincare maps, classification of known regimes, the analyze command."""

import json
from pathlib import Path

import numpy as np
import pytest

import geardyn
from geardyn.analysis.analyze import analyze, lyapunov, poincare, steady_state
from geardyn.analysis.chaos01 import zero_one_test
from geardyn.analysis.classify import classify
from geardyn.cli import main
from geardyn.model import model_info


def _both(p, periods):
    st = steady_state(p, samples=5)
    kw = dict(periods=periods, x0=st.final_state, t0=st.final_time, transient_revolutions=0)
    return lyapunov(p, kind="tangent", **kw), lyapunov(p, kind="two_trajectory", **kw)


def test_lyapunov_methods_agree_in_a_chaotic_gear_regime(preset):
    t, b = _both(preset.replace(er=4.8e-5), 80)
    assert t.largest > 10 * t.stderr and t.largest > 0
    # both start on the same trajectory, but the two-trajectory method's neighbour separates from
    # the tangent direction within a few Lyapunov times, so over 80 periods their estimates are
    # nearly independent samples: measured 59.8 +- 2.0 (tangent) and 53.6 +- 2.9 1/s, difference
    # 6.2 1/s = 1.8 combined standard errors; from four starts perturbed by 1e-9 the differences
    # are -2.2, -0.7, -2.8 and 5.0 1/s (0.2 to 1.5 combined standard errors)
    assert abs(t.largest - b.largest) < 2.5 * np.hypot(t.stderr, b.stderr)


def test_lyapunov_methods_agree_in_a_periodic_impacting_gear_regime(preset):
    p = preset.replace(er=1.6e-5)  # period-1 with one drive-side impact per period
    t, b = _both(p, 60)
    st = steady_state(p, samples=5)
    assert st.stats["contact_losses"] > 0  # the orbit has impacts: saltation is exercised
    assert t.largest < 0 and b.largest < 0
    # measured -1.557 (tangent) and -1.629 1/s (two-trajectory): difference 0.072 1/s
    assert abs(t.largest - b.largest) < 0.25


def _sdof(**kw):
    s = geardyn.presets.kahraman_singh1991()
    scale = kw.pop("ft_scale", 1.0)
    return s.replace(ft=tuple(scale * f for f in s.ft), **kw)


@pytest.mark.parametrize("case,expected", [
    (dict(), "period-1"),
    (dict(omega=1.2, ft_scale=5.0), "period-2"),
    (dict(omega=1.5, ft_scale=10.0), "chaotic"),
])
def test_classification_of_sdof_regimes(case, expected):
    an = analyze(_sdof(**case), transient_revolutions=400, samples=128, lyapunov_periods=150)
    assert an.classification.label == expected, an.classification
    b = an.lyapunov_two_trajectory
    if expected == "chaotic":
        assert an.K > 0.8
        # measured 0.0714 +- 0.0062 (tangent), 0.0686 +- 0.0044: difference 0.0028
        assert abs(an.lyapunov_tangent.largest - b.largest) < an.lyapunov_tangent.stderr + b.stderr
    else:
        # a stable periodic orbit: the two methods agree (measured difference 2.1e-4 at period 1,
        # 3.7e-4 at period 2) and the largest exponent lies at -zeta (a complex pair,
        # measured -0.0502) or above it (a real pair, -0.0469 at period 2)
        assert abs(an.lyapunov_tangent.largest - b.largest) < 2e-3
        assert -1.01 * _sdof().zeta < an.lyapunov_tangent.largest < 0


@pytest.mark.parametrize("case", [dict(), dict(omega=1.2, ft_scale=5.0)])
def test_sdof_exponents_sum_to_minus_two_zeta(case):
    # Liouville: the trace of the Jacobian is -2 zeta everywhere and the vector field is
    # continuous at the backlash (no saltation), so the two exponents sum to -2 zeta
    s = _sdof(**case)
    lam = lyapunov(s, transient_revolutions=400, periods=150, n_exponents=2)
    # measured |sum + 2 zeta| = 1.0e-12 (period 1) and 9.7e-14 (period 2)
    assert abs(lam.exponents.sum() + 2 * s.zeta) < 1e-11
    # largest first, as documented (a complex pair at period 1 came out in either order before the spectrum
    # was sorted), and the running estimate is that of the largest
    assert lam.exponents[0] >= lam.exponents[1] and lam.largest == lam.exponents[0]
    assert abs(lam.running[-1] - lam.largest) <= 1e-12 * abs(lam.largest)


def test_quasi_periodic_two_frequency_signal_is_classified_quasi_periodic():
    k = np.arange(2000)
    w = np.sqrt(2.0)
    pts = np.column_stack([np.sin(2 * np.pi * w * k), np.cos(2 * np.pi * w * k)])  # a circle, never closing
    sig = np.sin(2 * np.pi * w * k * 0.37) + 0.5 * np.sin(2 * np.pi * k * 0.37)
    K = zero_one_test(sig).K
    cl = classify(pts, K=K)
    assert cl.label == "quasi-periodic" and cl.distinct_points > 64
    # a period-3 set is recognised as such
    p3 = np.tile([[0.0, 1.0], [1.0, 0.0], [0.5, 0.5]], (20, 1))
    assert classify(p3).label == "period-3"


def test_poincare_points_of_period_one_repeat_and_rk4_agrees():
    s = _sdof()
    a = poincare(s, transient_revolutions=400, samples=10, coords=("x", "dx"))
    assert np.ptp(a, axis=0).max() < 1e-7
    b = poincare(s, transient_revolutions=400, samples=10, coords=("x", "dx"), method="rk4", steps_per_mesh=1600)
    # measured max |a - b| = 3.6e-8 (RK4 is first order across the impacts)
    assert np.max(np.abs(a - b)) < 2e-7


def test_steady_state_events_and_spectrum(preset):
    st = steady_state(preset.replace(er=4.8e-5), samples=20)
    assert st.stats["impacts"] > 0 and st.stats["back_impacts"] > 0
    sp = st.spectrum("y1")
    top = {pk.label for pk in sp.peaks(3)}
    assert {"f_r", "f_m"} <= top


def test_analyze_cli_writes_figure_and_numbers(tmp_path):
    rc = main(["analyze", "--preset", "zhou2015", "--set", "er=4.8e-5", "--speed", "800", "--transient", "20",
               "--samples", "20", "--lyapunov-periods", "20", "--out", str(tmp_path)])
    assert rc == 0
    d = json.loads((tmp_path / "analysis.json").read_text())
    # the chaotic reference point (measured lambda = 50.6 +- 3.3 1/s over 20 periods, K = 0.68)
    assert d["classification"]["label"] == "chaotic" and d["classification"]["contact"] == "double-sided impact"
    assert d["lyapunov_tangent"]["exponent_per_s"] > 3 * d["lyapunov_tangent"]["stderr_per_s"]
    assert "exponent_per_s" in d["lyapunov_tangent"] and d["peaks"]
    assert (tmp_path / "four_panel.png").stat().st_size > 10_000
    import xarray as xr

    ds = xr.open_dataset(tmp_path / "analysis.nc")
    assert ds.sizes["section_time"] == 20 and "y1" in ds


def test_a_moving_coordinate_keeps_every_peak(preset):
    # the seed's y1 at 800 r/min moves 1.2e-4 m peak to peak, far above its resolution (2.9e-11 m =
    # 300 rtol |y1|, measured): it is not constant and its peaks are the spectrum's own eight
    an = analyze(preset, lyapunov_periods=0, samples=40, transient_revolutions=50)
    assert not an.constant and an.spread > 1e5 * an.resolution
    assert an.peaks == an.spectrum.peaks(8) and an.resolution_text() == ""
    assert an.to_dict()["constant"] is False


def test_a_coordinate_at_rest_by_symmetry_is_measured_against_its_state_scale():
    # examples/helical_planetary_stage.toml: the sun's y stays at rest by symmetry (8.8e-20 m peak to
    # peak, measured); against its own size its round-off looked like motion (lines of 1e-21 m, K = 0.999).
    # Against its state scale (3.7e-6 m: resolution 1.1e-12 m) it is constant; no 0-1 test on it
    s = geardyn.load_system(Path(__file__).resolve().parents[1] / "examples" / "helical_planetary_stage.toml")
    an = analyze(s, lyapunov_periods=0, samples=40)
    info = model_info(an.steady.params)
    scale = info["state_scale"][info["state_names"].index("stage_sun.y")]
    assert an.coord == "stage_sun.y" and an.constant and an.peaks == [] and an.K is None
    assert an.resolution == pytest.approx(300 * 1e-9 * scale, rel=1e-12) and an.spread < 1e-6 * an.resolution
    # a sweep's point runs no 0-1 test on it either (the same point: K NaN, not the round-off's 0.999)
    ds = geardyn.sweep(s, "speed_rpm", [float(s.value("speed.rpm"))], progress=False, workers=1)
    assert np.isnan(float(ds["K"].values.ravel()[0]))
