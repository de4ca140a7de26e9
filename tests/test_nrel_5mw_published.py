"""The NREL 5 MW gearbox preset against a second model: the torsional model of the same train.

No published table of this gearbox's natural frequencies was at hand (docs/gearboxes.md, "Against
published values", says what was searched). What is checked instead is that geardyn's planar
model of the preset (Lin & Parker 1999 for the planetary stages) reduces to the purely torsional
model of the same gearbox, the kind of model Kahraman (1994, "Natural modes of planetary gear
trains", J. Sound Vib. 173) writes and the public Drivetrain repository of G. F. S. Reboucas uses
for it (`Kahraman_94`, its default `dynamic_model` of `@NREL_5MW/NREL_5MW.m`):

- the reference is built here from the cited data alone, not from the preset's stiffnesses or
  radii: Table V's teeth, modules, helix angle and centre distances (Nejad et al. 2016), the
  repository's mesh stiffnesses k_SP, k_RP, k_PW (`NREL_5MW_reference.subvar`), the shaft
  dimensions of `NREL_5MW.m` (`shaft`) with G = 206 GPa / 2.6; only the inertias and masses
  (the estimate A4 with the shaft halves A8, tested in tests/test_nrel_5mw_gearbox.py) and the
  ring's held support (A6) are the preset's. Its DOFs are the 16 rotations (rotor, generator,
  wheel, pinion; per stage sun, ring, carrier, 3 planets), its springs the mesh deflections along
  the line of action with the carrier's share `(r_bs + r_bp) th_c` (sun-planet) and
  `(r_br - r_bp) th_c` (ring-planet), the planets' masses on the carrier radius;
- (1) geardyn's own M and K (the core's linearisation, the matrices `geardyn.modes` solves)
  restricted to the torsional motions, i.e. every centre held and each planet's centre carried
  by its carrier (tangential displacement `a_w th_c`), give the same 16 frequencies;
- (2) geardyn's modes of the preset with every lateral support stiffened to k_b approach those
  frequencies as 1/k_b (the planar model's translations freeze out).

Check (1) fails with a wrong stage ratio (a ring's teeth and base radius) or a mesh stiffness off by 2x
(`test_the_check_fails_for_a_wrong_ratio_or_mesh_stiffness`).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.linalg as sl

import geardyn
from geardyn.model import compiled

#: Nejad et al. (2016), Table V: teeth (sun, planet, ring), normal module (m), centre distance (m)
STAGES = ({"teeth": (19, 17, 56), "module": 45e-3, "a_w": 0.863},
          {"teeth": (18, 36, 93), "module": 21e-3, "a_w": 0.584})
TEETH_3, MODULE_3, HELIX_3 = (24, 95), 14e-3, 10.0  # pinion, wheel; m_n; beta (deg)
ALPHA_N = 20.0  # deg, every stage
#: mesh stiffnesses (N/m) of the repository's NREL_5MW_reference.subvar: k_SP, k_RP per stage, k_PW
K_SP, K_RP, K_PW = (1.34953e10, 1.70943e10), (1.66471e10, 7.28588e10), 1.28568e10
#: shafts of NREL_5MW.m (`shaft`): (diameter, length) in m; LSS, ISS, HS-IS, HSS
SHAFTS = {"LSS": (0.700, 2.000), "ISS": (0.533, 0.500), "HS-IS": (0.333, 0.666), "HSS": (0.333, 1.000)}
G_STEEL = 206e9 / 2.6  # Pa, E / (2 (1 + 0.3))

ROT = ["rotor", "generator", "wheel3", "pinion3"] + [f"ps{i}_{m}" for i in (1, 2)
                                                     for m in ("sun", "ring", "carrier", "planet0", "planet1", "planet2")]


def _shaft_kt(name: str) -> float:
    d, length = SHAFTS[name]
    return G_STEEL * math.pi * d**4 / (32 * length)


def torsional_matrices(system: geardyn.System) -> tuple[np.ndarray, np.ndarray]:
    """M and K of the torsional model of the gearbox over the rotations `ROT` (absolute, one sense
    positive): stiffnesses and radii from the cited data (module docstring), inertias, masses and
    the ring support from `system`."""
    d = system.to_dict()
    body = {b["name"]: b for b in d["body"]}
    n = len(ROT)
    ix = {name: i for i, name in enumerate(ROT)}
    m, k = np.zeros((n, n)), np.zeros((n, n))

    def spring(stiffness: float, deflection: dict[str, float]) -> None:
        v = np.zeros(n)
        for name, c in deflection.items():
            v[ix[name]] += c
        k[:] += stiffness * np.outer(v, v)

    for name in ("rotor", "generator", "wheel3", "pinion3"):
        m[ix[name], ix[name]] = body[name]["J"]
    cos_n = math.cos(math.radians(ALPHA_N))
    for i, (st, pd) in enumerate(zip(STAGES, d["planetary"]), start=1):
        r_s, r_p, r_r = (st["module"] * z * cos_n / 2 for z in st["teeth"])
        sun, ring, carrier = f"ps{i}_sun", f"ps{i}_ring", f"ps{i}_carrier"
        m[ix[sun], ix[sun]] = pd["sun"]["J"]
        m[ix[ring], ix[ring]] = pd["ring"]["J"]
        # the planets ride on the carrier: their masses at the centre distance
        m[ix[carrier], ix[carrier]] = pd["carrier"]["J"] + 3 * pd["planet"]["mass"] * st["a_w"] ** 2
        k[ix[ring], ix[ring]] += pd["ring"]["kt"]  # held ring (A6)
        for p in range(3):
            planet = f"ps{i}_planet{p}"
            m[ix[planet], ix[planet]] = pd["planet"]["J"]
            # mesh deflections along the line of action (absolute rotations, one sense positive)
            spring(K_SP[i - 1], {sun: r_s, planet: r_p, carrier: -(r_s + r_p)})
            spring(K_RP[i - 1], {ring: r_r, planet: -r_p, carrier: -(r_r - r_p)})
    beta = math.radians(HELIX_3)
    alpha_t = math.atan(math.tan(math.radians(ALPHA_N)) / math.cos(beta))
    r_p3, r_w3 = (MODULE_3 / math.cos(beta) * z * math.cos(alpha_t) / 2 for z in TEETH_3)
    spring(K_PW, {"wheel3": r_w3, "pinion3": r_p3})
    for shaft, a, b in (("LSS", "rotor", "ps1_carrier"), ("ISS", "ps1_sun", "ps2_carrier"),
                        ("HS-IS", "ps2_sun", "wheel3"), ("HSS", "pinion3", "generator")):
        spring(_shaft_kt(shaft), {a: 1.0, b: -1.0})
    return m, k


def torsional_reference(system: geardyn.System) -> np.ndarray:
    """The natural frequencies (Hz, ascending) of the torsional model (`torsional_matrices`)."""
    m, k = torsional_matrices(system)
    return np.sqrt(np.clip(sl.eigh(k, m, eigvals_only=True), 0.0, None)) / (2 * math.pi)


def geardyn_torsional(system: geardyn.System) -> np.ndarray:
    """geardyn's linearised M, K of `system` restricted to the torsional motions: every centre
    held, each planet's centre carried by its carrier (tangential `carrier.radius x th_c`)."""
    lin = compiled(system).linearization()
    labels = list(lin["labels"])
    t = np.zeros((len(labels), len(ROT)))
    for j, name in enumerate(ROT):
        t[labels.index(f"{name}.th"), j] = 1.0
    for i, pd in enumerate(system.to_dict()["planetary"], start=1):
        for p in range(3):
            t[labels.index(f"ps{i}_planet{p}.tangential"), ROT.index(f"ps{i}_carrier")] = pd["carrier"]["radius"]
    m, k = t.T @ np.asarray(lin["M"]) @ t, t.T @ np.asarray(lin["K"]) @ t
    return np.sqrt(np.clip(sl.eigh(k, m, eigvals_only=True), 0.0, None)) / (2 * math.pi)


