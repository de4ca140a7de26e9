"""Response measures (geardyn.analysis.response) against independent solutions.

A linear pair (no backlash, constant stiffness, a harmonic static transmission error)
swept in speed: the dynamic factor and the RMS and peak-to-peak dynamic transmission
error equal the analytic steady state of its relative motion, at resonance too. A
perfect 3-planet stage shares its load equally; a pin position error raises the
load-sharing factor by what an independent static solve predicts."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import geardyn
from geardyn import _core
from geardyn.analysis import response
from geardyn.model import compiled
from geardyn.sweep.run import point_model, sweep_plan
from geardyn.sweep.spec import grid_points, make_spec

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
JA, JB, RA, RB = 0.01, 0.04, 0.05, 0.1  # kg m^2, m (examples/pair.toml)
KM, CM, ER, TA = 2e8, 300.0, 1e-6, 50.0  # N/m, N s/m, m, N m


def linear_pair(**mesh) -> geardyn.System:
    return geardyn.System.from_dict({
        "speed": {"body": "pinion", "rpm": 1000.0},
        "body": [{"name": "pinion", "kind": "gear", "J": JA, "base_radius": RA, "teeth": 20},
                 {"name": "wheel", "kind": "gear", "J": JB, "base_radius": RB, "teeth": 40}],
        "mesh": [{"gear_a": "pinion", "gear_b": "wheel", "km": KM, "cm": CM, "b": 0.0, "stiffness": "constant",
                  "er": ER, **mesh}],
        "torque": [{"body": "pinion", "mean": TA}, {"body": "wheel", "mean": -TA * RB / RA}]})


def analytic(rpm: np.ndarray) -> dict[str, np.ndarray]:
    """The steady state of the pair's relative motion along the line of action.

    With q = r_a th_a - r_b th_b and the mesh deflection delta = q - e(t), the mesh force
    F = k delta + c delta' acts on both gears: J_a th_a'' = T_a - r_a F, J_b th_b'' = T_b + r_b F.
    So m_e q'' + F = T_a / r_a = F_s (the static force; T_b = -T_a r_b / r_a) with
    1 / m_e = r_a^2 / J_a + r_b^2 / J_b, that is

        m_e delta'' + c delta' + k delta = F_s - m_e e''(t),   e = e_r sin(w t + phi),

    forced by m_e w^2 e_r sin(w t + phi): delta = F_s / k + A sin(w t + phi - psi),
    A = m_e w^2 e_r / |k - m_e w^2 + i c w|, and the force's fluctuation is A |k + i c w|.
    K_v = 1 + A |k + i c w| / F_s, RMS(delta) = A / sqrt(2), peak-to-peak 2 A."""
    me = 1.0 / (RA**2 / JA + RB**2 / JB)
    w = 2 * np.pi * 20 * np.asarray(rpm) / 60.0  # mesh frequency, rad/s
    a = me * w**2 * ER / np.abs(KM - me * w**2 + 1j * CM * w)
    fs = TA / RA
    return {"dynamic_factor": 1.0 + a * np.abs(KM + 1j * CM * w) / fs, "dte_rms": a / np.sqrt(2.0), "dte_pp": 2 * a,
            "mesh_force_max": fs + a * np.abs(KM + 1j * CM * w)}


def test_a_linear_pair_swept_in_speed_has_the_analytic_dynamic_factor_and_dte_at_resonance_too():
    me = 1.0 / (RA**2 / JA + RB**2 / JB)
    resonance = math.sqrt(KM / me) * 60.0 / (2 * np.pi * 20)  # r/min: the mesh frequency at the natural one
    rpm = np.array([1000.0, 3000.0, 0.98 * resonance, resonance, 1.03 * resonance, 8000.0])
    # the free motion decays at c / (2 m_e) = 75 1/s: 40 revolutions (0.3 s and more) leave e^-22 of it
    # transient_rtol=None: a transient at the loose default tolerance leaves a free motion of 1e-6 of the
    # response that has not decayed when sampling starts
    ds = geardyn.sweep(linear_pair(), "speed_rpm", rpm, transient_revolutions=40, samples=10, workers=2,
                       progress=False, transient_rtol=None)
    assert ds.sizes["mesh"] == 1 and str(ds["mesh"].values[0]) == "mesh_0"
    want = analytic(rpm)
    assert want["dynamic_factor"][3] > 10  # at resonance: K_v = 14.3
    # measured: dynamic_factor 3.7e-9, dte_rms 1.3e-8, dte_pp 2.5e-8, mesh_force_max 3.7e-9 (rtol 1e-9);
    # the largest sample alone (64 a mesh period) would miss the peak by up to 1.2e-3 of the amplitude
    for key, tol in (("dynamic_factor", 2e-8), ("dte_rms", 5e-8), ("dte_pp", 1e-7), ("mesh_force_max", 2e-8)):
        got = ds[key].sel(mesh="mesh_0").values
        err = np.max(np.abs(got / want[key] - 1))
        assert err < tol, (key, err, got, want[key])
    np.testing.assert_allclose(ds["static_mesh_force"].values, TA / RA, rtol=1e-12)
    assert np.all(ds["contact_loss_fraction"].values == 0)
    for k in response.MEASURES:
        assert ds[k].attrs["units"] and ds[k].attrs["long_name"]
    assert ds["dynamic_factor"].dims == ("speed_rpm", "mesh") and ds["bearing"].size == 0



def _stage_sweep(s: geardyn.System):
    # the run starts at the static equilibrium and stays there but for the integration error (rtol 1e-12)
    return geardyn.sweep(s, "speed_rpm", [300.0], transient_revolutions=2, samples=5, workers=1, progress=False,
                         rtol=1e-12, transient_rtol=None)


def test_a_perfect_three_planet_stage_shares_equally_and_a_pin_error_raises_k_gamma_as_a_static_solve_predicts():
    from test_planetary_assembly import _gradients
    from test_planetary_dynamics import KB, KM, ZR, ZS
    from test_planetary_dynamics import system as carrier_driven

    tq = 200.0
    s0 = carrier_driven(tq)
    ds0 = _stage_sweep(s0)
    assert list(ds0["stage"].values) == ["st.sun_planet", "st.ring_planet"]
    assert list(ds0["mesh"].values[:2]) == ["st.sun_planet_0", "st.ring_planet_0"]
    # the static mesh forces share to round-off: measured K_gamma - 1 = -2.0e-15 and -2.4e-15
    f0 = response.static_mesh_forces(s0)
    for idx in ([0, 2, 4], [1, 3, 5]):
        assert abs(np.max(f0[idx]) / np.mean(f0[idx]) - 1.0) < 1e-14
    # and the run's mean forces to its integration error: measured 3.7e-14 and 4.7e-15 (1.3e-13 at rtol 1e-9)
    k0 = ds0["load_sharing"].values[0]
    assert np.all(np.abs(k0 - 1.0) < 2e-13), k0 - 1.0
    eps = 20e-6  # m, planet 1's pin moved forwards along e_t
    s = s0.replace({"planetary.0.pin_error_tangential": [0.0, eps, 0.0]})
    ds = _stage_sweep(s)
    # independent (as tests/test_planetary_assembly.py): the pin error as a shift of the planet bearing's rest
    # position, K u = F - k_t eps G_bt with the carrier's rotation pinned; mesh forces -k_m G u
    lin = compiled(s).linearization()
    k, labels = np.asarray(lin["K"]), list(lin["labels"])
    f = np.zeros(len(labels))
    f[labels.index("input.th")] = tq
    f[labels.index("output.th")] = -tq * ZS / (ZS + ZR)
    f -= KB * eps * _gradients(labels, math.radians(120.0), 1)["bt"]
    keep = [i for i in range(len(labels)) if labels[i] != "st_carrier.th"]
    u = np.zeros(len(labels))
    u[keep] = np.linalg.solve(k[np.ix_(keep, keep)], f[keep])
    for kind, name in (("sp", "st.sun_planet"), ("rp", "st.ring_planet")):
        rows = [_gradients(labels, math.radians(120.0 * n), n)[kind] for n in range(3)]
        want = -KM * np.array([r @ u for r in rows])
        want = want * np.sign(want.mean())
        kg = ds["load_sharing"].sel(stage=name).values[0]
        # measured: 6.7e-16 (sun-planet, K_gamma 1.379) and 4.4e-16 (ring-planet): the run holds the static state
        assert kg == pytest.approx(np.max(want) / np.mean(want), rel=1e-12), (name, kg)
        assert kg > 1.3 if kind == "sp" else kg > 1.0
    # the static mesh forces the dynamic factors divide by are those of the same solve
    sp = np.abs(ds["static_mesh_force"].values[0][[0, 2, 4]])
    want = np.abs(-KM * np.array([_gradients(labels, math.radians(120.0 * n), n)["sp"] @ u for n in range(3)]))
    np.testing.assert_allclose(sp, want, rtol=1e-12)  # measured 4.1e-16
    # a steady state that is the static one: every dynamic factor is 1 (measured 1 - 2.2e-16 ... 1 + 6.7e-16)
    np.testing.assert_allclose(ds["dynamic_factor"].values, 1.0, rtol=1e-9)


def test_measures_of_a_periodic_series_refine_peaks_between_samples_and_not_across_a_jump():
    # a sinusoid sampled 64 times a period: the largest sample misses the peak by up to 1.2e-3,
    # the quartic through five samples by 4.4e-9 (measured over 37 phases)
    worst = 0.0
    for ph in np.linspace(0.0, 1.0, 37):
        t = np.arange(64 * 3) / 64
        v = np.sin(2 * np.pi * (t + ph / 64))
        assert np.max(v) < 1.0 or ph in (0.0, 1.0) or abs(np.max(v) - 1) < 1e-15
        worst = max(worst, abs(response._refined_max(v, None, False) - 1.0))
    assert worst < 2e-8, worst
    # a step (a stiffness switch) within the stencil: the largest sample, never an overshoot
    k = np.arange(40)
    v = np.where(k < 20, 1.0 + 0.01 * np.sin(k / 12), 0.2)  # rising up to the jump after sample 19
    smooth = response._smooth(40, 0.0, 1.0, np.array([19.5]), None, False)
    assert not smooth[18:22].any() and smooth[:17].all() and smooth[23:].all()
    assert response._refined_max(v, smooth, False) == v[19]
    # unmarked, the quartic across the jump disagrees with the parabola and is refused
    assert response._refined_max(v, None, False) == v[19]


def test_a_store_holds_the_measures_and_a_store_of_format_4_reads_them_as_nan(tmp_path):
    import json
    import shutil

    from geardyn.sweep.store import STORE_FORMAT, open_sweep

    store = tmp_path / "s.zarr"
    s = geardyn.load_system(str(EXAMPLES / "gearbox_two_stage.toml"))
    ds = geardyn.sweep(s, "speed_rpm", [2000.0, 3000.0], transient_revolutions=20, samples=5, workers=2,
                       store=store, progress=False)
    assert STORE_FORMAT == 5 and geardyn.verify(store).ok
    back = open_sweep(store)
    for k in response.MEASURES:
        assert np.array_equal(back[k].values, ds[k].values, equal_nan=True), k
        assert back[k].attrs["units"] == ds[k].attrs["units"] and back[k].attrs["long_name"]
    assert list(back["mesh"].values) == ["mesh_0", "mesh_1"] and list(back["bearing"].values) == ["pinion1", "wheel1"]
    assert list(back["mesh_bodies"].values) == ["pinion1-wheel1", "pinion2-wheel2"]
    assert back["dynamic_factor"].dims == ("speed_rpm", "mesh") and back["bearing_force_max"].dims == ("speed_rpm", "bearing")
    assert back["load_sharing"].dims == ("speed_rpm", "stage") and back.sizes["stage"] == 0
    assert back["dynamic_factor"].attrs["units"] == "1" and back["dte_rms"].attrs["units"] == "m"
    assert back["bearing_force_rms"].attrs["units"] == "N"
    # the first stage's static force is the motor torque over the pinion's base radius
    np.testing.assert_allclose(back["static_mesh_force"].values[:, 0], 30.0 / 0.02678123969239839, rtol=1e-12)
    assert np.all(back["dynamic_factor"].values > 1.0)
    # format 4 (before the measures): intact, read with NaN for them; a resume rebuilds it in format 5
    meta = json.loads((store / "zarr.json").read_text())
    meta["attributes"]["store_format"] = 4
    meta.pop("consolidated_metadata", None)
    (store / "zarr.json").write_text(json.dumps(meta))
    for k in response.MEASURES:
        shutil.rmtree(store / k)
    assert geardyn.verify(store).ok
    old = open_sweep(store)
    assert np.isnan(old["dynamic_factor"].values).all() and np.array_equal(old["poincare"].values, ds["poincare"].values)
    geardyn.sweep(s, "speed_rpm", [2000.0, 3000.0], transient_revolutions=20, samples=5, workers=2, store=store,
                  resume=True, progress=False)
    assert json.loads((store / "zarr.json").read_text())["attributes"]["store_format"] == 5 and geardyn.verify(store).ok


def test_a_continued_branch_of_the_linear_pair_has_the_analytic_measures(tmp_path):
    from geardyn.analysis.periodic.store import open_continuation, save_continuation

    # towards the resonance (4775 r/min; the arclength steps shrink as the response grows)
    # (Newton's corrector: its steps reach 4453 r/min in 40 points; Broyden's shorter steps reach 4217)
    br = geardyn.continuation(linear_pair(), "speed_rpm", 3000.0, 6000.0, ds=0.05, ds_max=0.1, max_points=40,
                              newton="full")
    rpm = br["param"].values
    want = analytic(rpm)
    assert br["dynamic_factor"].values.max() > 1.8  # measured 1.91 at 4453 r/min
    # measured: dynamic_factor 7.8e-11, dte_rms 1.1e-10, dte_pp 2.4e-10 (one period, 128 samples, rtol 1e-10)
    for key, tol in (("dynamic_factor", 1e-9), ("dte_rms", 1e-9), ("dte_pp", 2e-9)):
        err = np.max(np.abs(br[key].sel(mesh="mesh_0").values / want[key] - 1))
        assert err < tol, (key, err)
    assert br["dynamic_factor"].dims == ("point", "mesh") and br["dynamic_factor"].attrs["units"] == "1"
    back = open_continuation(save_continuation(br, tmp_path / "b.zarr"))
    assert np.array_equal(back["dte_pp"].values, br["dte_pp"].values) and list(back["mesh"].values) == ["mesh_0"]


def test_response_curves_from_the_command_line_overlay_a_follow_sweep_and_a_branch(tmp_path, capsys):
    from geardyn.cli import main
    from geardyn.analysis.periodic.store import save_continuation
    from geardyn.plot.response import crossings

    s = linear_pair()
    sweep_store, branch_store = tmp_path / "s.zarr", tmp_path / "b.zarr"
    geardyn.sweep(s, "speed_rpm", [4000.0, 4500.0, 5000.0], transient_revolutions=40, samples=5, follow=True,
                  workers=1, store=sweep_store, progress=False)
    save_continuation(geardyn.continuation(s, "speed_rpm", 4000.0, 5000.0, max_points=10), branch_store)
    fig = tmp_path / "kv.png"
    assert main(["plot", str(sweep_store), "--kind", "response", "--measure", "dynamic_factor", "--select", "mesh_0",
                 "--sweep", str(branch_store), "--out", str(fig)]) == 0
    assert fig.stat().st_size > 10_000
    assert main(["plot", str(branch_store), "--measure", "dte_rms", "--out", str(tmp_path / "dte.png")]) == 0
    # the natural frequency marked where the mesh order (20 x the pinion speed) meets it: 1591.5 Hz at 4774.6 r/min
    (rpm, f, order), = crossings(s, 4000.0, 5000.0)
    me = 1.0 / (RA**2 / JA + RB**2 / JB)
    assert order == 20 and f == pytest.approx(math.sqrt(KM / me) / (2 * np.pi), rel=1e-9)
    assert rpm == pytest.approx(60 * f / 20, rel=1e-12)
    capsys.readouterr()
    assert main(["plot", str(sweep_store), "--kind", "response", "--select", "mesh_9", "--out",
                 str(tmp_path / "x.png")]) == 2
    err = capsys.readouterr().err
    assert "invalid --select mesh_9: the store's meshes are mesh_0" in err and "Traceback" not in err
    assert main(["plot", str(sweep_store), "--kind", "response", "--measure", "load_sharing", "--out",
                 str(tmp_path / "y.png")]) == 2
    assert "has no stage" in capsys.readouterr().err


def test_each_point_of_a_sweep_is_measured_with_its_own_elements():
    """A swept backlash or bearing stiffness moves the elements the measures read (the contact
    threshold, the bearing's k): every point of one chunk is measured with its own, as when it
    is swept alone (before, the chunk's first point's stood for all of them)."""
    p = geardyn.presets.zhou2015().replace(er=3e-5)
    kw = dict(transient_revolutions=20, samples=8, workers=1, progress=False)
    for param, values in (("b", [5e-6, 1e-5, 2e-5]), ("kx1", [2e8, 6e8, 1.2e9])):
        ds = geardyn.sweep(p, param, values, chunk_size=3, **kw)
        for i, v in enumerate(values):
            alone = geardyn.sweep(p, param, [v], **kw)
            for key in ("contact_loss_fraction", "bearing_force_rms", "bearing_force_max", "dynamic_factor"):
                np.testing.assert_array_equal(ds[key].values[i], alone[key].values[0], f"{param} = {v}: {key}")
        # and the values do move with the swept element (the test is not idle)
        key = "contact_loss_fraction" if param == "b" else "bearing_force_rms"
        assert len({float(np.ravel(ds[key].values[i])[0]) for i in range(3)}) == 3, ds[key].values


def test_a_sweep_without_measures_is_the_same_sweep_without_them_and_its_store_says_so(tmp_path, capsys):
    import json

    from geardyn.cli import main
    from geardyn.sweep.store import open_sweep

    s = geardyn.load_system(str(EXAMPLES / "gearbox_two_stage.toml"))
    kw = dict(transient_revolutions=20, samples=5, workers=2, progress=False, finish="fast")
    full = geardyn.sweep(s, "speed_rpm", [2000.0, 3000.0], **kw)
    store = tmp_path / "n.zarr"
    bare = geardyn.sweep(s, "speed_rpm", [2000.0, 3000.0], store=store, measures=False, **kw)
    assert set(full.data_vars) - set(bare.data_vars) == set(response.MEASURES)
    # the same integration bit for bit; only the dense output's extra stages are counted less often
    # (fewer series samples: steps without one need none)
    for k in bare.data_vars:
        if k != "rhs_evals":
            assert np.array_equal(full[k].values, bare[k].values, equal_nan=full[k].dtype.kind in "fc"), k
    assert np.all(bare["rhs_evals"].values <= full["rhs_evals"].values)
    assert geardyn.verify(store).ok and json.loads(json.loads((store / "zarr.json").read_text())["attributes"]
                                                   ["spec_json"])["measures"] is False
    back = open_sweep(store)
    assert not set(response.MEASURES) & set(back.data_vars)
    assert np.array_equal(back["poincare"].values, full["poincare"].values)
    # resuming with the measures is another sweep: refused, naming the setting and its option
    with pytest.raises(geardyn.ParameterError, match=r"made with --no-measures \(measures=False\): resume it with that"):
        geardyn.sweep(s, "speed_rpm", [2000.0, 3000.0], store=store, resume=True, **kw)
    capsys.readouterr()
    assert main(["plot", str(store), "--kind", "response", "--out", str(tmp_path / "kv.png")]) == 2
    err = capsys.readouterr().err
    assert "the store holds no 'dynamic_factor' (made with --no-measures: run the sweep again without it)" in err
    assert "Traceback" not in err
    # the command line's option, and a bad value named
    out = tmp_path / "c.zarr"
    assert main(["sweep", "--system", str(EXAMPLES / "gearbox_two_stage.toml"), "--param", "speed_rpm", "--range",
                 "2000", "--transient", "20", "--samples", "5", "--out", str(out), "--no-measures", "--quiet"]) == 0
    assert "dynamic_factor" not in open_sweep(out).data_vars
    with pytest.raises(geardyn.ParameterError, match=r"'measures' \(--no-measures\) = 'no'"):
        geardyn.sweep(s, "speed_rpm", [2000.0], measures="no", **kw)


def test_the_attractor_extent_the_classification_reads_is_the_same_with_and_without_the_measures():
    # the core reads the state ranges at the series' own rate, so the 4x finer samples of the
    # measures leave them (and the classification's tolerance) bit for bit as without them;
    # read at every fine sample they differed by up to 8.5 % on these points
    p = geardyn.presets.zhou2015()
    ranges = {}
    for measures in (True, False):
        spec = make_spec(p, "er", [1e-5, 2.5e-5, 4.5e-5], transient_revolutions=3, samples=60, measures=measures)
        plan = sweep_plan(p, spec)
        args, kw = plan.core_args(spec)
        assert plan.fine == (4 if measures else 1)
        raw = _core.sweep_points([compiled(point_model(p, spec, pt)) for pt in grid_points(spec)], *args, **kw, threads=2)
        ranges[measures] = np.array([r["state_range"] for r in raw])
        if measures:
            kw1 = dict(kw, range_every=1)
            every = _core.sweep_points([compiled(point_model(p, spec, pt)) for pt in grid_points(spec)], *args, **kw1,
                                       threads=2)
            wider = np.array([r["state_range"] for r in every])
    assert np.array_equal(ranges[True], ranges[False])
    assert np.all(wider >= ranges[True]) and np.max(wider / np.where(ranges[True] > 0, ranges[True], 1.0)) > 1.01
