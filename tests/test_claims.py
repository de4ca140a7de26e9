"""The verdict checkers of the reproduction on small synthetic data: every checker
type flips its verdict when its data change the other way, missing data are an
error, and the likely reasons and the sensitivity sentence follow the data."""

import json

import numpy as np
import pytest
import xarray as xr

from geardyn.errors import GeardynError
from geardyn.reproduce.claims import CLAIMS, NOT, PARTLY, REPRODUCED, ClaimDataError, sensitivity_summary

BY_ID = {c.claim_id: c for c in CLAIMS}
Z1 = 20
ORDERS = np.arange(0, 3 * Z1 + 1, dtype=float)  # one bin per order of f_r


def sweep_ds(param, x, motion=None, lines=None, rms=None):
    """A sweep result as the checkers read it: motion codes, y1 amplitudes per order, y1 RMS."""
    x = np.asarray(x, float)
    amp = np.full((len(x), 1, len(ORDERS)), 1e-9)
    for order, a in (lines or {}).items():
        amp[:, 0, int(order)] = a
    ds = xr.Dataset(
        {"motion": (param, np.zeros(len(x), int) if motion is None else np.asarray(motion)),
         "amplitude": ((param, "coord", "frequency"), amp),
         "rms": ((param, "coord"), np.ones((len(x), 1)) if rms is None else np.asarray(rms, float)[:, None])},
        coords={param: x, "coord": ["y1"], "order": ("frequency", ORDERS)},
    )
    ds.attrs["spec_json"] = json.dumps({"params": [param]})
    ds.attrs["params_toml"] = f"# geardyn parameters\nz1 = {Z1}\n"
    return ds


ER = np.linspace(0, 5e-5, 11)
TR = np.linspace(0, 900, 10)


def verdict(cid, res):
    return BY_ID[cid].evaluate(res)


def test_dominant_checker_flips():
    # 5a: f_r largest and f_m second in e_r <= 0.7e-5
    good = {"fig5": sweep_ds("er", ER, lines={1: 2.0, Z1: 1.0})}
    bad = {"fig5": sweep_ds("er", ER, lines={1: 1.0, Z1: 2.0})}
    assert verdict("5a", good).verdict == REPRODUCED
    v = verdict("5a", bad)
    assert v.verdict == NOT and "the largest line is most often f_m (2 of 2 values)" in v.evidence
    v = verdict("5a", {"fig5": sweep_ds("er", ER, lines={1: 2.0, Z1: 1.0, 2: 1.5})})
    assert v.verdict == NOT and "f_r is the largest at 2 of 2 values, but the second line is most often 2f_r" in v.evidence
    # 9a: f_m largest, no second
    assert verdict("9a", {"fig9": sweep_ds("T_r", TR, lines={Z1: 2.0, 1: 1.0})}).verdict == REPRODUCED
    assert verdict("9a", {"fig9": sweep_ds("T_r", TR, lines={Z1: 1.0, 1: 2.0})}).verdict == NOT


def test_trend_checker_flips():
    up = {"fig5": sweep_ds("er", ER, lines={Z1: np.linspace(1, 3, 11)})}
    down = {"fig5": sweep_ds("er", ER, lines={Z1: np.linspace(3, 1, 11)})}
    assert verdict("5e", up).verdict == REPRODUCED
    v = verdict("5e", down)
    assert v.verdict == NOT and v.measured["spearman"] == pytest.approx(-1.0)
    assert "peaks at er = 0 " in v.evidence  # the reason names where the amplitude is largest
    # a flat amplitude has no trend (tied values are not ranked in index order)
    assert verdict("5e", {"fig5": sweep_ds("er", ER, lines={Z1: 2.0})}).measured["spearman"] == 0.0


def test_crossing_checker_flips():
    fm = np.full(10, 1.0)
    near = {"fig9": sweep_ds("T_r", TR, lines={Z1: fm, 1: np.where(TR >= 300, 2.0, 0.5)})}
    late = {"fig9": sweep_ds("T_r", TR, lines={Z1: fm, 1: np.where(TR >= 800, 2.0, 0.5)})}
    never = {"fig9": sweep_ds("T_r", TR, lines={Z1: fm, 1: np.full(10, 0.5)})}
    assert verdict("9d", near).verdict == REPRODUCED
    v = verdict("9d", late)
    assert v.verdict == PARTLY and "475 N m above" in v.evidence
    v = verdict("9d", never)
    assert v.verdict == NOT and "f_m stays above f_r at every value" in v.evidence