def _stiffened(system: geardyn.System, kb: float) -> geardyn.System:
    """`system` with every lateral support (bearings, sun/ring/carrier supports, planet bearings) k_b,
    and a spatial gear's axial and tilting supports too (N/m, N m/rad: the planar limit)."""
    bearings = system.to_dict()["bearing"]
    changes = {f"bearing.{j}.{a}": kb for j in range(len(bearings)) for a in ("kx", "ky")}
    changes |= {f"bearing.{j}.{a}": kb for j, b in enumerate(bearings) for a in ("kz", "krx", "kry") if b.get(a)}
    for j in (0, 1):
        changes |= {f"planetary.{j}.{mem}.{a}": kb for mem in ("sun", "ring", "carrier") for a in ("kx", "ky")}
        changes |= {f"planetary.{j}.planet.kr": kb, f"planetary.{j}.planet.kt": kb}
    return system.replace(changes)


def _rel(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Relative differences of the elastic frequencies (the first, rigid one is 0 in both)."""
    return np.abs(a[1:] / b[1:] - 1.0)


@pytest.fixture(scope="module")
def gearbox() -> geardyn.System:
    return geardyn.presets.nrel_5mw_gearbox()


@pytest.fixture(scope="module")
def reference(gearbox) -> np.ndarray:
    return torsional_reference(gearbox)


def test_torsional_reference_turns_as_table_v_says(gearbox):
    """The reference's one rigid-body mode (the rings held at 1e12 N m/rad keep it, as the train
    turns freely) turns the generator by the overall ratio of the teeth, the opposite way (the
    parallel stage), the suns by their stages' ratios, the rings not at all."""
    m, k = torsional_matrices(gearbox)
    w2, v = sl.eigh(k, m)
    assert w2[0] < 1e-12 * w2[-1] and w2[1] > 1.0  # one zero eigenvalue, the next (2 pi 2.05 Hz)^2
    q = dict(zip(ROT, v[:, 0] / v[ROT.index("rotor"), 0]))
    u1, u2, u3 = 1 + 56 / 19, 1 + 93 / 18, 95 / 24
    # measured: the ratios to 2.0e-10 (eigh's null vector; K's entries span 1e8 to 1e12), the rings 1.3e-13
    assert q["ps1_carrier"] == pytest.approx(1.0, rel=1e-9)
    assert q["ps1_sun"] == pytest.approx(u1, rel=1e-9)
    assert q["ps2_sun"] == pytest.approx(u1 * u2, rel=1e-9)
    assert q["generator"] == pytest.approx(-u1 * u2 * u3, rel=1e-9)
    assert abs(q["ps1_ring"]) < 1e-12 and abs(q["ps2_ring"]) < 1e-12


