"""Per-model facts from the Rust core: dimension, state and observable names, units,
periods (`model_info`), memoized on the parameter set."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from . import _core
from . import _rules as R
from .errors import ParameterError
from .params import GearParams, SdofParams


def check_params(p: Any) -> None:
    """A ParameterError unless `p` is a parameter set (GearParams / SdofParams)."""
    if isinstance(p, (GearParams, SdofParams)):
        return
    hint = " (a dict: GearParams.from_dict(d, base=geardyn.presets.zhou2015()))" if isinstance(p, Mapping) else ""
    raise ParameterError(
        f"invalid argument 'p' = {R.show(p)}: allowed a parameter set, e.g. geardyn.presets.zhou2015() "
        f"or GearParams(...){hint}"
    )


def model_info(p: GearParams | SdofParams) -> dict:
    """Dimension, state/observable names and periods of the model of `p`."""
    check_params(p)
    return p._memo("model_info", lambda: _core.model_info(p.model, p.core_dict()))
