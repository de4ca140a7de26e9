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


class DaskLost(GeardynError):
    """The Dask cluster went away (scheduler lost, or no worker for too long)."""


#: Seconds between checks of the cluster while chunks are pending.
POLL_S = 0.5


def _lost(msg: str, target, bar) -> DaskLost:
    kept = (f"; the {bar.done} finished points are kept in {target.store}: continue with --resume "
            "(Python: resume=True)") if target.store else "; nothing was stored (no store given)"
    return DaskLost(f"{msg} after {bar.done}/{len(target.points)} points{kept}")


def _n_workers(client) -> int:
    return len(client.scheduler_info(n_workers=-1).get("workers", {}))


def run_dask(dask: Any, p, spec, target, bar, lost_workers_timeout: float = 300.0) -> None:
    """Runs the pending chunks of `target` as Dask tasks and writes each result as it
    arrives. A lost scheduler, or a cluster without any worker for
    `lost_workers_timeout` seconds, ends the sweep with one `DaskLost` line (the
    finished chunks stay in the store)."""
    if spec.follow:
        raise ParameterError("follow=True is sequential and cannot be distributed; run it locally")
    import logging

    # distributed's own reconnect and comm warnings would bury the one line this ends with
    quiet = logging.getLogger("distributed")
    level = quiet.level
    quiet.setLevel(logging.CRITICAL)
    try:
        _run(dask, p, spec, target, bar, lost_workers_timeout)
    finally:
        quiet.setLevel(level)


def _run(dask, p, spec, target, bar, lost_workers_timeout) -> None:
    import time
    from concurrent.futures import CancelledError

    from distributed import wait
    from distributed.comm.core import CommClosedError

    from .sweep import run_chunk

    client, cluster, owned = connect(dask)
    address = getattr(client.scheduler, "address", None) or str(dask)
    lost = (CancelledError, CommClosedError, OSError, TimeoutError)
    try:
        futures = {}
        for a, b in target.todo():
            fut = client.submit(run_chunk, p, spec, target.points[a:b], 1, pure=False, key=f"geardyn-chunk-{a}-{id(target)}")
            futures[fut] = a
        pending = set(futures)
        no_workers_since = None
        while pending:
            try:
                res = wait(list(pending), timeout=POLL_S, return_when="FIRST_COMPLETED")
                finished, pending = res.done, set(res.not_done)
            except TimeoutError:
                finished = set()
            except lost:
                raise _lost(f"lost the Dask scheduler at {address}", target, bar) from None
            for fut in finished:
                try:
                    res = fut.result()
                except lost:
                    raise _lost(f"lost the Dask scheduler at {address}", target, bar) from None
                except Exception as e:
                    if type(e).__name__ == "KilledWorker":
                        raise _lost(f"Dask workers kept dying while running a chunk ({e})", target, bar) from None
                    raise
                target.write(futures[fut], res)
                bar.update(len(res))
            if not pending:
                break
            if client.status not in ("running", "connecting"):
                raise _lost(f"lost the Dask scheduler at {address}", target, bar)
            try:
                n = _n_workers(client)
            except lost:
                raise _lost(f"lost the Dask scheduler at {address}", target, bar) from None
            if n:
                no_workers_since = None
            elif no_workers_since is None:
                no_workers_since = time.monotonic()
            elif time.monotonic() - no_workers_since > lost_workers_timeout:
                raise _lost(f"the Dask cluster at {address} has had no worker for {lost_workers_timeout:g} s "
                            "(--dask-timeout)", target, bar)
    finally:
        if owned:
            try:
                client.close(timeout=5)
            except Exception:  # a client whose scheduler is gone cannot close cleanly
                pass
        if cluster is not None:
            cluster.close()
