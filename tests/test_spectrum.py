import math

import numpy as np
import pytest

import geardyn
from geardyn.errors import ParameterError
from geardyn.analysis.spectrum import Spectrum, amplitude_spectrum, combination_label, driven_frequency, spectrum

F_R = 800.0 / 60.0  # 13.333... Hz
F_M = 20.0 * F_R
REVS = 4  # record length in revolutions -> df = F_R / 4
SAMPLES_PER_REV = 256
DT = 1.0 / (F_R * SAMPLES_PER_REV)
T = np.arange(REVS * SAMPLES_PER_REV) * DT  # integer number of periods, no end point

# (frequency, amplitude, phase): f_r, f_m, 2 f_m - f_r, f_m + 2 f_r, 3 f_r
LINES = [
    (F_R, 0.7, 0.3),
    (F_M, 2.0, -1.1),
    (2 * F_M - F_R, 0.25, 2.0),
    (F_M + 2 * F_R, 0.5, 0.0),
    (3 * F_R, 0.1, 0.9),
]


def _signal(offset=0.0):
    return offset + sum(a * np.sin(2 * np.pi * f * T + p) for f, a, p in LINES)


def _bin(s, f):
    return int(np.argmin(np.abs(s.frequency - f)))


def test_rect_recovers_amplitudes_exactly():
    s = amplitude_spectrum(_signal(), DT)
    assert s.df == pytest.approx(F_R / REVS, rel=1e-12)
    expected = np.zeros_like(s.amplitude)
    for f, a, _ in LINES:
        assert s.frequency[_bin(s, f)] == pytest.approx(f, rel=1e-12)
        expected[_bin(s, f)] = a
    np.testing.assert_allclose(s.amplitude, expected, rtol=0, atol=1e-10)


def test_hann_amplitudes_within_two_percent():
    s = amplitude_spectrum(_signal(), DT, window="hann")
    assert s.window == "hann"
    for f, a, _ in LINES:
        assert s.amplitude[_bin(s, f)] == pytest.approx(a, rel=0.02)
    # the Hann window smears a line over its neighbour bins (A/2) but not further
    k = _bin(s, F_M)
    assert s.amplitude[k + 1] == pytest.approx(1.0, rel=0.02)
    assert s.amplitude[k + 3] < 1e-10


def test_nyquist_and_odd_lengths():
    n = 16
    x = np.cos(np.pi * np.arange(n))  # amplitude-1 line at the Nyquist frequency
    s = amplitude_spectrum(x, 0.5)
    assert s.frequency[-1] == pytest.approx(1.0)
    assert s.amplitude[-1] == pytest.approx(1.0, abs=1e-12)
    x = 3.0 * np.sin(2 * np.pi * 2 * np.arange(15) / 15)  # odd N: no Nyquist bin
    s = amplitude_spectrum(x, 1.0)
    assert s.amplitude[2] == pytest.approx(3.0, abs=1e-12) and len(s.frequency) == 8


def test_mean_removed():
    s0 = amplitude_spectrum(_signal(), DT)
    s1 = amplitude_spectrum(_signal(offset=5.0), DT)
    assert s1.amplitude[0] == pytest.approx(0.0, abs=1e-10)
    np.testing.assert_allclose(s1.amplitude, s0.amplitude, atol=1e-10)
    raw = amplitude_spectrum(_signal(offset=5.0), DT, detrend=None)
    assert raw.amplitude[0] == pytest.approx(5.0, abs=1e-10)


def test_linear_detrend():
    x = 2.0 * np.sin(2 * np.pi * F_M * T) + 3.0 * T / T[-1]
    s = amplitude_spectrum(x, DT, detrend="linear")
    assert s.amplitude[_bin(s, F_M)] == pytest.approx(2.0, rel=1e-3)
    assert s.amplitude[1] < 0.03  # the ramp leaks ~1 into bin 1 with the mean only
    assert amplitude_spectrum(x, DT).amplitude[1] > 0.5


