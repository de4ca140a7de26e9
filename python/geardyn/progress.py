"""Progress of long runs: a progress bar in a terminal or a Jupyter notebook (tqdm's auto
front end where tqdm is installed: a widget in a notebook with ipywidgets, a text bar
otherwise), plain lines on any other stream.

Three kinds, one rule for when they show (`enabled=None`: only in a terminal or a notebook;
True or False decide):

- `Progress`: points done of a known number (a sweep): `sweep: 3/8 points, 1.2 points/s, ETA 4 s`.
- `TimeProgress`: one long computation as the fraction of the model time it plans to
  integrate, in stages (`analyze`, `runup`): `analyze: 45%, lyapunov (tangent)`. A single core
  integration cannot call Python while it runs with the GIL released, so the core advances a
  counter (`geardyn._core.Progress`: the model time integrated so far) and a thread of this
  module reads it every `REFRESH` s to move the bar; the thread ends with the call, whatever
  way the call ends (a result, an error, Ctrl-C). The counter changes no result.
- `RangeProgress`: a continuation as the share of its parameter range covered so far, with
  the last point (`continue: 40% of the range, point 12, er = 0.28, stable`).
"""

from __future__ import annotations

import contextlib
import contextvars
import sys
import threading
import time
import warnings
from typing import Iterator, Sequence

from . import _core
from ._rules import show
from .errors import ParameterError


def in_notebook() -> bool:
    """True inside a Jupyter kernel (where stderr is the kernel's stream, not a terminal)."""
    shell = sys.modules.get("IPython")
    if shell is None or "ipykernel" not in sys.modules:
        return False
    try:
        ip = shell.get_ipython()
    except Exception:  # pragma: no cover - a broken IPython
        return False
    return ip is not None and type(ip).__name__ == "ZMQInteractiveShell"


try:  # tqdm's auto front end (tqdm.autonotebook): the notebook widget where ipywidgets works, else the text bar
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # its note that ipywidgets is missing: the text bar is used
        from tqdm.autonotebook import tqdm as _tqdm
except ImportError:  # tqdm is a dependency; without it, the plain line
    _tqdm = None


class Progress:
    """Shows `label: done/total points, rate, ETA` as work completes.

    `enabled=None` shows it only in a terminal or a Jupyter notebook (quiet in scripts,
    pipes and logs); True or False decide explicitly. In a terminal or a notebook, with tqdm
    installed, it is a tqdm bar; on any other stream (a file, a pipe, a log) each update is
    one plain line."""

    def __init__(self, total: int, label: str = "sweep", enabled: bool | None = True, stream=None):
        self.total = total
        self.label = label
        self.stream = stream or sys.stderr
        tty = bool(getattr(self.stream, "isatty", lambda: False)())
        notebook = stream is None and in_notebook()
        if enabled is None:
            enabled = tty or notebook
        self.enabled = enabled
        self.start = time.perf_counter()
        self.done = 0
        self.skipped = 0
        self._bar = None
        if enabled and (tty or notebook):
            cls = _FractionBar if _tqdm is not None else None  # no monitor thread outlives the sweep
            if cls is not None:
                count = " point" if total == 1 else " points"
                self._bar = cls(total=total, desc=label, file=self.stream, unit=" points", leave=True,
                                bar_format="{desc}: {n}/{total}" + count + ", {rate_fmt}, ETA {remaining} {bar}",
                                dynamic_ncols=True)

    def skip(self, n: int) -> None:
        """Points already in the store (resumed): counted, not timed."""
        self.skipped += n
        self.done += n
        if self._bar is not None:  # counted from here: the rate is that of the points computed now
            self._bar.n = self._bar.initial = self._bar.last_print_n = self.done
            self._bar.refresh()

    def update(self, n: int) -> None:
        self.done += n
        if not self.enabled:
            return
        if self._bar is not None:
            self._bar.update(n)
            if self.done >= self.total:
                self._bar.close()
            return
        el = time.perf_counter() - self.start
        fresh = self.done - self.skipped
        rate = fresh / el if el > 0 else float("nan")
        eta = (self.total - self.done) / rate if rate and rate > 0 else float("nan")
        tty = getattr(self.stream, "isatty", lambda: False)()
        end = "\r" if tty and self.done < self.total else "\n"
        unit = "point" if self.total == 1 else "points"
        self.stream.write(f"{self.label}: {self.done}/{self.total} {unit}, {rate:.2f} points/s, ETA {eta:.0f} s{end}")
        self.stream.flush()

    def close(self) -> None:
        """Ends the bar (a run stopped before the last point)."""
        if self._bar is not None:
            self._bar.close()


