"""Slightly undercut gears: allowed with a warning, the involute starting at the undercut radius
(where the trochoid of the rack's flank end leaves it), the contact starting there and the tooth
below it taken at its undercut neck (docs/geometry.md, "Undercut")."""

import copy
import json
import math
import warnings

import numpy as np
import pytest

from geardyn import ParameterError
from geardyn.cli import main
from geardyn.geometry import GearPair, mesh_stiffness, tooth_compliance
from geardyn.geometry.involute import UndercutWarning


def _quiet(**kw):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UndercutWarning)
        return GearPair(**kw)


def _inside(p, i, rho):
    """Involute half angle less the trochoid's at rho: > 0 where the trochoid cuts the involute."""
    return p.thickness_at(i, rho) / (2 * rho) - p.trochoid_half_angle(i, rho)


@pytest.mark.parametrize("z, x, beta", [(18, 0.0, 0.0), (25, 0.0, 0.0), (40, -0.3, 0.0), (14, 0.2, 0.0),
                                        (16, 0.0, 15.0)])
def test_the_trochoid_touches_the_involute_at_the_form_radius(z, x, beta):
    # without undercut the flank end's trochoid stays outside the tooth and touches the involute where
    # that point generates it: the form radius r_form = sqrt(r_b^2 + (r sin(alpha) - (h_a - x) m /
    # sin(alpha))^2), a formula independent of the trochoid (measured: the largest difference -2e-10 to
    # -1e-17 rad on the 20001 radii, at r_form to 2.6e-6 relative)
    p = GearPair(module=3e-3, teeth=(z, 60), profile_shift=(x, 0.0), helix_angle_deg=beta, face_width=0.03)
    assert p.undercut_section(0) is None
    rb, ra = p.base_radius[0], p.tip_radius[0]
    rho = np.linspace(rb * (1 + 1e-12), ra, 20001)
    d = np.array([_inside(p, 0, r) for r in rho])
    assert -1e-9 < d.max() < 1e-9
    assert rho[np.argmax(d)] == pytest.approx(p.form_radius[0], rel=1e-5)


def test_a_17_tooth_pinion_at_zero_shift_is_allowed_with_a_warning():
    with pytest.warns(UndercutWarning, match=r"gear 1 \(z = 17, x = 0\) is undercut \(x < x_min = 0.0057\).*"
                                             r"eps_alpha 1.6142 -> 1.6142"):
        p = GearPair(module=3e-3, teeth=(17, 40))
    r_u, neck = p.undercut_section(0)
    # the undercut radius: where the trochoid leaves the involute (to rounding), just above the base circle
    assert abs(_inside(p, 0, r_u)) < 1e-12
    assert _inside(p, 0, r_u * (1 - 1e-7)) > 0 > _inside(p, 0, r_u * (1 + 1e-7))
    assert p.base_radius[0] < r_u < p.base_radius[0] * (1 + 1e-5)  # measured 5.4e-7 above it: slight
    assert p.form_radius[0] == r_u
    # here the mating tip meets the pinion above r_u: the path of contact is the unmodified one
    a = p.line_of_action_length - p.roll_tip[1]
    assert p.path_of_contact[0] == a and math.hypot(p.base_radius[0], a) > r_u
    # the neck: at most the tooth's half thickness anywhere on the involute just above r_u
    assert neck <= p.thickness_at(0, r_u * 1.001) / 2
    c = mesh_stiffness(p)
    assert np.all(np.isfinite(c.stiffness)) and c.mean > 0


def test_the_undercut_neck_is_a_softer_tooth():
    # the conservative approximation: the compliance of the undercut tooth (involute from r_u, the neck's
    # thickness below it) is at least that of the involute continued to the root (the model without undercut)
    p = _quiet(module=3e-3, teeth=(15, 40))
    plain = copy.copy(p)
    object.__setattr__(plain, "_undercut", (None, None))
    a, e = p.path_of_contact
    s = np.linspace(a, e, 9)
    soft, stiff = tooth_compliance(p, 0, s).total, tooth_compliance(plain, 0, s).total
    assert np.all(soft > stiff)
    # measured 1.0098 to 1.0175 (the neck, 4.94 mm thick, lies where the involute tooth is thicker)
    assert np.all(soft / stiff < 1.05)


