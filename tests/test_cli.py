import subprocess
import sys

import pytest
import xarray as xr

from geardyn.cli import main
from geardyn.sweep.store import open_sweep


def run(*args):
    return subprocess.run([sys.executable, "-m", "geardyn.cli", *args], capture_output=True, text=True)


def test_simulate_writes_netcdf_and_plots(tmp_path):
    out = tmp_path / "run.nc"
    rc = main(["simulate", "--preset", "zhou2015", "--set", "er=4.8e-5", "--speed", "800", "--revolutions", "2",
               "--transient", "1", "--method", "rk4", "--out", str(out), "--plot", str(tmp_path / "fig")])
    assert rc == 0
    ds = xr.open_dataset(out)
    assert "y1" in ds and "delta" in ds and ds.sizes["time"] == 2 * 20 * 200 + 1
    assert "er = 4.8e-05" in ds.attrs["params_toml"]
    assert ds["time"].values[0] == pytest.approx(60 / 800)
    assert (tmp_path / "fig" / "waveform.png").stat().st_size > 1000
    assert (tmp_path / "fig" / "phase_portrait.png").exists()


@pytest.mark.parametrize(
    "args,fragment",
    [
        (["simulate", "--set", "er=abc"], "invalid parameter 'er'"),
        (["simulate", "--set", "err=1"], "did you mean 'er'"),
        (["simulate", "--set", "eps=3"], "allowed a finite number > 1 and < 2"),
        (["simulate", "--preset", "zhou"], "unknown preset"),
        (["simulate", "--params", "/nonexistent.toml"], "does not exist"),
        (["simulate", "--revolutions", "-1"], "'revolutions'"),
        (["simulate", "--steps-per-mesh", "0"], "'steps_per_mesh'"),
        (["simulate", "--set", "Tlm=100"], "Tlm"),
    ],
)
def test_user_errors_exit_nonzero_without_traceback(args, fragment):
    r = run(*args)
    assert r.returncode == 2
    assert fragment in r.stderr
    assert "Traceback" not in r.stderr
    assert r.stderr.count("\n") == 1


COMMANDS = ("simulate", "analyze", "sweep", "plot", "reproduce", "params")


def test_help_on_every_command(capsys):
    r = run("--help")
    assert r.returncode == 0 and "usage: geardyn" in r.stdout
    for cmd in COMMANDS:
        assert f"    {cmd}" in r.stdout  # listed with its one-line help
    parser_options = {"simulate": "--revolutions", "analyze": "--lyapunov-periods", "sweep": "--follow",
                      "plot": "--kind", "reproduce": "--quick", "params": "--describe"}
    for cmd in COMMANDS:
        with pytest.raises(SystemExit) as e:
            main([cmd, "--help"])
        out = capsys.readouterr().out
        assert e.value.code == 0, cmd
        assert out.startswith(f"usage: geardyn {cmd}") and parser_options[cmd] in out, cmd
    # no command: the overview, and a user-error exit
    assert main([]) == 2


def test_integration_failure_exits_3_with_one_line(capsys):
    # RK4 beyond its stability limit: one step per mesh period is w dt = 12 for the mesh mode
    assert main(["simulate", "--method", "rk4", "--steps-per-mesh", "1", "--revolutions", "10"]) == 3
    err = capsys.readouterr().err
    assert err.startswith("geardyn: integration failed: non-finite state at t = ")
    assert err.count("\n") == 1 and "Traceback" not in err


def test_failed_sweep_points_exit_3_and_are_stored(tmp_path, capsys):
    store = tmp_path / "f.zarr"
    rc = main(["sweep", "--method", "rk4", "--steps-per-mesh", "1", "--param", "er", "--range", "1e-5,2e-5",
               "--transient", "10", "--samples", "4", "--out", str(store), "--quiet"])
    assert rc == 3
    assert "2 points, 2 failed" in capsys.readouterr().out
    ds = open_sweep(store)
    assert list(ds["motion"].values) == [-1, -1] and all("non-finite state" in e for e in ds["error"].values)


def test_params_describe_lists_every_field(capsys):
    from geardyn.params import GearParams, SdofParams

    for preset, cls in (("zhou2015", GearParams), ("kahraman_singh1991", SdofParams)):
        assert main(["params", "--preset", preset, "--set", "b=2e-5" if cls is GearParams else "b=0.5", "--describe"]) == 0
        rows = {line.split()[0]: line for line in capsys.readouterr().out.splitlines() if line.strip()}
        for name in cls.field_names():
            info = cls.field_info(name)
            assert name in rows, name
            assert info["doc"] in rows[name], name
            if info["unit"]:
                assert f" {info['unit']} " in rows[name], name
        assert rows["b"].split()[1] == ("2e-05" if cls is GearParams else "0.5")  # the value after --set


def test_params_prints_toml(tmp_path):
    r = run("params", "--set", "er=1e-5")
    assert r.returncode == 0 and "er = 1e-05" in r.stdout
    out = tmp_path / "p.toml"
    assert main(["params", "--out", str(out)]) == 0
    assert main(["simulate", "--params", str(out), "--revolutions", "1"]) == 0
