"""What users hit first: progress lines, messages, help texts, CSV exports, parameter tables."""

import csv
import io
import subprocess
import sys

import numpy as np
import pytest

import geardyn
from geardyn.cli import main
from geardyn.progress import Progress


class _TTY(io.StringIO):
    def isatty(self):
        return True


def test_progress_shows_only_on_a_terminal_by_default():
    tty, pipe = _TTY(), io.StringIO()
    for stream in (tty, pipe):
        bar = Progress(1, enabled=None, stream=stream)
        bar.update(1)
    assert "sweep: 1/1 point," in tty.getvalue() and "points/s" in tty.getvalue()
    assert pipe.getvalue() == ""
    forced = io.StringIO()
    Progress(3, enabled=True, stream=forced).update(3)
    assert "3/3 points" in forced.getvalue()


def test_python_sweep_is_quiet_when_not_a_terminal(capsys):
    p = geardyn.presets.zhou2015()
    geardyn.sweep(p, "er", [0.0], transient_revolutions=1, samples=2, spectrum=False, workers=1)
    assert capsys.readouterr().err == ""  # pytest's stderr is not a terminal
    geardyn.sweep(p, "er", [0.0], transient_revolutions=1, samples=2, spectrum=False, workers=1, progress=True)
    assert "1/1 point," in capsys.readouterr().err


def test_simulate_without_outputs_says_nothing_is_saved(capsys, tmp_path):
    assert main(["simulate", "--revolutions", "1"]) == 0
    out = capsys.readouterr().out
    assert "to t = 0.075 s;" in out and "nothing saved" in out
    assert main(["simulate", "--revolutions", "1", "--csv", str(tmp_path / "t.csv")]) == 0
    assert "nothing saved" not in capsys.readouterr().out


def _read_csv(path):
    lines = path.read_text().splitlines()
    assert lines[0].startswith("# geardyn ")
    return list(csv.reader(lines[1:]))


def test_trajectory_csv_matches_the_trajectory(tmp_path):
    p = geardyn.presets.zhou2015()
    path = tmp_path / "t.csv"
    assert main(["simulate", "--revolutions", "1", "--csv", str(path)]) == 0
    rows = _read_csv(path)
    header, body = rows[0], np.array(rows[1:], dtype=float)
    traj = geardyn.simulate(p, revolutions=1)
    assert header[0] == "t (s)" and "y1 (m)" in header and "dy1 (m/s)" in header and "mesh_force (N)" in header
    assert body.shape == (len(traj), 1 + len(traj.names))
    np.testing.assert_array_equal(body[:, header.index("y1 (m)")], traj["y1"])  # repr round-trips floats exactly
    # an existing export is replaced only with --overwrite; a foreign file never
    assert main(["simulate", "--revolutions", "1", "--csv", str(path)]) == 2
    assert main(["simulate", "--revolutions", "1", "--csv", str(path), "--overwrite"]) == 0
    foreign = tmp_path / "mine.csv"
    foreign.write_text("a,b\n1,2\n")
    assert main(["simulate", "--revolutions", "1", "--csv", str(foreign), "--overwrite"]) == 2
    assert foreign.read_text() == "a,b\n1,2\n"


def test_sweep_summary_csv(tmp_path, capsys):
    store, path = tmp_path / "s.zarr", tmp_path / "s.csv"
    assert main(["sweep", "--param", "er", "--range", "0:4e-5:2", "--transient", "2", "--samples", "4",
                 "--coords", "y1,dy1", "--out", str(store), "--csv", str(path), "--quiet"]) == 0
    assert "(2 points)" in capsys.readouterr().out
    rows = _read_csv(path)
    header, body = rows[0], rows[1:]
    from geardyn.sweep.store import open_sweep

    ds = open_sweep(store)
    assert header[0] == "er (m)" and "y1 rms (m)" in header and "dy1 max (m/s)" in header
    assert len(body) == 2
    col = header.index("y1 rms (m)")
    np.testing.assert_array_equal([float(r[col]) for r in body], ds["rms"].sel(coord="y1").values)
    assert [int(r[header.index("motion code")]) for r in body] == ds["motion"].values.tolist()


def test_one_point_is_singular(tmp_path, capsys):
    assert main(["sweep", "--param", "er", "--range", "1e-5", "--transient", "1", "--samples", "2",
                 "--out", str(tmp_path / "one.zarr"), "--quiet"]) == 0
    assert "(1 point)" in capsys.readouterr().out


def _help(*args):
    r = subprocess.run([sys.executable, "-m", "geardyn.cli", *args, "--help"], capture_output=True, text=True)
    return " ".join(r.stdout.split())


def test_help_texts_state_defaults():
    assert "bifurcation (default)" in _help("plot")
    assert "about 2 minutes" in _help("reproduce")


def test_parameter_table_and_toml_header():
    table = geardyn.presets.kahraman_singh1991().describe().splitlines()
    assert table[0].split()[:3] == ["field", "value", "unit"]
    model_row = next(r for r in table if r.startswith("model"))
    assert "dimensionless" not in model_row.split("model:")[0]  # a string choice has no unit
    assert "SI units" not in geardyn.presets.kahraman_singh1991().to_toml().splitlines()[0]
    assert "SI units" in geardyn.presets.zhou2015().to_toml().splitlines()[0]


def test_choice_errors_do_not_call_strings_dimensionless():
    with pytest.raises(ValueError) as e:
        geardyn.presets.zhou2015().replace(model="nope")
    assert "dimensionless" not in str(e.value)
    with pytest.raises(ValueError) as e:
        geardyn.presets.kahraman_singh1991().replace(zeta=-1.0)
    assert "(dimensionless)" in str(e.value)