def test_peaks_are_labelled():
    s = amplitude_spectrum(_signal(), DT, f_r=F_R, f_m=F_M)
    peaks = s.peaks()
    assert [p.label for p in peaks] == ["f_m", "f_r", "f_m + 2f_r", "2f_m - f_r", "3f_r"]
    assert [p.amplitude for p in peaks] == pytest.approx([2.0, 0.7, 0.5, 0.25, 0.1], abs=1e-10)
    assert peaks[0].frequency == pytest.approx(F_M)
    assert len(s.peaks(n=2)) == 2
    # rel_height cuts the small lines
    assert [p.label for p in s.peaks(rel_height=0.2)] == ["f_m", "f_r", "f_m + 2f_r"]
    # off any combination: no label
    assert s.label(F_R * 0.5) == ""
    # unknown bases: no labels
    assert all(p.label == "" for p in amplitude_spectrum(_signal(), DT).peaks())


def test_labels_with_hann_window_and_incommensurate_mesh():
    s = amplitude_spectrum(_signal(), DT, window="hann", f_r=F_R, f_m=F_M)
    assert {p.label for p in s.peaks(n=5)} == {"f_m", "f_r", "f_m + 2f_r", "2f_m - f_r", "3f_r"}
    s = Spectrum(np.linspace(0, 100, 1001), np.zeros(1001), f_r=1.0, f_m=7.3)
    assert s.label(7.3 - 2.0) == "f_m - 2f_r"
    assert s.label(2 * 7.3 - 1.0) == "2f_m - f_r"
    assert s.label(3.0) == "3f_r"


def test_combination_label_text():
    assert combination_label(1, 0) == "f_r"
    assert combination_label(0, 2) == "2f_m"
    assert combination_label(-1, 2) == "2f_m - f_r"
    assert combination_label(2, 1) == "f_m + 2f_r"
    assert combination_label(3, -1) == "3f_r - f_m"


def test_in_orders_and_xarray():
    s = amplitude_spectrum(_signal(), DT, f_r=F_R, f_m=F_M)
    np.testing.assert_allclose(s.in_orders("f_r")[:5], np.arange(5) / REVS)
    np.testing.assert_allclose(s.in_orders(F_M), s.frequency / F_M)
    with pytest.raises(ParameterError, match="base"):
        amplitude_spectrum(_signal(), DT).in_orders("f_m")
    da = s.to_xarray()
    assert da.dims == ("frequency",) and da.attrs["f_m"] == pytest.approx(F_M)
    np.testing.assert_array_equal(da.values, s.amplitude)


@pytest.mark.parametrize(
    "kwargs,name",
    [
        ({"dt": 0.0}, "dt"),
        ({"dt": -1e-3}, "dt"),
        ({"dt": float("nan")}, "dt"),
        ({"signal": [1.0, 2.0, 3.0]}, "signal"),
        ({"signal": np.ones((4, 4))}, "signal"),
        ({"signal": [1.0, np.inf, 0.0, 1.0, 2.0]}, "signal"),
        ({"window": "hamming"}, "window"),
        ({"detrend": "quadratic"}, "detrend"),
        ({"f_m": -3.0}, "f_m"),
    ],
)
def test_invalid_input(kwargs, name):
    args = {"signal": _signal(), "dt": DT, **kwargs}
    with pytest.raises(ParameterError, match=f"'{name}'"):
        amplitude_spectrum(args.pop("signal"), args.pop("dt"), **args)


def test_peaks_arguments_validated():
    s = amplitude_spectrum(_signal(), DT)
    with pytest.raises(ParameterError, match="'n'"):
        s.peaks(n=0)
    with pytest.raises(ParameterError, match="'rel_height'"):
        s.peaks(rel_height=1.5)


class _FakeTraj:
    """A stand-in for Trajectory: `t`, `params` and `traj[name]`."""

    def __init__(self, t, x, params):
        self.t, self._x, self.params = t, x, params

    def __getitem__(self, name):
        return self._x