def test_geardyn_restricted_to_torsion_is_the_torsional_model(gearbox, reference):
    """All 16 frequencies (2.05 Hz to 2.27 kHz), measured at most 7.7e-7 apart: the preset prints
    the shafts' torsional stiffnesses to 6 digits (A8), the reference computes them; tolerance 5e-6."""
    f = geardyn_torsional(gearbox)
    assert f[0] < 1e-5 * f[-1]
    assert np.max(_rel(f, reference)) < 5e-6


def test_stiffened_planar_model_converges_to_the_torsional_model(gearbox, reference):
    """The first three elastic frequencies of geardyn's model (`geardyn.modes`) with every lateral
    support k_b = 1e10 and 1e11 N/m (the largest a [[bearing]] takes), the spatial gears' axial and
    tilting supports too: measured relative distances to the torsional model 2.2e-2, 9.4e-2, 1.6e-1
    and 2.2e-3, 1.0e-2, 1.0e-2; the distance falls by 9.7, 9.1, 15.5 for 10x k_b (first order in
    1/k_b; the third faster, a stiffened tilting mode of wheel3 passing it between the two)."""
    e10 = _rel(np.asarray(geardyn.modes(_stiffened(gearbox, 1e10)).frequencies_hz)[:4], reference[:4])
    e11 = _rel(np.asarray(geardyn.modes(_stiffened(gearbox, 1e11)).frequencies_hz)[:4], reference[:4])
    assert np.all(e11 < np.array([1e-2, 5e-2, 5e-2]))
    ratio = e10 / e11
    assert np.all((ratio > 7.0) & (ratio < 17.0))


