"""Gear-train descriptions: validation messages, did-you-mean, name resolution,
key paths, the TOML round trip (no integration: these need only Python)."""

import copy
import tomllib
from pathlib import Path

import pytest

import geardyn
from geardyn.errors import ParameterError
from geardyn.system import System, load_system
from geardyn.system.fields import LISTS

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def seed() -> dict:
    with open(EXAMPLES / "zhou2015.toml", "rb") as f:
        return tomllib.load(f)


def bad(d: dict, match: str):
    with pytest.raises(ParameterError, match=match) as e:
        System.from_dict(d)
    return str(e.value)


def test_examples_load():
    s = load_system(EXAMPLES / "zhou2015.toml")
    assert s.body_names == ("driver", "gear1", "gear2", "load") and s.n_meshes == 1 and s.speed_rpm == 800.0
    t = load_system(EXAMPLES / "two_stage.toml")
    assert t.n_meshes == 2 and t.model == "train"


def test_record_resolves_names_to_indices():
    r = load_system(EXAMPLES / "two_stage.toml").core_dict()
    names = [b["name"] for b in r["bodies"]]
    assert names == ["motor", "pinion1", "gear2", "pinion3", "gear4", "load"]
    assert [(m["gear_a"], m["gear_b"]) for m in r["meshes"]] == [(1, 2), (3, 4)]
    assert [(s["body_a"], s["body_b"]) for s in r["shafts"]] == [(0, 1), (2, 3), (4, 5)]
    assert [(t["body"], t["of"]) for t in r["torques"]] == [(0, 0), (5, 5)]  # `of` defaults to the body itself
    assert r["reference"] == {"body": 0, "speed_rpm": 1500.0}
    assert r["g"] == 0.0
    # every key of the draft contract is there, with its default
    m = r["meshes"][0]
    assert set(m) >= {"gear_a", "gear_b", "km", "cm", "b", "pressure_angle_deg", "orientation_deg", "stiffness", "eps",
                      "kd_ks", "k_amp", "k_cos", "k_sin", "phi_k", "em", "phi_m", "er", "damping"}
    assert m["pressure_angle_deg"] == 20.0 and m["k_cos"] == [] and m["damping"] == "contact"
    assert load_system(EXAMPLES / "zhou2015.toml").core_dict()["g"] == 9.81


def test_ground_is_minus_one():
    d = seed()
    d["shaft"][0]["body_b"] = "ground"
    assert System.from_dict(d).core_dict()["shafts"][0]["body_b"] == -1


def test_toml_round_trip(tmp_path):
    for name in ("zhou2015.toml", "two_stage.toml"):
        s = load_system(EXAMPLES / name)
        p = tmp_path / name
        s.to_toml(p)
        back = load_system(p)
        assert back == s and back.core_dict() == s.core_dict() and back.to_toml() == s.to_toml()


def test_python_builder_equals_file():
    d = seed()
    assert System(**d) == load_system(EXAMPLES / "zhou2015.toml")
    assert System.from_dict(d).to_dict()["mesh"][0]["km"] == 5e8


def test_immutable_and_replace():
    s = System.from_dict(seed())
    with pytest.raises(AttributeError):
        s.gravity = False
    q = s.replace({"mesh.0.er": 1e-5, "body.gear1.J": 2.0, "speed.rpm": 1000.0}, gravity=False)
    assert q.value("mesh[0].er") == 1e-5 and q.value("body.1.J") == 2.0 and q.speed_rpm == 1000.0
    assert q.core_dict()["g"] == 0.0 and q.core_dict()["bodies"][1]["J"] == 2.0
    assert s.value("mesh.0.er") == 3e-5  # the original is unchanged
    assert q.field_info("body.gear1.J")["unit"] == "kg m^2"


@pytest.mark.parametrize("path, msg", [
    ("mesh.0.err", r"unknown key 'mesh\[0\]\.err' in key path 'mesh.0.err' \(did you mean 'er'\?\)"),
    ("body.geer1.J", r"unknown body 'geer1' in key path 'body.geer1.J' \(did you mean 'gear1'\?\)"),
    ("mesh.3.er", r"the description has 1 mesh element \(indices 0 ... 0\)"),
    ("meshes.0.er", r"unknown section 'meshes' in key path 'meshes.0.er' \(did you mean 'mesh'\?\)"),
    ("mesh.er", r"allowed mesh.INDEX.KEY"),
])
def test_key_path_errors(path, msg):
    with pytest.raises(ParameterError, match=msg):
        System.from_dict(seed()).replace({path: 1.0})


def test_replace_value_is_checked():
    with pytest.raises(ParameterError, match=r"invalid key 'mesh\[0\]\.km' = -1\.0 \(N/m\): allowed a finite number > 0"):
        System.from_dict(seed()).replace({"mesh.0.km": -1.0})


