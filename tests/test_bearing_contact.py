"""The contact stiffness of a rolling element from the geometry and material
(`geardyn.system.bearing_contact`, docs/model.md, "Contact stiffness from the geometry"):
Hertz's elliptical point contact solved exactly, against the circular contact's closed form,
the curve fits of Hamrock & Brewe, the law's scaling, and Palmgren's line contact in its
published form; and the keys that give it in a description."""

from __future__ import annotations

import math

import pytest
from scipy.special import ellipe, ellipk

import geardyn
from geardyn import ParameterError
from geardyn.system import System
from geardyn.system.bearing_contact import ball_contact_stiffness, point_contact, roller_contact_stiffness

E, NU = 2.06e11, 0.3


def test_a_circular_contact_is_hertz_sphere_on_a_plane():
    # equal radii: Q = 4/3 E* sqrt(R) delta^1.5, E* = E / (2 (1 - nu^2)), R the radius in each plane
    for r in (1e-3, 5e-3, 0.02):
        pc = point_contact(r, r, E, NU)
        want = 4 / 3 * E / (2 * (1 - NU ** 2)) * math.sqrt(r)
        assert pc.ellipticity == 1.0
        # measured: 2.5e-16 (the same formula at k = 1)
        assert pc.stiffness == pytest.approx(want, rel=1e-12)
    # and the exact solution tends to it as the radii close in (measured 6.5e-7 at a ratio of 1 + 1e-6)
    near = point_contact(5e-3, 5e-3 * (1 + 1e-6), E, NU)
    assert near.stiffness == pytest.approx(point_contact(5e-3, 5e-3, E, NU).stiffness, rel=2e-6)


@pytest.mark.parametrize("ratio", [2.0, 5.0, 10.0, 20.0, 30.0])
def test_the_ellipse_solves_hertz_equation_and_agrees_with_the_curve_fits(ratio):
    pc = point_contact(5e-3, 5e-3 * ratio, E, NU)
    k = pc.ellipticity
    m = 1 - 1 / k ** 2
    lhs = ((k * k + 1) * ellipe(m) - 2 * ellipk(m)) / ((k * k - 1) * ellipe(m))
    assert lhs == pytest.approx((ratio - 1) / (ratio + 1), abs=1e-13)
    # Brewe & Hamrock's fits: k = 1.0339 ratio^0.636, E = 1.0003 + 0.5968 / ratio, F = 1.5277 + 0.6023 ln ratio
    kf = 1.0339 * ratio ** 0.636
    ef, ff = 1.0003 + 0.5968 / ratio, 1.5277 + 0.6023 * math.log(ratio)
    r = 1 / (1 / 5e-3 + 1 / (5e-3 * ratio))
    fit = math.pi * kf * E / (1 - NU ** 2) * math.sqrt(2 * ef * r / 9) / ff ** 1.5
    print(f"ratio {ratio}: k {k:.5f} (fit {kf:.5f}), K {pc.stiffness:.6e} (fit {fit:.6e}, {pc.stiffness / fit - 1:+.2%})")
    # measured: k within 1.4 %, the stiffness within 1.9 % over ratios 2 to 30 (the ball bearings' range;
    # the fits' own accuracy is a few per cent there and worse beyond: k 3.7 % off at 60)
    assert k == pytest.approx(kf, rel=0.025)
    assert pc.stiffness == pytest.approx(fit, rel=0.025)


def test_a_ball_bearings_stiffness_scales_as_the_hertz_law_says():
    # Q = K delta^1.5 with K ~ E' sqrt(R): every length doubled multiplies K by sqrt(2); E' doubled by 2
    b = ball_contact_stiffness(0.0127, 0.065, 0.0, 0.52, 0.52, E, NU)
    b2 = ball_contact_stiffness(2 * 0.0127, 2 * 0.065, 0.0, 0.52, 0.52, E, NU)
    be = ball_contact_stiffness(0.0127, 0.065, 0.0, 0.52, 0.52, 2 * E, NU)
    assert b2.stiffness == pytest.approx(math.sqrt(2) * b.stiffness, rel=1e-12)
    assert be.stiffness == pytest.approx(2 * b.stiffness, rel=1e-12)
    # the two contacts in series: delta = (Q/K_i)^(2/3) + (Q/K_o)^(2/3)
    q = 1000.0
    delta = (q / b.inner.stiffness) ** (2 / 3) + (q / b.outer.stiffness) ** (2 / 3)
    assert q == pytest.approx(b.stiffness * delta ** 1.5, rel=1e-12)
    # the inner contact is the smaller and more elongated: a convex race in the rolling direction
    assert b.inner.r_x < b.outer.r_x and b.inner.ellipticity > b.outer.ellipticity
    # a closer conformity (0.51) makes the groove hug the ball: a stiffer, longer contact
    tight = ball_contact_stiffness(0.0127, 0.065, 0.0, 0.51, 0.51, E, NU)
    assert tight.stiffness > b.stiffness and tight.inner.ellipticity > b.inner.ellipticity


