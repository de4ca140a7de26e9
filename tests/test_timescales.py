"""Defaults from the system's own time scales (docs/analysis.md, "Defaults from the
system's time scales"): the slowest damped mode against its closed form, the transient
and section rules, the estimated cost against the run it estimates."""

import json
from pathlib import Path

import numpy as np
import pytest

import geardyn
from geardyn.analysis import timescales as ts
from geardyn.cli import main
from geardyn.model import facts, model_info
from geardyn.sweep.store import store_matches

# two rotors on a damped shaft, the speed given on the first: the only non-rigid mode is
# J_e th'' + c th' + k th = 0 (J_e = J1 J2 / (J1 + J2)): decay c / (2 J_e), damped frequency
# sqrt(k / J_e - (c / 2 J_e)^2) / 2 pi
J1, J2, KT, CT = 0.5, 2.0, 4.0e4, 8.0
TWO_ROTORS = f"""
gravity = false
[speed]
body = "motor"
rpm = 1500.0
[[body]]
name = "motor"
kind = "rotor"
J = {J1}
[[body]]
name = "load"
kind = "rotor"
J = {J2}
[[shaft]]
body_a = "motor"
body_b = "load"
kt = {KT}
ct = {CT}
"""


@pytest.fixture
def two_rotors(tmp_path):
    path = tmp_path / "two_rotors.toml"
    path.write_text(TWO_ROTORS)
    return geardyn.load_system(path)


def test_the_slowest_damped_mode_is_the_shafts_closed_form(two_rotors):
    je = J1 * J2 / (J1 + J2)
    rate, freq = ts.slowest_decay(two_rotors)
    assert rate == pytest.approx(CT / (2 * je), rel=1e-12)  # measured 7e-16
    assert freq == pytest.approx(np.sqrt(KT / je - (CT / (2 * je)) ** 2) / (2 * np.pi), rel=1e-12)
    tr = ts.transient(two_rotors)
    period = ts.section(two_rotors).period
    # 14 decay times, rounded up to whole section periods
    assert tr.time == pytest.approx(np.ceil(14 / rate / period - 1e-9) * period, rel=1e-12)
    assert tr.revolutions == pytest.approx(tr.time / model_info(two_rotors)["revolution_period"], rel=1e-12)
    assert "14 decay times" in tr.reason and "50.3 Hz" in tr.reason


def test_an_undamped_train_gets_the_least_transient_and_a_heavily_damped_one_too(two_rotors):
    undamped = two_rotors.replace({"shaft.0.ct": 0.0})
    assert ts.slowest_decay(undamped) is None
    period = ts.section(undamped).period
    assert ts.transient(undamped).time == pytest.approx(ts.MIN_SECTION_PERIODS * period)
    fast = two_rotors.replace({"shaft.0.ct": 100.0})  # decay 125 1/s: 14 decay times are 0.11 s < 20 periods
    assert ts.transient(fast).time == pytest.approx(ts.MIN_SECTION_PERIODS * period)


def test_the_seeds_models_keep_the_papers_procedure(preset):
    tr = ts.transient(preset)
    assert tr.revolutions == 200 and tr.decay_rate is None
    sec = ts.section(preset)
    assert sec.common and sec.period == model_info(preset)["excitation_period"]
    assert ts.series_per_mesh(preset) == ts.MIN_SERIES_PER_MESH


def test_a_too_long_common_period_gives_the_longest_excitation_period_unless_one_is_given():
    s = geardyn.presets.nrel_5mw_gearbox()
    f = facts(s)
    sec = ts.section(s)
    longest = max(f.excitation_periods)
    assert not sec.common and sec.period == longest
    assert sec.common_period == pytest.approx(model_info(s)["excitation_period"])
    assert sec.common_period > ts.MAX_COMMON_PERIODS * longest  # 188.4 s, 2128 stage-1 mesh periods
    given = s.replace({"poincare_period": 0.5})
    g = ts.section(given)
    assert g.common and g.period == 0.5 and "poincare_period" in g.reason
    assert ts.with_section(given, g) is given


def test_the_estimated_cost_is_within_a_factor_of_the_run(preset):
    # the seed at its chaotic point: the estimate of 100 section periods from a pilot of 2 (at most
    # 2 % of the run), against the steps of the run itself from the same start
    from geardyn.model import compiled
    from geardyn.analysis.simulate import static_equilibrium

    p = preset.replace(er=4.8e-5, speed_rpm=800.0)
    T = 100 * ts.section(p).period
    cost = ts.estimate(p, T, memory=0.0)
    _, _, stats = compiled(p).integrate_dop853(static_equilibrium(p), 0.0, T, rtol=1e-9, t_eval=np.array([T]),
                                               max_outputs=4)
    ratio = cost.steps / stats["steps"]
    assert 0.5 <= ratio <= 2.0, ratio  # measured 0.993
    assert cost.simulated == pytest.approx(T) and cost.wall > 0


