"""The settling test of `classify` (docs/analysis.md, "Classification"): a slowly decaying
transient onto a periodic orbit is "not settled" (a class of its own, never periodic), with
the period it settles onto, the decay rate and the further transient it needs, never
quasi-periodic or chaotic; quasi-periodic and chaotic motion are never called settling."""

import numpy as np
import pytest

import geardyn
from geardyn.analysis.analyze import steady_state
from geardyn.analysis.classify import _tolerance, classify, noise_floor, settling

# x'' + 2 zeta x' + x = F_m + F Omega^2 cos(Omega tau): linear (no backlash, constant stiffness).
# Its transient decays as exp(-zeta tau), by exp(-2 pi zeta / Omega) per forcing period. 1/Omega =
# 1.95 turns the transient by 0.95 cycles a period, so no lag n <= 8 brings it nearly back (a
# whole number of turns in n periods would make the lag-n distances small and pick n first).
ZETA, OMEGA = 0.01, 1 / 1.95
DECAY = np.exp(-2 * np.pi * ZETA / OMEGA)  # 0.88469 per period
LINEAR = geardyn.SdofParams(b=0.0, k_cos=(), ft=(0.1,), zeta=ZETA, fm=0.1, omega=OMEGA)


def _linear(transient: float, samples: int = 40):
    st = steady_state(LINEAR, transient_revolutions=transient, samples=samples)
    return classify(st.poincare, period=st.period, scale=[np.ptp(st["x"]), np.ptp(st["dx"])])


def test_a_damped_oscillator_is_not_settled_at_its_analytic_decay():
    # started at rest at the static deflection, away from its orbit: after 30 periods of
    # transient the 40 section points still do not repeat at 1e-4 of the orbit's size
    cl = _linear(30)
    assert cl.kind == "not settled" and cl.period == 1 and cl.settled_after is None
    # measured 0.885092 against 0.884686 (4.6e-4 relative: the envelope's window)
    assert cl.settling_decay == pytest.approx(DECAY, rel=2e-3)
    need = cl.settling_periods
    assert cl.label == f"not settled (decay {cl.settling_decay:.4g} per period, about {need:.0f} more periods needed; " \
                       "settling onto period-1)"
    assert cl.label.startswith("not settled (decay 0.885")
    assert 30 <= need <= 50, need  # measured 40
    # the predicted further transient makes it plainly period-1; three quarters of it do not
    plain = _linear(30 + need)
    assert plain.label == "period-1" and plain.settling_decay is None
    short = _linear(30 + 0.75 * need)
    assert short.period == 1 and short.settling_periods == 0 and short.settled_after > 0
    assert short.label.startswith(f"period-1 (settled after {short.settled_after} periods")


def test_the_transient_decays_into_the_noise_floor():
    # points that fall geometrically to a floor of noise above the tolerance have settled
    # once the floor counts as the tolerance, and not before (the tail levels off)
    rng = np.random.default_rng(5)
    k = np.arange(60)
    pts = np.column_stack([np.cos(2.0 * k), np.sin(2.0 * k)]) * 0.4**k[:, None] + 1e-3 * rng.normal(size=(60, 2))
    pts += [1.0, 2.0]
    scale = [1.0, 1.0]
    cl = classify(pts, scale=scale)
    assert cl.settling_decay is None and cl.kind == "quasi-periodic"
    cl = classify(pts, scale=scale, noise_floor=1e-2)
    assert cl.label.startswith("period-1 (settled after") and cl.settling_decay == pytest.approx(0.4, rel=0.05)


def _torus(m: int = 80, a: float = 1.0) -> np.ndarray:
    """Section points on an invariant closed curve: two incommensurate frequencies."""
    k = np.arange(m)
    phi = 2 * np.pi * (np.sqrt(5) - 1) / 2 * k
    return np.column_stack([np.cos(phi) + 0.3 * np.cos(2 * phi), np.sin(phi) + 0.1 * np.sin(3 * phi)]) * a


def test_quasi_periodic_motion_is_never_settling():
    assert settling(_torus(), 1e-4) is None
    assert classify(_torus()).kind == "quasi-periodic"
    # nor a transient that decays onto a torus: the distances level off at the torus's
    k = np.arange(80)[:, None]
    approach = _torus() + 3.0 * 0.9**k * np.array([[1.0, -0.5]])
    assert settling(approach, 1e-4 * 6) is None
    # nor a torus whose points drift slowly (the distances do not fall)
    assert settling(_torus() * (1 + 0.002 * k), 1e-4) is None


def test_a_positive_exponent_wins_over_a_settling_fit():
    st = steady_state(LINEAR, transient_revolutions=30, samples=40)
    scale = [np.ptp(st["x"]), np.ptp(st["dx"])]
    assert classify(st.poincare, scale=scale).settling_decay is not None
    cl = classify(st.poincare, period=st.period, scale=scale, lyapunov=1.0, lyapunov_stderr=0.01)
    assert cl.kind == "chaotic" and cl.settling_decay is None


def test_the_chaotic_seed_point_is_never_settling(preset):
    # zhou2015 at e_r = 4.8e-5 m, 800 r/min: chaotic (docs/analysis.md); no exponent given
    st = steady_state(preset.replace(er=4.8e-5), transient_revolutions=50, samples=60)
    pts = np.column_stack([st.section("y1"), st.section("dy1")])
    scale = [np.ptp(st["y1"]), np.ptp(st["dy1"])]
    for floor in (0.0, 1e-6 * np.max(np.abs(pts))):
        assert settling(pts, _tolerance(pts, scale, 1e-4, 0.0), noise_floor=floor) is None
    cl = classify(pts, period=st.period, scale=scale, K=0.95)
    assert cl.kind == "chaotic" and cl.settling_decay is None