def test_parse_assignment():
    s = System.from_dict(seed())
    assert s.parse_assignment("mesh.0.er=1e-5") == ("mesh.0.er", 1e-5)
    assert s.parse_assignment("body.gear1.teeth = 30") == ("body.gear1.teeth", 30)
    assert s.parse_assignment("gravity=false") == ("gravity", False)
    with pytest.raises(ParameterError, match=r"invalid key 'mesh.0.er' = 'abc': allowed a finite number"):
        s.parse_assignment("mesh.0.er=abc")
    with pytest.raises(ParameterError, match="--set expects KEY.PATH=VALUE"):
        s.parse_assignment("mesh.0.er")


def _with(change) -> dict:
    d = copy.deepcopy(seed())
    change(d)
    return d


@pytest.mark.parametrize("change, msg", [
    (lambda d: d["mesh"][0].update(km=-1.0), r"^invalid key 'mesh\[0\]\.km' = -1\.0 \(N/m\): allowed a finite number > 0 and <= 1e\+11$"),
    (lambda d: d["mesh"][0].update(kmm=1.0), r"^unknown key 'mesh\[0\]\.kmm' \(did you mean 'km'\?\)$"),
    (lambda d: d["body"][1].pop("J"), r"^missing key 'body\[1\]\.J' \(polar moment of inertia, kg m\^2\): allowed"),
    (lambda d: d["mesh"][0].update(gear_a="geer1"), r"^unknown body 'geer1' in mesh\[0\]\.gear_a \(did you mean 'gear1'\?\)$"),
    (lambda d: d["mesh"][0].update(gear_b="load"), r"^invalid key 'mesh\[0\]\.gear_b' = 'load': allowed a body of kind 'gear' \('load' is a rotor"),
    (lambda d: d["mesh"][0].update(gear_b="gear1"), r"allowed a gear other than gear_a"),
    (lambda d: d.pop("speed"), r"^the train has no reference speed: allowed a \[speed\] table"),
    (lambda d: d["speed"].update(body="gaer1"), r"^unknown body 'gaer1' in speed\.body \(did you mean 'gear1'\?\)$"),
    (lambda d: d.update(bodies=d.pop("body")), r"^unknown section 'bodies' \(did you mean 'body'\?\)$"),
    (lambda d: d["body"][2].update(name="gear1"), r"^invalid key 'body\[2\]\.name' = 'gear1': allowed a name not used before \(body\[1\] has it\)$"),
    (lambda d: d["body"][0].update(name="1st"), r"^invalid key 'body\[0\]\.name' = '1st': allowed a body name"),
    (lambda d: d["body"][1].update(kind="pinion"), r"^invalid key 'body\[1\]\.kind' = 'pinion': allowed one of 'gear', 'rotor'$"),
    (lambda d: d["body"][1].update(teeth=0), r"^invalid key 'body\[1\]\.teeth' = 0: allowed an integer >= 1 for a gear$"),
    (lambda d: d["body"][1].update(mass=0.0), r"^invalid key 'body\[1\]\.mass' = 0\.0 \(kg\): allowed a finite number > 0 with lateral = true$"),
    (lambda d: d["body"][2].update(base_radius=0.2), r"^invalid key 'body\[2\]\.base_radius' = 0\.2 \(m\): allowed 0\.1 = base_radius of 'gear1' \* 20 / 20"),
    (lambda d: d["bearing"][0].update(body="driver"), r"^invalid key 'bearing\[0\]\.body' = 'driver': allowed a body with lateral = true"),
    (lambda d: d["shaft"][0].update(body_b="grund"), r"^unknown body 'grund' in shaft\[0\]\.body_b \(did you mean 'ground'\?\)$"),
    (lambda d: d["torque"][0].update(of="drivr"), r"^unknown body 'drivr' in torque\[0\]\.of \(did you mean 'driver'\?\)$"),
    (lambda d: d["mesh"][0].update(stiffness="fourier", k_cos=[0.6], k_sin=[0.5]), r"sum of \|coefficients\| = 1\.1\): allowed a sum < 1"),
    (lambda d: d["mesh"][0].update(damping="sometimes"), r"^invalid key 'mesh\[0\]\.damping' = 'sometimes': allowed one of 'contact', 'always'$"),
    (lambda d: d.update(gravity="yes"), r"^invalid key 'gravity' = 'yes': allowed true or false$"),
    (lambda d: d.update(body=[]), r"^the description has no body"),
    (lambda d: d.update(mesh={"gear_a": "gear1"}), r"^missing key 'mesh\[0\]\.gear_b'"),
    (lambda d: d.update(mesh="gear1-gear2"), r"^invalid 'mesh' = 'gear1-gear2': allowed a list of tables \(\[\[mesh\]\] in TOML\)$"),
])
def test_validation_messages(change, msg):
    bad(_with(change), msg)


