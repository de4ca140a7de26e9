"""Sweeps finished by shooting (finish="shoot", docs/analysis.md): the same
classification and Poincare points as the brute-force sweep, fallback points
bit for bit the brute-force result, on the seed and on a gear train, and the
store records how each point was finished."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import geardyn
from geardyn.cli import main
from geardyn.sweep.run import FINISH_CODES

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
#: Results that must be bit for bit the brute-force sweep's at a fallback point.
SAME = ("poincare", "amplitude", "minimum", "maximum", "rms", "contact_losses", "impacts", "back_impacts", "K",
        "motion", "period", "final_state", "final_time")


def both(p, param, values, **kw):
    a = geardyn.sweep(p, param, values, workers=2, progress=False, **kw)
    b = geardyn.sweep(p, param, values, workers=2, progress=False, finish="shoot", **kw)
    return a, b


@pytest.fixture(scope="module")
def fig5_subset():
    # Fig. 5 settings (800 r/min, 200 + 100 revolutions): period-1 points at e_r = 0 and 1e-5 m,
    # quasi-periodic at 2.925e-5 m (the middle of the band 2.875e-5 .. 2.975e-5 m that stays
    # quasi-periodic under round-off changes of the integration; near 2e-5 m periodic windows and
    # transient chaos alternate), chaotic at 4.5e-5 m
    p = geardyn.presets.zhou2015()
    return both(p, "er", [0.0, 1e-5, 2.925e-5, 4.5e-5], transient_revolutions=200, samples=100, coords=("y1", "mesh_force"))


def test_fig5_subset_shoots_the_periodic_points_and_agrees_with_brute_force(fig5_subset):
    a, b = fig5_subset
    used = b["finish_used"].values
    assert list(used) == [FINISH_CODES["shoot"]] * 2 + [FINISH_CODES["fallback"]] * 2, used
    assert np.array_equal(a["motion"].values, b["motion"].values) and np.array_equal(a["period"].values, b["period"].values)
    assert list(a["motion"].values) == [0, 0, 1, 2] and list(b["period"].values[:2]) == [1, 1]
    # the shot orbits against the brute-force points, relative to the largest value of each variable
    # (measured: y1 9.3e-7 (4.4e-11 m), 1.0e-6, 6.1e-7, 1.5e-6, 1.1e-7 for the section points, spectrum,
    # minimum, maximum and RMS; the mesh force 3.1e-5, 6.9e-4, 1.7e-8, 4.0e-8, 1.6e-4: it also depends on
    # the rotation angle th1 through the eccentricity, a neutral rigid-body component that the shooting leaves
    # where the short transient put it, 0.014 rad from the brute-force run's after 170 more revolutions)
    shot = slice(0, 2)
    tol = {"poincare": (5e-6, 2e-4), "amplitude": (5e-6, 3e-3), "minimum": (5e-6, 1e-7), "maximum": (1e-5, 2e-7),
           "rms": (1e-6, 1e-3)}
    for v, (t_y1, t_force) in tol.items():
        for c, t in enumerate((t_y1, t_force)):
            x, y = a[v].values[shot].take(c, axis=-1 if v != "amplitude" else 1), \
                b[v].values[shot].take(c, axis=-1 if v != "amplitude" else 1)
            err = np.max(np.abs(x - y)) / np.max(np.abs(x))
            assert err < t, (v, c, err)
    for v in ("contact_losses", "impacts", "back_impacts"):
        assert np.array_equal(a[v].values, b[v].values), v
    # stable orbits: the largest multiplier inside the unit circle, and the shooting cost less
    assert np.all(b["multiplier"].values[shot] < 1) and np.all(np.isnan(b["multiplier"].values[2:]))
    assert np.all(b["rhs_evals"].values[shot] < a["rhs_evals"].values[shot] / 2)
    assert np.all(b["tangent_evals"].values[shot] > 0) and np.all(b["tangent_evals"].values[2:] == 0)


def test_fallback_points_are_bit_identical_to_brute_force(fig5_subset):
    a, b = fig5_subset
    for v in SAME:
        assert np.array_equal(a[v].values[2:], b[v].values[2:], equal_nan=True), v
    # the attempt's short transient is counted on top of the brute-force work
    assert np.all(b["rhs_evals"].values[2:] > a["rhs_evals"].values[2:])


def test_the_multiplier_is_that_of_the_periodic_orbit_by_shooting(fig5_subset):
    _, b = fig5_subset
    orbit = geardyn.periodic_orbit(geardyn.presets.zhou2015().replace(er=1e-5))
    # the sweep's multiplier from the chord Jacobian (rtol 1e-7, near the orbit) against the
    # Python shooting's monodromy at the converged orbit (rtol 1e-10): measured 4.5e-7 apart (0.9103697 and 0.9103702)
    assert abs(b["multiplier"].values[1] - orbit.max_multiplier) < 3e-6, (b["multiplier"].values[1], orbit.max_multiplier)


def test_a_train_sweep_by_shooting_matches_brute_force():
    s = geardyn.load_system(EXAMPLES / "two_stage.toml")
    a, b = both(s, "mesh.0.er", [0.0, 1e-5], transient_revolutions=20, samples=10)
    assert list(b["finish_used"].values) == [FINISH_CODES["shoot"]] * 2
    assert np.array_equal(a["motion"].values, b["motion"].values) and np.array_equal(a["period"].values, b["period"].values)
    # pinion1.y: measured 4.3e-12 m apart on an amplitude of 3e-5 m
    d = np.max(np.abs(a["poincare"].values - b["poincare"].values))
    assert d < 3e-11, d
    assert np.all(b["rhs_evals"].values < a["rhs_evals"].values)


def test_the_store_records_the_finish_and_refuses_a_mismatch(tmp_path):
    p = geardyn.presets.zhou2015()
    store = tmp_path / "s.zarr"
    ds = geardyn.sweep(p, "er", [1e-5], transient_revolutions=200, samples=8, workers=1, progress=False,
                       store=store, finish="shoot")
    back = geardyn.open_sweep(store)
    assert int(back["finish_used"].values[0]) == FINISH_CODES["shoot"] and '"finish": "shoot"' in back.attrs["spec_json"]
    assert np.array_equal(back["poincare"].values, ds["poincare"].values)
    # resuming with the other finish is a different sweep
    with pytest.raises(geardyn.ParameterError, match="finish"):
        geardyn.sweep(p, "er", [1e-5], transient_revolutions=200, samples=8, workers=1, progress=False, store=store,
                      resume=True)
    # a brute-force store has no finish variables and the record it always had
    plain = geardyn.sweep(p, "er", [1e-5], transient_revolutions=60, samples=8, workers=1, progress=False)
    assert "finish_used" not in plain and "finish" not in plain.attrs["spec_json"]


def test_bad_finish_is_named(capsys):
    p = geardyn.presets.zhou2015()
    with pytest.raises(geardyn.ParameterError, match="'finish'.*allowed 'brute_force', 'shoot'"):
        geardyn.sweep(p, "er", [1e-5], finish="newton")
    with pytest.raises(geardyn.ParameterError, match="needs method 'dop853'"):
        geardyn.sweep(p, "er", [1e-5], finish="shoot", method="rk4")
    with pytest.raises(SystemExit) as e:
        main(["sweep", "--preset", "zhou2015", "--param", "er", "--range", "0:1e-5:2", "--finish", "newton",
              "--out", "x.zarr"])
    assert e.value.code == 2 and "--finish" in capsys.readouterr().err


def test_a_period_2_orbit_is_shot_at_the_phase_of_the_brute_force_run():
    # the single-DOF pair (Kahraman & Singh): period-2 at Omega = 1.925; at 1.95 a period-2 orbit that
    # attracts slowly (the whole state's lag-2 distances fall by 0.979 per period, from 6.4e-6 to 9.6e-8
    # state scales over 200 periods), too slowly for the shooting, which falls back: the brute-force run
    # finds it settled within the 32 sampled periods
    p = geardyn.presets.kahraman_singh1991()
    a, b = both(p, "omega", [1.925, 1.95], transient_revolutions=301, samples=32)
    assert list(b["finish_used"].values) == [FINISH_CODES["shoot"], FINISH_CODES["fallback"]]
    assert list(a["period"].values) == [2, 2] and np.array_equal(a["motion"].values, b["motion"].values)
    assert np.array_equal(a["period"].values, b["period"].values)
    # the two section points alternate in the same order (an odd transient: the phase matters). The
    # brute-force points of this orbit do not repeat exactly: every second one scatters by 2.2e-6 (the
    # state scale is the backlash, 1) even after 301 periods; the shot points lie 1.7e-6 from them, within
    # that scatter
    pa, pb = a["poincare"].values[0, :, 0], b["poincare"].values[0, :, 0]
    scatter = max(np.ptp(pa[::2]), np.ptp(pa[1::2]))
    d = np.max(np.abs(pa - pb))
    assert d < 3 * scatter and d < 1e-5, (d, scatter)
    assert np.min(np.abs(np.diff(pa))) > 1e4 * d  # the points do alternate, far more than they differ
    for v in SAME:
        assert np.array_equal(a[v].values[1], b[v].values[1], equal_nan=True), v


def test_an_orbit_the_transient_would_not_reach_falls_back():
    # e_r = 1e-5 m attracts at |mu| = 0.91 per period: 60 revolutions do not settle the
    # brute-force run on the orbit to 1e-6 state scales, so the shooting gives the point back
    p = geardyn.presets.zhou2015()
    a, b = both(p, "er", [1e-5], transient_revolutions=60, samples=8)
    assert b["finish_used"].values[0] == FINISH_CODES["fallback"]
    for v in SAME:
        assert np.array_equal(a[v].values, b[v].values, equal_nan=True), v
