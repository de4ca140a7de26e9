"""Bit-identity of the existing presets' results.

Every case of tests/data/pinned/make_pinned.py is recomputed and compared with
the stored arrays EXACTLY (np.array_equal, same shape, same floats). A change
that is meant to alter these numbers regenerates them with that script and says
so in its commit message; any other change must leave them untouched.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest

PINNED = Path(__file__).parent / "data" / "pinned"
_spec = importlib.util.spec_from_file_location("make_pinned", PINNED / "make_pinned.py")
make_pinned = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(make_pinned)


@pytest.mark.parametrize("name", sorted(make_pinned.CASES))
def test_results_are_bit_identical(name):
    stored = np.load(PINNED / f"{name}.npz")
    now = make_pinned.CASES[name]()
    assert sorted(now) == sorted(stored.files), f"{name}: pinned keys changed"
    for key in stored.files:
        a, b = np.asarray(now[key]), stored[key]
        assert a.shape == b.shape, f"{name}/{key}: shape {a.shape} vs pinned {b.shape}"
        same = np.array_equal(a, b, equal_nan=True)
        if not same:
            diff = np.nanmax(np.abs(a.astype(float) - b.astype(float))) if a.size else 0.0
            pytest.fail(f"{name}/{key} differs from the pinned result (max abs difference {diff:.3g})")
