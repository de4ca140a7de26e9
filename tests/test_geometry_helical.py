"""Helical pairs: the transverse geometry against a second route (a spur pair of the transverse
quantities) and closed forms, beta = 0 as the spur pair bit for bit, the sliced stiffness
(convergence in the slices, eps_beta = 1, the mean against ISO), the loaded TE, the keys, the
command line and a system file (docs/geometry.md, "Helical pairs")."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

import geardyn
from geardyn import ParameterError, System
from geardyn.cli import main
from geardyn.geometry import GearPair, TipRelief, iso6336, mesh_stiffness, pair_stiffness
from geardyn.geometry.helical import (_contacts, exact_mean, face_nodes, helical_transmission_error,
                                      normal_pair_stiffness, sliced_stiffness, transverse_pair_stiffness)
from geardyn.geometry.keys import parse, stiffness_table
from geardyn.geometry.potential_energy import fillet_root_half_angle, hertz_compliance
from geardyn.geometry.stage import stage_pair
from geardyn.geometry.transmission_error import loaded_transmission_error, relief_gap

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
RAD = math.pi / 180
HELICAL = GearPair(module=3e-3, teeth=(20, 40), face_width=0.03, helix_angle_deg=15.0)


@pytest.mark.parametrize("args", [dict(module=3e-3, teeth=(20, 20)),
                                  dict(module=3e-3, teeth=(12, 24), profile_shift=(0.6, 0.36), centre_distance=56.5e-3),
                                  dict(module=2e-3, teeth=(25, 60), profile_shift=(0.2, -0.1),
                                       thickness_allowance=(-2e-5, -3e-5))])
def test_zero_helix_is_the_spur_pair_bit_for_bit(args):
    spur, zero = GearPair(**args), GearPair(**args, helix_angle_deg=0.0, hand="left")
    assert zero.summary() == {**spur.summary(), "hand": None}
    a, b = mesh_stiffness(spur), mesh_stiffness(zero)
    assert np.array_equal(a.stiffness, b.stiffness) and a.mean == b.mean
    assert np.array_equal(loaded_transmission_error(spur, 50.0).te, loaded_transmission_error(zero, 50.0).te)
    assert iso6336(spur) == iso6336(zero)
    s = np.linspace(*spur.path_of_contact, 7)
    assert np.array_equal(transverse_pair_stiffness(spur, s), pair_stiffness(spur, s))
    # one slice of a spur pair: the pairs in contact at each uniform position, summed
    one = sliced_stiffness(spur, n_slices=1, n_samples=64)
    a0, pb, eps = spur.path_of_contact[0], spur.base_pitch, spur.contact_ratio
    u = np.mod(one.position, 1.0)
    want = pair_stiffness(spur, a0 + u * pb) + np.where(u + 1 <= eps, pair_stiffness(spur, np.minimum(
        a0 + (u + 1) * pb, spur.path_of_contact[1])), 0.0)
    assert np.array_equal(one.stiffness, want)
    assert exact_mean(spur) == pytest.approx(a.mean, rel=1e-13)  # two quadratures: measured 7e-16


def test_transverse_geometry_is_the_spur_pair_of_the_transverse_quantities():
    # ISO 21771: the transverse section of a helical pair is a spur pair of module m_t, pressure angle
    # alpha_t, shifts x m_n = (x cos(beta)) m_t and rack heights h* m_n = (h* cos(beta)) m_t
    for beta, x, a_w in ((15.0, (0.2, -0.1), None), (30.0, (0.0, 0.4), None), (22.5, (0.3, 0.1), 0.1)):
        p = GearPair(module=3e-3, teeth=(19, 41), face_width=0.03, helix_angle_deg=beta, profile_shift=x,
                     centre_distance=a_w, thickness_allowance=(-3e-5, -1e-5))
        cb = math.cos(beta * RAD)
        at = math.atan(math.tan(20 * RAD) / cb)
        q = GearPair(module=3e-3 / cb, teeth=(19, 41), face_width=0.03, pressure_angle_deg=at / RAD,
                     profile_shift=(x[0] * cb, x[1] * cb), addendum=cb, dedendum=1.25 * cb, centre_distance=a_w,
                     thickness_allowance=(-3e-5 / cb, -1e-5 / cb))
        for name in ("pitch_radius", "base_radius", "tip_radius", "root_radius", "form_radius"):
            assert getattr(p, name) == pytest.approx(getattr(q, name), rel=1e-13), name
        for name in ("working_pressure_angle", "working_centre_distance", "contact_ratio", "base_pitch"):
            assert getattr(p, name) == pytest.approx(getattr(q, name), rel=1e-12), name
        assert p.backlash == pytest.approx(q.backlash, rel=1e-9, abs=1e-15)
        assert p.thickness_at(0, p.tip_radius[0]) == pytest.approx(q.thickness_at(0, q.tip_radius[0]), rel=1e-12)
        # closed forms
        assert p.transverse_module == pytest.approx(3e-3 / cb, rel=1e-15)
        assert math.sin(p.base_helix_angle) == pytest.approx(math.sin(beta * RAD) * math.cos(20 * RAD), rel=1e-15)
        assert math.tan(p.base_helix_angle) == pytest.approx(math.tan(beta * RAD) * math.cos(at), rel=1e-14)
        assert p.overlap_ratio == pytest.approx(0.03 * math.sin(beta * RAD) / (math.pi * 3e-3), rel=1e-15)
        assert p.total_contact_ratio == p.contact_ratio + p.overlap_ratio
        # the contact line spans b tan(beta_b) = eps_beta p_bt across the face
        assert 0.03 * math.tan(p.base_helix_angle) == pytest.approx(p.overlap_ratio * p.base_pitch, rel=1e-13)


def test_a_published_helical_pair_geometry():
    # ISO/TR 6336-30:2017 Example 1 (m_n = 8 mm, z = 17/103, beta = 15.8 deg, x1 = 0.145, a_w = 500 mm),
    # the virtual numbers of teeth as published (Annex A, transcribed in the open-source Drivetrain
    # project, MATISO_6336.example_01): z_n1 = 18.905, z_n2 = 114.543
    p = GearPair(module=8e-3, teeth=(17, 103), face_width=0.1, profile_shift=(0.145, 0.0), helix_angle_deg=15.8,
                 centre_distance=0.5, dedendum=1.4, root_radius_coefficient=0.39, tip_shortening=False)
    zn = iso6336(p).virtual_teeth
    assert zn[0] == pytest.approx(18.905, abs=5e-4) and zn[1] == pytest.approx(114.543, abs=5e-4)
    assert p.transverse_module * 1e3 == pytest.approx(8 / math.cos(15.8 * RAD), rel=1e-15)


def test_sliced_stiffness_converges_with_the_number_of_slices():
    # the slices' entry and exit steps are N-th parts of a pair's stiffness: N equal slices converge as
    # 1/N, to the limit that Gauss-Legendre across the face computes between the contact-line breaks
    exact = sliced_stiffness(HELICAL)
    assert exact.slices is None
    curves = {n: sliced_stiffness(HELICAL, n_slices=n) for n in (10, 20, 40, 80, 160, 320)}
    diffs = [np.max(np.abs(curves[2 * n].stiffness - curves[n].stiffness)) / exact.mean for n in (10, 20, 40, 80)]
    # successive differences, measured 0.0502, 0.0249, 0.0125, 0.0062: ratios 2.02, 2.00, 2.00
    rates = [d0 / d1 for d0, d1 in zip(diffs, diffs[1:])]
    assert all(1.9 < r < 2.1 for r in rates), (diffs, rates)
    n = np.array(list(curves))
    sup = np.array([np.max(np.abs(c.stiffness - exact.stiffness)) for c in curves.values()]) / exact.mean
    l1 = np.array([np.mean(np.abs(c.stiffness - exact.stiffness)) for c in curves.values()]) / exact.mean
    # against the limit: N x max error 0.32 to 0.47 (measured), fitted orders -0.95 (max) and -1.05 (mean)
    assert np.all(n * sup < 0.55), n * sup
    assert -1.15 < np.polyfit(np.log(n), np.log(sup), 1)[0] < -0.85
    assert -1.15 < np.polyfit(np.log(n), np.log(l1), 1)[0] < -0.85
    # the limit's own quadrature: 12 Gauss nodes per piece against 24 (measured 4e-16 of the mean)
    sig, wt = face_nodes(HELICAL, exact.position, None, 24)
    s, on = _contacts(HELICAL, exact.position, sig)
    k24 = np.sum(np.where(on, transverse_pair_stiffness(HELICAL, s.ravel()).reshape(s.shape), 0) * wt[:, :, None],
                 axis=(1, 2))
    assert np.max(np.abs(k24 - exact.stiffness)) < 1e-13 * exact.mean
    # the mean does not depend on the slicing (each slice has the same mean): the sampled curves'
    # trapezoidal means approach the exact one (measured 4e-6 for the limit, up to 2.0e-4 with N slices)
    assert np.trapezoid(exact.stiffness, exact.position) == pytest.approx(exact.mean, rel=2e-5)
    for c in curves.values():
        assert c.mean == exact.mean
        assert np.trapezoid(c.stiffness, c.position) == pytest.approx(c.mean, rel=3e-4)


def test_sliced_mean_against_iso_and_the_spur_band():
    # docs/geometry.md: the potential-energy mean is within 25 % of ISO's c_gamma_alpha for spur pairs.
    # The helical pairs' sliced transverse mean k_t = k_n cos^2(beta_b) against ISO's helical
    # c_gamma_alpha (z_n, cos(beta)): in the band, and as flat in beta as ISO's own helix terms (an
    # independent, measurement-based scaling): measured 1.0844 at 0 deg, 1.0850 at 10, 1.0859 at 20,
    # 1.0847 at 30 deg for z = 20/40; 1.0459 to 1.0485 for 25/60; 1.0648 to 1.0689 for 40/40
    for z in ((20, 40), (25, 60), (40, 40)):
        ratios = []
        for beta in (0.0, 10.0, 20.0, 30.0):
            p = GearPair(module=3e-3, teeth=z, face_width=0.03, helix_angle_deg=beta)
            mean = sliced_stiffness(p).mean if beta else mesh_stiffness(p).mean
            ratios.append(mean / iso6336(p).c_gamma_alpha_n_per_m)
        assert all(0.75 < r < 1.25 for r in ratios), (z, ratios)
        assert max(ratios) / min(ratios) < 1.01, (z, ratios)


def test_an_integer_overlap_ratio_gives_a_nearly_constant_stiffness():
    # eps_beta = 1: the slices cover one base pitch evenly, so the sum of their pair stiffnesses is the
    # same at every position up to the slicing's steps (continuum limit: exactly constant)
    m, beta = 3e-3, 15.0
    p = GearPair(module=m, teeth=(20, 40), face_width=math.pi * m / math.sin(beta * RAD), helix_angle_deg=beta)
    assert p.overlap_ratio == pytest.approx(1.0, rel=1e-14)
    assert sliced_stiffness(p).fluctuation < 1e-13  # the limit: measured 6.8e-16
    fl = {n: sliced_stiffness(p, n_slices=n).fluctuation for n in (10, 20, 40, 80)}
    # N equal slices: measured 0.0503, 0.0249, 0.0125, 0.0062, N x fluctuation = 0.50
    for n, f in fl.items():
        assert 0.45 < n * f < 0.55, fl
    # against eps_beta = 0.55 and 0.82 (same pair, narrower faces), 40 slices: 0.42 and 0.13
    for b in (0.02, 0.03):
        q = GearPair(module=m, teeth=(20, 40), face_width=b, helix_angle_deg=beta)
        assert sliced_stiffness(q, n_slices=40).fluctuation > 8 * fl[40]
    # the fluctuation falls as eps_beta approaches 1
    f = [sliced_stiffness(GearPair(module=m, teeth=(20, 40), face_width=e * math.pi * m / math.sin(beta * RAD),
                                   helix_angle_deg=beta), n_slices=80).fluctuation for e in (0.4, 0.7, 0.9, 1.0)]
    assert f == sorted(f, reverse=True), f


def test_normal_and_transverse_stiffness():
    c = sliced_stiffness(HELICAL)
    cb = math.cos(HELICAL.base_helix_angle)
    assert np.allclose(c.normal_stiffness * cb ** 2, c.stiffness, rtol=1e-15, atol=0)
    # per pair: k_t = k_n cos^2(beta_b); k_n has the Hertzian compliance of the longer contact line
    # b / cos(beta_b), the tooth terms of the transverse section as the spur machinery's
    s = np.linspace(*HELICAL.path_of_contact, 5)
    k_n = normal_pair_stiffness(HELICAL, s)
    assert np.allclose(transverse_pair_stiffness(HELICAL, s), k_n * cb ** 2, rtol=1e-15, atol=0)
    c_h = hertz_compliance(HELICAL)
    assert np.allclose(1 / k_n - 1 / pair_stiffness(HELICAL, s), c_h * (cb - 1), rtol=1e-9, atol=0)


def test_loaded_te_of_a_helical_pair():
    torque = 100.0
    te = helical_transmission_error(HELICAL, torque)
    k = sliced_stiffness(HELICAL)
    force = torque / HELICAL.base_radius[0]
    assert np.array_equal(te.position, k.position)
    assert np.max(np.abs(te.te - force / k.stiffness)) < 1e-18  # no relief: F / k(t) (measured 3.4e-21 m)
    assert np.allclose(te.stiffness, k.stiffness, rtol=1e-13)
    # the helical pair's TE fluctuates less than the spur pair's of the same transverse section
    spur = GearPair(module=3e-3, teeth=(20, 40), face_width=0.03)
    assert te.peak_to_peak < 0.5 * loaded_transmission_error(spur, torque).peak_to_peak  # measured 0.67 vs 3.79 um
    # tip relief: never less TE, loads shared by the pairs with delta > gap (checked by the force balance)
    relief = TipRelief(amount=10e-6, length=1.5e-3, kind="linear")
    tr = helical_transmission_error(HELICAL, torque, relief=relief)
    assert np.all(tr.te >= te.te - 1e-18)
    sig, wt = face_nodes(HELICAL, tr.position, None)
    s, on = _contacts(HELICAL, tr.position, sig)
    kk = np.where(on, transverse_pair_stiffness(HELICAL, s.ravel()).reshape(s.shape) * wt[:, :, None], 0.0)
    gap = relief_gap(HELICAL, s, relief)
    carried = np.sum(kk * np.maximum(tr.te[:, None, None] - gap, 0.0), axis=(1, 2))
    assert np.allclose(carried, force, rtol=1e-12)
    # the spur functions refuse a helical pair by name; the geometry keys route it
    with pytest.raises(ParameterError, match="helical_transmission_error"):
        loaded_transmission_error(HELICAL, torque)
    with pytest.raises(ParameterError, match="sliced_stiffness"):
        mesh_stiffness(HELICAL)
    g = parse({"module": 3e-3, "teeth": [20, 40], "face_width": 0.03, "helix_angle_deg": 15.0})
    assert np.array_equal(g.transmission_error(torque).te, te.te)
    assert np.array_equal(g.stiffness().stiffness, k.stiffness)


def test_root_radius_and_iso53_profiles():
    g = parse({"module": 3e-3, "teeth": [20, 40], "face_width": 0.02, "profile": "D"})
    assert (g.pair.addendum, g.pair.dedendum, g.pair.rack_tip_round) == (1.0, 1.4, pytest.approx(0.39 * 3e-3))
    # the default round of profile A's rack is the largest that fits, 0.37995 m_n (ISO 53 rounds to 0.38)
    a = parse({"module": 3e-3, "teeth": [20, 40], "face_width": 0.02})
    assert a.pair.rack_tip_round / 3e-3 == pytest.approx(0.25 / (1 - math.sin(20 * RAD)), rel=1e-15)
    # a smaller round leaves a thinner root: a smaller half angle theta_f by the rack's geometry,
    # d theta_f / d rho = (1 / cos(alpha) - tan(alpha)) / r
    c = parse({"module": 3e-3, "teeth": [20, 40], "face_width": 0.02, "profile": "C"}).pair
    dtheta = fillet_root_half_angle(a.pair, 0) - fillet_root_half_angle(c, 0)
    drho = a.pair.rack_tip_round - c.rack_tip_round
    assert dtheta == pytest.approx(drho * (1 / math.cos(20 * RAD) - math.tan(20 * RAD)) / 0.03, rel=1e-12)
    assert mesh_stiffness(c).mean < mesh_stiffness(a.pair).mean
    with pytest.raises(ParameterError, match=r"'dedendum' = 1.25 with profile = 'D'.*allowed 1.4"):
        parse({"module": 3e-3, "teeth": [20, 40], "face_width": 0.02, "profile": "D", "dedendum": 1.25})
    parse({"module": 3e-3, "teeth": [20, 40], "face_width": 0.02, "profile": "D", "dedendum": 1.4})  # agrees
    with pytest.raises(ParameterError, match=r"'mesh\[0\].geometry.profile' = 'E'.*'A', 'B', 'C', 'D'"):
        parse({"module": 3e-3, "teeth": [20, 40], "face_width": 0.02, "profile": "E"}, where="mesh[0].geometry.")
    with pytest.raises(ParameterError, match=r"'root_radius' = 0.5: allowed .*\[0, 0.3838\].*0.37995 for h_a\* = 1"):
        parse({"module": 3e-3, "teeth": [20, 40], "face_width": 0.02, "root_radius": 0.5})


def test_bad_helical_keys_are_refused_by_name():
    base = {"module": 3e-3, "teeth": [20, 40], "face_width": 0.03}
    for change, message in [({"helix_angle_deg": 50.0}, r"'helix_angle_deg' = 50.0 \(deg\).*\[0, 45\]"),
                            ({"helix_angle_deg": 10.0, "hand": "up"}, r"'hand' = 'up'.*'right' or 'left'"),
                            ({"helix_angle_deg": 10.0, "crack": {"depth": 1e-3}}, r"'crack' with helix_angle_deg"),
                            ({"helix_angle_deg": 10.0, "internal": True, "teeth": [20, 60]},
                             r"'helix_angle_deg' = 10.0 with internal = true"),
                            ({"slices": 0}, r"'slices' = 0")]:
        with pytest.raises(ParameterError, match=message):
            parse({**base, **change})


def test_total_contact_ratio_decides_for_a_helical_pair():
    # eps_alpha < 1 is a spur pair that cannot mesh; with enough overlap a helical pair meshes
    args = dict(module=3e-3, teeth=(20, 40), profile_shift=(0.0, 0.0), addendum=0.5, dedendum=0.9)
    with pytest.raises(ParameterError, match="eps_alpha = 0.8848"):
        GearPair(**args, face_width=0.03)
    p = GearPair(**args, face_width=0.03, helix_angle_deg=20.0)
    assert p.contact_ratio < 1 < p.total_contact_ratio
    c = sliced_stiffness(p)
    assert np.all(c.stiffness > 0) and c.mean == pytest.approx(np.trapezoid(c.stiffness, c.position), rel=1e-3)
    with pytest.raises(ParameterError, match="eps_gamma"):
        GearPair(**args, face_width=0.003, helix_angle_deg=5.0)
    with pytest.raises(ParameterError, match="infinitely many slices is for a helical pair"):
        sliced_stiffness(GearPair(module=3e-3, teeth=(20, 40)))


def test_cli_mesh_on_the_helical_example(tmp_path, capsys):
    js = tmp_path / "m.json"
    assert main(["mesh", "--geometry", str(EXAMPLES / "helical_geometry.toml"), "--json", str(js)]) == 0
    out = capsys.readouterr().out
    assert "eps_beta = 0.8238" in out and "eps_gamma = 2.3848" in out and "beta_b = 14.0761 deg" in out
    v = json.loads(js.read_text())
    p = GearPair(module=3e-3, teeth=(20, 40), face_width=0.03, helix_angle_deg=15.0, root_radius_coefficient=0.38)
    assert v["eps_beta"] == pytest.approx(p.overlap_ratio, rel=1e-15)
    assert v["eps_gamma"] == pytest.approx(p.total_contact_ratio, rel=1e-15)
    assert v["geometry"]["transverse_module"] == pytest.approx(p.transverse_module, rel=1e-15)
    assert v["geometry"]["base_helix_angle_deg"] == pytest.approx(math.degrees(p.base_helix_angle), rel=1e-15)
    assert v["mean_stiffness"] == pytest.approx(sliced_stiffness(p).mean, rel=1e-15)
    assert v["iso6336_c_gamma_beta"] == pytest.approx(0.85 * v["iso6336_c_gamma_alpha"], rel=1e-15)
    assert v["helical"]["stiffness_line"] == "transverse"


def test_a_system_file_with_a_helical_mesh_geometry(tmp_path):
    d = geardyn.load_system(EXAMPLES / "pair_geometry.toml").to_dict()
    geo = {"module": 3e-3, "face_width": 0.03, "helix_angle_deg": 15.0}
    d["mesh"][0]["geometry"] = geo
    with pytest.raises(ParameterError, match=r"base_radius.*allowed 0.0290634502679"):
        System.from_dict(d)
    for body, z in zip(d["body"], (20, 40)):
        body["base_radius"] = GearPair(module=3e-3, teeth=(20, 40), face_width=0.03,
                                       helix_angle_deg=15.0).base_radius[0 if z == 20 else 1]
    s = System.from_dict(d)
    rec = s.core_dict()["meshes"][0]
    table, mean = stiffness_table(geo, (20, 40))
    p = GearPair(module=3e-3, teeth=(20, 40), face_width=0.03, helix_angle_deg=15.0)
    curve = sliced_stiffness(p, n_samples=8 * 16)
    assert rec["km"] == mean == curve.mean and rec["k_table"] == pytest.approx(list(curve.stiffness / curve.mean),
                                                                               rel=1e-15)
    # the command line runs the train on it
    path = tmp_path / "helical_pair.toml"
    path.write_text(s.to_toml())
    assert main(["analyze", "--system", str(path), "--out", str(tmp_path / "out"), "--samples", "10",
                 "--lyapunov-periods", "0", "--transient", "20", "--quiet"]) == 0
    assert (tmp_path / "out" / "analysis.json").exists()


def test_a_planetary_stage_refuses_a_helix():
    stage = {"sun_planet": {"geometry": {"module": 3e-3, "face_width": 0.02, "helix_angle_deg": 10.0}},
             "sun": {"teeth": 20}, "planet": {"teeth": 30}, "ring": {"teeth": 80}, "planets": 3}
    with pytest.raises(ParameterError, match=r"'planetary\[0\].sun_planet.geometry.helix_angle_deg' = 10.0: allowed 0"):
        stage_pair(stage, "sun_planet", where="planetary[0].sun_planet.geometry.")
    stage["sun_planet"]["geometry"]["helix_angle_deg"] = 0.0
    assert stage_pair(stage, "sun_planet")[1] == (20, 30)


def test_a_helical_mesh_names_the_transverse_base_radius_it_needs(tmp_path):
    """A [[mesh.geometry]] with a helix: the gears' base radius must be the transverse one,
    m_n z cos(alpha_t) / (2 cos(beta)); the message gives that formula (not the spur one) and
    its value (3 mm, 20 teeth, alpha_n 20 deg, beta 15 deg: 0.0290634502679... m)."""
    text = (Path(__file__).parent.parent / "examples" / "pair_geometry.toml").read_text()
    f = tmp_path / "helical_pair.toml"
    f.write_text(text.replace("\n[mesh.geometry]\n", "\n[mesh.geometry]\nhelix_angle_deg = 15.0\n", 1))
    at = math.atan(math.tan(math.radians(20.0)) / math.cos(math.radians(15.0)))
    rb = 0.003 * 20 * math.cos(at) / (2 * math.cos(math.radians(15.0)))
    with pytest.raises(ParameterError, match=r"cos\(alpha_t\) / \(2 cos\(beta\)\)") as err:
        geardyn.load_system(f)
    got = float(str(err.value).split("allowed ")[1].split(" ")[0])
    assert math.isclose(got, rb, rel_tol=1e-12)
