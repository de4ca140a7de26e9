"""`geardyn system --describe / --check` and the errors of --system / --set before any run."""

from pathlib import Path

import pytest

from geardyn.cli import main
from geardyn.system.fields import LISTS

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def test_describe_prints_every_key(capsys):
    assert main(["system", "--describe"]) == 0
    out = capsys.readouterr().out
    for section, keys in LISTS.items():
        assert f"[[{section}]]" in out
        assert all(f"  {k.name} " in out for k in keys)
    assert "[speed]" in out and "gravity" in out and "N/m" in out


def test_check_valid_and_invalid(tmp_path, capsys):
    assert main(["system", "--check", str(EXAMPLES / "two_stage.toml")]) == 0
    assert "valid gear train (6 bodies, 0 bearings, 3 shafts, 2 meshes, 2 torques" in capsys.readouterr().out
    bad = tmp_path / "bad.toml"
    bad.write_text((EXAMPLES / "two_stage.toml").read_text().replace('gear_b = "gear4"', 'gear_b = "gaer4"'))
    assert main(["system", "--check", str(bad)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "unknown body 'gaer4' in mesh[1].gear_b (did you mean 'gear4'?)" in err
    assert ", line " in err
    assert main(["system"]) == 2


@pytest.mark.parametrize("args, msg", [
    (["--set", "mesh.0.err=1e-5"], "unknown key 'mesh[0].err' in key path 'mesh.0.err' (did you mean 'er'?)"),
    (["--set", "body.gear1.J=-2"], "invalid key 'body[1].J' = -2.0 (kg m^2): allowed a finite number >= 1e-06"),
    (["--set", "mesh.0.er=1e-5", "--set", "mesh.0.er=2e-5"], "--set mesh.0.er is given twice"),
    (["--set", "speed.rpm=900", "--speed", "800"], "--speed and --set speed.rpm=... both set the speed"),
    (["--preset", "shen2dof"], "--system describes the whole train: give it without --preset and --params"),
])
def test_system_option_errors(args, msg, capsys):
    rc = main(["simulate", "--system", str(EXAMPLES / "zhou2015.toml"), *args])
    err = capsys.readouterr().err
    assert rc == 2 and msg in err and err.count("\n") == 1, err
