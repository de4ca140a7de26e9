"""Tick labels of geardyn's figures (`plot.style.plain_ticks`): plain numbers without an offset or
a shared exponent for values of ordinary size, and a value of its own on each tick, never a row
of zeros, for a motion at round-off (1e-14 um) or a huge quantity."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from geardyn.plot.style import plain_ticks  # noqa: E402


def labels(y: np.ndarray) -> list[str]:
    fig, ax = plt.subplots()
    ax.plot(np.arange(y.size), y)
    plain_ticks(ax, "y")
    fig.canvas.draw()
    out = [t.get_text().replace("\u2212", "-") for t in ax.get_yticklabels() if t.get_text()]
    plt.close(fig)
    return out


def test_ordinary_values_are_plain_without_offset():
    got = labels(np.array([1.0, 1.000166]))
    assert got and all("e" not in t for t in got)
    # no offset: every label is the value itself (a "+1" offset would print 0.000050, ...)
    assert all(0.9999 < float(t) < 1.0002 for t in got), got


def test_round_off_values_get_their_own_label_each():
    got = labels(np.array([-5.5e-14, 5.5e-14]))
    assert len(set(got)) == len(got) >= 3, got
    assert all(float(t) == 0.0 or 1e-15 < abs(float(t)) < 1e-13 for t in got), got
    assert not any("0.0000" in t for t in got), got


def test_large_values_stay_plain_below_1e7_and_get_their_own_labels_above():
    assert all("e" not in t for t in labels(np.array([250000.0, 650000.0])))
    got = labels(np.array([2e9, 6e9]))
    assert all(float(t) == 0.0 or 1e9 <= abs(float(t)) <= 1e10 for t in got), got


def test_a_tiny_span_about_a_large_value_takes_an_offset():
    # a steady state's round-off about its static deflection: 2e-10 um about -138 um; plain
    # labels would need a dozen digits each and ran into each other on an x axis
    for axis in ("x", "y"):
        fig, ax = plt.subplots()
        v = -138.0878575 + 1e-10 * np.array([-3.0, -1.0])
        ax.plot(*((v, [0.0, 1.0]) if axis == "x" else ([0.0, 1.0], v)))
        ax.set_xlabel("wheel3.y (um)")
        plain_ticks(ax)
        fig.canvas.draw()
        a = getattr(ax, f"{axis}axis")
        got = [t.get_text() for t in a.get_ticklabels() if t.get_text()]
        offset = a.get_offset_text().get_text()
        plt.close(fig)
        assert len(set(got)) == len(got) >= 3 and all(len(t) <= 5 for t in got), (axis, got)
        assert "1.380878575e2" in offset.replace("\u2212", "-"), (axis, offset)
        if axis == "x":
            assert a.labelpad >= 16.0  # the axis label below the offset
    # a span of 1.7e-4 of the value stays plain (the test above it)
    assert all("e" not in t for t in labels(np.array([1.0, 1.000166])))


def test_a_dynamic_factor_just_above_1_is_labelled_with_its_values():
    # K_v of the NREL gearbox's meshes: 1 + 2e-5 at most. An offset ("1e-5+1" over ticks 0 ... 2)
    # read as K_v = 2; the labels are the values themselves (at most 8 digits)
    got = labels(np.array([1.0, 1.00002]))
    assert len(set(got)) == len(got) >= 3 and all(0.99999 <= float(t) <= 1.00003 for t in got), got
    assert all(len(t) <= 9 for t in got), got
