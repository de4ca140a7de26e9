"""Poincare sections of observables (e.g. `delta`), not only of states."""

from __future__ import annotations

import numpy as np
import pytest

import geardyn


def test_section_of_an_observable_matches_a_trajectory_sampled_at_the_section_times():
    p = geardyn.presets.zhou2015().replace(er=1e-5, speed_rpm=800.0)
    st = geardyn.steady_state(p, transient_revolutions=2, samples=4, coords=("y1",))
    d = st.section("delta")
    assert d.shape == (4,)
    # second method: one trajectory from the same start, its dense output at the section times
    tr = geardyn.simulate(p, t_end=float(st.t_section[-1]) + 1e-3, t_eval=st.t_section)
    ref = np.interp(st.t_section, tr.t, tr.delta)
    # measured 5.2e-13 relative to the amplitude of delta (the two runs step differently)
    assert np.max(np.abs(d - ref)) <= 5e-12 * np.max(np.abs(ref))


def test_rattle_poincare_section_of_delta():
    an = geardyn.analyze(geardyn.presets.idle_rattle(), transient_revolutions=20, samples=20, lyapunov_periods=0)
    assert an.steady.section("delta").shape == (20,)
    with pytest.raises(geardyn.ParameterError, match="allowed a state or an observable"):
        an.steady.section("nope")
