"""Distributed sweeps: chunks of points as Dask tasks (dask.distributed).

Each task runs `geardyn.sweep.run_chunk` (one thread per task) on a worker; the
results come back to this process, which writes them to the store as they
complete, so a lost client loses only unfinished chunks. The numbers equal a
local run: every point is integrated on its own.
"""

from __future__ import annotations

from typing import Any

from .errors import GeardynError, ParameterError


def connect(dask: Any):
    """(client, cluster or None, whether geardyn opened the client) from a Client,
    "tcp://HOST:PORT" or "local:N" (a LocalCluster of N worker processes)."""
    try:
        from distributed import Client, LocalCluster
    except ImportError:  # pragma: no cover - depends on the extra
        raise GeardynError("Dask is not installed: pip install 'geardyn[distributed]'") from None
    if isinstance(dask, Client):
        return dask, None, False
    if isinstance(dask, str) and dask.startswith("local:"):
        try:
            n = int(dask.split(":", 1)[1])
        except ValueError:
            n = 0
        if n < 1:
            raise ParameterError(f"invalid Dask address {dask!r}: allowed 'local:N' with N >= 1, or 'tcp://HOST:PORT'")
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None,
                               host="127.0.0.1")
        return Client(cluster), cluster, True
    if isinstance(dask, str) and "://" in dask:
        try:
            return Client(dask, timeout=30), None, True
        except OSError as e:
            raise GeardynError(f"cannot reach the Dask scheduler at {dask}: {e}") from None
    raise ParameterError(f"invalid Dask address {dask!r}: allowed a Client, 'tcp://HOST:PORT' or 'local:N'")


def run_dask(dask: Any, p, spec, target, bar) -> None:
    from distributed import as_completed

    from .sweep import run_chunk

    if spec.follow:
        raise ParameterError("follow=True is sequential and cannot be distributed; run it locally")
    client, cluster, owned = connect(dask)
    try:
        futures = {}
        for a, b in target.todo():
            fut = client.submit(run_chunk, p, spec, target.points[a:b], 1, pure=False, key=f"geardyn-chunk-{a}-{id(target)}")
            futures[fut] = a
        for fut in as_completed(futures):
            a = futures[fut]
            res = fut.result()
            target.write(a, res)
            bar.update(len(res))
    finally:
        if owned:
            client.close()
        if cluster is not None:
            cluster.close()