def test_a_sweep_stores_the_settling_evidence_and_older_stores_stay_readable(tmp_path):
    import json
    import shutil

    from geardyn.sweep.store import STORE_FORMAT, open_sweep

    store = tmp_path / "s.zarr"
    # the damped oscillator after 30 periods of transient (settling), at two values of zeta 1e-7 apart
    ds = geardyn.sweep(LINEAR, "zeta", [ZETA, ZETA * 1.0000001], transient_revolutions=30, samples=40,
                       coords=("x", "dx"), spectrum=False, workers=1, store=store, progress=False)
    # not settled: motion code 3, the period it settles onto beside it
    assert list(ds["motion"].values) == [3, 3] and list(ds["period"].values) == [1, 1]
    assert ds["settling_decay"].values[0] == pytest.approx(DECAY, rel=2e-3)  # measured 4.6e-4
    assert 30 <= ds["settling_periods"].values[0] <= 50
    assert geardyn.verify(store).ok and open_sweep(store)["settling_decay"].values[0] == ds["settling_decay"].values[0]
    # a store of format 3 (before the settling variables): intact, read with NaN for them
    meta = json.loads((store / "zarr.json").read_text())
    meta["attributes"]["store_format"] = 3
    meta.pop("consolidated_metadata", None)
    (store / "zarr.json").write_text(json.dumps(meta))
    for name in ("settling_decay", "settling_periods"):
        shutil.rmtree(store / name)
    assert geardyn.verify(store).ok
    old = open_sweep(store)
    assert np.isnan(old["settling_decay"].values).all() and list(old["motion"].values) == [3, 3]
    # resuming it rebuilds it in the current layout (nothing recomputed: both points are done)
    again = geardyn.sweep(LINEAR, "zeta", [ZETA, ZETA * 1.0000001], transient_revolutions=30, samples=40,
                          coords=("x", "dx"), spectrum=False, workers=1, store=store, resume=True, progress=False)
    assert np.array_equal(again["poincare"].values, ds["poincare"].values)
    assert json.loads((store / "zarr.json").read_text())["attributes"]["store_format"] == STORE_FORMAT
    assert geardyn.verify(store).ok


def test_the_seeds_torus_is_never_settling(preset):
    # zhou2015 at e_r = 1.8123e-5 m, 800 r/min: just past the Neimark-Sacker point, the section
    # points on a closed curve (docs/analysis.md, "The seed at 800 r/min, continued in e_r")
    st = steady_state(preset.replace(er=1.8123e-5), transient_revolutions=100, samples=60)
    pts = np.column_stack([st.section("y1"), st.section("dy1")])
    scale = [np.ptp(st["y1"]), np.ptp(st["dy1"])]
    assert np.ptp(pts[:, 0]) > 5e-7  # measured 1.08e-6 m: a torus, not a settling orbit
    assert settling(pts, _tolerance(pts, scale, 1e-4, 0.0), noise_floor=noise_floor(pts, 1e-9)) is None
    assert classify(pts, period=st.period, scale=scale).kind == "quasi-periodic"


def _levelling(knee: float, fall: float = 2.4, m: int = 80) -> np.ndarray:
    """Section points spiralling onto (1, 2), turned by 2 rad a period, whose distance to it falls
    exponentially by e^-fall over the first `knee` of the run and then stays put: a transient that
    stops decaying (it has reached a small closed curve, not the point)."""
    k = np.arange(m + 1)
    amp = np.exp(-fall * np.minimum(k / (knee * m), 1.0))
    return np.column_stack([np.cos(2.0 * k), np.sin(2.0 * k)]) * amp[:, None] + [1.0, 2.0]


def test_a_transient_that_levels_off_is_never_settling(monkeypatch):
    # decaying for 65 % of the run and then level: the envelope's straight-line fit falls far enough
    # (e^-2.4 = 0.09 over the run, SETTLE_MAX_FALL 0.1) and steadily enough (RMS scatter 0.219 of
    # SETTLE_MAX_SCATTER 0.25) to pass, but its second half falls at 0.355 of the whole fit's
    # slope (measured), below SETTLE_MIN_TAIL_SLOPE = 0.5: it does not decay to the end, so it is not settling
    import geardyn.analysis.classify as gc

    pts = _levelling(0.65)
    assert settling(pts, 1e-9) is None
    cl = classify(pts, scale=[1.0, 1.0])
    assert cl.kind != "not settled" and cl.settling_decay is None and cl.settled_after is None
    # the same points without the tail condition would pass as settling onto period-1: the case
    # depends on that condition alone (the test of the condition, not of the data)
    with monkeypatch.context() as mp:
        mp.setattr(gc, "SETTLE_MIN_TAIL_SLOPE", -np.inf)
        loose = settling(pts, 1e-9)
    assert loose is not None and loose.period == 1
    assert loose.scatter == pytest.approx(0.219, abs=0.005)  # measured 0.2190
    assert loose.tail_slope / loose.slope == pytest.approx(0.355, abs=0.005)  # measured 0.3552
    # levelling off at half the run: rejected (then the scatter of the fit is beyond the limit too)
    assert settling(_levelling(0.5), 1e-9) is None
    # decaying to the end at the same rate, the same data are settling onto period-1 (the reference)
    steady = np.column_stack([np.cos(2.0 * np.arange(81)), np.sin(2.0 * np.arange(81))]) \
        * np.exp(-2.4 / 52.0 * np.arange(81))[:, None] + [1.0, 2.0]
    s = settling(steady, 1e-9)
    assert s is not None and s.period == 1 and s.decay == pytest.approx(np.exp(-2.4 / 52.0), rel=2e-4)  # measured 5.0e-5
