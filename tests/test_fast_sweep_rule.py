"""The rule for chaotic and quasi-periodic sweep points (geardyn.sweep.agreement), and the
fast finish (finish="fast") against the brute-force sweep under it.

The checker is tested on its own first: it accepts two brute-force runs from slightly
different starts and flags a different attractor. Then the fast sweep of a few e_r values of
the seed's Fig. 5 sweep (800 r/min) is judged against the brute-force one (rtol 1e-9, 200
transient revolutions): a periodic point point by point, a chaotic and a quasi-periodic one by
class, lambda_max and the distribution of their Poincare clouds, the null level of the cloud
distance calibrated here from perturbed brute-force pairs.
"""

from __future__ import annotations

import numpy as np
import pytest

import geardyn
from geardyn.errors import ParameterError
from geardyn.sweep.agreement import agrees, cloud_distance, lyapunov_agree, null_level
from geardyn.sweep.codes import FINISH_CODES, MOTION_CODES
from geardyn.sweep.run import run_chunk
from geardyn.sweep.spec import grid_points, make_spec

#: e_r (m) of the points: periodic (period 1), quasi-periodic, chaotic in the brute-force Fig. 5 sweep
PERIODIC, QUASI, CHAOTIC = 1.0e-5, 1.925e-5, 4.8e-5
KW = dict(transient_revolutions=200, samples=100, coords=("y1", "y2"))
SCALE = 4e-5  # y1's and y2's state scale (m)


def _points(values, x0=None, **kw):
    p = geardyn.presets.zhou2015()
    spec = make_spec(p, "er", values, **{**KW, **kw})
    return run_chunk(p, spec, grid_points(spec), threads=2, x0=x0)


@pytest.fixture(scope="module")
def runs():
    """Brute force, five perturbed brute-force runs of the non-periodic points,
    the fast finish, and the chaotic point with its exponent by both finishes. The perturbed runs are samples of the attractor at rtol
    1e-9 after 60 revolutions (the attractor is reached within the 30 of the short transient:
    docs/numerics.md, "Fast sweeps"), which keeps this file short."""
    p = geardyn.presets.zhou2015()
    x0 = geardyn.static_equilibrium(p)
    rng = np.random.default_rng(3)
    vals = (PERIODIC, QUASI, CHAOTIC)
    brute = _points(vals)
    perturbed = [_points(vals[1:], x0=x0 * (1 + 1e-9 * rng.standard_normal(len(x0))), transient_revolutions=60)
                 for _ in range(5)]
    fast = _points(vals, finish="fast")
    # the chaotic point with its exponent (with one, the class follows it rather than the 0-1 test)
    lyap = [_points((CHAOTIC,), finish=f, lyapunov=True, lyapunov_periods=40)[0] for f in ("brute_force", "fast")]
    return brute, perturbed, fast, lyap


def _clouds(brute, perturbed, i):
    return [brute[i]["poincare"]] + [q[i - 1]["poincare"] for q in perturbed]


def _null(clouds, leave_out=None):
    """The null level: the 95th percentile of the cloud distances of every pair of brute-force
    runs (those with run `leave_out` left out)."""
    keep = [c for k, c in enumerate(clouds) if k != leave_out]
    d = [cloud_distance(a, b) for k, a in enumerate(keep) for b in keep[k + 1:]]
    return null_level(d), d


def test_the_cloud_distance_is_zero_for_one_cloud_and_scale_free():
    rng = np.random.default_rng(0)
    a = rng.standard_normal((200, 2))
    assert cloud_distance(a, a) == 0.0 and cloud_distance(a, a, kind="ks") == 0.0
    b = rng.standard_normal((150, 2))
    # the same distribution scaled and shifted the same way: the same distance
    assert cloud_distance(3e-5 * a + 1.0, 3e-5 * b + 1.0) == pytest.approx(cloud_distance(a, b), rel=1e-9)
    # a shifted distribution is far, a same-distribution sample near (energy distance of two
    # 200/150-point normal samples: measured 0.05; of means 1 apart: 0.60)
    assert cloud_distance(a, b) < 0.15 < cloud_distance(a, b + np.array([1.0, 0.0]))
    assert cloud_distance(a, b, kind="ks") < 0.2 < cloud_distance(a, b + 1.0, kind="ks")