def test_spectrum_of_trajectory_drops_end_point():
    p = geardyn.presets.zhou2015()
    assert p.f_r == pytest.approx(F_R) and p.excitation_period == pytest.approx(1 / F_R)
    t = np.arange(REVS * SAMPLES_PER_REV + 1) * DT + 7 * p.excitation_period
    x = 2.0 * np.sin(2 * np.pi * F_M * t) + 0.5 * np.cos(2 * np.pi * F_R * t)
    s = spectrum(_FakeTraj(t, x, p), "delta")
    assert len(s.frequency) == REVS * SAMPLES_PER_REV // 2 + 1
    assert (s.f_r, s.f_m) == (pytest.approx(F_R), pytest.approx(F_M))
    assert s.amplitude[_bin(s, F_M)] == pytest.approx(2.0, abs=1e-9)
    assert [p.label for p in s.peaks()] == ["f_m", "f_r"]
    # without the end point nothing is dropped
    s2 = spectrum(_FakeTraj(t[:-1], x[:-1], p), "delta")
    np.testing.assert_allclose(s2.amplitude, s.amplitude, atol=1e-12)


def test_spectrum_sdof_defaults_and_nonuniform_times():
    p = geardyn.SdofParams(omega=0.8)
    tp = p.excitation_period
    t = np.linspace(0.0, 10 * tp, 10 * 64 + 1)
    x = np.sin(p.omega * t)
    s = spectrum(_FakeTraj(t, x, p), "x")
    assert s.f_r is None and s.f_m == pytest.approx(0.8 / (2 * math.pi))
    assert s.peaks()[0].label == "f_m"
    assert s.peaks()[0].amplitude == pytest.approx(1.0, abs=1e-9)
    t_bad = t.copy()
    t_bad[5] += 0.3 * (t[1] - t[0])
    with pytest.raises(ParameterError, match="uniform"):
        spectrum(_FakeTraj(t_bad, x, p), "x")


def test_spectrum_of_simulated_trajectory():
    p = geardyn.presets.zhou2015().replace(model="torsional2")
    traj = geardyn.simulate(p, revolutions=2, transient_revolutions=5)
    s = spectrum(traj, "delta")
    assert len(s.frequency) == (len(traj) - 1) // 2 + 1
    labels = [pk.label for pk in s.peaks(n=5)]
    assert "f_m" in labels
    with pytest.raises(ParameterError, match="unknown quantity"):
        spectrum(traj, "nope")


def test_dimensionless_model_spectrum_is_not_labelled_hz():
    import geardyn
    from geardyn.analysis.analyze import steady_state

    st = steady_state(geardyn.presets.kahraman_singh1991(), transient_revolutions=20, samples=8)
    sp = st.spectrum("x")
    assert sp.units == "1/time unit"
    assert sp.to_xarray()["frequency"].attrs["units"] == "1/time unit"


def test_split_line_is_one_labelled_peak():
    # A line at 12 f_r whose amplitude changes sign over the record,
    # cos(2 pi 12 f_r t) cos(2 pi t / T_record), has its energy at 12 f_r +- df and
    # none at 12 f_r itself: one feature, labelled (12 f_r = f_m - 8 f_r), not two
    # unlabelled peaks. This is the split line of the chaotic Fig. 10 spectrum.
    f0 = 12 * F_R
    t_rec = REVS / F_R
    x = 2.0 * np.sin(2 * np.pi * F_M * T) + np.cos(2 * np.pi * f0 * T) * np.cos(2 * np.pi * T / t_rec)
    s = amplitude_spectrum(x, DT, f_r=F_R, f_m=F_M)
    peaks = s.peaks(n=3)
    assert [p.label for p in peaks] == ["f_m", "f_m - 8f_r"]
    assert abs(peaks[1].frequency - f0) == pytest.approx(s.df)
    # a bin one step off a line is labelled; two steps off (here half of f_r) is not
    assert s.label(f0 + s.df) == "f_m - 8f_r"
    assert s.label(f0 + 2 * s.df) == ""


