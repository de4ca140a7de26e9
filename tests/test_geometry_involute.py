"""Involute spur gear geometry against a published worked example and closed forms."""

import math

import numpy as np
import pytest

from geardyn import ParameterError
from geardyn.geometry import GearPair, inv, inv_inverse

RAD = math.pi / 180


def test_profile_shifted_worked_example():
    # Worked example "Profile Shifted External Spur Gears" (the KHK gear technical reference
    # calculation as tabulated at bolsover.com/utilitiesforalibre): m = 3 mm, alpha = 20 deg,
    # z = 12 / 24, x = 0.6 / 0.36, working centre distance 56.500 mm. Published (rounded):
    # inv alpha_w = 0.034317, alpha_w = 26.0888 deg, y = 0.83333, d = 36 / 72, d_b = 33.8289 /
    # 67.6579, d_w = 37.667 / 75.333, d_a = 44.840 / 79.400, d_f = 32.100 / 66.660, eps = 1.202.
    p = GearPair(module=3e-3, teeth=(12, 24), profile_shift=(0.6, 0.36), centre_distance=56.5e-3)
    mm = 1e3
    assert inv(p.working_pressure_angle) == pytest.approx(0.034317, abs=1e-6)
    assert p.working_pressure_angle / RAD == pytest.approx(26.0888, abs=1e-4)
    assert p.centre_distance_modification == pytest.approx(0.83333, abs=1e-5)
    assert [2 * r * mm for r in p.pitch_radius] == pytest.approx([36.0, 72.0], abs=1e-9)
    assert [2 * r * mm for r in p.base_radius] == pytest.approx([33.8289, 67.6579], abs=1e-4)
    assert [2 * r * mm for r in p.working_pitch_radius] == pytest.approx([37.667, 75.333], abs=1e-3)
    assert [2 * r * mm for r in p.tip_radius] == pytest.approx([44.840, 79.400], abs=1e-3)
    assert [2 * r * mm for r in p.root_radius] == pytest.approx([32.100, 66.660], abs=1e-3)
    assert p.contact_ratio == pytest.approx(1.202, abs=5e-4)
    # the same pair at the zero-backlash distance of its shifts: KHK's 56.4999 mm
    q = GearPair(module=3e-3, teeth=(12, 24), profile_shift=(0.6, 0.36))
    assert q.working_centre_distance * mm == pytest.approx(56.4999, abs=1e-4)
    assert abs(q.backlash) < 1e-15


def test_involute_inversion_round_trip_and_small_angle_series():
    for a in np.linspace(0.01, 1.3, 50):
        assert inv_inverse(inv(a)) == pytest.approx(a, rel=1e-14)
    # inv(a) = a^3/3 + 2 a^5/15 + ... for small angles
    a = 1e-3
    assert inv(a) == pytest.approx(a ** 3 / 3 + 2 * a ** 5 / 15, rel=1e-6)
    with pytest.raises(ParameterError, match="involute"):
        inv_inverse(-1.0)


@pytest.mark.parametrize("z1, z2", [(20, 20), (18, 40), (25, 77)])
def test_standard_pair_by_hand(z1, z2):
    # unshifted full-depth pair, m = 1: eps = (sqrt(ra1^2 - rb1^2) + sqrt(ra2^2 - rb2^2) - a sin(alpha)) / (pi cos(alpha))
    m, al = 1e-3, 20 * RAD
    p = GearPair(module=m, teeth=(z1, z2))
    r1, r2 = m * z1 / 2, m * z2 / 2
    rb1, rb2, ra1, ra2 = r1 * math.cos(al), r2 * math.cos(al), r1 + m, r2 + m
    g = math.sqrt(ra1 ** 2 - rb1 ** 2) + math.sqrt(ra2 ** 2 - rb2 ** 2) - (r1 + r2) * math.sin(al)
    assert p.working_pressure_angle == pytest.approx(al, rel=1e-15)
    assert p.working_centre_distance == pytest.approx(r1 + r2, rel=1e-15)
    assert p.contact_length == pytest.approx(g, rel=1e-12)
    assert p.contact_ratio == pytest.approx(g / (math.pi * m * math.cos(al)), rel=1e-12)
    assert p.root_radius == pytest.approx((r1 - 1.25 * m, r2 - 1.25 * m), rel=1e-15)
    assert abs(p.backlash) < 1e-15
    zn = p.zones()
    lengths = [b - a for a, b in zn["double_path"] + zn["single_path"]]
    pb, eps = p.base_pitch, p.contact_ratio
    assert lengths == pytest.approx([(eps - 1) * pb, (eps - 1) * pb, (2 - eps) * pb], rel=1e-12)
    assert sum(lengths) == pytest.approx(g, rel=1e-12)


