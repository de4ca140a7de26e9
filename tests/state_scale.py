"""Distances between states measured in the model's state scales (shared by the tests of the
integration methods)."""

import numpy as np

import geardyn


def scaled(a, b, p) -> float:
    """The largest |a - b| over the components, each divided by its state scale (`model_info`)."""
    scale = np.array(geardyn.model_info(p)["state_scale"])
    return float(np.max(np.abs((np.asarray(a) - np.asarray(b)) / scale)))
