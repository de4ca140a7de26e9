"""The seed system at 800 r/min continued in e_r: the period-1 branch, where it
starts to lose contact (grazing) and where it loses stability (a Neimark-Sacker
point), each checked against orbits or brute-force runs beside it."""

from __future__ import annotations

import numpy as np

import geardyn
from geardyn.analysis.periodic import continuation, periodic_orbit


def _seed(er):
    return geardyn.presets.zhou2015().replace(er=er)


def test_the_seed_branch_grazes_where_contact_loss_starts():
    ds = continuation(_seed(1.5e-5), "er", 1.5e-5, 1.65e-5, ds_max=0.2)
    k = np.flatnonzero(ds.bifurcation_kind.values == "grazing")
    assert k.size == 1 and ds.bifurcation_detail.values[k[0]] == "switching function 0 (min)"
    er = float(ds.bifurcation_param.values[k[0]])  # measured 1.5618e-5 m
    assert 1.5e-5 < er < 1.65e-5 and ds.stable.all()
    for d, loses in ((-2e-8, False), (0.0, None), (2e-8, True)):
        o = periodic_orbit(_seed(er + d), samples_per_period=8000)
        g_min = o.switching()[:, 0].min()  # smallest delta - b (m) over the finely sampled orbit
        if loses is None:
            assert abs(g_min) < 2e-9, g_min  # the located orbit touches delta = b: measured 2.6e-10 m
        else:  # measured +4.2e-9 m and -3.7e-9 m
            assert (g_min < 0) == loses and (o.events["t"].size > 0) == loses, (d, g_min)


def test_the_seed_branch_loses_stability_at_a_neimark_sacker_point():
    ds = continuation(_seed(1.78e-5), "er", 1.78e-5, 1.81e-5, ds_max=0.2)
    k = np.flatnonzero(ds.bifurcation_kind.values == "neimark_sacker")
    assert k.size == 1, ds.bifurcation_kind.values
    er = float(ds.bifurcation_param.values[k[0]])  # measured 1.8023e-5 m
    assert abs(ds.bifurcation_max_multiplier.values[k[0]] - 1.0) < 1e-7  # measured 9.9e-9
    after = ds.bifurcation_after.values[k[0]] + 1
    mu = ds.multiplier_real.values[after] + 1j * ds.multiplier_imag.values[after]
    lead = mu[np.argmax(np.abs(mu))]
    assert abs(lead) > 1 and abs(lead.imag) > 0.01  # a complex pair outside the unit circle
    # brute force (600 revolutions, 60 Poincare points of y1): one point below, a closed curve above
    spread = []
    for e in (er - 2e-7, er + 1e-7):
        st = geardyn.steady_state(_seed(e), transient_revolutions=600, samples=60)
        spread.append(np.ptp(st.section("y1")))
    assert spread[0] < 1e-9 and spread[1] > 1e-8, spread  # measured 2.2e-12 m and 1.1e-6 m