def test_seed_contact_ratio():
    # docs/model.md: eps = 1.557 for the standard 20 deg full-depth pair z1 = z2 = 20
    assert GearPair(module=3e-3, teeth=(20, 20)).contact_ratio == pytest.approx(1.557, abs=5e-4)


def test_working_pressure_angle_closed_form_for_shifts():
    # inv(alpha_w) = inv(alpha) + 2 tan(alpha) (x1 + x2) / (z1 + z2); a_w = a cos(alpha) / cos(alpha_w)
    for x1, x2 in [(0.3, 0.2), (0.5, -0.2), (0.0, 0.8)]:
        p = GearPair(module=2e-3, teeth=(19, 43), profile_shift=(x1, x2))
        al = 20 * RAD
        assert inv(p.working_pressure_angle) == pytest.approx(inv(al) + 2 * math.tan(al) * (x1 + x2) / 62, rel=1e-13)
        assert p.working_centre_distance == pytest.approx(2e-3 * 62 / 2 * math.cos(al) / math.cos(p.working_pressure_angle),
                                                          rel=1e-14)
        assert abs(p.backlash) < 1e-15  # the zero-backlash distance of the shifts


def test_backlash_from_centre_distance_and_allowances():
    al = 20 * RAD
    for da in (1e-6, 1e-5, 1e-4):
        p = GearPair(module=3e-3, teeth=(20, 31), centre_distance=76.5e-3 + da)
        aw = p.working_pressure_angle
        assert p.backlash == pytest.approx(2 * p.working_centre_distance * (inv(aw) - inv(al)) * math.cos(aw), rel=1e-9)
        # first order in da: j_n = 2 da sin(alpha); the second-order term measured at 3.7 da / a
        assert p.backlash == pytest.approx(2 * da * math.sin(al), rel=10 * da / 76.5e-3)
    # thinning the teeth by A_s at the standard distance: j_n = -(A_s1 + A_s2) cos(alpha)
    p = GearPair(module=3e-3, teeth=(20, 31), thickness_allowance=(-40e-6, -60e-6))
    assert p.backlash == pytest.approx(100e-6 * math.cos(al), rel=1e-9)


def test_undercut_and_interference_are_refused_by_key():
    GearPair(module=3e-3, teeth=(18, 40))  # z = 18: no undercut (z_min = 2 / sin^2(20 deg) = 17.1)
    # slight undercut is allowed with a warning (tests/test_geometry_undercut.py); a pinion so small that
    # the mating tip passes the interference point stays an error
    with pytest.warns(UserWarning, match=r"gear 1 \(z = 17, x = 0\) is undercut \(x < x_min = 0.0057\)"):
        GearPair(module=3e-3, teeth=(17, 40))
    with pytest.raises(ParameterError, match="tip interference"):
        GearPair(module=3e-3, teeth=(14, 40))
    GearPair(module=3e-3, teeth=(12, 40), profile_shift=(0.3, 0.0))  # x_min = 1 - 12 sin^2(20 deg) / 2 = 0.2982
    with pytest.raises(ParameterError, match="tip interference"):
        GearPair(module=3e-3, teeth=(25, 60), profile_shift=(0.0, 1.5), tip_shortening=False)
    with pytest.raises(ParameterError, match="pointed teeth"):
        GearPair(module=3e-3, teeth=(12, 40), profile_shift=(1.2, 0.0), tip_shortening=False)
    with pytest.raises(ParameterError, match="'centre_distance'.*overlap"):
        GearPair(module=3e-3, teeth=(20, 31), centre_distance=76.4e-3)
    with pytest.raises(ParameterError, match=r"'teeth' = \(3, 40\)"):
        GearPair(module=3e-3, teeth=(3, 40))
    with pytest.raises(ParameterError, match=r"'module' = -1"):
        GearPair(module=-1, teeth=(20, 20))
