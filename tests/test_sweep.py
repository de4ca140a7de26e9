"""Sweeps: determinism over threads and Dask workers, resume after a kill,
continuation (hysteresis), the T_r alias, CLI and figures."""

import os
import signal
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import geardyn
from geardyn.cli import main
from geardyn.errors import ParameterError
from geardyn.sweep.run import sweep
from geardyn.sweep.store import open_sweep

FAST = dict(transient_revolutions=20, samples=12)
VARS = ("poincare", "amplitude", "minimum", "maximum", "rms", "contact_losses", "impacts", "motion", "final_state", "K")


def same(a, b):
    for v in VARS:
        assert np.array_equal(a[v].values, b[v].values, equal_nan=True), v


def test_one_and_two_threads_are_bit_identical(preset):
    vals = np.linspace(1e-5, 5e-5, 4)
    same(sweep(preset, "er", vals, workers=1, **FAST), sweep(preset, "er", vals, workers=2, **FAST))


def test_dask_local_cluster_equals_local_run(preset):
    distributed = pytest.importorskip("distributed")
    vals = np.linspace(2e-5, 5e-5, 4)
    local = sweep(preset, "er", vals, workers=1, chunk_size=2, **FAST)
    dist = sweep(preset, "er", vals, dask="local:2", chunk_size=1, **FAST)
    same(local, dist)
    # a scheduler reached by its tcp:// address on loopback, 2 worker processes
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as cluster:
        assert cluster.scheduler_address.startswith("tcp://127.0.0.1")
        remote = sweep(preset, "er", vals, dask=cluster.scheduler_address, chunk_size=1, **FAST)
    same(local, remote)


SCRIPT = textwrap.dedent("""
    import numpy as np, geardyn
    from geardyn.sweep.run import sweep
    p = geardyn.presets.zhou2015()
    sweep(p, "er", np.linspace(0, 5e-5, 24), transient_revolutions=60, samples=12, workers=1, chunk_size=2,
          store={store!r}, progress=True)
""")


def counting(monkeypatch):
    """Counts the points `sweep` computes (every computation goes through run_points on this
    machine, run_chunk on a Dask worker or in a continuation)."""
    sw = sys.modules["geardyn.sweep.run"]  # the module (geardyn.sweep is the function)
    computed = []
    real, real_points = sw.run_chunk, sw.run_points

    def run_chunk(p, spec, points, *a, **k):
        computed.extend(points)
        return real(p, spec, points, *a, **k)

    def run_points(p, spec, points, *a, **k):
        for k_, out in real_points(p, spec, points, *a, **k):
            computed.append(points[k_])
            yield k_, out

    monkeypatch.setattr(sw, "run_chunk", run_chunk)
    monkeypatch.setattr(sw, "run_points", run_points)
    return computed


def test_resume_after_kill_equals_uninterrupted_run(tmp_path, preset, monkeypatch):
    store = tmp_path / "s.zarr"
    proc = subprocess.Popen([sys.executable, "-c", SCRIPT.format(store=str(store))], stderr=subprocess.PIPE, text=True)
    for line in proc.stderr:
        if line.startswith("sweep: 6/24"):
            os.kill(proc.pid, signal.SIGKILL)
            break
    proc.wait()
    partial = open_sweep(store).load()  # readable after the kill
    n_done = int(partial["done"].sum())
    assert 6 <= n_done < 24
    computed = counting(monkeypatch)
    resumed = sweep(preset, "er", np.linspace(0, 5e-5, 24), transient_revolutions=60, samples=12, workers=2,
                    chunk_size=2, store=store, resume=True)
    # the points finished before the kill were kept, not recomputed: only the others were run
    assert len(computed) == 24 - n_done
    done = partial["done"].values
    assert not set(computed) & {(v,) for v in partial["er"].values[done]}
    full = sweep(preset, "er", np.linspace(0, 5e-5, 24), transient_revolutions=60, samples=12, workers=2)
    same(resumed, full)
    assert bool(open_sweep(store)["done"].all())
    # resuming a finished store computes nothing
    computed.clear()
    again = sweep(preset, "er", np.linspace(0, 5e-5, 24), transient_revolutions=60, samples=12, chunk_size=2,
                  store=store, resume=True)
    assert computed == []
    same(again, full)
    with pytest.raises(ParameterError, match="cannot resume"):
        sweep(preset, "er", np.linspace(0, 5e-5, 24), transient_revolutions=61, samples=12, chunk_size=2,
              store=store, resume=True)