def test_bad_arguments_name_the_field():
    with pytest.raises(ParameterError, match="'kind'"):
        cloud_distance(np.zeros((3, 1)), np.zeros((3, 1)), kind="l2")
    with pytest.raises(ParameterError, match="'b'.*coordinates"):
        cloud_distance(np.zeros((3, 1)), np.zeros((3, 2)))
    with pytest.raises(ParameterError, match="NaN"):
        cloud_distance(np.full((3, 1), np.nan), np.zeros((3, 1)))
    with pytest.raises(ParameterError, match="'distances'"):
        null_level([0.1])
    with pytest.raises(ParameterError, match="'q'"):
        null_level([0.1, 0.2], q=0.0)
    point = {"motion": MOTION_CODES["chaotic"], "period": 0, "poincare": np.zeros((4, 1))}
    with pytest.raises(ParameterError, match="'null'"):
        agrees(point, point)


def test_the_checker_accepts_perturbed_brute_force_runs_and_flags_another_attractor(runs):
    brute, perturbed, _, lyap = runs
    for i in (1, 2):
        clouds = _clouds(brute, perturbed, i)
        # each perturbed run against the reference, the null level calibrated without it: a level
        # at the 95th percentile of 10 pairs is passed by a new pair of the same distribution
        # about 9 times in 10, so at least 3 of 5 pass but for a chance below 1 % (binomial;
        # 4 of 5 would fail a correct method 8 % of the time). Measured: 5 and 3 of 5 (before a
        # round-off change of the excitation's sines, 5 and 5)
        verdicts = [agrees(brute[i], dict(brute[i], poincare=clouds[k]), null=_null(clouds, k)[0]) for k in range(1, 6)]
        print(f"point {i}: distances {[round(v.distance, 3) for v in verdicts]}, null {_null(clouds)[0]:.3f}, "
              f"passed {sum(v.ok for v in verdicts)}")
        assert sum(v.ok for v in verdicts) >= 3, [v.reasons for v in verdicts]
    # a different attractor: the quasi-periodic cloud against the chaotic one (same class forced),
    # and a period-2 cloud (two of the chaotic points alternating) under the chaotic class
    null, _ = _null(_clouds(brute, perturbed, 2))
    other = dict(brute[1], motion=brute[2]["motion"], lyapunov=np.nan)
    v = agrees(brute[2], other, null=null)
    # (measured: distance 0.76 against the null level 0.22)
    assert not v.ok and "clouds differ" in v.reasons[0] and v.distance > 2 * null, v
    two = dict(brute[2], poincare=np.resize(brute[2]["poincare"][:2], brute[2]["poincare"].shape))
    v = agrees(brute[2], two, null=null)
    assert not v.ok and v.distance > 2 * null, v
    # and a different class by (a): the period-2 cloud classified period-2
    v = agrees(brute[2], dict(two, motion=MOTION_CODES["period-n"], period=2), null=null)
    assert not v.ok and "class differs" in v.reasons[0]
    # (b): an exponent far outside the combined interval
    lam, se = lyap[0]["lyapunov"], lyap[0]["lyapunov_stderr"]
    assert lyapunov_agree(lam, se, lam + 1.9 * se, se) and not lyapunov_agree(lam, se, lam + 3 * se, se)
    v = agrees(lyap[0], dict(lyap[0], lyapunov=lam + 10 * se), null=null)
    assert not v.ok and "lambda_max differs" in v.reasons[0]


def test_the_brute_force_points_are_of_the_classes_chosen(runs):
    brute, _, _, _ = runs
    assert [r["motion"] for r in brute] == [MOTION_CODES[k] for k in ("period-n", "quasi-periodic", "chaotic")]
    assert brute[0]["period"] == 1


def test_the_fast_finish_passes_the_rule_at_periodic_quasi_periodic_and_chaotic_points(runs):
    brute, perturbed, fast, lyap = runs
    used = [r["finish_used"] for r in fast]
    assert used == [FINISH_CODES["shoot"], FINISH_CODES["stationary"], FINISH_CODES["stationary"]], used
    # periodic: point by point (shot; measured 3.8e-7 of the state scale)
    v = agrees(brute[0], fast[0], scale=SCALE, periodic_tol=1e-6)
    assert v.ok, v.reasons
    print("periodic difference", v.values["periodic_difference"])
    for i in (1, 2):
        null, _ = _null(_clouds(brute, perturbed, i))
        v = agrees(brute[i], fast[i], null=null)
        print(f"point {i}: {v.values}, null {null:.3f}")
        # (measured with the record at 1e-7: quasi-periodic 0.168 against the null level 0.207, chaotic 0.210
        # against 0.221; at 1e-6 they were 0.203 and 0.090: single draws of a statistic, see docs/numerics.md)
        assert v.ok, v.reasons
    # (b) with the exponents: class, exponent and cloud (the exponent's record: 40 section periods;
    # measured 50.6 (stderr 5.0) brute force, 48.3 (stderr 4.6) fast: 2.3 against the bound 13.3)
    null, _ = _null(_clouds(brute, perturbed, 2))
    v = agrees(lyap[0], lyap[1], null=null)
    print("with the exponent:", v.values)
    assert v.ok, v.reasons
    assert lyap[1]["lyapunov"] > 3 * lyap[1]["lyapunov_stderr"] and lyap[1]["finish_used"] == FINISH_CODES["stationary"]
    # less work at the fast non-periodic points (30 short-transient periods at rtol 1e-6 and the record
    # at 1e-7, against 200 at 1e-6 and the record at 1e-9)
    for i in (1, 2):
        print("work ratio", fast[i]["rhs_evals"] / brute[i]["rhs_evals"])
        assert fast[i]["rhs_evals"] < 0.5 * brute[i]["rhs_evals"], (fast[i]["rhs_evals"], brute[i]["rhs_evals"])  # measured 0.42 and 0.40


