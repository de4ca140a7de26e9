"""Per-body senses of rotation (`[speed] senses`, docs/model.md "Sense of rotation"): "common"
turns every body counter-clockwise seen from +z (each shaft the mirror image of the real one
across its mesh's line of action), "physical" turns each body its own way. Checked against the
mirror image (a clockwise shaft is the common model's reflected across the line of action: the
same eigenvalues, the orbits mirrored, with an anisotropic cross-coupled bearing reflected
too) and a closed-form rotor turned clockwise (its whirl frequencies and its synchronous
unbalance response)."""

from __future__ import annotations

import math
import tomllib
from pathlib import Path

import numpy as np
import pytest

import geardyn
from geardyn.analysis.damped import damped_modes
from geardyn.model import compiled

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def _beam_rotor(senses: str | None = None, **bearing) -> geardyn.System:
    """examples/geared_beam_rotor.toml, with `senses` and the output shaft's first bearing's
    further coefficients `bearing` (kx, ky, kxy, ...)."""
    d = tomllib.loads((EXAMPLES / "geared_beam_rotor.toml").read_text())
    if senses is not None:
        d["speed"]["senses"] = senses
    b = next(b for b in d["bearing"] if b.get("body") == "s2_start")
    b.update(bearing)
    return geardyn.System.from_dict(d)


def _mesh_line() -> np.ndarray:
    """The line of action of the example's mesh (pressure angle 20 deg, orientation 0): (sin, cos)."""
    a = math.radians(20.0)
    return np.array([math.sin(a), math.cos(a)])


def _reflected(a: np.ndarray, n: np.ndarray) -> np.ndarray:
    r = 2.0 * np.outer(n, n) - np.eye(2)
    return r @ a @ r


def _mirror(dofs: tuple[str, ...], shaft: str, n: np.ndarray) -> np.ndarray:
    """The reflection of the DOFs across the line `n` on the nodes of `shaft`: x, y by R = 2 n n^T - I,
    the tilts rx, ry (an axial vector) by -R, th kept."""
    r = 2.0 * np.outer(n, n) - np.eye(2)
    t = np.eye(len(dofs))
    where = {d: k for k, d in enumerate(dofs)}
    for d in dofs:
        if d.startswith(shaft + ".") and d.endswith((".x", ".rx")):
            a, b = where[d], where[d[:-1] + "y"]
            sign = 1.0 if d.endswith(".x") else -1.0
            t[np.ix_([a, b], [a, b])] = sign * r
    return t


def test_the_senses_are_read_and_bad_values_refused_by_name():
    lin = compiled(_beam_rotor("physical")).linearization()
    senses = dict(lin["senses"])
    assert {k for k, v in senses.items() if v < 0} == {f"s2.node{k}" for k in range(5)}
    assert set(dict(compiled(_beam_rotor()).linearization()["senses"]).values()) == {1.0}
    with pytest.raises(geardyn.ParameterError, match="senses"):
        _beam_rotor("clockwise")
    # "common" given is the default: the same matrices, bit for bit
    a, b = compiled(_beam_rotor("common")).linearization(), compiled(_beam_rotor()).linearization()
    for k in ("M", "K", "C", "gyroscopic"):
        assert np.array_equal(np.asarray(a[k]), np.asarray(b[k]))


def test_a_planetary_stage_refuses_physical_senses_by_name():
    d = tomllib.loads((EXAMPLES / "planetary_stage.toml").read_text()) if (EXAMPLES / "planetary_stage.toml").exists() \
        else None
    if d is None:
        d = next(tomllib.loads(p.read_text()) for p in sorted(EXAMPLES.glob("*.toml")) if "[[planetary]]" in p.read_text())
    d["speed"]["senses"] = "physical"
    with pytest.raises(geardyn.ParameterError, match=r"speed\.senses.*planetary"):
        compiled(geardyn.System.from_dict(d)).linearization()