def test_follow_shows_hysteresis_near_primary_resonance():
    s = geardyn.presets.kahraman_singh1991()
    ds = sweep(s, "omega", np.linspace(0.6, 1.0, 9), transient_revolutions=100, samples=16, coords=("x",),
               follow=True, spectrum=False)
    up = ds.rms.sel(coord="x", branch="up")
    down = ds.rms.sel(coord="x", branch="down")
    ratio = (down / up).values
    assert ratio.max() > 2.0, ratio  # the jump: a high-amplitude branch coming down, low going up
    assert np.allclose(ratio[[0, -1]], 1.0, rtol=0.05)  # single-valued far from the resonance


def test_load_fluctuation_alias_sets_both_torques(preset):
    ds = sweep(preset.replace(speed_rpm=500), "T_r", [0.0, 600.0], **FAST)
    assert list(ds["T_r"].values) == [0.0, 600.0]
    from geardyn.varied import expand

    q = expand(preset, "T_r", 600.0)
    assert q.Tdr == 600.0 and q.Tlr == 600.0


def test_bad_sweep_input(preset):
    with pytest.raises(ParameterError, match="did you mean 'er'"):
        sweep(preset, "err", [1.0])
    with pytest.raises(ParameterError, match="'eps'"):
        sweep(preset, "eps", [1.2, 2.5])
    with pytest.raises(ParameterError, match="only numeric"):
        sweep(preset, "stiffness", [1.0])


def test_cli_sweep_and_plots(tmp_path):
    store = tmp_path / "s.zarr"
    rc = main(["sweep", "--preset", "zhou2015", "--param", "er", "--range", "1e-5:5e-5:3", "--speed", "800",
               "--transient", "10", "--samples", "8", "--out", str(store), "--quiet", "--netcdf", str(tmp_path / "s.nc")])
    assert rc == 0 and (tmp_path / "s.nc").exists()
    for kind in ("bifurcation", "waterfall"):
        assert main(["plot", str(store), "--kind", kind, "--out", str(tmp_path / f"{kind}.png")]) == 0
        assert (tmp_path / f"{kind}.png").stat().st_size > 5000
    grid = tmp_path / "g.zarr"
    rc = main(["sweep", "--param", "eps,kd_ks", "--range", "1.4:1.7:2", "--range", "1.2,1.8", "--transient", "10",
               "--samples", "8", "--out", str(grid), "--quiet"])
    assert rc == 0
    assert main(["plot", str(grid), "--kind", "map", "--out", str(tmp_path / "map.png")]) == 0
    ds = open_sweep(grid)
    assert ds["motion"].dims == ("eps", "kd_ks")
    r = subprocess.run([sys.executable, "-m", "geardyn.cli", "plot", str(grid), "--kind", "bifurcation", "--out",
                        str(tmp_path / "x.png")], capture_output=True, text=True)
    assert r.returncode == 2 and "one-parameter" in r.stderr and "Traceback" not in r.stderr


def test_looser_transient_reaches_the_same_attractors(preset):
    vals = np.linspace(0, 5e-5, 6)
    kw = dict(transient_revolutions=100, samples=20, workers=2)
    a = sweep(preset, "er", vals, transient_rtol=None, **kw)  # the transient at rtol too
    b = sweep(preset, "er", vals, **kw)  # default: transient at 1e-6
    periodic = a["motion"].values == 0
    assert periodic.any() and (~periodic).any()
    # the same periodic points; the non-periodic ones stay non-periodic (which of quasi-periodic
    # and chaotic the 0-1 test says near K = 0.5 is not a property of the transient)
    assert list(periodic) == list(b["motion"].values == 0)
    # periodic points: the same section points to well within the classification tolerance
    pa = a["poincare"].values[periodic]
    pb = b["poincare"].values[periodic]
    assert np.max(np.abs(pa - pb)) < 1e-6 * np.max(np.abs(pa))


def test_ctrl_c_keeps_finished_chunks_and_says_how_to_resume(tmp_path):
    store = tmp_path / "s.zarr"
    code = textwrap.dedent(f"""
        import sys, numpy as np, geardyn
        from geardyn.cli import main
        sw = sys.modules["geardyn.sweep.run"]
        real = sw.run_points
        def flaky(*a, **k):
            # Ctrl-C as the fifth point comes in (two chunks of 2 are written by then)
            for n, got in enumerate(real(*a, **k)):
                if n == 4:
                    raise KeyboardInterrupt
                yield got
        sw.run_points = flaky
        sys.exit(main(["sweep", "--param", "er", "--range", "0:5e-5:12", "--transient", "5", "--samples", "4",
                       "--workers", "1", "--out", {str(store)!r}, "--quiet"]))
    """)
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 130, r.stderr
    assert "resume" in r.stderr and "Traceback" not in r.stderr
    assert int(open_sweep(store)["done"].sum()) == 4  # two chunks of 2 (one point per thread, 2 at least) finished


