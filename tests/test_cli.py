import subprocess
import sys

import pytest
import xarray as xr

from geardyn.cli import main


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


def test_help_on_every_command():
    for cmd in ([], ["simulate"], ["params"]):
        r = run(*cmd, "--help")
        assert r.returncode == 0 and "usage: geardyn" in r.stdout


def test_params_prints_toml(tmp_path):
    r = run("params", "--set", "er=1e-5")
    assert r.returncode == 0 and "er = 1e-05" in r.stdout
    out = tmp_path / "p.toml"
    assert main(["params", "--out", str(out)]) == 0
    assert main(["simulate", "--params", str(out), "--revolutions", "1"]) == 0
