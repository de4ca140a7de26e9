"""ISO 6336-1:2006 method B stiffness, against the standard's formulas written out here."""

import math

import pytest

from geardyn import ParameterError
from geardyn.geometry import GearPair, iso6336


def q_prime_iso(z1, z2, x1, x2):
    # ISO 6336-1:2006, Eq. (96) with Table 10: q' = C1 + C2/zn1 + C3/zn2 + C4 x1 + C5 x1/zn1
    # + C6 x2 + C7 x2/zn2 + C8 x1^2 + C9 x2^2 (mm um/N), spur gears zn = z
    return (0.04723 + 0.15551 / z1 + 0.25791 / z2 - 0.00635 * x1 - 0.11654 * x1 / z1 - 0.00193 * x2
            - 0.24188 * x2 / z2 + 0.00529 * x1 ** 2 + 0.00182 * x2 ** 2)


@pytest.mark.parametrize("z1, z2, x1, x2", [(20, 20, 0.0, 0.0), (17, 53, 0.3, -0.1), (25, 90, 0.5, 0.4),
                                            (30, 31, -0.2, 0.2)])
def test_single_and_mesh_stiffness_full_load(z1, z2, x1, x2):
    p = GearPair(module=4e-3, teeth=(z1, z2), profile_shift=(x1, x2), face_width=0.03)
    s = iso6336(p)
    c_th = 1.0 / q_prime_iso(z1, z2, x1, x2)
    # Eq. (95): c' = c'_th C_M C_R C_B cos(beta); C_M = 0.8, C_R = 1 (solid), Eq. (98):
    # C_B = [1 + 0.5 (1.2 - h_fP/m)] [1 - 0.02 (20 - alpha)] = 0.975 for h_fP = 1.25 m, 20 deg
    c_prime = c_th * 0.8 * 1.0 * 0.975
    assert s.q_prime == pytest.approx(q_prime_iso(z1, z2, x1, x2), rel=1e-14)
    assert s.c_prime == pytest.approx(c_prime, rel=1e-14)
    # Eq. (99): c_gamma_alpha = c' (0.75 eps_alpha + 0.25)
    assert s.c_gamma_alpha == pytest.approx(c_prime * (0.75 * p.contact_ratio + 0.25), rel=1e-14)
    # N/(mm um) -> N/m for b = 30 mm: * 30 mm * 1e6 um/m
    assert s.c_gamma_alpha_n_per_m == pytest.approx(s.c_gamma_alpha * 30 * 1e6, rel=1e-14)
    assert 10 < s.c_prime < 16  # the usual range of solid steel spur gears (ISO: about 14 for standard gears)


def test_correction_factors_and_partial_load():
    p = GearPair(module=4e-3, teeth=(20, 40), face_width=0.03, pressure_angle_deg=22.5, dedendum=1.4)
    cb = (1 + 0.5 * (1.2 - 1.4)) * (1 - 0.02 * (20 - 22.5))
    # a line load of 25 N/mm: F_t = 25 N/mm * 30 mm at r_1 = 40 mm -> T = 30 N m; factor (25/100)^0.25
    s = iso6336(p, torque=750 * 0.04)
    assert s.c_b == pytest.approx(cb, rel=1e-14)
    assert s.load_factor == pytest.approx(0.25 ** 0.25, rel=1e-12)
    assert s.c_prime == pytest.approx(0.8 * cb * 0.25 ** 0.25 / q_prime_iso(20, 40, 0, 0), rel=1e-12)
    assert iso6336(p, torque=1e4).load_factor == 1.0  # above 100 N/mm
    # a webbed blank b_s/b = 0.5, s_R/m = 2: C_R = 1 + ln(0.5) / (5 exp(2/5))
    s = iso6336(p, rim_width_ratio=0.5, web_thickness_ratio=2.0)
    assert s.c_r == pytest.approx(1 + math.log(0.5) / (5 * math.exp(0.4)), rel=1e-14)
    with pytest.raises(ParameterError, match="torque"):
        iso6336(p, torque=-1.0)


@pytest.mark.parametrize("beta, z1, z2, x1, x2, alpha_n, hf", [(10.0, 20, 47, 0.0, 0.0, 20.0, 1.25),
                                                               (22.0, 23, 71, 0.3, -0.1, 17.5, 1.4),
                                                               (35.0, 30, 31, 0.1, 0.2, 25.0, 1.3)])