def check_enabled(progress, name: str = "progress") -> bool | None:
    """A `progress` argument: None (shown in a terminal or a notebook), True or False;
    anything else is a `ParameterError` naming it."""
    if progress is None:
        return None
    if isinstance(progress, bool) or type(progress).__name__ == "bool_":  # numpy's too
        return bool(progress)
    raise ParameterError(f"invalid argument '{name}' = {show(progress)}: allowed None (a bar in a terminal or a "
                         "notebook), True or False")


#: Seconds between two reads of a running core call's counter (`TimeProgress`).
REFRESH = 0.2
#: A plain-line `TimeProgress` writes a line at each stage and each whole tenth of the plan.
LINE_STEP = 0.1
#: Steps of a bar over a fraction (`TimeProgress`, `RangeProgress`).
_STEPS = 1000


def _shown(enabled: bool | None, stream) -> tuple[bool, bool, object]:
    """(enabled, a tqdm bar is drawn, the stream) by the rule of `Progress`."""
    out = stream or sys.stderr
    tty = bool(getattr(out, "isatty", lambda: False)())
    notebook = stream is None and in_notebook()
    if enabled is None:
        enabled = tty or notebook
    return bool(enabled), bool(enabled) and (tty or notebook) and _tqdm is not None, out


#: tqdm's bar without its monitor thread: every bar here is moved by its owner, and no thread
#: of it outlives the call.
_FractionBar = None if _tqdm is None else type("_FractionBar", (_tqdm,), {"monitor_interval": 0})


def _fraction_bar(label: str, stream, bar_format: str, postfix: str):
    """A tqdm bar over `_STEPS` steps."""
    return _FractionBar(total=_STEPS, desc=label, file=stream, leave=True, bar_format=bar_format,
                        dynamic_ncols=True, postfix=postfix)


def _move(bar, fraction: float, postfix: str) -> None:
    """Moves a fraction bar to `fraction` (0 ... 1) with the text `postfix`; a new text (a new
    stage) is drawn at once, which tqdm's update alone would skip within its minimum interval."""
    n = round(_STEPS * min(max(fraction, 0.0), 1.0))
    new_stage = postfix != getattr(bar, "_geardyn_postfix", None)
    bar._geardyn_postfix = postfix
    bar.set_postfix_str(postfix, refresh=False)
    if n != bar.n:
        bar.update(n - bar.n)  # tqdm's rate and ETA follow its updates (a step back is allowed)
        if new_stage:
            bar.refresh()
    else:
        bar.refresh()


_ACTIVE: contextvars.ContextVar = contextvars.ContextVar("geardyn_time_progress", default=None)


class TimeProgress:
    """The progress of one long computation: the model time integrated so far against the
    time it plans to integrate, `stages` being (name, planned time) in order (e.g. transient,
    sampling, Lyapunov). Shown as `label: 45%, stage` (a bar with the elapsed time and an
    ETA) in a terminal or a notebook, or as plain lines on another stream when enabled
    explicitly (one at each stage and each whole tenth of the plan).

    Each core call of the computation runs inside `counting()`, which hands it a counter and
    moves the bar from a background thread while it runs. Use `timed(...)` rather than the
    class: inside another computation's bar (`analyze` calling `steady_state`), it is that bar.
    """

    def __init__(self, label: str, stages: Sequence[tuple[str, float]], enabled: bool | None = True, stream=None):
        self.label = label
        self.stages = [(str(name), max(float(t), 0.0)) for name, t in stages]
        self.total = sum(t for _, t in self.stages)
        self.enabled, tqdm_bar, self.stream = _shown(enabled, stream)
        self.start = time.perf_counter()
        self.done = 0.0  # model time integrated by the finished core calls
        self._line = -1.0  # the fraction and the stage of the last plain line
        self._line_stage = None
        self._bar = None
        if tqdm_bar:
            self._bar = _fraction_bar(label, self.stream,
                                      "{desc}: {percentage:3.0f}%{postfix} {bar} {elapsed}, ETA {remaining}",
                                      self.stage_at(0.0))
        else:
            self._show(0.0)

    def stage_at(self, t: float) -> str:
        """The name of the stage the model time `t` (summed over the calls) falls in."""
        end = 0.0
        for name, dt in self.stages:
            end += dt
            if t < end:
                return name
        return self.stages[-1][0] if self.stages else ""

    def fraction(self, t: float) -> float:
        return min(t / self.total, 1.0) if self.total > 0 else 1.0

    def _show(self, t: float) -> None:
        if not self.enabled:
            return
        frac, stage = self.fraction(t), self.stage_at(t)
        if self._bar is not None:
            _move(self._bar, frac, stage)
            return
        if frac >= 1.0 or (stage == self._line_stage and frac < self._line + LINE_STEP):
            return  # the last line is close()'s
        self._line = LINE_STEP * int(frac / LINE_STEP + 1e-9)
        self._line_stage = stage
        self._write(f"{self.label}: {100 * frac:.0f}%, {stage}, {time.perf_counter() - self.start:.1f} s")

    def _write(self, line: str) -> None:
        self.stream.write(line + "\n")
        self.stream.flush()

    @contextlib.contextmanager
    def counting(self) -> Iterator:
        """A core call's counter (`geardyn._core.Progress`; None when nothing is shown: the
        call then runs without one). While the block runs a thread reads the counter every
        `REFRESH` s and moves the bar; it has ended when the block is left, however it is left."""
        if not self.enabled:
            yield None
            return
        counter = _core.Progress()
        base = self.done
        self._show(base)  # the call's stage, drawn as it begins (a call may end before the first poll)
        stop = threading.Event()

        def poll() -> None:
            while not stop.wait(REFRESH):
                try:
                    self._show(base + counter.value())
                except Exception:  # pragma: no cover - a closed stream: the bar stops, the computation goes on
                    return

        reader = threading.Thread(target=poll, name="geardyn-progress", daemon=True)
        reader.start()
        try:
            yield counter
        finally:
            stop.set()
            reader.join()
            self.done = base + counter.value()
            self._show(self.done)

    def close(self, complete: bool = True) -> None:
        """Ends the bar: at 100% when the computation `complete`d, else where it stopped."""
        if not self.enabled:
            return
        took = time.perf_counter() - self.start
        if self._bar is not None:
            if complete:
                _move(self._bar, 1.0, "done")
            self._bar.close()
            self._bar = None
        elif complete:
            self._write(f"{self.label}: 100%, done, {took:.1f} s")
        self.enabled = False