def test_a_rollers_stiffness_is_palmgrens_law():
    # Palmgren (Harris & Kotzalas): per contact K = 8.06e4 l^(8/9) N/mm^(10/9), l in mm; both in series
    for l_m in (0.005, 0.012, 0.03):
        per = 8.06e4 * (l_m * 1e3) ** (8 / 9)
        want = per / 2 ** (10 / 9) * 1e3 ** (10 / 9)
        # 8.06e4 is the rounded (1 / 3.84e-5)^(1/0.9) = 8.0599e4: measured 1.2e-5
        assert roller_contact_stiffness(l_m) == pytest.approx(want, rel=1e-4)
    # in the law itself: delta (mm) = 3.84e-5 Q^0.9 / l^0.8 per contact
    l_m, q = 0.012, 2000.0
    delta_mm = 2 * 3.84e-5 * q ** 0.9 / (l_m * 1e3) ** 0.8
    assert q == pytest.approx(roller_contact_stiffness(l_m) * (delta_mm * 1e-3) ** (10 / 9), rel=1e-12)


def _example(**bearing0):
    d = geardyn.load_system("examples/pair_ball_bearings.toml").to_dict()
    d["bearing"][0].update(bearing0)
    return d


def test_a_bearing_without_contact_stiffness_takes_it_from_its_geometry():
    s = System.from_dict(_example(contact_stiffness=None, outer_conformity=0.53))
    got = s.core_dict()["bearings"][0]["contact_stiffness"]
    want = ball_contact_stiffness(0.01, 0.04, 0.0, 0.52, 0.53, E, NU).stiffness
    assert got == want
    r = System.from_dict(_example(kind="roller", contact_stiffness=None, roller_length=0.01))
    assert r.core_dict()["bearings"][0]["contact_stiffness"] == roller_contact_stiffness(0.01)


@pytest.mark.parametrize("changes,words", [
    ({"inner_conformity": 0.52}, ["bearing[0].inner_conformity", "only without contact_stiffness"]),
    ({"contact_stiffness": None, "inner_conformity": 0.5}, ["bearing[0].inner_conformity", "0.5", "> 0.5"]),
    ({"contact_stiffness": None, "roller_length": 0.01}, ["bearing[0].roller_length", "kind = 'roller'"]),
    ({"kind": "roller", "contact_stiffness": None}, ["bearing[0].contact_stiffness", "roller_length"]),
    ({"kind": "roller", "contact_stiffness": None, "roller_length": 0.01, "poisson": 0.3},
     ["bearing[0].poisson", "kind = 'ball'"]),
])
def test_bad_contact_keys_name_the_field_the_value_and_what_is_allowed(changes, words):
    with pytest.raises(ParameterError) as e:
        System.from_dict(_example(**changes))
    print(e.value)
    for w in words:
        assert w in str(e.value), (w, str(e.value))


def test_an_angular_contact_takes_the_radial_part_of_the_normal_stiffness():
    # the radial model: a radial displacement delta deflects a contact at alpha by delta cos(alpha), and
    # the radial part of its normal force is cos(alpha) of it: K_radial = K_n cos(alpha)^(n + 1)
    s = System.from_dict(_example(contact_stiffness=None, contact_angle_deg=25.0))
    got = s.core_dict()["bearings"][0]["contact_stiffness"]
    k_n = ball_contact_stiffness(0.01, 0.04, 25.0, 0.52, 0.52, E, NU).stiffness
    assert got == pytest.approx(k_n * math.cos(math.radians(25.0)) ** 2.5, rel=1e-14)
    r = System.from_dict(_example(kind="roller", contact_stiffness=None, roller_length=0.01, contact_angle_deg=15.0))
    assert r.core_dict()["bearings"][0]["contact_stiffness"] == pytest.approx(
        roller_contact_stiffness(0.01) * math.cos(math.radians(15.0)) ** (19 / 9), rel=1e-14)


def test_a_defect_element_is_only_a_balls():
    d = _example()
    d["bearing"][0]["defect"] = {"race": "inner", "width": 1e-3, "depth": 1e-5, "element": 3}
    with pytest.raises(ParameterError, match=r"bearing\[0\]\.defect\.element' = 3: allowed only with race = 'ball'"):
        System.from_dict(d)