def test_helical_pair_against_the_standards_formulas(beta, z1, z2, x1, x2, alpha_n, hf):
    p = GearPair(module=3e-3, teeth=(z1, z2), profile_shift=(x1, x2), face_width=0.04, helix_angle_deg=beta,
                 pressure_angle_deg=alpha_n, dedendum=hf)
    s = iso6336(p)
    b, an = math.radians(beta), math.radians(alpha_n)
    bb = math.asin(math.sin(b) * math.cos(an))
    zn = [z / (math.cos(bb) ** 2 * math.cos(b)) for z in (z1, z2)]  # virtual numbers of teeth
    assert list(s.virtual_teeth) == pytest.approx(zn, rel=1e-14)
    cb = (1 + 0.5 * (1.2 - hf)) * (1 - 0.02 * (20 - alpha_n))  # C_B of the normal basic rack
    c_prime = 0.8 * cb * math.cos(b) / q_prime_iso(zn[0], zn[1], x1, x2)
    assert s.c_b == pytest.approx(cb, rel=1e-15)
    assert s.c_prime == pytest.approx(c_prime, rel=1e-14)
    assert s.c_gamma_alpha == pytest.approx(c_prime * (0.75 * p.contact_ratio + 0.25), rel=1e-14)
    assert s.c_gamma_beta == pytest.approx(0.85 * s.c_gamma_alpha, rel=1e-15)
    # two racks: C_B = 0.5 (C_B1 + C_B2)
    t = iso6336(p, dedendum_gear2=1.25)
    cb2 = (1 + 0.5 * (1.2 - 1.25)) * (1 - 0.02 * (20 - alpha_n))
    assert t.c_b == pytest.approx(0.5 * (cb + cb2), rel=1e-14)
    assert t.c_prime == pytest.approx(s.c_prime * t.c_b / cb, rel=1e-14)
    with pytest.raises(ParameterError, match="dedendum_gear2"):
        iso6336(p, dedendum_gear2=3.0)


def test_iso_tr_6336_30_example_1():
    # ISO/TR 6336-30:2017, Example 1 (single helical, case carburized): m_n = 8 mm, alpha_n = 20 deg,
    # z = 17/103, b = 100 mm, x = 0.145/0, beta = 15.8 deg, a_w = 500 mm, basic rack ISO 53 profile D
    # (h_fP = 1.4 m_n, rho_fP = 0.39 m_n), torque 9000 N m (line load 1273.5 N/mm: full load). Published
    # values of Annex A, as transcribed in the open-source Drivetrain project (MATISO_6336.example_01;
    # the TR itself was not consulted): z_n1 = 18.905, z_n2 = 114.543, c'_th = 17.85584, c' = 12.37047,
    # c_gamma_alpha = 17.46485, c_gamma_beta = 14.84512 N/(mm um).
    p = GearPair(module=8e-3, teeth=(17, 103), face_width=0.1, profile_shift=(0.145, 0.0), helix_angle_deg=15.8,
                 centre_distance=0.5, dedendum=1.4, root_radius_coefficient=0.39, tip_shortening=False)
    s = iso6336(p, torque=9000.0)
    assert s.load_factor == 1.0
    assert s.virtual_teeth[0] == pytest.approx(18.905, abs=5e-4)   # measured 18.90512
    assert s.virtual_teeth[1] == pytest.approx(114.543, abs=5e-4)  # measured 114.54280
    assert s.c_th == pytest.approx(17.85584, abs=5e-6)             # measured 17.855840
    assert s.c_prime == pytest.approx(12.37047, abs=5e-6)          # measured 12.370472
    # c_gamma_alpha needs eps_alpha, i.e. the tip diameters, which the transcription does not give: with the
    # tips of h_a* = 1 and x m_n (no tip shortening) eps_alpha = 1.54934 against 1.54909 implied by the
    # published c_gamma_alpha / c': measured 17.46719 (1.3e-4 relative) and 14.84711
    assert s.c_gamma_alpha == pytest.approx(17.46485, rel=2e-4)
    assert s.c_gamma_beta == pytest.approx(14.84512, rel=2e-4)
    assert s.c_gamma_beta / s.c_gamma_alpha == pytest.approx(14.84512 / 17.46485, abs=1e-6)  # 0.85 both
