"""Inputs and outputs that used to end in a crash, a traceback, a hang or a silent wrong
answer (issue 25): each refused up front with one clear error naming what to change."""

from __future__ import annotations

import importlib
import math
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import geardyn
from geardyn.errors import OutputTooLarge, ParameterError

simulate_module = importlib.import_module("geardyn.analysis.simulate")
ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"


def cli(*args: str, timeout: float = 60) -> subprocess.CompletedProcess:
    """The command line in a process of its own (a crash, an abort or a hang must not take pytest with it)."""
    return subprocess.run([sys.executable, "-m", "geardyn.cli", *args], capture_output=True, text=True,
                          timeout=timeout, cwd=ROOT)


def one_line_refusal(r: subprocess.CompletedProcess, *fragments: str) -> str:
    assert r.returncode == 2, (r.returncode, r.stderr[-2000:])
    assert "Traceback" not in r.stderr and "panicked" not in r.stderr, r.stderr[-2000:]
    for f in fragments:
        assert f in r.stderr, r.stderr
    return r.stderr


# ---------------------------------------------------------------- memory budgets above the machine

def test_a_budget_above_the_machine_is_refused_before_the_run(monkeypatch):
    # before: `max_output_bytes = 60e9` passed the budget check, and the 35.8 GiB trajectory of
    # two_stage.toml (1000 revolutions, 10000 samples per mesh) was allocated until "memory
    # allocation of ... bytes failed" aborted the process (SIGABRT) on a machine of 23 GiB.
    # Here the machine is given 16 GiB (half of it usable), whatever this one has.
    monkeypatch.setattr(simulate_module, "memory_limit", lambda: 8 << 30)
    s = geardyn.load_system(EXAMPLES / "two_stage.toml")
    t = time.monotonic()
    with pytest.raises(OutputTooLarge, match=r"35\.8 GiB.*half of this machine's memory \(16 GiB; max_output_bytes = "
                                              r"55\.9 GiB cannot raise that\).*lower samples_per_mesh"):
        geardyn.simulate(s, revolutions=1000, samples_per_mesh=10_000, max_output_bytes=60e9)
    assert time.monotonic() - t < 5
    # natural step ends (no samples_per_mesh): the output limit is the machine's, not the budget
    seen = {}
    real = simulate_module.compiled

    class Spy:
        def __init__(self, m):
            self.m = m

        def __getattr__(self, name):
            return getattr(self.m, name)

        def record_after_transient(self, *a, **k):
            seen["max_outputs"] = k["max_outputs"]
            return self.m.record_after_transient(*a, **k)

    monkeypatch.setattr(simulate_module, "compiled", lambda p: Spy(real(p)))
    monkeypatch.setattr(simulate_module, "memory_limit", lambda: 1 << 20)
    geardyn.simulate(geardyn.presets.zhou2015().replace(er=1.1e-5), revolutions=0.01, samples_per_mesh=None,
                     max_output_bytes=60e9)
    per_output = 8 * (1 + 16 + len(geardyn.model.model_info(geardyn.presets.zhou2015())["observable_names"]) + 1)
    assert seen["max_outputs"] == (1 << 20) // per_output


def test_memory_limit_is_half_the_physical_memory():
    # an independent reading of the machine's memory: /proc/meminfo (kB)
    meminfo = Path("/proc/meminfo")
    if not meminfo.exists():
        pytest.skip("no /proc/meminfo")
    total = int(next(line for line in meminfo.read_text().splitlines() if line.startswith("MemTotal")).split()[1]) * 1024
    # MemTotal leaves out the kernel's reserved pages: a few percent below the physical pages
    assert 0.45 * total < simulate_module.memory_limit() < 0.55 * total / 0.95


def test_the_command_line_refuses_a_budget_above_the_machine():
    r = cli("simulate", "--system", str(EXAMPLES / "two_stage.toml"), "--revolutions", "1000000",
            "--samples-per-mesh", "10000", "--max-output", "1000TB", "--out", "never.nc")
    one_line_refusal(r, "half of this machine's memory", "--samples-per-mesh")
    assert not (ROOT / "never.nc").exists()


# ---------------------------------------------------------------- size refusals come first