def test_fast_is_refused_where_it_cannot_run():
    p = geardyn.presets.zhou2015()
    with pytest.raises(ParameterError, match="'finish'.*follow"):
        make_spec(p, "er", [1e-5], finish="fast", follow=True)
    with pytest.raises(ParameterError, match="'finish'.*rk4"):
        make_spec(p, "er", [1e-5], finish="fast", method="rk4")
    with pytest.raises(ParameterError, match="'fast_rtol'.*finish"):
        make_spec(p, "er", [1e-5], fast_rtol=1e-6)
    with pytest.raises(ParameterError, match="'fast_rtol'.*>= rtol"):
        make_spec(p, "er", [1e-5], finish="fast", fast_rtol=1e-10)
    # the record of the spec: absent fields keep old stores' records
    assert "fast_rtol" not in make_spec(p, "er", [1e-5]).to_json()
    assert '"fast_rtol": 1e-07' in make_spec(p, "er", [1e-5], finish="fast").to_json()


def test_a_fast_sweep_store_keeps_how_each_point_was_finished_and_resumes(tmp_path):
    p = geardyn.presets.zhou2015()
    kw = dict(transient_revolutions=40, samples=20, coords=("y1",), finish="fast", workers=2, progress=False)
    ds = geardyn.sweep(p, "er", [1e-5, 4.8e-5], store=tmp_path / "s.zarr", **kw)
    # (40 revolutions leave the periodic point 10 periods after the short transient: it falls back)
    assert list(ds["finish_used"].values) == [FINISH_CODES["fallback"], FINISH_CODES["stationary"]]
    assert "stationary" in ds.attrs["finish_codes"]
    assert ds["motion"].values[1] == MOTION_CODES["chaotic"]
    again = geardyn.sweep(p, "er", [1e-5, 4.8e-5], store=tmp_path / "s.zarr", resume=True, **kw)
    assert np.array_equal(again["poincare"].values, ds["poincare"].values)


def _cli(*args: str):
    import subprocess
    import sys
    return subprocess.run([sys.executable, "-m", "geardyn.cli", *args], capture_output=True, text=True, timeout=300)


def test_the_command_line_runs_a_fast_sweep_and_refuses_what_it_cannot(tmp_path):
    out = tmp_path / "fast.zarr"
    r = _cli("sweep", "--preset", "zhou2015", "--param", "er", "--range", "1e-5:4.8e-5:2", "--transient", "40",
             "--samples", "20", "--coords", "y1", "--finish", "fast", "--fast-rtol", "1e-7", "--workers", "2",
             "--quiet", "--out", str(out))
    assert r.returncode == 0, r.stderr[-2000:]
    ds = geardyn.open_sweep(out)
    assert list(ds["finish_used"].values) == [FINISH_CODES["fallback"], FINISH_CODES["stationary"]]
    # the user is told how the points were finished (a fallback costs the full transient)
    assert "finish: 0 shot, 1 by the full transient (the shooting fell back), 1 recorded once stationary" in r.stdout
    assert '"fast_rtol": 1e-07' in ds.attrs["spec_json"]
    for extra, fragment in ((("--finish", "fast", "--follow"), "follow"),
                            (("--fast-rtol", "1e-6"), "fast_rtol")):
        r = _cli("sweep", "--preset", "zhou2015", "--param", "er", "--range", "1e-5:2e-5:2", "--transient", "10",
                 "--samples", "10", "--quiet", "--out", str(tmp_path / "x.zarr"), *extra)
        assert r.returncode == 2 and fragment in r.stderr and "Traceback" not in r.stderr, r.stderr[-2000:]
        assert not (tmp_path / "x.zarr").exists()