def test_file_errors_name_file_and_line(tmp_path):
    text = (EXAMPLES / "zhou2015.toml").read_text().replace("km = 5e8", "km = -5e8")
    p = tmp_path / "bad.toml"
    p.write_text(text)
    line = next(i for i, s in enumerate(text.splitlines(), 1) if s.startswith("km = -5e8"))
    with pytest.raises(ParameterError, match=rf"^system file '{p}', line {line}: invalid key 'mesh\[0\]\.km' = -500000000\.0 \(N/m\)"):
        load_system(p)
    with pytest.raises(ParameterError, match="does not exist"):
        load_system(tmp_path / "none.toml")
    (tmp_path / "broken.toml").write_text("[[body]\n")
    with pytest.raises(ParameterError, match="is not valid TOML"):
        load_system(tmp_path / "broken.toml")


def test_every_key_has_unit_doc_and_default_record():
    for section, keys in LISTS.items():
        for k in keys:
            assert k.doc and isinstance(k.unit, str), (section, k.name)
            if not k.required and k.default is not None:
                k.rule.check(k.name, k.default)  # every default passes its own rule


def test_top_level_exports():
    assert geardyn.System is System and geardyn.load_system is load_system


def test_docs_key_tables_are_current():
    from geardyn.system.describe import BEGIN, END, key_tables_markdown

    doc = (EXAMPLES.parent / "docs" / "systems.md").read_text()
    assert doc.count(BEGIN) == 1 and doc.count(END) == 1
    current = doc[doc.index(BEGIN): doc.index(END) + len(END)]
    assert current == key_tables_markdown(), "docs/systems.md is stale: python -m geardyn.system.describe"


def test_docs_show_the_smallest_file():
    pair = (EXAMPLES / "pair.toml").read_text().rstrip()
    assert pair in (EXAMPLES.parent / "docs" / "systems.md").read_text()
    assert pair in (EXAMPLES.parent / "docs" / "guide" / "trains.md").read_text()  # the user guide (once the README)
    load_system(EXAMPLES / "pair.toml")


def test_describe_lists_every_key_with_unit():
    from geardyn.system.describe import describe_keys

    text = describe_keys()
    for section, keys in LISTS.items():
        assert f"[[{section}]]" in text
        for k in keys:
            assert any(line.split()[:2] == [k.name, k.unit.split()[0] if k.unit else ("dimensionless" if k.numeric else "-")]
                       for line in text.splitlines() if line.strip()), k.name


def test_top_level_poincare_period_and_limits():
    d = seed()
    d["poincare_period"] = 0.075
    s = System.from_dict(d)
    assert s.core_dict()["poincare_period"] == 0.075 and "poincare_period" not in System.from_dict(seed()).core_dict()
    assert load_system_text(s.to_toml()) == s
    assert s.replace({"poincare_period": 0.15}).value("poincare_period") == 0.15
    bad(_with(lambda d: d.update(poincare_period=-1.0)), r"^invalid key 'poincare_period' = -1\.0 \(s\): allowed a finite number > 0")
    bad(_with(lambda d: d["body"][0].update(rho=1e-5)), r"^invalid key 'body\[0\]\.rho' = 1e-05 \(m\): allowed 0 without lateral = true")
    many = _with(lambda d: d.update(mesh=[dict(d["mesh"][0]) for _ in range(33)]))
    bad(many, r"^invalid 'mesh': 33 meshes given, allowed at most 32$")
    d = seed()
    d["torque"][0]["order"] = 0.0  # a constant torque
    assert System.from_dict(d).core_dict()["torques"][0]["order"] == 0.0


def load_system_text(text: str) -> System:
    return System.from_dict(tomllib.loads(text))


def test_sweep_takes_key_paths():
    from geardyn.sweep.spec import _check
    from geardyn.varied import expand

    s = System.from_dict(seed())
    assert expand(s, "mesh.0.er", 1e-5).value("mesh.0.er") == 1e-5
    assert expand(s, "body.gear1.J", 2.0).core_dict()["bodies"][1]["J"] == 2.0
    with pytest.raises(ParameterError, match=r"invalid sweep parameter 'mesh.0.err': unknown key .*did you mean 'er'"):
        _check(s, ("mesh.0.err",), ((1e-5,),))
    with pytest.raises(ParameterError, match="only numeric keys can be swept"):
        _check(s, ("mesh.0.damping",), ((1.0,),))
    with pytest.raises(ParameterError, match=r"invalid key 'mesh\[0\]\.er' = -1\.0 \(m\)"):
        _check(s, ("mesh.0.er",), ((1e-5, -1.0),))


def test_stored_train_parameters_read_back():
    from geardyn.sweep.store import params_from_toml

    s = System.from_dict(seed())
    assert params_from_toml(s.to_toml()) == s