def test_a_sweep_too_large_for_memory_is_refused_within_a_second():
    # before: a 1,000,000-value sweep with 100,000 samples was refused after 150 s (every point
    # validated first); 1e8 values (a range, so the test itself holds none of them) were not
    # refused within 120 s
    p = geardyn.presets.zhou2015()
    for values in (np.linspace(1e-5, 5e-5, 1_000_000), range(10**8)):
        t = time.monotonic()
        with pytest.raises(ParameterError, match=r"the sweep's results need about .* GB .*more than half of this "
                                                 r"machine's memory.*fewer --samples"):
            geardyn.sweep(p, "er", values, samples=100_000, transient_revolutions=10)
        assert time.monotonic() - t < 1.0, f"{time.monotonic() - t:.2f} s"
    t = time.monotonic()
    with pytest.raises(ParameterError, match="more than half of this machine's memory"):  # a grid of 1e4 x 1e4
        geardyn.sweep(p, ("er", "speed_rpm"), (range(10**4), range(10**4)), samples=1000, transient_revolutions=10)
    assert time.monotonic() - t < 1.0, f"{time.monotonic() - t:.2f} s"


# ---------------------------------------------------------------- contradictory continuation steps

PAIR = ["--preset", "kahraman_singh1991", "--set", "k_cos=[]", "--set", "ft=[0.1]"]


