"""A local sweep streams its points from the core's threads (`_core.sweep_stream`) and
reduces each one as it arrives, while the threads integrate the next (`run_points`): the
results are those of the chunk path (`run_chunk`, a Dask worker's task) bit for bit,
whatever the thread count and the finish; every point comes exactly once; closing the
stream, or Ctrl-C while it waits, stops the points still running."""

from __future__ import annotations

import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pytest

import geardyn
from geardyn import _core
from geardyn.model import compiled
from geardyn.sweep import run
from geardyn.sweep.spec import grid_points, make_spec

P = geardyn.presets.zhou2015()
VALUES = np.linspace(0, 5e-5, 201)[::40]  # periodic, quasi-periodic and chaotic points of Fig. 5
KW = dict(transient_revolutions=40, samples=24, coords=("y1",))


def same(a: dict, b: dict) -> None:
    assert sorted(a) == sorted(b)
    for k in a:
        assert np.array_equal(np.asarray(a[k]), np.asarray(b[k]), equal_nan=k != "error"), k


@pytest.mark.parametrize("finish", ["brute_force", "fast"])
def test_streamed_points_are_the_chunk_results_whatever_the_threads(finish):
    spec = make_spec(P, "er", VALUES, finish=finish, **KW)
    points = grid_points(spec)
    want = run.run_chunk(P, spec, points, threads=2)
    for workers in (1, 2, 3):
        got = list(run.run_points(P, spec, points, workers))
        assert sorted(k for k, _ in got) == list(range(len(points)))  # each point once
        for k, out in got:
            same(out, want[k])
    # and the whole sweep, stored or not
    ds = geardyn.sweep(P, "er", VALUES, finish=finish, workers=2, progress=False, **KW)
    assert np.array_equal(ds["poincare"].values, np.stack([w["poincare"] for w in want]))


def _stream(models, threads=1):
    spec = make_spec(P, "er", [0.0], **KW)
    args, kw = run.sweep_plan(P, spec).core_args(spec)
    return _core.sweep_stream([compiled(m) for m in models], *args, **kw, threads=threads)


def test_a_closed_stream_stops_and_ends_its_iteration():
    models = [P.replace(er=e) for e in np.linspace(1e-5, 4e-5, 8)]
    s = _stream(models)
    k, first = next(s)
    assert k == 0 and first["error"] is None
    t = time.monotonic()
    s.close()
    assert time.monotonic() - t < 2.0  # the running point stops at its next interrupt check (measured 0.01 s)
    with pytest.raises(StopIteration):
        next(s)
    s.close()  # again: nothing to do


def test_ctrl_c_while_the_stream_waits_stops_its_points_promptly():
    code = textwrap.dedent("""
        import numpy as np, geardyn
        from geardyn.sweep import run
        from geardyn.sweep.spec import grid_points, make_spec
        p = geardyn.presets.zhou2015()
        spec = make_spec(p, "er", np.linspace(1e-5, 4e-5, 6), transient_revolutions=4000, samples=4, coords=("y1",))
        it = run.run_points(p, spec, grid_points(spec), 2)
        print("ready", flush=True)
        try:
            next(it)
            print("returned", flush=True)
        except geardyn.Interrupted as e:
            print("Interrupted:", e, flush=True)
    """)
    pr = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert pr.stdout.readline().strip() == "ready"
        time.sleep(1.0)
        t = time.monotonic()
        pr.send_signal(signal.SIGINT)
        line = pr.stdout.readline()
        assert time.monotonic() - t < 2.0  # signals are checked every 0.1 s while the stream waits
        assert line.startswith("Interrupted: sweep interrupted"), line + pr.stderr.read()
        pr.communicate(timeout=30)
    finally:
        pr.kill()
    assert pr.returncode == 0