def _stage1_ring_57(system: geardyn.System) -> dict:
    """Stage 1 with a 57-tooth ring (ratio 1 + 57/19 = 4.0 for Table V's 3.947): the ring's base
    radius and its mesh's working angle moved with it, the centre distance kept."""
    planet = system.to_dict()["planetary"][0]["planet"]
    r_r = planet["base_radius"] * 57 / 17
    alpha = math.degrees(math.acos((r_r - planet["base_radius"]) / 0.863))
    return {"planetary.0.ring.teeth": 57, "planetary.0.ring.base_radius": r_r,
            "planetary.0.ring_planet.pressure_angle_deg": alpha,
            "planetary.0.layout_check": False}  # (19 + 57) / 3 planets: not assembled, only the ratio is wrong


@pytest.mark.parametrize("wrong, measured", [
    (_stage1_ring_57, 1.1e-2),                                            # a wrong stage ratio
    (lambda s: {"planetary.0.sun_planet.km": 2 * K_SP[0]}, 2.0e-1),       # stage 1 k_SP doubled
    (lambda s: {"planetary.1.sun_planet.km": 2 * K_SP[1]}, 2.6e-1),       # stage 2 k_SP doubled
    (lambda s: {"mesh.0.km": 0.5 * K_PW}, 1.6e-1),                        # k_PW halved
], ids=["stage1_ratio_4.0", "stage1_k_SP_x2", "stage2_k_SP_x2", "k_PW_half"])
def test_the_check_fails_for_a_wrong_ratio_or_mesh_stiffness(gearbox, reference, wrong, measured):
    """The same comparison on a preset with one ratio or mesh stiffness wrong: the largest relative
    distance measured (beside each case) is 2000 times the 5e-6 tolerance or more."""
    worst = np.max(_rel(geardyn_torsional(gearbox.replace(wrong(gearbox))), reference))
    assert worst == pytest.approx(measured, rel=0.1)
    assert worst > 1000 * 5e-6


def test_two_inertia_model_of_the_repository():
    """The repository's own two-inertia model of this drivetrain (`torsional_2DOF` of the Python
    port gfsReboucas/Drivetrain-python: rotor against the generator reflected through the overall
    ratio, the LSS in series with the reflected HSS) computes 2.27549207 Hz (its
    tests/test_nrel_5mw.py, line 56). The same from the cited values here: rotor 5.7231535e7 kg m^2
    (A5), generator 534.116 kg m^2 (Jonkman et al. 2009, Table 5-1), the shafts above, the teeth
    of Table V: measured 2.2754920663 Hz, 1.5e-9 from theirs (rounded to 9 digits); tolerance 1e-8."""
    u = (1 + 56 / 19) * (1 + 93 / 18) * 95 / 24
    k_lss, k_hss = _shaft_kt("LSS"), _shaft_kt("HSS") * u**2
    k = k_lss * k_hss / (k_lss + k_hss)
    f = math.sqrt(k * (1 / 5.7231535e7 + 1 / (534.116 * u**2))) / (2 * math.pi)
    assert f == pytest.approx(2.27549207, rel=1e-8)