def analysis(label, period=None, peaks=("f_r", "f_m"), lam_T=None):
    return {"classification": {"label": label, "period": period, "distinct_points": period or 100, "contact": "no-impact",
                               "lyapunov_per_period": lam_T},
            "K": 0.9, "lyapunov_tangent": {"exponent_per_s": 1.0, "stderr_per_s": 0.1},
            "peaks": [{"label": lab, "amplitude": 1.0 / (i + 1)} for i, lab in enumerate(peaks)]}


def test_point_checker_flips():
    assert verdict("6a", {"fig6": analysis("chaotic", lam_T=3.0)}).verdict == REPRODUCED
    v = verdict("6a", {"fig6": analysis("period-2", period=2)})
    assert v.verdict == NOT and "repeat with period 2" in v.evidence
    v = verdict("6a", {"fig6": analysis("quasi-periodic", lam_T=0.001)})
    assert v.verdict == NOT and "is not above the chaos threshold" in v.evidence
    assert verdict("10a", {"fig10": analysis("period-3", period=3)}).verdict == REPRODUCED
    assert verdict("10a", {"fig10": analysis("chaotic", lam_T=3.0)}).verdict == NOT


def test_peaks_checker_flips():
    assert verdict("10b", {"fig10": analysis("period-1", 1, peaks=("f_r", "f_m", "2f_r"))}).verdict == REPRODUCED
    assert verdict("10b", {"fig10": analysis("period-1", 1, peaks=("f_r", "2f_r", "f_m"))}).verdict == PARTLY
    v = verdict("10b", {"fig10": analysis("period-1", 1, peaks=("f_m", "2f_r", "f_r"))})
    assert v.verdict == NOT and "f_r ranks 3, f_m is the largest" in v.evidence


def test_speed_checker_flips():
    def three(vals, what):
        if what == "rms":
            return {f: sweep_ds("er", ER, rms=np.full(11, v)) for f, v in zip(("fig7", "fig5", "fig8"), vals)}
        return {f: sweep_ds("er", ER, motion=(np.arange(11) < v) * 2) for f, v in zip(("fig7", "fig5", "fig8"), vals)}

    assert verdict("578a", three([1.0, 2.0, 3.0], "rms")).verdict == REPRODUCED
    assert verdict("578a", three([1.0, 3.0, 2.0], "rms")).verdict == PARTLY
    v = verdict("578a", three([3.0, 2.0, 1.0], "rms"))
    assert v.verdict == NOT and "RMS of y1 falls with speed: 3 m at 600 r/min, 2 m at 800 r/min and 1 m at 1000 r/min" in v.evidence
    assert verdict("578b", three([8, 5, 2], "chaos")).verdict == REPRODUCED
    assert verdict("578b", three([2, 5, 8], "chaos")).verdict == NOT


def test_speed_reason_says_what_the_values_do_with_their_speeds():
    def chaos(counts):
        return {f: sweep_ds("er", ER, motion=(np.arange(11) < k) * 2) for f, k in zip(("fig7", "fig5", "fig8"), counts)}

    # the opposite of the claimed narrowing: the reason gives the fractions at their speeds, rising
    v = verdict("578b", chaos([0, 6, 9]))
    assert v.verdict == NOT
    assert v.measured["likely_reason"] == ("the chaotic fraction rises with speed: 0 at 600 r/min, 0.545 at 800 r/min "
                                           "and 0.818 at 1000 r/min"), v.measured["likely_reason"]
    assert "fig7 (600 r/min): 0" in v.evidence
    # a change of direction is told step by step
    v = verdict("578b", chaos([2, 6, 4]))
    assert v.verdict == PARTLY
    assert ("0.182 at 600 r/min, 0.545 at 800 r/min and 0.364 at 1000 r/min: it rises from 600 r/min to 800 r/min "
            "and falls from 800 r/min to 1000 r/min") in v.evidence
    # the speed comes from the results where they carry it
    res = chaos([0, 6, 9])
    res["fig7"].attrs["speed_rpm"] = 650.0
    assert "0 at 650 r/min" in verdict("578b", res).evidence


def test_fig4_checker_flips():
    t = np.linspace(0, 1, 200)

    def fig4(a8, a2):
        return {"fig4": xr.Dataset({"delta_8dof": ("time", a8 * np.sin(40 * t)), "delta_2dof": ("time", a2 * np.sin(40 * t))})}

    assert verdict("4a", fig4(2.0, 1.0)).verdict == REPRODUCED
    v = verdict("4a", fig4(1.0, 2.0))
    assert v.verdict == NOT and "2.00x that of the 8-DOF model" in v.evidence