def test_a_given_transient_is_lengthened_to_whole_section_periods_so_the_section_keeps_its_phase(tmp_path):
    # examples/gearbox_two_stage.toml settles on a period-1 orbit: a transient of 100 or 112 motor
    # revolutions ends between section times (35.85 and 40.2 section periods). Lengthened to whole
    # periods, the section points are the default analysis' (before: -1.8842 and -1.8666 um against
    # -1.8209 um, the section at another phase); the seed's 200 revolutions are whole and unchanged
    s = geardyn.load_system(Path(__file__).resolve().parents[1] / "examples" / "gearbox_two_stage.toml")
    period = ts.section(s).period
    rev = model_info(s)["revolution_period"]
    for given in (100.0, 112.0):
        whole = ts.whole_periods(s, given, period)
        k = whole * rev / period
        assert whole > given and abs(k - round(k)) < 1e-9 and round(k) == int(np.ceil(given * rev / period))
    seed = geardyn.presets.zhou2015()
    assert ts.whole_periods(seed, 200.0, ts.section(seed).period) == 200.0
    ref = geardyn.analyze(s, lyapunov_periods=0, samples=20).steady.section("pinion1.y")
    for given in (100.0, 112.0):
        an = geardyn.analyze(s, transient_revolutions=given, lyapunov_periods=0, samples=20)
        assert "lengthened to" in an.transient.reason
        pts = an.steady.section("pinion1.y")
        # measured: 1.5e-14 m apart (the orbit's own settling); 6.3e-8 m before, the section at another phase
        assert np.abs(pts - ref).max() < 1e-12, (given, np.abs(pts - ref).max())
        st = geardyn.steady_state(s, transient_revolutions=given, samples=20, coords=("pinion1.y",))
        assert np.array_equal(st.section("pinion1.y"), pts)
    kw = dict(transient_revolutions=100.0, samples=20, coords=("pinion1.y",))
    ds = geardyn.sweep(s, "speed_rpm", [float(s.value("speed.rpm"))], progress=False, workers=1,
                       store=tmp_path / "s.zarr", **kw)
    # the store records the lengthened transient, and the same arguments match it
    stored = json.loads(json.loads((tmp_path / "s.zarr" / "zarr.json").read_text())["attributes"]["spec_json"])
    assert stored["transient_revolutions"] == ts.whole_periods(s, 100.0, period) > 100.0
    assert store_matches(tmp_path / "s.zarr", s, "speed_rpm", [float(s.value("speed.rpm"))], **kw)
    # the sweep's transient runs at its looser transient tolerance (1e-6): its first point is 2.1e-12 m
    # off, the others 8.6e-15 (measured); at the wrong phase they were 6.3e-8 m off
    assert np.abs(ds["poincare"].values.ravel() - ref).max() < 1e-11


def test_a_decay_within_the_eigenvalues_round_off_is_undamped_and_a_transient_over_the_step_limit_is_refused(
        tmp_path, capsys):
    # examples/ross_geared_rotor.toml: its 13.5 kHz beam mode "decays" at 9.3e-5 1/s, below the
    # eigenvalues' round-off (10 eps ||A||_2 = 2.6e-3 1/s, measured): undamped. Its default transient
    # is still capped (20000 section periods, about 8e7 steps): refused at once, with one that fits
    path = Path(__file__).resolve().parents[1] / "examples" / "ross_geared_rotor.toml"
    rate, freq = ts.slowest_decay(geardyn.load_system(path))
    assert rate > 2.6e-3 and abs(freq - 13513.5) > 100.0, (rate, freq)
    out = tmp_path / "a"
    assert main(["analyze", "--system", str(path), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "needs about" in err and "more than the 1e+07 one integration may take; give a shorter transient" in err
    assert "Traceback" not in err and not out.exists()
    # the same with --quiet and from Python: the refusal does not depend on the printed plan
    assert main(["analyze", "--system", str(path), "--quiet", "--out", str(out)]) == 2
    with pytest.raises(geardyn.ParameterError, match=r"needs about .* steps .* give a shorter transient: --transient"):
        geardyn.analyze(geardyn.load_system(path))
