import math

import pytest

import geardyn
from geardyn.params import GearParams, SdofParams, parse_assignment

PAPER_SYMBOLS = (
    "z1 z2 rb1 rb2 m1 m2 J1 J2 Jd Jl alpha_deg km cm rho1 rho2 kt1 kt2 ct1 ct2 "
    "kx1 ky1 kx2 ky2 cx1 cy1 cx2 cy2 em er Tdm Tlm Tdr Tlr b g eps kd_ks phi_m phi_d phi_l speed_rpm"
).split()


def test_fields_are_the_paper_symbols():
    names = GearParams.field_names()
    for s in PAPER_SYMBOLS:
        assert s in names


def test_preset_is_table_1(preset):
    assert preset.km == 5e8 and preset.cm == 1.2e3 and preset.b == 4e-5
    assert preset.Tdm == 400 and preset.Tdr == 300 and preset.er == 3e-5 and preset.em == 2e-5
    assert preset.speed_rpm == 800 and preset.eps == 1.557 and preset.kd_ks == 1.5
    assert preset.f_m == pytest.approx(20 * 800 / 60)


def test_immutable_and_replace(preset):
    with pytest.raises(AttributeError):
        preset.er = 1.0  # type: ignore[misc]
    q = preset.replace(er=4.8e-5)
    assert q.er == 4.8e-5 and preset.er == 3e-5


@pytest.mark.parametrize(
    "field,value,fragment",
    [
        ("eps", 2.5, "> 1 and < 2"),
        ("eps", 1.0, "> 1 and < 2"),
        ("km", -1.0, "> 0"),
        ("b", -1e-6, ">= 0"),
        ("z1", 0, "integer >= 1"),
        ("z1", 2.5, "integer >= 1"),
        ("speed_rpm", float("nan"), "finite"),
        ("cm", float("inf"), "finite"),
        ("stiffness", "square", "'rectangular'"),
        ("mesh_damping", "never", "'contact'"),
    ],
)
def test_validation_names_field_value_and_range(preset, field, value, fragment):
    with pytest.raises(geardyn.ParameterError) as e:
        preset.replace(**{field: value})
    msg = str(e.value)
    assert f"'{field}'" in msg and fragment in msg and repr(value) in msg


def test_base_radii_must_match_teeth(preset):
    with pytest.raises(geardyn.ParameterError, match="rb2"):
        preset.replace(z2=40)
    q = preset.replace(z2=40, rb2=0.2)
    assert q.excitation_period == pytest.approx(2 * q.revolution_period)


def test_unknown_key_gets_a_hint(preset):
    with pytest.raises(geardyn.ParameterError, match="did you mean 'alpha_deg'"):
        preset.replace(alpha=20.0)


def test_toml_round_trip(tmp_path, preset):
    q = preset.replace(er=4.1e-5, stiffness="fourier", k_cos=(0.1, -0.05), speed_rpm=1234.5)
    path = tmp_path / "p.toml"
    q.to_toml(path)
    assert geardyn.load_params(path) == q
    s = geardyn.presets.kahraman_singh1991().replace(zeta=0.07)
    s.to_toml(path, overwrite=True)  # replacing a parameter file needs overwrite=True
    assert geardyn.load_params(path) == s


def test_toml_partial_file_and_unknown_key(tmp_path):
    path = tmp_path / "p.toml"
    path.write_text("er = 4.8e-5\nspeed_rpm = 600\n")
    p = geardyn.load_params(path)
    assert p.er == 4.8e-5 and p.speed_rpm == 600.0 and p.km == 5e8
    path.write_text("er = 4.8e-5\nbacklash = 1e-5\n")
    with pytest.raises(geardyn.ParameterError, match="unknown parameter 'backlash'"):
        geardyn.load_params(path)
    path.write_text("er = = 3\n")
    with pytest.raises(geardyn.ParameterError, match="not valid TOML"):
        geardyn.load_params(path)


def test_parse_assignment_types():
    assert parse_assignment("er=4.8e-5") == ("er", 4.8e-5)
    assert parse_assignment("z1=30") == ("z1", 30)
    assert parse_assignment("k_cos=0.1,0.2") == ("k_cos", (0.1, 0.2))
    with pytest.raises(geardyn.ParameterError, match="did you mean"):
        parse_assignment("speed=3")
    with pytest.raises(geardyn.ParameterError, match="'z1'"):
        parse_assignment("z1=abc")


def test_periods(preset):
    assert preset.revolution_period == pytest.approx(60 / 800)
    assert preset.mesh_period == pytest.approx(60 / 800 / 20)
    info = geardyn.model_info(preset)
    assert info["mesh_period"] == pytest.approx(preset.mesh_period, rel=1e-14)
    assert info["excitation_period"] == pytest.approx(preset.excitation_period, rel=1e-14)
    s = SdofParams()
    assert s.excitation_period == pytest.approx(2 * math.pi / 0.5)