def test_a_stronger_undercut_shortens_the_path_of_contact():
    with pytest.warns(UndercutWarning, match=r"eps_alpha 1.5975 -> 1.5518"):
        p = GearPair(module=3e-3, teeth=(15, 40))
    r_u = p.undercut_section(0)[0]
    a, e = p.path_of_contact
    assert a == pytest.approx(math.sqrt(r_u ** 2 - p.base_radius[0] ** 2), rel=1e-15)  # starts at r_u
    assert a > p.line_of_action_length - p.roll_tip[1]
    assert p.contact_ratio == pytest.approx((e - a) / p.base_pitch, rel=1e-15)
    assert p.contact_ratio < 1.5975


def test_undercut_onset_is_continuous():
    # just below x_min the undercut radius is the base radius to first order; just above, the form radius
    z = 16
    xmin = 1 - z * math.sin(math.radians(20)) ** 2 / 2
    below = _quiet(module=3e-3, teeth=(z, 40), profile_shift=(xmin - 1e-3, 0.0))
    above = GearPair(module=3e-3, teeth=(z, 40), profile_shift=(xmin + 1e-3, 0.0))
    rb = below.base_radius[0]
    assert below.undercut_section(0)[0] / rb - 1 < 1e-6  # measured 1.9e-8
    assert above.form_radius[0] / rb - 1 < 1e-6           # measured 7.6e-8
    assert below.contact_ratio == pytest.approx(above.contact_ratio, rel=1e-3)  # measured 4.7e-4 (the shift)


def test_helical_undercut_limit():
    # x_min = h_a - z sin^2(alpha_t) / (2 cos(beta)): a 15-tooth pinion is undercut at 0 deg, not at 30 deg
    with pytest.warns(UndercutWarning):
        GearPair(module=3e-3, teeth=(15, 40), face_width=0.03, helix_angle_deg=5.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error", UndercutWarning)
        p = GearPair(module=3e-3, teeth=(15, 40), face_width=0.03, helix_angle_deg=30.0)
    at = p.alpha
    assert p.undercut_limit(0) == pytest.approx(1 - 15 * math.sin(at) ** 2 / (2 * math.cos(math.radians(30))),
                                                rel=1e-15)
    assert p.undercut_limit(0) < 0


def test_profiles_that_cannot_mesh_stay_errors():
    # the mating tip passes the interference point of the undercut pinion
    with pytest.raises(ParameterError, match=r"'profile_shift\[0\]' = 0.0: gear 1 \(z = 14\) is undercut and the tip "
                                             r"of gear 2 .* passes its interference point.*x >= .* = 0.1812"):
        GearPair(module=3e-3, teeth=(14, 40))
    with pytest.raises(ParameterError, match="pointed teeth"):
        GearPair(module=3e-3, teeth=(12, 40), profile_shift=(1.2, 0.0), tip_shortening=False)


def test_geardyn_mesh_reports_the_undercut(tmp_path, capsys):
    geo = tmp_path / "g.toml"
    geo.write_text("module = 0.003\nteeth = [15, 40]\nface_width = 0.02\n")
    js = tmp_path / "m.json"
    assert main(["mesh", "--geometry", str(geo), "--json", str(js)]) == 0
    cap = capsys.readouterr()
    assert "warning: gear 1 (z = 15, x = 0) is undercut" in cap.out
    # the warning itself (a GeardynWarning) as the command line shows geardyn's warnings: one line
    assert "geardyn: warning: gear 1 (z = 15, x = 0) is undercut" in cap.err
    v = json.loads(js.read_text())
    assert v["undercut"][1] is None and v["undercut"][0]["radius"] > v["geometry"]["base_radius"][0]
    assert v["warnings"] and v["contact_ratio"] == pytest.approx(1.5518, abs=1e-4)
