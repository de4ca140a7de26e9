"""A sweep holds BLAS to one thread while it runs and reduces its points (an idle BLAS pool
spins on the cores the core's threads integrate on: the Fig. 5 sweep's fast finish took 90 s
of CPU time on 2 cores with the default pool, 70 s with one thread), and gives the pool back
as it was; the results do not depend on it."""

import numpy as np
from threadpoolctl import threadpool_info, threadpool_limits

import geardyn
from geardyn.sweep import run
from geardyn.sweep.spec import grid_points, make_spec

P = geardyn.presets.zhou2015()
KW = dict(transient_revolutions=2, samples=4, coords=("y1",), progress=False)


def blas_threads() -> list[int]:
    return [i["num_threads"] for i in threadpool_info() if i["user_api"] == "blas"]


def test_blas_is_one_thread_while_points_are_reduced_and_restored_after(monkeypatch):
    assert blas_threads(), "numpy's BLAS is not seen by threadpoolctl"
    seen = []
    real_reduce = run._reduce

    def spy(*args, **kwargs):
        seen.append(blas_threads())
        return real_reduce(*args, **kwargs)

    monkeypatch.setattr(run, "_reduce", spy)
    with threadpool_limits(limits=2, user_api="blas"):
        before = blas_threads()
        ds = geardyn.sweep(P, "er", [1e-5, 2e-5], workers=1, **KW)
        after = blas_threads()
    assert seen and all(n == [1] * len(n) for n in seen), seen
    assert after == before
    # the same numbers as the chunk's work run with the pool as it was
    monkeypatch.setattr(run, "_reduce", real_reduce)
    spec = make_spec(P, "er", [1e-5, 2e-5], transient_revolutions=2, samples=4, coords=("y1",))
    with threadpool_limits(limits=2, user_api="blas"):
        pts = run._run_chunk(P, spec, grid_points(spec), 1, None, 0.0, None)
    np.testing.assert_array_equal(np.stack([q["poincare"] for q in pts]), ds["poincare"].values)
    for key in ("bearing_force_rms", "dynamic_factor", "rms"):
        np.testing.assert_array_equal(np.stack([np.asarray(q[key]) for q in pts]), ds[key].values.reshape(2, -1), key)