def test_isotropic_bearings_give_the_same_frequencies_and_whirl_relative_to_the_spin():
    common, physical = geardyn.modes(_beam_rotor()), geardyn.modes(_beam_rotor("physical"))
    gap = float(np.max(np.abs(common.frequencies_hz - physical.frequencies_hz)) / np.max(common.frequencies_hz))
    # measured 2.9e-15 (round-off: the output shaft's gyroscopic sign flipped)
    assert gap < 1e-13, gap
    assert list(common.whirl) == list(physical.whirl)
    assert any(w == "forward" for w in physical.whirl) and any(w == "backward" for w in physical.whirl)
    # measured 2.6e-12 (the ratios of the shapes' eigensolves)
    assert float(np.max(np.abs(common.whirl_ratios - physical.whirl_ratios))) < 1e-10


def test_an_anisotropic_cross_coupled_bearing_is_the_common_model_with_it_reflected():
    # the output shaft's bearing: anisotropic and cross-coupled (stiffness and damping)
    k = np.array([[3e8, 5e7], [-8e7, 2e8]])
    c = np.array([[800.0, 120.0], [-60.0, 1500.0]])
    n = _mesh_line()
    kr, cr = _reflected(k, n), _reflected(c, n)

    def coefficients(k, c):
        return {"kx": k[0, 0], "ky": k[1, 1], "kxy": k[0, 1], "kyx": k[1, 0],
                "cx": c[0, 0], "cy": c[1, 1], "cxy": c[0, 1], "cyx": c[1, 0]}

    physical = damped_modes(_beam_rotor("physical", **coefficients(k, c)))
    mirrored = damped_modes(_beam_rotor("common", **coefficients(kr, cr)))
    plain = damped_modes(_beam_rotor("common", **coefficients(k, c)))
    size = float(np.max(np.abs(physical.eigenvalues)))
    gap = float(np.max(np.abs(physical.eigenvalues - mirrored.eigenvalues))) / size
    # the common model without the reflection differs: the test sees the senses
    unreflected = float(np.max(np.abs(physical.eigenvalues - plain.eigenvalues))) / size
    # measured 4.0e-15 against 1.9e-3 unreflected
    assert gap < 1e-12 and unreflected > 1e-6, (gap, unreflected)
    # the orbits mirrored: each physical shape is the mirrored common one (times a phase)
    t = _mirror(physical.dofs, "s2", n)
    p, m = physical.shapes, t @ mirrored.shapes
    mac = np.abs(np.sum(np.conj(p) * m, axis=0)) ** 2 / (np.sum(np.abs(p) ** 2, axis=0) * np.sum(np.abs(m) ** 2, axis=0))
    # measured 1 - MAC 1.1e-15 at worst (0.99996 without mirroring the common shapes)
    assert float(np.max(1.0 - mac)) < 1e-10, float(np.max(1.0 - mac))
    # and the whirl relative to the spin is the same
    assert list(physical.whirl) == list(mirrored.whirl)


# a closed-form rotor turned clockwise: a rigid disc (mass M, polar Ip, diametral Id) on an isotropic
# bearing (k, c; tilting kr), turned by a shaft from an idler one external mesh from the reference
M, IP, ID, K, KR, C, ME = 4.0, 0.02, 0.012, 2e6, 3e4, 60.0, 2e-4


def _disc(senses: str) -> geardyn.System:
    return geardyn.System.from_dict({
        "gravity": False,
        "speed": {"body": "pinion", "rpm": 6000.0, "senses": senses},
        "body": [
            {"name": "pinion", "kind": "gear", "J": 1e-3, "base_radius": 0.04, "teeth": 20},
            {"name": "idler", "kind": "gear", "J": 4e-3, "base_radius": 0.08, "teeth": 40},
            {"name": "disc", "kind": "rotor", "J": IP, "lateral": True, "spatial": True, "mass": M, "Id": ID},
        ],
        "bearing": [{"body": "disc", "kx": K, "ky": K, "cx": C, "cy": C, "krx": KR, "kry": KR, "kz": 1e7}],
        "shaft": [{"body_a": "idler", "body_b": "disc", "kt": 1e5}],
        "mesh": [{"gear_a": "pinion", "gear_b": "idler", "km": 2e8, "b": 0.0}],
        "unbalance": [{"at": "disc", "me": ME, "phase_deg": 30.0}],
    })


