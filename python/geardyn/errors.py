"""Exceptions of geardyn.

`ParameterError` is a user error (bad input): the CLI prints it as one line.
`IntegrationError` is a numerical failure (blow-up, step-size collapse, too many
steps, chattering); it comes from the Rust core with the time and the cause.
"""

from __future__ import annotations

from ._core import IntegrationError


class GeardynError(Exception):
    """Base class of geardyn's user-facing errors."""


class ParameterError(GeardynError, ValueError):
    """A parameter or argument has an invalid value (names field, value, allowed range)."""


class Interrupted(GeardynError):
    """A long run was interrupted (Ctrl-C); finished work is kept where stated."""


__all__ = ["GeardynError", "ParameterError", "IntegrationError", "Interrupted"]