def test_cli_sweep_options_give_the_api_results(tmp_path, monkeypatch):
    s = geardyn.presets.kahraman_singh1991()
    omegas = np.linspace(0.6, 1.0, 5)
    base = ["sweep", "--preset", "kahraman_singh1991", "--param", "omega", "--range", "0.6:1.0:5", "--transient", "50",
            "--samples", "8", "--coords", "x", "--quiet"]
    kw = dict(transient_revolutions=50, samples=8, coords=("x",))
    # --follow: continuation up and down
    assert main(base + ["--follow", "--out", str(tmp_path / "f.zarr")]) == 0
    f = open_sweep(tmp_path / "f.zarr")
    assert set(f["rms"].dims) >= {"omega", "branch"}
    same(f, sweep(s, "omega", omegas, follow=True, **kw))
    # --method rk4 (series samples on the step grid: 10 per mesh period at 100 steps)
    assert main(base + ["--method", "rk4", "--steps-per-mesh", "100", "--out", str(tmp_path / "r.zarr")]) == 0
    r = open_sweep(tmp_path / "r.zarr")
    same(r, sweep(s, "omega", omegas, method="rk4", steps_per_mesh=100, series_per_mesh=10, **kw))
    plain = sweep(s, "omega", omegas, **kw)
    assert not np.array_equal(r["poincare"].values, plain["poincare"].values)  # it is another integrator
    # --resume after an interrupt: only the missing chunk is computed
    sw = sys.modules["geardyn.sweep.run"]
    real, seen = sw.run_points, []

    def interrupted(*a, **k):
        # Ctrl-C once, as the third point comes in (one chunk of 2 is written by then)
        for got in real(*a, **k):
            seen.append(1)
            if len(seen) == 3:
                raise KeyboardInterrupt
            yield got

    monkeypatch.setattr(sw, "run_points", interrupted)
    assert main(base + ["--workers", "1", "--out", str(tmp_path / "i.zarr")]) == 130
    assert int(open_sweep(tmp_path / "i.zarr")["done"].sum()) == 2  # one chunk of 2 points
    computed = counting(monkeypatch)
    assert main(base + ["--workers", "1", "--resume", "--out", str(tmp_path / "i.zarr")]) == 0
    assert [c[0] for c in computed] == pytest.approx([0.8, 0.9, 1.0])
    same(open_sweep(tmp_path / "i.zarr"), plain)
    # --dask local:2 (distributed is in the test extra)
    assert main(base + ["--dask", "local:2", "--out", str(tmp_path / "d.zarr")]) == 0
    same(open_sweep(tmp_path / "d.zarr"), plain)


def test_store_keeps_the_mean_speed_of_every_point(tmp_path, preset, capsys):
    """`mean_speed_rpm` is stored per point (units r/min), checksummed like every
    variable and read back by open_sweep bit for bit."""
    store = tmp_path / "s.zarr"
    ds = sweep(preset, "speed_rpm", [700.0, 900.0], transient_revolutions=4, samples=4, workers=1, chunk_size=1,
               store=store)
    back = open_sweep(store)
    assert np.array_equal(back["mean_speed_rpm"].values, ds["mean_speed_rpm"].values)
    assert back["mean_speed_rpm"].attrs["units"] == ds["mean_speed_rpm"].attrs["units"] == "r/min"
    # the default start is on the periodic rigid-body motion: each point turns at its own nominal speed
    dev = np.abs(ds["mean_speed_rpm"].values / np.array([700.0, 900.0]) - 1)
    assert np.all(dev < 5e-6), dev  # measured 3.5e-8 and 8.6e-7
    assert main(["verify", str(store)]) == 0
    assert "intact" in capsys.readouterr().out
    # a flipped byte in its chunk is found like in any other variable
    f = next(p for p in sorted((store / "mean_speed_rpm" / "c").rglob("*")) if p.is_file())
    data = bytearray(f.read_bytes())
    data[len(data) // 2] ^= 0x01
    f.write_bytes(bytes(data))
    assert [p.variable for p in geardyn.verify(store).problems] == ["mean_speed_rpm"]