@contextlib.contextmanager
def timed(label: str, stages: Sequence[tuple[str, float]], enabled: bool | None = None, stream=None) -> Iterator:
    """The `TimeProgress` of a computation, closed when the block is left (at 100% when it
    completed). Inside another computation's block, that one's bar (its stages include this
    computation's): so `analyze` shows one bar over its `steady_state` and `lyapunov` calls."""
    outer = _ACTIVE.get()
    if outer is not None:
        yield outer
        return
    bar = TimeProgress(label, stages, enabled=enabled, stream=stream)
    token = _ACTIVE.set(bar)
    complete = False
    try:
        yield bar
        complete = True
    finally:
        _ACTIVE.reset(token)
        bar.close(complete)


class RangeProgress:
    """The progress of a continuation over `param` from `start` to `stop`: the share of the
    range the last point has reached (a branch can fold back: the share goes back with it)
    and that point, `label: 40% of the range, point 12, er = 0.28, stable`, as a bar in a
    terminal or a notebook, or one plain line per point on another stream when enabled
    explicitly (`label: point 12, er = 0.28, stable (40% of the range)`)."""

    def __init__(self, param: str, start: float, stop: float, label: str = "continue", enabled: bool | None = True,
                 stream=None):
        self.param, self.start_value, self.stop_value, self.label = param, float(start), float(stop), label
        self.enabled, tqdm_bar, self.stream = _shown(enabled, stream)
        self.points = 0
        self._bar = None
        if tqdm_bar:
            self._bar = _fraction_bar(label, self.stream, "{desc}: {percentage:3.0f}% of the range{postfix} {bar} {elapsed}",
                                      "the first orbit")

    def fraction(self, value: float) -> float:
        """The share of the range from start to `value` (clipped to 0 ... 1)."""
        span = self.stop_value - self.start_value
        return min(max((value - self.start_value) / span, 0.0), 1.0) if span else 1.0

    def point(self, index: int, value: float, stable: bool) -> None:
        """Point `index` of the branch converged at `param` = `value`."""
        if not self.enabled:
            return
        self.points += 1
        text = f"point {index}, {self.param} = {value:.6g}, {'stable' if stable else 'unstable'}"
        if self._bar is not None:
            _move(self._bar, self.fraction(value), text)
            return
        self.write(f"{self.label}: {text} ({100 * self.fraction(value):.0f}% of the range)")

    def write(self, line: str) -> None:
        """A message line (kept apart from the bar)."""
        if not self.enabled:
            return
        if self._bar is not None:
            self._bar.write(line, file=self.stream)
        else:
            self.stream.write(line + "\n")
            self.stream.flush()

    def close(self) -> None:
        """Ends the bar where the branch ended (a bar that saw no point is cleared: the call
        failed or was stopped before its first orbit)."""
        if self._bar is not None:
            if not self.points:
                self._bar.leave = False
            self._bar.close()
            self._bar = None
        self.enabled = False