def test_contradictory_continuation_steps_are_an_error(tmp_path, capsys):
    # before: `--ds 0.5 --ds-max 0.1` was run as ds_max = 0.5: 3 points, both folds of the
    # Kahraman-Singh response (0.585, 0.731) missed, exit 0
    from geardyn.cli import main

    out = tmp_path / "frc.zarr"
    assert main(["continue", *PAIR, "--param", "omega", "--range", "0.5:0.8", "--ds", "0.5", "--ds-max", "0.1",
                 "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "'ds' (--ds) = 0.5" in err and "ds_max (--ds-max) = 0.1" in err and err.count("\n") == 1, err
    assert not out.exists()
    p = geardyn.presets.kahraman_singh1991()
    for kw, says in (({"ds": 0.5, "ds_max": 0.1}, "ds_max (--ds-max) = 0.1"),
                     ({"ds": 1e-6, "ds_min": 1e-5}, "ds_min = 1e-05"),
                     ({"ds_min": 0.2, "ds_max": 0.1, "ds": 0.15}, "'ds_min' = 0.2: allowed ds_min <= ds_max")):
        with pytest.raises(ParameterError, match=re.escape(says)):
            geardyn.continuation(p, "omega", 0.5, 0.8, **kw)


# ---------------------------------------------------------------- files that never end or nest without end

READERS = {  # what reads the file, as the command line reads it
    "system file": lambda path: geardyn.load_system(path),
    "parameter file": lambda path: geardyn.load_params(path),
    "geometry file": lambda path: _read_geometry(path),
}


def _read_geometry(path):
    from geardyn.system.load import read_toml

    return read_toml(path, what="geometry file")


@pytest.mark.parametrize("what", READERS)
@pytest.mark.parametrize("text", ["a = " + "[" * 50_000 + "]" * 50_000,
                                  "a = " + "{b = " * 20_000 + "1" + "}" * 20_000,
                                  "a = " + "[" * 100 + "]" * 100],
                         ids=["arrays 50000 deep", "inline tables 20000 deep", "arrays 100 deep"])
def test_values_nested_without_end_are_refused(tmp_path, what, text):
    # before: RecursionError (a traceback at the command line) for the first two; the third
    # parsed, and its value met checks written for numbers and lists of numbers
    f = tmp_path / "deep.toml"
    f.write_text(text)
    with pytest.raises(ParameterError, match=rf"{what} '.*deep.toml'.* nested more than 32 levels deep"):
        READERS[what](f)


@pytest.fixture
def deadline():
    """Ends a test that blocks (an open() of a FIFO without a writer) after 10 s, as a failure."""
    def expired(signum, frame):
        raise TimeoutError("still reading after 10 s")

    old = signal.signal(signal.SIGALRM, expired)
    signal.alarm(10)
    yield
    signal.alarm(0)
    signal.signal(signal.SIGALRM, old)


@pytest.mark.parametrize("what", READERS)
@pytest.mark.parametrize("device", ["/dev/zero", "/dev/urandom", "fifo"])
def test_devices_and_fifos_are_refused_at_once(tmp_path, what, device, deadline):
    # before: /dev/zero and /dev/urandom (st_size 0) were read until memory ran out; a FIFO
    # without a writer blocked forever in open()
    if device == "fifo":
        device = tmp_path / "pipe.toml"
        os.mkfifo(device)
    elif not os.path.exists(device):
        pytest.skip(f"no {device}")
    t = time.monotonic()
    with pytest.raises(ParameterError, match=rf"{what} '{re.escape(str(device))}' is not a regular file"):
        READERS[what](device)
    assert time.monotonic() - t < 1


def test_a_file_is_read_to_its_limit_plus_one_byte_only(tmp_path, monkeypatch):
    # a file larger than the limit is refused from its size, unread; one that grows while it is
    # read (its size said small: here fstat is made to say 10 bytes) is cut at the limit + 1 byte
    params_module = importlib.import_module("geardyn.params")
    f = tmp_path / "big.toml"
    f.write_text("z1 = 20\n" + "# comment\n" * 200_000)  # 2 MB
    with pytest.raises(ParameterError, match=r"parameter file '.*big.toml' is 2000008 bytes: allowed at most 1048576"):
        geardyn.load_params(f)
    reads = []
    real_read, real_fstat = os.read, os.fstat

    class Small:
        def __init__(self, st):
            self.st_mode, self.st_size = st.st_mode, 10

    monkeypatch.setattr(params_module.os, "fstat", lambda fd: Small(real_fstat(fd)))
    monkeypatch.setattr(params_module.os, "read", lambda fd, n: reads.append(n) or real_read(fd, n))
    with pytest.raises(ParameterError, match=r"grew past 1048576 bytes while it was read"):
        geardyn.load_params(f)
    assert sum(reads) == params_module.MAX_TOML_BYTES + 1


def test_the_command_line_refuses_a_fifo_and_deep_nesting_in_one_line(tmp_path):
    fifo = tmp_path / "pipe.toml"
    os.mkfifo(fifo)
    deep = tmp_path / "deep.toml"
    deep.write_text("a = " + "[" * 50_000 + "]" * 50_000)
    for args in (["system", "--check", str(fifo)], ["system", "--check", str(deep)],
                 ["mesh", "--geometry", str(deep)], ["params", "--params", str(deep)],
                 ["params", "--params", "/dev/zero"]):
        r = cli(*args, timeout=30)
        one_line_refusal(r)
        assert r.stderr.count("\n") == 1, r.stderr


# ---------------------------------------------------------------- every output path checked before any work

GEOMETRY = str(EXAMPLES / "gear_geometry.toml")
SIM = ["simulate", "--revolutions", "2"]
SWEEP_SMALL = ["sweep", "--param", "er", "--range", "1e-5:2e-5:2", "--transient", "2", "--samples", "4", "--quiet"]


def _unwritable_cases(tmp_path: Path):
    afile = tmp_path / "afile"
    afile.write_text("not a folder\n")
    t = str(tmp_path)
    cases = []
    for where, why in ((f"{afile}/x", "is not a folder"), ("/proc/x", "cannot be written")):
        cases += [
            (SIM + ["--csv", where + ".csv"], "--csv", why),
            (SIM + ["--out", where + ".nc"], "--out", why),
            (SWEEP_SMALL + ["--out", f"{t}/s.zarr", "--netcdf", where + ".nc"], "--netcdf", why),
            (SWEEP_SMALL + ["--out", f"{t}/s.zarr", "--csv", where + ".csv"], "--csv", why),
            (SWEEP_SMALL + ["--out", where + ".zarr"], "--out", why),
            (["mesh", "--geometry", GEOMETRY, "--json", where + ".json"], "--json", why),
            (["mesh", "--geometry", GEOMETRY, "--plot", where + ".png"], "--plot", why),
        ]
    cases += [
        (SIM + ["--out", f"{t}/same.nc", "--csv", f"{t}/same.nc"], "--csv", "--out and --csv name the same file"),
        (SWEEP_SMALL + ["--out", f"{t}/s.zarr", "--csv", f"{t}/s.zarr"], "--csv", "--out and --csv name the same"),
        (SWEEP_SMALL + ["--out", f"{t}/same.nc", "--netcdf", f"{t}/same.nc"], "--netcdf", "--out and --netcdf name the"),
        (SWEEP_SMALL + ["--out", f"{t}/s.zarr", "--netcdf", f"{t}/x.nc", "--csv", f"{t}/./x.nc"], "--csv",
         "--netcdf and --csv name the same file"),
    ]
    return cases


def test_unwritable_and_colliding_outputs_are_refused_before_any_work(tmp_path, capsys):
    # before: the run was done first ("simulated 2001 outputs ...", "wrote s3.zarr (2 points)"), then
    # "geardyn: error: [Errno 2] No such file or directory: '/proc/.x.tmp-25148-ecb3c0ea.csv'" (a raw
    # errno naming a temporary), or "[Errno 20] Not a directory: 'afile/.x.tmp-...csv'"; for colliding
    # paths the first file was written, then "--csv 'same.nc' exists (a file geardyn did not write)"
    from geardyn.cli import main

    for args, option, why in _unwritable_cases(tmp_path):
        before = sorted(p.name for p in tmp_path.iterdir())
        rc = main(args)
        out, err = capsys.readouterr()
        assert rc == 2, (args, out, err)
        assert err.count("\n") == 1 and option in err and why in err, (args, err)
        assert ".tmp-" not in err and "Errno" not in err, err
        assert "simulated" not in out and "wrote" not in out and "TE " not in out, (args, out)
        assert sorted(p.name for p in tmp_path.iterdir()) == before, args  # nothing written


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into a read-only folder")
def test_a_read_only_folder_is_refused_before_any_work(tmp_path, capsys):
    from geardyn.cli import main

    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o500)
    try:
        assert main(SIM + ["--csv", str(ro / "x.csv")]) == 2
        out, err = capsys.readouterr()
        assert "--csv" in err and "cannot be written" in err and "simulated" not in out
    finally:
        ro.chmod(0o700)


# ---------------------------------------------------------------- physically impossible trains and pairs

def _train(meshes: list[tuple[str, str]], teeth=None) -> dict:
    names = sorted({n for m in meshes for n in m})
    teeth = teeth or {n: 20 + 10 * i for i, n in enumerate(names)}
    return {
        "speed": {"body": names[0], "rpm": 1000.0},
        "body": [{"name": n, "kind": "gear", "J": 0.01, "base_radius": 0.0025 * teeth[n], "teeth": teeth[n]}
                 for n in names],
        "mesh": [{"gear_a": a, "gear_b": b, "km": 2e8, "cm": 300.0, "b": 1e-5} for a, b in meshes],
        "torque": [{"body": names[0], "mean": 50.0}, {"body": names[-1], "mean": -50.0 * teeth[names[-1]] / teeth[names[0]]}],
    }


def test_an_odd_loop_of_external_meshes_is_refused(tmp_path, capsys):
    # before: three gears meshing in a triangle passed `system --check`, and `modes` reported a
    # free rotation of a train that cannot turn (each external mesh reverses the sense of rotation:
    # around a loop of 3 the first gear would have to turn against itself)
    from geardyn.system.system import System

    with pytest.raises(ParameterError, match=r"mesh\[2\].*closes a loop of 3 external meshes \(mesh\[0\], mesh\[1\], "
                                             r"mesh\[2\]\) through 'a', 'b', 'c'.*locks the train"):
        System.from_dict(_train([("a", "b"), ("b", "c"), ("c", "a")]))
    with pytest.raises(ParameterError, match=r"a loop of 5 external meshes"):
        System.from_dict(_train([("a", "b"), ("b", "c"), ("c", "d"), ("d", "e"), ("e", "a")]))
    # an even loop turns (each gear's sense is fixed around it), and so do chains and trees
    for meshes in ([("a", "b"), ("b", "c"), ("c", "d"), ("d", "a")], [("a", "b"), ("b", "c"), ("b", "d")]):
        System.from_dict(_train(meshes))
    import tomli_w
    f = tmp_path / "triangle.toml"
    f.write_text(tomli_w.dumps(_train([("a", "b"), ("b", "c"), ("c", "a")])))
    from geardyn.cli import main

    assert main(["system", "--check", str(f)]) == 2
    err = capsys.readouterr().err
    assert "locks the train" in err and err.count("\n") == 1


def _geometry(**changes) -> dict:
    g = {"module": 0.003, "teeth": [20, 40], "face_width": 0.02, "torque": 100.0}
    g.update(changes)
    return {k: v for k, v in g.items() if v is not None}


def test_a_modulus_in_the_wrong_unit_and_an_impossible_torque_are_refused():
    # before: youngs_modulus = 206 (GPa typed as Pa) and torque = 1e30 were accepted, and gave a
    # loaded TE of 3.8e9 um and 3.8e28 um
    from geardyn.geometry.keys import parse

    with pytest.raises(ParameterError, match=r"'youngs_modulus' = 206 \(Pa\): allowed 1e\+09 to 1\.2e\+12 Pa .*GPa "
                                             r"typed as Pa\? 206 GPa = 2\.06e\+11 Pa"):
        parse(_geometry(youngs_modulus=206))
    with pytest.raises(ParameterError, match=r"MPa typed as Pa\? 206000 MPa = 2\.06e\+11 Pa"):
        parse(_geometry(youngs_modulus=206_000))
    parse(_geometry(youngs_modulus=3e9, torque=20.0))  # a polymer gear (POM, nylon: 2-3.5 GPa)
    # the tooth's strength: the nominal stress F_t / (b m) at the reference circle at most 1 % of E
    # (steel: 2.06 GPa, far beyond any tooth root's strength); here F_t = T / (m z1 / 2)
    t_max = 0.01 * 2.06e11 * 0.02 * 0.003 * (0.003 * 20 / 2)
    with pytest.raises(ParameterError, match=r"'torque' = 1e\+30 \(N m\): allowed at most 3\.71e\+03 N m"):
        parse(_geometry(torque=1e30))
    assert t_max == pytest.approx(3708, rel=1e-3)
    parse(_geometry(torque=0.99 * t_max))
    with pytest.raises(ParameterError, match=r"'torque'"):
        parse(_geometry(torque=1.01 * t_max))
    with pytest.raises(ParameterError, match=r"allowed at most 54 N m"):  # with POM's 3 GPa: 0.01 E b m r
        parse(_geometry(torque=100.0, youngs_modulus=3e9))


def test_a_spall_off_the_path_of_contact_is_refused():
    # before: a [spall] starting beyond the end of contact was accepted and changed nothing
    from geardyn.geometry.keys import parse

    g = parse(_geometry()).pair
    path = g.contact_length  # A to E; an independent value: sqrt(ra1^2 - rb1^2) + sqrt(ra2^2 - rb2^2) - a_w sin(alpha_w)
    ra, rb = g.tip_radius, g.base_radius
    a_w, alpha = 0.003 * 60 / 2, math.radians(20.0)
    assert path == pytest.approx(math.sqrt(ra[0]**2 - rb[0]**2) + math.sqrt(ra[1]**2 - rb[1]**2) - a_w * math.sin(alpha),
                                 rel=1e-12)
    with pytest.raises(ParameterError, match=rf"'spall.start' = 0.05 \(m\): allowed less than the length of the path "
                                             rf"of contact, {path:.6g} m"):
        parse(_geometry(spall={"start": 0.05, "length": 0.002, "width": 0.005}))
    on = parse(_geometry(spall={"start": 0.5 * path, "length": 0.002, "width": 0.005}))
    healthy = on.stiffness(healthy=True).stiffness
    assert np.min(on.stiffness().stiffness) < np.min(healthy)  # a spall on the path lowers the stiffness
    with pytest.raises(ParameterError, match=r"'spall.width' = 0.03 \(m\): allowed less than the face width 0.02 m"):
        parse(_geometry(spall={"start": 0.0, "length": 0.002, "width": 0.03}))


@pytest.mark.parametrize("change, says", [
    ("planet_angles_deg = [0.0, 1.0, 2.0, 180.0]", "planet 1 cannot be assembled"),
    ("planet_angles_deg = [0.0, 3.6, 7.2, 180.0]", "the tip circles of planets 0 and 1 overlap"),
    ("planets = 16", "equally spaced planets can be assembled only if"),
    ("planet_angles_deg = [" + ", ".join(f"{a:.1f}" for a in (0.0, 21.6, 43.2, 68.4, 90.0, 111.6, 136.8, 158.4, 180.0,
                                                              201.6, 223.2, 248.4, 270.0, 291.6, 316.8, 338.4)) + "]",
     "overlap"),
])
def test_planets_that_cannot_be_built_are_refused_by_system_check(tmp_path, capsys, change, says):
    # before: planets at 0/1/2 degrees, or 16 planets that cannot fit on the carrier, passed
    from geardyn.cli import main

    text = (EXAMPLES / "planetary_stage.toml").read_text()
    key = change.split(" = ")[0]
    if key == "planet_angles_deg":
        n = change.count(",") + 1
        text = text.replace("\nplanets = 4", f"\nplanets = {n}\n{change}", 1)
    else:
        text = text.replace("\nplanets = 4", f"\n{change}", 1)
    assert change.split(" = ")[1][:5] in text
    f = tmp_path / "stage.toml"
    f.write_text(text)
    assert main(["system", "--check", str(f)]) == 2
    err = capsys.readouterr().err
    assert says in err and f"planetary[0].{key}" in err and err.count("\n") == 1, err