PROBE_MESH = {"param": "er", "value": 0.35e-5, "excitation": {"label": "period-1", "distinct_points": 1, "samples": 8},
              "mesh": {"label": "quasi-periodic", "distinct_points": 20, "samples": 60}}
PROBE_FLAT = {**PROBE_MESH, "mesh": {"label": "period-1", "distinct_points": 1, "samples": 60}}


def test_motion_reason_names_the_mesh_section_only_where_the_probe_supports_it():
    periodic = sweep_ds("er", ER, motion=np.zeros(11, int))
    v = verdict("5b", {"fig5": periodic, "fig5_mesh": PROBE_MESH})
    assert v.verdict == NOT and "once per mesh period (not per revolution) it shows 20 points" in v.evidence
    assert "no value of the sweep shows quasi-periodic motion; the range is mostly periodic" in v.evidence
    # a probe with one point at the mesh section does not support that reading
    v = verdict("5b", {"fig5": periodic, "fig5_mesh": PROBE_FLAT})
    assert v.verdict == NOT and "per mesh period (not" not in v.evidence
    # a chaos claim never gets the mesh-section explanation; it says where chaos is found
    motion = np.where(ER >= 1.5e-5, 2, 0)
    sens = {"er_values": list(ER), "rows": [{"onset_er": 1.5e-5}, {"onset_er": 2.5e-5}]}
    v = verdict("5d", {"fig5": sweep_ds("er", ER, motion=motion), "fig5_mesh": PROBE_MESH, "sensitivity": sens})
    assert v.verdict == REPRODUCED and "Likely reason" not in v.evidence
    v = verdict("5d", {"fig5": sweep_ds("er", ER, motion=np.where(ER <= 2e-5, 2, 0)), "sensitivity": sens})
    assert v.verdict == NOT and "mesh" not in v.evidence
    assert "chaotic motion is found at 5 of 11 values of the sweep: 0 to 2e-05 m" in v.evidence
    assert "onset of chaos in this sweep moves between 1.5e-05 and 2.5e-05 m" in v.evidence
    # a quasi-periodic claim reproduced: no reason
    assert "Likely reason" not in verdict("5b", {"fig5": sweep_ds("er", ER, motion=np.ones(11, int)),
                                                 "fig5_mesh": PROBE_MESH}).evidence


def test_sensitivity_reason_only_for_the_sweep_the_grid_was_computed_for():
    sens = {"study": "fig5", "speed_rpm": 800.0, "er_values": list(ER), "rows": [{"onset_er": 2e-5}, {"onset_er": 2.5e-5}]}
    none = np.zeros(11, int)  # no chaos anywhere: 5d, 7a and 8a are not reproduced
    res = {f: sweep_ds("er", ER, motion=none) for f in ("fig5", "fig7", "fig8")}
    res["sensitivity"] = sens
    assert "sensitivity study" in verdict("5d", res).evidence
    for cid in ("7a", "8a"):  # other speeds: the 800 r/min grid says nothing about their onset
        v = verdict(cid, res)
        assert v.verdict == NOT and "sensitivity" not in v.evidence, v.evidence
    # the grid's own metadata decides, not the claim id: a grid at 600 r/min explains 7a only
    res["sensitivity"] = {k: v for k, v in sens.items() if k != "study"} | {"speed_rpm": 600.0}
    assert "sensitivity study" in verdict("7a", res).evidence
    assert "sensitivity" not in verdict("5d", res).evidence
    # a grid stored without metadata is the Fig. 5 sweep's, as the reproduction computes it
    res["sensitivity"] = {"er_values": list(ER), "rows": sens["rows"]}
    assert "sensitivity study" in verdict("5d", res).evidence
    assert "sensitivity" not in verdict("7a", res).evidence


def test_where_the_motion_is_found_lists_contiguous_stretches():
    # 9e (periodic in [560, 780] N m): periodic at 0-100 and 800-900 N m, not in between
    motion = np.where((TR <= 100) | (TR >= 800), 0, 1)
    v = verdict("9e", {"fig9": sweep_ds("T_r", TR, motion=motion)})
    assert v.verdict == NOT
    assert "periodic motion is found at 4 of 10 values of the sweep: 0 to 100 N m and 800 to 900 N m" in v.evidence
    assert "for 0 to 900" not in v.evidence
    # three stretches, one of them a single value; the sweep order of the data does not matter
    motion = np.where((TR <= 100) | (TR == 500) | (TR >= 800), 0, 1)
    ds = sweep_ds("T_r", TR[::-1], motion=motion[::-1])
    v = verdict("9e", {"fig9": ds})
    assert "at 5 of 10 values of the sweep: 0 to 100 N m, 500 N m and 800 to 900 N m" in v.evidence
    # a single value
    v = verdict("9c", {"fig9": sweep_ds("T_r", TR, motion=np.where(TR == 600, 2, 0))})
    assert "chaotic motion is found only at 600 N m;" in v.evidence


