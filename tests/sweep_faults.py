"""Failures injected into a sweep's points for the tests of stores and reports: the points whose
`omega` is one of the given values come back failed with a message, whichever way the sweep runs
them (`_core.sweep_points`: a chunk, a Dask task, a re-run; `_core.sweep_stream`: a local sweep)."""

from __future__ import annotations

import importlib
from typing import Callable


def fail_points(monkeypatch, omegas, message: Callable[[dict], str]) -> None:
    """Points at these omegas come back failed (as a step-size collapse would), `message(params)` their error."""
    sw = importlib.import_module("geardyn.sweep.run")

    def failed(d: dict) -> bool:
        return any(abs(d["omega"] - w) < 1e-12 for w in omegas)

    real = sw._core.sweep_points

    def flaky(models, *a, **k):
        raw = real(models, *a, **k)
        for r, d in zip(raw, (m.params for m in models)):
            if failed(d):
                r["error"] = message(d)
        return raw

    real_stream = sw._core.sweep_stream

    class FlakyStream:
        """A local sweep's stream, the same points failed."""

        def __init__(self, models, *a, **k):
            self.models, self.inner = models, real_stream(models, *a, **k)

        def __iter__(self):
            return self

        def __next__(self):
            k, r = next(self.inner)
            d = self.models[k].params
            if failed(d):
                r["error"] = message(d)
            return k, r

        def close(self):
            self.inner.close()

    monkeypatch.setattr(sw._core, "sweep_points", flaky)
    monkeypatch.setattr(sw._core, "sweep_stream", FlakyStream)