def test_peak_of_a_continuous_band_is_named_broad_band():
    # band-limited noise around 7.7 f_r (no combination tone) plus two lines: the
    # band's peak is "broad band" whatever combination it happens to lie near; the
    # lines keep their labels
    rng = np.random.default_rng(0)
    n_rev, spr = 64, 256
    dt = 1.0 / (F_R * spr)
    t = np.arange(n_rev * spr) * dt
    f = np.fft.rfftfreq(t.size, dt)
    band = np.exp(-0.5 * ((f - 7.7 * F_R) / (0.8 * F_R)) ** 2) * np.exp(2j * np.pi * rng.random(f.size))
    noise = np.fft.irfft(band, t.size)
    noise *= 0.3 / np.abs(noise).max()
    x = 2.0 * np.sin(2 * np.pi * F_M * t) + 0.7 * np.sin(2 * np.pi * F_R * t) + noise
    s = amplitude_spectrum(x, dt, f_r=F_R, f_m=F_M)
    peaks = s.peaks(n=3)
    assert [p.label for p in peaks[:2]] == ["f_m", "f_r"]
    assert peaks[2].label == "broad band" and abs(peaks[2].frequency - 7.7 * F_R) < F_R
    # the split line of test_split_line_is_one_labelled_peak is a line, not a band
    # (at this finer resolution, where the band test applies)
    x = 2.0 * np.sin(2 * np.pi * F_M * t) + np.cos(2 * np.pi * 12 * F_R * t) * np.cos(2 * np.pi * t * F_R / n_rev)
    split = amplitude_spectrum(x, dt, f_r=F_R, f_m=F_M).peaks(n=2)[1]
    assert split.label == "f_m - 8f_r" and abs(split.frequency - 12 * F_R) == pytest.approx(F_R / n_rev)


def test_unequal_pair_lines_of_the_driven_gear_are_named():
    # z1 = 20, z2 = 40: the driven gear turns at f_r2 = f_r / 2. A signal made of
    # f_r2, f_r1, f_m - f_r2 and 3 f_r2 (lines of both gears' rotation) is labelled with
    # the gears named apart; without f_r2 the odd multiples of f_r2 have no label.
    # 3 f_r2 = f_r1 + f_r2: the label with the fewest orders wins (see Spectrum.peaks).
    f_r1, z1, z2 = F_R, 20, 40
    f_r2 = f_r1 * z1 / z2
    f_m = z1 * f_r1
    t = np.arange(8 * SAMPLES_PER_REV) * DT  # 8 driver revolutions = 4 driven ones
    lines = [(f_r2, 1.0), (f_r1, 0.6), (f_m - f_r2, 0.4), (3 * f_r2, 0.2)]
    x = sum(a * np.sin(2 * np.pi * f * t) for f, a in lines)
    s = amplitude_spectrum(x, DT, f_r=f_r1, f_m=f_m, f_r2=f_r2)
    assert [(round(p.frequency, 6), p.label) for p in s.peaks(n=4)] == [
        (round(f_r2, 6), "f_r2"), (round(f_r1, 6), "f_r1"), (round(f_m - f_r2, 6), "f_m - f_r2"),
        (round(3 * f_r2, 6), "f_r1 + f_r2")]
    plain = amplitude_spectrum(x, DT, f_r=f_r1, f_m=f_m)
    assert plain.label(f_r2) == "" and plain.label(3 * f_r2) == ""
    assert s.to_xarray().attrs["f_r2"] == pytest.approx(f_r2, rel=1e-15)


def test_driven_frequency_only_for_unequal_pairs():
    p = geardyn.presets.zhou2015()
    assert driven_frequency(p) is None  # z1 = z2: one f_r names both gears
    q = p.replace(z2=40, rb2=0.2, m2=200.0, J2=4.0, Tlm=800.0, Tlr=600.0)
    assert driven_frequency(q) == pytest.approx(p.f_r / 2, rel=1e-15)
    sim = geardyn.simulate(q, revolutions=2, transient_revolutions=0)
    assert spectrum(sim, "y1").f_r2 == pytest.approx(p.f_r / 2, rel=1e-15)