def test_counts_of_one_read_as_english():
    # 5a with a single value in its range, f_m largest there
    v = verdict("5a", {"fig5": sweep_ds("er", [0.0, 1e-5, 2e-5], lines={1: 1.0, Z1: 2.0})})
    assert "f_r largest and f_m second at 0 of 1 value in [0, 7e-06] m (0 %)" in v.evidence
    assert "the largest line is f_m (at the single such value)" in v.evidence and "1 of 1" not in v.evidence
    v = verdict("5b", {"fig5": sweep_ds("er", [0.0, 1e-5, 2e-5], motion=[1, 0, 0]), "fig5_mesh": PROBE_FLAT})
    assert v.evidence.startswith("the single value in [0, 7e-06] m is quasi-periodic (100 %)"), v.evidence
    v = verdict("9c", {"fig9": sweep_ds("T_r", TR, motion=np.where(TR == 200, 2, 0))})
    assert v.evidence.startswith("1 of 4 values in [120, 560] N m is chaotic"), v.evidence
    v = verdict("5b", {"fig5": sweep_ds("er", ER, motion=np.zeros(11, int)), "fig5_mesh": PROBE_FLAT})
    assert "shows 1 distinct point of 60 (period-1)" in v.evidence
    v = verdict("6a", {"fig6": analysis("period-1", period=1)})
    assert "period-1 (1 distinct section point)" in v.evidence and "(1 distinct point)" in v.evidence
    v = verdict("10b", {"fig10": analysis("period-1", 1, peaks=("f_m",))})
    assert "f_r ranks below the only peak found" in v.evidence
    text = sensitivity_summary(sens([2e-5, 2.25e-5, None], ers=np.linspace(0, 5e-5, 21)))
    assert "1 grid step of 2.5e-06 m" in text and "1 grid steps" not in text
    assert "1 setting shows no chaos at all" in text


def test_likely_reasons_are_specific_to_each_claim():
    res = {"fig5": sweep_ds("er", ER, motion=np.full(11, 1), lines={1: 1.0, Z1: 2.0}), "fig5_mesh": PROBE_FLAT}
    reasons = {cid: verdict(cid, res).measured["likely_reason"] for cid in ("5a", "5c", "5d", "5e")}
    assert all(reasons.values()) and len(set(reasons.values())) == 4, reasons


def test_missing_study_or_attribute_is_an_error():
    with pytest.raises(ClaimDataError, match="claim 5d: no results for 'fig5'"):
        verdict("5d", {})
    with pytest.raises(ClaimDataError, match="claim 5b: no results for 'fig5_mesh'"):
        verdict("5b", {"fig5": sweep_ds("er", ER)})
    ds = sweep_ds("er", ER)
    del ds.attrs["spec_json"]
    with pytest.raises(ClaimDataError, match="claim 5d: missing data 'spec_json'"):
        verdict("5d", {"fig5": ds})
    with pytest.raises(ClaimDataError, match="claim 6a: missing data 'classification'"):
        verdict("6a", {"fig6": {"peaks": []}})
    assert issubclass(ClaimDataError, GeardynError)


def sens(onsets, ers=np.linspace(0, 5e-5, 21)):
    return {"er_values": list(ers), "rows": [{"onset_er": o, "eps": 1.5, "kd_ks": 1.5, "chaotic_fraction": 0.3}
                                               for o in onsets]}


def test_sensitivity_sentence_follows_the_grid_spread():
    below = sensitivity_summary(sens([1.5e-5, 2e-5, 2.5e-5]))
    assert "between 1.5e-05 m and 2.5e-05 m (a spread of 1e-05 m, 4 grid steps of 2.5e-06 m; 3 of 3" in below
    assert "Every setting puts the onset below the paper's value" in below and "does not hinge" in below
    across = sensitivity_summary(sens([2e-5, 4e-5]))
    assert "moves across the paper's value" in across and "hinges on" in across and "does not" not in across
    some = sensitivity_summary(sens([2e-5, None]))
    assert "1 setting shows no chaos at all" in some and "does not hinge" not in some
    assert sensitivity_summary(sens([None, None])).startswith("No setting of the grid becomes chaotic")
