"""Bearings at axial offsets on a spatial body (`[[bearing]] offset`): a rigid shaft on two
bearings at their places, its modes against the closed forms, and the key's errors.

Independent reference: a rigid rotor (mass m, diametral inertia Id, no spin to speak of) on two
equal bearings k at -L and +L has the lateral modes sqrt(2 k / m) and the tilting modes
sqrt((2 k L^2 + k_r) / Id), decoupled; on unequal places the lateral and tilting motions couple,
the 2x2 eigenproblem [[k1 + k2, k1 a1 + k2 a2], [k1 a1 + k2 a2, k1 a1^2 + k2 a2^2]] against diag(m, Id)
(train/offset_tests.rs checks the matrices entry by entry)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import geardyn
from geardyn import ParameterError
from geardyn.model import compiled


def _rotor(places, k=5e8, kr=1e6, spatial=True) -> geardyn.System:
    """A rigid shaft (400 kg, Id 25 kg m^2, J 1e-6 kg m^2) on bearings k at `places` (m), each with
    the tilting kr / 2 and an axial spring on the first."""
    bearings = [{"body": "shaft", "kx": k, "ky": k, "offset": a, **({"krx": kr / 2, "kry": kr / 2} if spatial else {}),
                 **({"kz": 1e8} if i == 0 and spatial else {})} for i, a in enumerate(places)]
    return geardyn.System(
        body=[{"name": "shaft", "kind": "rotor", "J": 1e-6, "lateral": True, "mass": 400.0, "spatial": spatial,
               **({"Id": 25.0} if spatial else {})}],
        bearing=bearings, speed={"body": "shaft", "rpm": 60.0}, gravity=False)


def test_a_symmetric_rigid_rotor_has_its_closed_form_frequencies():
    m = geardyn.modes(_rotor([-0.3, 0.3]))
    f = np.sort(np.asarray(m.frequencies_hz)[~np.asarray(m.rigid)])
    lateral = math.sqrt(2 * 5e8 / 400.0) / (2 * math.pi)
    tilt = math.sqrt((2 * 5e8 * 0.09 + 1e6) / 25.0) / (2 * math.pi)
    axial = math.sqrt(1e8 / 400.0) / (2 * math.pi)
    want = np.sort([axial, lateral, lateral, tilt, tilt])
    # measured 6.6e-11 relative (the spin makes the modes gyroscopic: the quadratic eigenproblem's
    # round-off; the coupling J w / Id itself is 2.5e-7 rad/s)
    assert np.max(np.abs(f / want - 1)) < 3e-10, (f, want)


def test_unequal_places_couple_the_lateral_and_tilting_motions_as_their_2x2_problem():
    a1, a2, k, kr = -0.252, 0.288, 5e8, 1e6
    m = geardyn.modes(_rotor([a1, a2]))
    f = np.sort(np.asarray(m.frequencies_hz)[~np.asarray(m.rigid)])
    K = np.array([[2 * k, k * (a1 + a2)], [k * (a1 + a2), k * (a1 * a1 + a2 * a2) + kr]])
    w2 = np.linalg.eigvals(np.linalg.solve(np.diag([400.0, 25.0]), K)).real
    pair = np.sort(np.sqrt(w2) / (2 * math.pi))
    want = np.sort([math.sqrt(1e8 / 400.0) / (2 * math.pi), *pair, *pair])
    # measured 6.5e-11 relative (x with ry and y with rx, the same pair)
    assert np.max(np.abs(f / want - 1)) < 3e-10, (f, want)


def test_two_places_hold_the_tilt_without_tilting_springs():
    s = _rotor([-0.2, 0.3], kr=0.0)
    assert compiled(s).info()  # accepted: the bearings' spacing holds the tilts
    with pytest.raises(ParameterError, match=r"spatial.*holds in tilt"):
        compiled(_rotor([0.3, 0.3], kr=0.0))


def test_an_offset_on_a_planar_body_is_refused_naming_the_key():
    with pytest.raises(ParameterError, match=r"bearing\[0\]\.offset' = -0\.2 \(m\): allowed only for a bearing of a "
                                             "spatial body"):
        compiled(_rotor([-0.2, 0.3], spatial=False))
