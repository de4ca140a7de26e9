"""`classify`: the contact-regime labels from located events of the gear model,
the decision order, and the notes it attaches when its evidence disagrees."""

import numpy as np
import pytest

import geardyn
from geardyn.analysis.analyze import steady_state
from geardyn.analysis.classify import classify, contact_regime

RNG = np.random.default_rng(3)
CLOUD = RNG.normal(size=(40, 2))  # never repeating section points


def test_contact_regime_from_counts():
    assert contact_regime(0, 0) == "no-impact"
    assert contact_regime(5, 0) == "single-sided impact"
    assert contact_regime(5, 1) == "double-sided impact"


@pytest.mark.parametrize("changes,regime,impacts_per_period", [
    (dict(er=2e-6, Tdr=0.0, Tlr=0.0), "no-impact", 0.0),  # permanent contact
    (dict(er=1.6e-5), "single-sided impact", 1.0),  # period-1, one drive-side impact per revolution
    (dict(er=4.8e-5), "double-sided impact", None),  # chaotic, back-side impacts too
])
def test_contact_regimes_of_the_gear_model(preset, changes, regime, impacts_per_period):
    st = steady_state(preset.replace(**changes), transient_revolutions=100, samples=10)
    pts = np.column_stack([st.section("y1"), st.section("dy1")])
    cl = classify(pts, period=st.period, scale=[np.ptp(st["y1"]), np.ptp(st["dy1"])], contact_losses=st.stats["contact_losses"], impacts=st.stats["impacts"],
                  back_impacts=st.stats["back_impacts"], samples=10)
    assert cl.contact == regime
    assert cl.impacts_per_period == pytest.approx(st.stats["impacts"] / 10)
    if impacts_per_period is not None:
        assert cl.impacts_per_period == impacts_per_period and cl.label == "period-1"
    else:
        assert cl.impacts_per_period > 10 and cl.label != "period-1"  # measured 19.2 impacts per revolution


def test_the_exponent_decides_and_a_disagreeing_0_1_test_is_noted():
    # a positive exponent well above its error: chaotic; K says regular: noted
    cl = classify(CLOUD, period=0.1, lyapunov=50.0, lyapunov_stderr=3.0, K=0.1)
    assert cl.label == "chaotic" and cl.notes == ("the 0-1 test (K = 0.10) disagrees with the Lyapunov exponent",)
    assert cl.lyapunov_per_period == pytest.approx(5.0)
    # a negative exponent: quasi-periodic (bounded, not repeating); K says chaotic: noted
    cl = classify(CLOUD, period=0.1, lyapunov=-2.0, lyapunov_stderr=0.5, K=0.9)
    assert cl.label == "quasi-periodic" and "K = 0.90" in cl.notes[0]
    # agreement: no note
    assert classify(CLOUD, period=0.1, lyapunov=50.0, lyapunov_stderr=3.0, K=0.9).notes == ()
    # an exponent within 3 standard errors of zero is not chaos
    assert classify(CLOUD, period=0.1, lyapunov=5.0, lyapunov_stderr=2.0, K=0.1).label == "quasi-periodic"


def test_without_an_exponent_the_0_1_test_decides():
    assert classify(CLOUD, K=0.9).label == "chaotic"
    assert classify(CLOUD, K=0.2).label == "quasi-periodic"
    cl = classify(CLOUD)
    assert cl.label == "quasi-periodic" and "no exponent or 0-1 test" in cl.notes[0]


def test_repeating_points_win_and_a_positive_exponent_is_noted():
    p2 = np.tile([[0.0, 1.0], [1.0, 0.0]], (10, 1))
    cl = classify(p2, period=0.1, lyapunov=50.0, lyapunov_stderr=1.0, K=0.9)
    assert cl.label == "period-2" and cl.lyapunov_significance == "positive"
    assert cl.contradiction and "significantly positive" in cl.contradiction and "record is too short" in cl.contradiction
    assert cl.notes == ("contradiction: " + cl.contradiction,) and "CONTRADICTION" in cl.headline
    assert classify(p2, period=0.1, lyapunov=-1.0, K=0.9).notes == ()