def test_a_clockwise_disc_whirls_forward_clockwise_at_the_closed_form_frequencies():
    w = 2.0 * math.pi * 3000.0 / 60.0  # the disc's speed: 6000 r/min x 20 / 40
    root = math.sqrt((IP * w) ** 2 + 4.0 * ID * KR)
    wf, wb = (IP * w + root) / (2.0 * ID), (-IP * w + root) / (2.0 * ID)
    m = geardyn.modes(_disc("physical"))
    assert dict(m.senses)["disc"] == -1.0 and dict(m.senses)["pinion"] == 1.0
    where = {d: k for k, d in enumerate(m.dofs)}
    for omega, label in ((wf, "forward"), (wb, "backward")):
        i = int(np.argmin(np.abs(m.frequencies_hz - omega / (2.0 * math.pi))))
        rel = abs(m.frequencies_hz[i] * 2.0 * math.pi - omega) / omega
        # measured 7.3e-16 and 0 (round-off)
        assert rel < 1e-12, (label, rel)
        assert m.whirl[i] == label
        # in the common frame the forward tilt orbit turns clockwise (against +z): the ratio of
        # (rx, ry) without the senses is -1 for the forward mode
        rx, ry = m.shapes[where["disc.rx"], i], m.shapes[where["disc.ry"], i]
        raw = -2.0 * np.imag(np.conj(rx) * ry) / (abs(rx) ** 2 + abs(ry) ** 2)
        assert raw == pytest.approx(-1.0 if label == "forward" else 1.0, abs=1e-9)
    # the common model's forward mode turns counter-clockwise, at the same frequencies (the mirror image)
    mc = geardyn.modes(_disc("common"))
    assert float(np.max(np.abs(mc.frequencies_hz - m.frequencies_hz) / np.max(m.frequencies_hz))) < 1e-13


def test_a_clockwise_unbalance_drives_a_clockwise_synchronous_orbit_of_the_closed_form_amplitude():
    w = 2.0 * math.pi * 3000.0 / 60.0
    amplitude = ME * w * w / abs(K - M * w * w + 1j * C * w)
    for senses, turn in (("physical", -1.0), ("common", 1.0)):
        r = geardyn.unbalance_response(_disc(senses), [5000.0, 6000.0])
        ix, iy = r.dofs.index("disc.x"), r.dofs.index("disc.y")
        x, y = r.amplitudes[1, 0, ix], r.amplitudes[1, 0, iy]
        # a circle: y = Re(Y e^{i W t}) with Y = -i turn X (turn = -1: clockwise seen from +z)
        assert abs(y - (-1j * turn * x)) < 1e-12 * abs(x)
        o = r.orbit("disc")
        # forward: with the disc's own spin, the closed form's amplitude (measured 2.8e-16 relative; backward 0)
        assert o["forward"][1, 0] == pytest.approx(amplitude, rel=1e-12)
        assert o["backward"][1, 0] < 1e-12 * amplitude


def test_the_integrated_clockwise_orbit_is_the_steady_response():
    # the train's own equations (the unbalance force of the core) integrated from the linear steady
    # state of the unbalance response stay on it: the orbit turns clockwise for "physical"
    w = 2.0 * math.pi * 3000.0 / 60.0
    for senses, turn in (("physical", -1.0), ("common", 1.0)):
        s = _disc(senses)
        r = geardyn.unbalance_response(s, [5000.0, 6000.0])
        ix, iy = r.dofs.index("disc.x"), r.dofs.index("disc.y")
        x, y = r.amplitudes[1, 0, ix], r.amplitudes[1, 0, iy]
        n = len(r.dofs)
        x0 = np.zeros(2 * n)
        x0[[ix, iy]] = x.real, y.real
        x0[[n + ix, n + iy]] = (1j * w * x).real, (1j * w * y).real
        tr = geardyn.simulate(s, 0.1, x0=x0, rtol=1e-10)
        t, xs, ys = np.asarray(tr.t), np.asarray(tr["disc.x"]), np.asarray(tr["disc.y"])
        gap = max(np.max(np.abs(xs - (x * np.exp(1j * w * t)).real)), np.max(np.abs(ys - (y * np.exp(1j * w * t)).real)))
        # measured 2.2e-10 of the radius (the integration's tolerance, rtol 1e-10)
        assert gap < 2e-8 * abs(x), (senses, gap / abs(x))
        angle = np.unwrap(np.arctan2(ys, xs))
        assert (angle[-1] - angle[0]) / (t[-1] - t[0]) == pytest.approx(turn * w, rel=1e-9)
