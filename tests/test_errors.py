"""Every core error kind maps to its own geardyn exception class, under
GeardynError and the built-in base callers catch (crates/geardyn-py/src/errors.rs)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

import geardyn
from geardyn import _core, errors

#: core error kind -> (class, the built-in base it keeps)
MAPPING = {
    "InvalidParameter": (errors.ParameterError, ValueError),
    "InvalidArgument": (errors.ParameterError, ValueError),
    "OutputLimit": (errors.OutputTooLarge, MemoryError),
    "OutOfMemory": (errors.OutputTooLarge, MemoryError),
    "NonFinite": (errors.BlowUpError, RuntimeError),
    "StepSizeUnderflow": (errors.StepSizeError, RuntimeError),
    "TooManySteps": (errors.TooManyStepsError, RuntimeError),
    "Chattering": (errors.ChatteringError, RuntimeError),
    "Interrupted": (errors.Interrupted, KeyboardInterrupt),
}

NUMERICAL = {"NonFinite", "StepSizeUnderflow", "TooManySteps", "Chattering"}


def _core_error_kinds() -> list[str]:
    """The variants of the core's error enum, read from its source."""
    src = (Path(__file__).resolve().parents[1] / "crates" / "geardyn-core" / "src" / "error.rs").read_text()
    body = src[src.index("pub enum GearError"):]
    body = body[: body.index("\n}")]
    return re.findall(r"^\s{4}([A-Z][A-Za-z]+)\s*[({,]", body, re.M)


def test_every_core_error_kind_has_a_mapping():
    kinds = _core_error_kinds()
    assert len(kinds) >= 5
    assert sorted(kinds) == sorted(MAPPING)


@pytest.mark.parametrize("kind", sorted(MAPPING))
def test_core_error_maps_to_its_class(kind):
    cls, base = MAPPING[kind]
    e = _core._mapped_error(kind)
    assert type(e) is cls
    assert isinstance(e, errors.GeardynError) and isinstance(e, base)
    assert isinstance(e, errors.IntegrationError) == (kind in NUMERICAL)
    assert str(e)  # the core's message is kept


def test_the_classes_are_distinct_and_exported():
    numerical = {MAPPING[k][0] for k in NUMERICAL}
    assert len(numerical) == 4 and all(issubclass(c, errors.IntegrationError) for c in numerical)
    assert all(c.__name__ in errors.__all__ for c, _ in MAPPING.values())


def test_an_explicit_rk4_step_beyond_its_stability_limit_raises_blow_up():
    # 5 steps per mesh period is beyond RK4's stability limit for the stiff bearings:
    # the state overflows within 3 mesh periods (measured: t = 1.05e-2 s)
    p = geardyn.presets.zhou2015()
    with pytest.raises(errors.BlowUpError, match="non-finite state"):
        geardyn.simulate(p, t_end=2000 * p.mesh_period, method="rk4", steps_per_mesh=5, save_every=1000)


def test_a_step_budget_too_small_raises_too_many_steps():
    p = geardyn.presets.zhou2015()
    with pytest.raises(errors.TooManyStepsError, match="more than 25 steps"):
        geardyn.simulate(p, t_end=10 * p.mesh_period, max_steps=25)
