"""Exceptions of geardyn: every error geardyn raises on purpose is a `GeardynError`.

- `ParameterError` (also a `ValueError`): a bad parameter or argument; the
  message names the field or option, the value and what is allowed. The CLI
  prints it as one line and exits with 2.
- `OutputTooLarge` (also a `MemoryError`): a run would record more than its
  output budget (`max_output_bytes`); the message gives the estimate and the
  option that reduces it. Raised before any integration starts. Exit code 2.
- `IntegrationError` (also a `RuntimeError`): a numerical failure with the
  time and the cause, from the Rust core. Exit code 3. One subclass per kind:
  `BlowUpError` (a non-finite state: the solution blew up), `StepSizeError`
  (the step size collapsed), `TooManyStepsError` (more than `max_steps`
  steps), `ChatteringError` (contact events that do not resolve, grazing).
  `ConvergenceError`, raised in Python, not mapped from the core: Newton's
  method for a periodic orbit (or a continuation step) did not converge; gives
  the residual and the iteration count.
- `Interrupted` (also a `KeyboardInterrupt`): Ctrl-C (SIGINT) stopped a long
  run; the core stops within a few thousand steps. Exit code 130.

Warnings: every warning geardyn issues is a `GeardynWarning` (a `UserWarning`):
`DriftWarning` (a run's mean speed off the nominal speed, `geardyn.analysis.drift`),
`UndercutWarning` (a slightly undercut tooth, `geardyn.geometry.involute`); filter them
by these paths, e.g. `-W ignore::geardyn.errors.DriftWarning`.

The Rust bindings raise these classes (they look them up in this module; the
table from each core error kind to its class is in
`crates/geardyn-py/src/errors.rs`), so `except RuntimeError` / `except
ValueError` / `except KeyboardInterrupt` callers keep working.
"""

from __future__ import annotations


class GeardynError(Exception):
    """Base class of geardyn's user-facing errors."""


class ParameterError(GeardynError, ValueError):
    """A parameter or argument has an invalid value (names field, value, allowed range)."""


class OutputTooLarge(GeardynError, MemoryError):
    """The requested output would exceed the memory budget (gives the estimate and how to reduce it)."""


class IntegrationError(GeardynError, RuntimeError):
    """Numerical failure of an integration (blow-up, step-size collapse, too many steps, chattering)."""


class BlowUpError(IntegrationError):
    """The state became non-finite (the solution blew up); gives the time and the component."""


class StepSizeError(IntegrationError):
    """The adaptive step size collapsed (tolerance too tight or a singular vector field)."""


class TooManyStepsError(IntegrationError):
    """The run needed more than `max_steps` steps; gives where it stopped."""


class ChatteringError(IntegrationError):
    """Contact events accumulate without resolving (grazing contact); gives the count and the window."""


class ConvergenceError(IntegrationError):
    """Newton's method for a periodic orbit did not converge; gives the residual and the iterations."""


class Interrupted(GeardynError, KeyboardInterrupt):
    """A long run was interrupted (Ctrl-C); finished work is kept where stated."""


class GeardynWarning(UserWarning):
    """Base class of geardyn's warnings."""


class DriftWarning(GeardynWarning):
    """The mean speed of a run deviates from the nominal speed (rigid-body drift)."""


__all__ = ["GeardynWarning", "DriftWarning", "GeardynError", "ParameterError", "OutputTooLarge", "IntegrationError", "BlowUpError", "StepSizeError",
           "TooManyStepsError", "ChatteringError", "ConvergenceError", "Interrupted"]
