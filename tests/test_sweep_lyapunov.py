"""Lyapunov exponents inside sweeps (the path behind the full reproduction's
verdicts): `sweep(lyapunov=True)` and CLI `--lyapunov` give the numbers of
`lyapunov()` run point by point from the same state, and the right signs at the
chaotic and periodic reference points."""

import numpy as np
import pytest

import geardyn
from geardyn.analysis.analyze import lyapunov
from geardyn.cli import main
from geardyn.sweep.run import sweep
from geardyn.sweep.store import open_sweep

REFERENCE = [1.6e-5, 4.8e-5]  # period-1 with drive-side impacts; chaotic (lambda about 52 1/s)
KW = dict(lyapunov=True, lyapunov_periods=60, transient_revolutions=100, samples=10)


@pytest.fixture(scope="module")
def gear_sweep():
    return sweep(geardyn.presets.zhou2015(), "er", REFERENCE, workers=2, **KW)


def test_sweep_exponents_are_those_of_lyapunov_point_by_point(gear_sweep):
    p = geardyn.presets.zhou2015()
    for i, er in enumerate(REFERENCE):
        # the sweep's exponent starts where the sampled periods end, at the sweep's rtol
        est = lyapunov(p.replace(er=er), transient_revolutions=0, periods=KW["lyapunov_periods"],
                       x0=gear_sweep["final_state"].values[i], t0=float(gear_sweep["final_time"].values[i]), rtol=1e-9)
        assert gear_sweep["lyapunov"].values[i] == est.largest
        assert gear_sweep["lyapunov_stderr"].values[i] == est.stderr


def test_sweep_exponents_at_the_reference_points(gear_sweep):
    lam, se = gear_sweep["lyapunov"].values, gear_sweep["lyapunov_stderr"].values
    # periodic: measured -1.557 1/s (as test_analysis, from another start), chaotic 63.6 +- 3.2 1/s
    assert lam[0] < -3 * se[0] and lam[1] > 10 * se[1]
    assert list(gear_sweep["motion"].values) == [0, 2]
    # the chaotic value against the independent two-trajectory estimate from the same state
    # (measured 51.7 +- 3.1 1/s: difference 11.9, 1.9 combined standard errors)
    p = geardyn.presets.zhou2015().replace(er=4.8e-5)
    b = lyapunov(p, kind="two_trajectory", transient_revolutions=0, periods=KW["lyapunov_periods"],
                 x0=gear_sweep["final_state"].values[1], t0=float(gear_sweep["final_time"].values[1]))
    assert abs(lam[1] - b.largest) < 3 * (se[1] + b.stderr)


def test_sdof_sweep_exponent_of_a_periodic_orbit_is_minus_zeta():
    s = geardyn.presets.kahraman_singh1991()
    ds = sweep(s, "omega", [0.5, 0.8], lyapunov=True, lyapunov_periods=100, transient_revolutions=400, samples=16,
               coords=("x",), spectrum=False, workers=1)
    # a complex pair with real part -zeta (trace -2 zeta): measured -0.04968 and -0.05002
    np.testing.assert_allclose(ds["lyapunov"].values, -s.zeta, atol=1e-3)
    chaotic = s.replace(ft=tuple(10 * f for f in s.ft))
    dc = sweep(chaotic, "omega", [1.5], lyapunov=True, lyapunov_periods=150, transient_revolutions=400, samples=64,
               coords=("x",), spectrum=False, workers=1)
    # measured 0.066 +- 0.012 (test_analysis: 0.071 +- 0.006 from another start)
    assert dc["lyapunov"].values[0] > 3 * dc["lyapunov_stderr"].values[0] and dc["motion"].values[0] == 2


def test_cli_lyapunov_writes_the_same_numbers(tmp_path, gear_sweep):
    store = tmp_path / "l.zarr"
    rc = main(["sweep", "--param", "er", "--range", ",".join(map(str, REFERENCE)), "--transient", "100", "--samples", "10",
               "--lyapunov", "--lyapunov-periods", "60", "--workers", "1", "--out", str(store), "--quiet"])
    assert rc == 0
    ds = open_sweep(store)
    np.testing.assert_array_equal(ds["lyapunov"].values, gear_sweep["lyapunov"].values)
    # without --lyapunov: no exponent
    rc = main(["sweep", "--param", "er", "--range", "1.6e-5", "--transient", "5", "--samples", "4", "--out",
               str(tmp_path / "n.zarr"), "--quiet"])
    assert rc == 0 and np.isnan(open_sweep(tmp_path / "n.zarr")["lyapunov"].values).all()
