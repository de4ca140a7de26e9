"""Gyroscopic modes (carrier rotation of a planetary stage) and the speed-dependent Campbell
diagram (geardyn.modes), against independent references: the closed forms of an isotropic
and of an anisotropic oscillator in a rotating frame, the symmetric solver at zero speed, the
free response of the same linear equations integrated in time, the modal structure of
equally spaced planets (derived here and checked by computation), and a brute-force search
for the Campbell crossings on a fine grid.

The gyroscopic and centripetal matrices are built here by hand from the blocks of
docs/systems.md, "Carrier rotation" (`2 m Omega [[0, -1], [1, 0]]` and `m Omega^2 I` on every
stage translation, a planet's softening on its displacement from the carrier's rigid
rotation), so that these tests check the modal analysis on matrices of known form.

The rotating-frame equations `M q'' + G q' + (K - Kc) q = 0` of one body on an isotropic
spring k (fixed frame, hence the same in the rotating one):
    m (q'' + 2 Omega Jm q' - Omega^2 q) + k q = 0,    Jm = [[0, -1], [1, 0]].
With q = phi e^(lambda t) and phi an eigenvector of Jm (Jm phi = +-i phi):
    lambda^2 +- 2 i Omega lambda + k/m - Omega^2 = 0,  lambda = i omega:
    (omega +- Omega)^2 = k/m,  so omega = |sqrt(k/m) -+ Omega|:
the fixed-frame frequency sqrt(k/m) seen from the frame turning at Omega, split into
sqrt(k/m) - Omega (forward whirl) and sqrt(k/m) + Omega (backward whirl); above
Omega = sqrt(k/m) the lower one is Omega - sqrt(k/m) (it passes through 0 at Omega =
sqrt(k/m), where the forward whirl is at rest in the rotating frame). Stable at every speed.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

import geardyn
from geardyn.analysis.modes import GROWTH_RTOL, Modes, campbell

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
JM = np.array([[0.0, -1.0], [1.0, 0.0]])


def rotation_matrices(labels, M, omega, radius=0.0):
    """G and Kc of carrier rotation at omega (rad/s), by hand: every translation pair (x, y) or
    (radial, tangential) of a body gets 2 m omega Jm and m omega^2 I, a planet's softening on its
    displacement from the carrier's rigid rotation, (radial, tangential - radius th_c), so that
    the rigid rotation of the train stays free (`radius` the planet centre circle; th_c the
    rotation of the `_carrier` body of the planet's stage)."""
    M = np.asarray(M)
    n = len(labels)
    G, Kc = np.zeros((n, n)), np.zeros((n, n))
    ix = {k: j for j, k in enumerate(labels)}
    for k, j in ix.items():
        body, q = k.rsplit(".", 1)
        if q in ("x", "radial"):
            j2 = ix[body + (".y" if q == "x" else ".tangential")]
            m = M[j, j]
            G[np.ix_([j, j2], [j, j2])] = 2.0 * m * omega * JM
            Kc[j, j] += m * omega ** 2
            row = np.zeros(n)
            row[j2] = 1.0
            carrier = body.rsplit("_planet", 1)[0] + "_carrier.th"
            if q == "radial" and carrier in ix:
                row[ix[carrier]] = -radius
            Kc += m * omega ** 2 * np.outer(row, row)
    return G, Kc


def rotating_stage(s: geardyn.System, rpm: float) -> Modes:
    """The modes of train `s` with the carrier rotation of its first stage at `rpm` of the
    reference body (hand-made G, Kc) and the train's kinematics (for the Campbell diagram)."""
    lin = geardyn.model.compiled(s).linearization()
    carrier = next(n for n, _ in lin["speed_ratios"] if n.endswith("_carrier"))
    omega = dict(lin["speed_ratios"])[carrier] * rpm * 2.0 * math.pi / 60.0
    G, Kc = rotation_matrices(lin["labels"], lin["M"], omega, s.to_dict()["planetary"][0]["carrier"]["radius"])
    return Modes.from_matrices(lin["M"], lin["K"], lin["labels"], lin["elements"], gyroscopic=G, centripetal=Kc,
                               reference=lin["reference"], reference_rpm=rpm,
                               speed_ratios=dict(lin["speed_ratios"]), mesh_orders=tuple(lin["mesh_orders"]))


def oscillator(m, kx, ky, omega):
    M = np.diag([m, m])
    G, Kc = 2.0 * m * omega * JM, m * omega ** 2 * np.eye(2)
    return Modes.from_matrices(M, np.diag([kx, ky]), ["b.x", "b.y"], gyroscopic=G, centripetal=Kc,
                               reference_rpm=omega * 60.0 / (2.0 * math.pi))


def stage_system(n: int) -> geardyn.System:
    import test_planetary_modes as tpm

    return tpm.system(n)


# -- closed forms ---------------------------------------------------------------
@pytest.mark.parametrize("omega", [0.3, 50.0, 199.0, 300.0, 1000.0])
def test_an_isotropic_oscillator_in_the_rotating_frame_splits_into_wn_plus_and_minus_omega(omega):
    m, k = 2.0, 8e4  # sqrt(k/m) = 200 rad/s
    mo = oscillator(m, k, k, omega)
    wn = math.sqrt(k / m)
    expect = sorted([abs(wn - omega), wn + omega])
    # measured: at most 1.3e-15 relative (omega = 1000)
    np.testing.assert_allclose(2 * math.pi * mo.frequencies_hz, expect, rtol=1e-14)
    assert mo.gyroscopic and mo.stable and not mo.rigid.any()
    # circular whirl: the y part is the x part turned by a quarter period (|phi_y| = |phi_x|)
    np.testing.assert_allclose(np.abs(mo.shapes[0]), np.abs(mo.shapes[1]), rtol=1e-12)  # measured: 3.0e-13
    # the eigenproblem itself: (lambda^2 M + lambda G + K - Kc) phi = 0 (measured: 3.1e-15 of |K| |phi|)
    M, K = np.diag([m, m]), np.diag([k, k])
    G, Kc = 2 * m * omega * JM, m * omega ** 2 * np.eye(2)
    for lam, phi in zip(mo.lambdas, mo.shapes.T):
        r = (lam ** 2 * M + lam * G + K - Kc) @ phi
        assert np.linalg.norm(r) < 2e-14 * (k + m * abs(lam) ** 2) * np.linalg.norm(phi)
        assert abs(np.conj(phi) @ M @ phi - 1) < 2e-15  # mass-normalised (measured: 2.2e-16)


@pytest.mark.parametrize("omega", [50.0, 160.0, 250.0])
def test_an_anisotropic_rotating_oscillator_diverges_between_its_two_frequencies(omega):
    # a rotating shaft with unequal stiffnesses (constant in the rotating frame): with
    # a = kx/m - omega^2, b = ky/m - omega^2 the characteristic equation
    # (lambda^2 + a)(lambda^2 + b) + 4 omega^2 lambda^2 = 0 gives lambda^2 real; one is
    # positive (divergence) exactly when ab < 0, i.e. for wx < omega < wy (here 141 and 200 rad/s)
    m, kx, ky = 1.0, 2e4, 4e4
    mo = oscillator(m, kx, ky, omega)
    a, b = kx / m - omega ** 2, ky / m - omega ** 2
    p = a + b + 4 * omega ** 2
    lam2 = np.array([(-p - math.sqrt(p * p - 4 * a * b)) / 2, (-p + math.sqrt(p * p - 4 * a * b)) / 2])
    inside = math.sqrt(kx / m) < omega < math.sqrt(ky / m)
    assert (a * b < 0) == inside
    assert mo.stable == (not inside) and mo.unstable.sum() == int(inside)
    # measured: 3.9e-16 relative to the largest |lambda^2|
    np.testing.assert_allclose(np.sort(-mo.eigenvalues), np.sort(lam2), atol=3e-15 * abs(lam2).max())
    if inside:
        i = int(np.flatnonzero(mo.unstable)[0])
        assert mo.frequencies_hz[i] == 0.0 and math.isclose(mo.growth_rates[i], math.sqrt(lam2[1]), rel_tol=1e-14)
        assert "UNSTABLE, 1 mode: mode 0 divergence (growth rate" in mo.table()
        d = mo.to_dict()
        assert d["stable"] is False and d["unstable"] == mo.unstable.tolist()
    else:
        assert "stable (largest |Re lambda|" in mo.table() and mo.to_dict()["stable"] is True
        assert np.max(np.abs(mo.growth_rates)) < GROWTH_RTOL * np.abs(mo.lambdas).max()


# -- the symmetric problem stays the symmetric problem -------------------------------
def test_zero_speed_and_zero_matrices_give_eigh_exactly():
    s = geardyn.load_system(EXAMPLES / "planetary_stage.toml")
    lin = geardyn.model.compiled(s).linearization()
    plain = Modes.from_matrices(lin["M"], lin["K"], lin["labels"], lin["elements"])
    n = len(lin["labels"])
    zero = Modes.from_matrices(lin["M"], lin["K"], lin["labels"], lin["elements"], gyroscopic=np.zeros((n, n)),
                               centripetal=np.zeros((n, n)), reference_rpm=100.0)
    at0 = rotating_stage(s, 3000.0).at_speed(0.0)
    for m in (zero, at0):
        assert not m.gyroscopic and m.lambdas is None
        assert np.array_equal(m.frequencies_hz, plain.frequencies_hz) and np.array_equal(m.shapes, plain.shapes)
        assert np.array_equal(m.energy_shares, plain.energy_shares) and m.labels == plain.labels
    assert not zero.speed_dependent and rotating_stage(s, 3000.0).speed_dependent
    # and the rotating modes tend to them: at 0.01 r/min the shift (of the order of the carrier
    # speed over the frequency) is 2.1e-7 relative at most
    slow = rotating_stage(s, 3000.0).at_speed(0.01)
    assert slow.gyroscopic
    elastic = ~plain.rigid
    np.testing.assert_allclose(slow.frequencies_hz[elastic], plain.frequencies_hz[elastic], rtol=1e-6)


# -- a second method: the free response integrated in time --------------------------
def test_frequencies_equal_those_of_the_free_response_integrated_in_time():
    from scipy.integrate import solve_ivp
    from scipy.optimize import least_squares

    s = stage_system(3)
    rpm = 3000.0  # carrier speed (the reference body)
    m = rotating_stage(s, rpm)
    lin = geardyn.model.compiled(s).linearization()
    M, K = np.asarray(lin["M"]), np.asarray(lin["K"])
    G, Kc = rotation_matrices(lin["labels"], M, rpm * 2 * math.pi / 60, s.to_dict()["planetary"][0]["carrier"]["radius"])
    Minv = np.linalg.inv(M)
    A = np.block([[np.zeros_like(M), np.eye(len(M))], [-Minv @ (K - Kc), -Minv @ G]])
    # the split lowest translational pair, a rotational and the highest mode
    picks = [1, 2, 5, len(m) - 1]
    for i in picks:
        f, phi, lam = m.frequencies_hz[i], m.shapes[:, i], m.lambdas[i]
        x0 = np.concatenate([phi.real, (lam * phi).real])  # the real motion Re(phi e^(lambda t)) at t = 0
        T = 30.0 / f
        t = np.linspace(0.0, T, 1501)
        scale = np.max(np.abs(phi))
        atol = np.r_[np.full(len(M), 1e-10 * scale), np.full(len(M), 1e-10 * scale * abs(lam))]
        sol = solve_ivp(lambda _, x: A @ x, (0.0, T), x0, method="DOP853", t_eval=t, rtol=1e-10, atol=atol)
        y = sol.y[: len(M)]
        k = int(np.argmax(np.abs(phi)))
        # the frequency of the DOF that moves most: FFT peak, then a least-squares fit of a sinusoid
        spec = np.abs(np.fft.rfft(y[k] * np.hanning(t.size)))
        f0 = np.fft.rfftfreq(t.size, t[1] - t[0])[int(np.argmax(spec))]
        fit = least_squares(lambda p: p[0] * np.cos(2 * np.pi * p[2] * t) + p[1] * np.sin(2 * np.pi * p[2] * t) - y[k],
                            [y[k][0], 0.0, f0], x_scale=[abs(phi[k]), abs(phi[k]), f0], xtol=1e-15, ftol=1e-15)
        # measured: 6.5e-11 relative at most (the integration tolerance over 30 periods)
        assert abs(fit.x[2] - f) < 5e-10 * f, (i, fit.x[2], f)
        # and the motion stays in that mode: the response is Re(phi e^(i omega t)) (measured 1.0e-7)
        exact = np.real(np.outer(phi, np.exp(lam * t)))
        assert np.max(np.abs(y - exact)) < 1e-6 * scale


# -- the modal structure of equally spaced planets -----------------------------------
CENTRAL = [f"st_{m}.{q}" for m in ("sun", "ring", "carrier") for q in ("x", "y", "th")]


def kinds(m, n):
    ix = {k: j for j, k in enumerate(m.dofs)}
    out = []
    for i in range(len(m)):
        phi = m.shapes[:, i]
        tol = 3e-13 * np.max(np.abs(phi))  # measured: the vanishing parts <= 2.6e-14 of the largest entry
        ct = max(abs(phi[ix[k]]) for k in CENTRAL if not k.endswith(".th"))
        cr = max(abs(phi[ix[k]]) for k in CENTRAL if k.endswith(".th"))
        pl = np.array([[phi[ix[f"st_planet{p}.{q}"]] for q in ("radial", "tangential", "th")] for p in range(n)])
        out.append("planet" if ct < tol and cr < tol else
                   "rotational" if ct < tol and np.max(np.abs(pl - pl[0])) < tol else
                   "translational" if cr < tol else "other")
    return out


@pytest.mark.parametrize("n", [3, 4, 5])
def test_equally_spaced_planets_keep_their_mode_types_and_the_translational_pairs_split(n):
    """Derived here, not cited (the published statement of Cooley & Parker 2012 was not found):
    G and Kc act on each body's own translations and are the same for every planet in its own
    radial/tangential axes, so they commute with the cyclic symmetry of the stage. The planet
    modes (planets moving so that their forces cancel on the central members, multiplicity
    N - 3) keep their type and multiplicity, at the frequencies of one planet with its own
    G, Kc against fixed central members; rotational modes stay single; each translational pair
    (a standing wave in two directions) splits into two single modes (forward and backward)."""
    s = stage_system(n)
    still, fast = geardyn.modes(s), rotating_stage(s, 3000.0)
    a, b = kinds(still, n), kinds(fast, n)
    assert "other" not in a and "other" not in b
    assert {k: a.count(k) for k in set(a)} == {k: b.count(k) for k in set(b)}
    sizes = {k: sorted({len(g) for g in fast.clusters if b[g[0]] == k}) for k in set(b)}
    assert sizes["rotational"] == [1] and sizes["translational"] == [1]
    assert sizes.get("planet", []) == ([] if n == 3 else [n - 3])
    # at rest they were pairs; with rotation they split well beyond REPEATED_RTOL (measured: the
    # closest two translational frequencies 6.3 Hz apart for N = 3, carrier at 50 Hz)
    pairs = [g for g in still.clusters if a[g[0]] == "translational"]
    assert len(pairs) == a.count("translational") // 2 and all(len(g) == 2 for g in pairs)
    assert np.min(np.diff(fast.frequencies_hz[[i for i in range(len(b)) if b[i] == "translational"]])) > 1.0
    if n > 3:
        # the planet modes against one planet with its own G, Kc and fixed central members
        ix = [j for j, d in enumerate(fast.dofs) if d.startswith("st_planet0.")]
        lin = geardyn.model.compiled(s).linearization()
        M, K = np.asarray(lin["M"])[np.ix_(ix, ix)], np.asarray(lin["K"])[np.ix_(ix, ix)]
        G, Kc = rotation_matrices([fast.dofs[j] for j in ix], M, 3000.0 * 2 * math.pi / 60)
        one = Modes.from_matrices(M, K, [fast.dofs[j] for j in ix], gyroscopic=G, centripetal=Kc,
                                  reference_rpm=3000.0)
        planet = [fast.frequencies_hz[g[0]] for g in fast.clusters if b[g[0]] == "planet"]
        # measured: 1.8e-15 relative
        np.testing.assert_allclose(planet, one.frequencies_hz, rtol=1e-14)


def test_unequal_spacing_breaks_the_structure_with_rotation_too():
    import test_planetary_modes as tpm

    s = tpm.system(4, [0.0, 80.0, 180.0, 270.0])
    assert "other" in kinds(rotating_stage(s, 3000.0), 4)


# -- the speed-dependent Campbell diagram -------------------------------------------
def test_campbell_curves_cross_the_lines_where_a_fine_grid_says():
    s = stage_system(4)
    m = rotating_stage(s, 3000.0)
    speeds = np.linspace(0.0, 12000.0, 25)
    c = campbell(m, speeds)
    assert c.curves_hz.shape == (25, len(m)) and c.unstable.shape == (25,)
    # speed 0 gives the non-rotating frequencies exactly (the symmetric solver)
    assert np.array_equal(c.curves_hz[0], geardyn.modes(s).frequencies_hz)
    # the curves bend: the lowest translational pair splits by about 2 x carrier speed / 60 at 12000 r/min
    assert c.curves_hz[-1, 2] - c.curves_hz[-1, 1] > 100.0
    # brute force: sign changes on a fine grid of the same curves, located by linear interpolation
    fine = np.linspace(0.0, 12000.0, 601)
    curves = np.array([m.at_speed(v).frequencies_hz for v in fine])
    found = []
    for e in c.excitations:
        for k in range(curves.shape[1]):
            if np.all(curves[:, k] == 0):
                continue
            h = curves[:, k] - e.order * fine / 60.0
            for j in np.flatnonzero(np.sign(h[:-1]) != np.sign(h[1:])):
                found.append((fine[j] - h[j] * (fine[j + 1] - fine[j]) / (h[j + 1] - h[j]), e.name, k))
    got = sorted((r.speed_rpm, r.excitation, k) for r in c.resonances for k in r.modes)
    found.sort()
    assert len(got) == len(found) > 5
    for (v, name, k), (w, name2, k2) in zip(found, got):
        # measured: 1.7e-4 r/min at most (the interpolation error of the 20 r/min grid)
        assert name == name2 and k == k2 and abs(v - w) < 1e-3
    for r in c.resonances:  # on the curve at that speed, and on the line
        assert math.isclose(m.at_speed(r.speed_rpm).frequencies_hz[r.modes[0]], r.frequency_hz, rel_tol=1e-9)
        assert math.isclose(r.order * r.speed_rpm / 60.0, r.frequency_hz, rel_tol=1e-14)


def test_campbell_figure_draws_curves_and_shades_instability(tmp_path):
    from geardyn.plot.campbell import campbell_axes, plot_campbell

    s = stage_system(4)
    c = campbell(rotating_stage(s, 3000.0), np.linspace(0.0, 6000.0, 13))
    ax = campbell_axes(c)
    assert ax.get_xlabel() == "reference speed: st_carrier (r/min)" and ax.get_ylabel() == "frequency (Hz)"
    curves = [ln for ln in ax.get_lines() if len(ln.get_xdata()) == 13 and ln.get_color() == "0.45"]
    # each curve is drawn in pieces, one line style per whirl direction (forward solid, backward
    # dashed, ...): every speed of every elastic curve in the range is on exactly one piece in the
    # style of its whirl (one rigid curve; those above fmax at every speed are not drawn)
    style = {"-": "forward", "--": "backward", "-.": "planar", ":": ""}
    drawn = np.zeros(c.curves_hz.shape, dtype=int)
    for ln in curves:
        y = np.asarray(ln.get_ydata(), dtype=float)
        on = ~np.isnan(y)
        k = [j for j in range(c.curves_hz.shape[1]) if np.array_equal(y[on], c.curves_hz[on, j])]
        assert len(k) >= 1 and np.all(c.whirl[on, k[0]] == style[ln.get_linestyle()])
        drawn[on, k[0]] += 1
    shown = [k for k in range(1, c.curves_hz.shape[1]) if not np.all(c.curves_hz[:, k] > c.fmax_hz)]
    assert c.modes_above > 0 and len(shown) == len(c.modes) - 1 - c.modes_above
    assert np.all(drawn[:, shown] == 1) and not np.any(drawn[:, 0])
    assert any(not np.allclose(c.curves_hz[:, k], c.curves_hz[0, k]) for k in shown)  # curved, not flat
    labels = ax.get_legend_handles_labels()[1]
    assert {f"natural frequency, {w} whirl" for w in ("forward", "backward")} <= set(labels)
    assert ("unstable (a growth rate > 0)" in labels) == bool(np.any(c.unstable))
    out = plot_campbell(c, tmp_path / "c.png")
    assert out.read_bytes().startswith(b"\x89PNG")


def test_gyroscopic_record_carries_complex_shapes_and_stability():
    s = stage_system(3)
    m = rotating_stage(s, 3000.0)
    d = m.to_dict()
    assert d["gyroscopic"] is True and len(d["growth_rates_per_s"]) == len(m)
    k = m.dofs[3]
    assert d["shapes"][k] == m.shapes[3].real.tolist() and d["shapes_imag"][k] == m.shapes[3].imag.tolist()
    assert d["frequencies_hz"] == sorted(d["frequencies_hz"])
    assert geardyn.modes(s).to_dict()["gyroscopic"] is False and "shapes_imag" not in geardyn.modes(s).to_dict()
    c = campbell(m, np.linspace(0.0, 3000.0, 4)).to_dict()
    assert c["speed_dependent"] is True and len(c["curves_hz"]) == 4 and len(c["unstable"]) == 4


def test_bad_gyroscopic_input_is_refused_by_name():
    M, K = np.eye(2), np.eye(2)
    with pytest.raises(geardyn.ParameterError, match=r"matrix gyroscopic: not skew-symmetric"):
        Modes.from_matrices(M, K, ["a", "b"], gyroscopic=np.eye(2))
    with pytest.raises(geardyn.ParameterError, match=r"matrix centripetal: not symmetric"):
        Modes.from_matrices(M, K, ["a", "b"], centripetal=[[0, 1.0], [0, 0]])
    m = Modes.from_matrices(M, K, ["a", "b"], gyroscopic=JM)  # no reference_rpm
    with pytest.raises(geardyn.ParameterError, match="invalid reference_rpm"):
        m.at_speed(10.0)
    s = stage_system(3)
    with pytest.raises(geardyn.ParameterError, match="at most 2001"):
        campbell(rotating_stage(s, 100.0), np.linspace(0, 100, 2002))


# -- the train's own carrier rotation (the core's linearisation) -----------------------
def test_the_core_gives_the_hand_made_matrices_and_modes_uses_them():
    s = geardyn.load_system(EXAMPLES / "planetary_stage.toml").replace({"planetary.0.carrier_rotation": True})
    lin = geardyn.model.compiled(s).linearization()
    G, Kc = rotation_matrices(lin["labels"], lin["M"], 100.0 * 2 * math.pi / 60,
                              s.to_dict()["planetary"][0]["carrier"]["radius"])
    # measured: equal to the last bit
    assert np.array_equal(np.asarray(lin["gyroscopic"]), G) and np.array_equal(np.asarray(lin["centripetal"]), Kc)
    m = geardyn.modes(s)
    hand = rotating_stage(s, 100.0)
    assert m.gyroscopic and m.speed_dependent and m.stable
    assert np.array_equal(m.frequencies_hz, hand.frequencies_hz) and np.array_equal(m.shapes, hand.shapes)
    off = geardyn.load_system(EXAMPLES / "planetary_stage.toml")
    assert not geardyn.modes(off).gyroscopic and not geardyn.modes(off).speed_dependent


def test_the_modes_command_with_carrier_rotation_end_to_end(tmp_path, capsys):
    from geardyn.cli import main

    out, fig = tmp_path / "m.json", tmp_path / "c.png"
    argv = ["modes", "--system", str(EXAMPLES / "planetary_stage.toml"), "--set", "planetary.0.carrier_rotation=true",
            "--speed", "0:3000:16", "--json", str(out), "--campbell", str(fig)]
    assert main(argv) == 0
    text = capsys.readouterr().out
    assert "gyroscopic modes at 100 r/min of stage_carrier: stable" in text
    assert "gyroscopic modes: stable at every speed" in text
    d = json.loads(out.read_text())
    s = geardyn.load_system(EXAMPLES / "planetary_stage.toml").replace({"planetary.0.carrier_rotation": True})
    m = geardyn.modes(s)
    assert d["gyroscopic"] is True and d["stable"] is True and d["frequencies_hz"] == m.frequencies_hz.tolist()
    assert d["shapes_imag"]["stage_sun.y"] == m.shapes[1].imag.tolist()
    assert d["campbell"]["speed_dependent"] is True and len(d["campbell"]["curves_hz"]) == 16
    # speed 0 of the curves: the stationary-carrier frequencies
    off = geardyn.modes(geardyn.load_system(EXAMPLES / "planetary_stage.toml"))
    assert d["campbell"]["curves_hz"][0] == off.frequencies_hz.tolist()
    assert fig.read_bytes().startswith(b"\x89PNG")
    # too many speeds for a speed-dependent diagram: one line, exit 2, nothing written
    (tmp_path / "x").mkdir()
    rc = main(["modes", "--system", str(EXAMPLES / "planetary_stage.toml"), "--set",
               "planetary.0.carrier_rotation=true", "--speed", "0:3000:5000", "--json", str(tmp_path / "x" / "m.json")])
    err = capsys.readouterr().err
    assert rc == 2 and "allowed at most 2001 with carrier rotation" in err and len(err.strip().splitlines()) == 1
    assert not any((tmp_path / "x").iterdir())


def test_the_nrel_gearbox_with_carrier_rotation_at_rated_speed():
    """Both stages with carrier rotation at the rated 12.1 r/min (supports made isotropic: the
    mean of kx, ky and of cx, cy of each carrier, the same in the run without rotation). To first
    order a mode moves by Im(phi^H G phi) / 2 <= Omega times its kinetic share in the turning
    translations, so no frequency moves by more than the fastest carrier's rotation frequency
    (stage 2: 3.947 x 12.1 / 60 = 0.796 Hz)."""
    # the planar model of the gearbox (its spur-equivalent parallel stage): the preset's spatial
    # gears turn gyroscopically without carrier rotation too, this isolates the carriers' terms
    s = geardyn.load_system(Path(__file__).resolve().parents[1] / "examples" / "nrel_5mw_spur_equivalent.toml")
    d, iso = s.to_dict(), {}
    for i in (0, 1):
        for member in ("sun", "ring", "carrier"):
            e = d["planetary"][i][member]
            for a, b in (("kx", "ky"), ("cx", "cy")):
                v = 0.5 * (e[a] + e[b])
                iso[f"planetary.{i}.{member}.{a}"] = iso[f"planetary.{i}.{member}.{b}"] = v
    still = geardyn.modes(s.replace(iso))
    turning = geardyn.modes(s.replace({**iso, "planetary.0.carrier_rotation": True,
                                       "planetary.1.carrier_rotation": True}))
    assert turning.gyroscopic and turning.stable
    shift = turning.frequencies_hz - still.frequencies_hz
    f_carrier = dict(geardyn.model.compiled(s).linearization()["speed_ratios"])["ps2_carrier"] * 12.1 / 60.0
    # measured: 0.653 Hz at most (the 2346.86 Hz pair; the 37.45 Hz pair splits into 36.99 and 37.89 Hz)
    assert np.max(np.abs(shift)) < f_carrier
    # the drivetrain torsion (1.963 Hz) hardly moves: measured -5.6e-6 Hz (-2.9e-6 relative)
    assert abs(shift[1]) < 3e-5 * still.frequencies_hz[1]
    # the lowest translational pair (repeated without rotation) splits: measured 0.896 Hz
    assert still.frequencies_hz[2] == pytest.approx(still.frequencies_hz[3], rel=1e-8)
    assert 0.5 < turning.frequencies_hz[3] - turning.frequencies_hz[2] < 2 * f_carrier


def test_frequencies_at_are_those_of_at_speed():
    m = rotating_stage(stage_system(4), 3000.0)
    for v in (0.0, 10.0, 3000.0, 20000.0):
        # measured: 4.5e-16 relative (the same eigenvalues, computed without the vectors)
        np.testing.assert_allclose(m.frequencies_at(v), m.at_speed(v).frequencies_hz, rtol=1e-13, atol=0)
    with pytest.raises(geardyn.ParameterError, match="invalid speed -1.0 r/min"):
        m.frequencies_at(-1.0)


# -- scaling to another speed against the core's own matrices at that speed -------------
def _stage_at(rpm: float, n: int = 4) -> geardyn.System:
    """The Lin & Parker-sized stage with its carrier rotation on, the carrier at `rpm` (its G and Kc
    assembled by the core at that speed)."""
    import test_planetary_modes as tpm

    return geardyn.System.from_dict({"planetary": [tpm.stage(n, carrier_rotation=True)],
                                     "speed": {"body": "st_carrier", "rpm": rpm}})


@pytest.mark.parametrize("rpm", [500.0, 7000.0, 12000.0])
def test_at_speed_and_frequencies_at_are_the_modes_of_the_system_built_at_that_speed(rpm):
    # the modes of the 3000 r/min system scaled to `rpm` (G by s, Kc by s^2) against those of the
    # same system assembled by the core at `rpm`: an independent source of G and Kc at the new speed
    # (s = 1/6 to 4: a Kc scaled by s instead of s^2 is off by 1e-2 to 1e-1 of a frequency)
    ref = geardyn.modes(_stage_at(3000.0))
    there = geardyn.modes(_stage_at(rpm))
    assert ref.gyroscopic and there.gyroscopic and there.stable
    scaled = ref.at_speed(rpm)
    # measured: at most 8.1e-15 relative (round-off of the eigenvalues)
    np.testing.assert_allclose(scaled.frequencies_hz, there.frequencies_hz, rtol=1e-13, atol=1e-9)
    np.testing.assert_allclose(ref.frequencies_at(rpm), there.frequencies_hz, rtol=1e-13, atol=1e-9)
    assert np.array_equal(scaled.rigid, there.rigid) and scaled.stable == there.stable
    # the frequencies do move with the speed (a check that cannot pass by the scaling doing nothing)
    assert np.max(np.abs(there.frequencies_hz - ref.frequencies_hz)) > 10.0


@pytest.mark.parametrize("speed", [0.1, 2.5, 3.4, 6.0])
def test_the_rotating_oscillator_scaled_to_another_speed_has_its_closed_form(speed):
    # built at omega_ref = 50 rad/s, evaluated at speed * omega_ref: (omega -+ Omega)^2 = k/m at the new
    # Omega (module docstring), Omega from 5 to 300 rad/s, through the forward whirl's rest at 200 rad/s
    m, k, omega_ref = 2.0, 8e4, 50.0
    mo = oscillator(m, k, k, omega_ref)
    rpm = speed * omega_ref * 60.0 / (2.0 * math.pi)
    omega = speed * omega_ref
    wn = math.sqrt(k / m)
    expect = sorted([abs(wn - omega), wn + omega])
    # measured: 1.3e-15 relative at most
    np.testing.assert_allclose(2 * math.pi * mo.at_speed(rpm).frequencies_hz, expect, rtol=1e-13)
    np.testing.assert_allclose(2 * math.pi * mo.frequencies_at(rpm), expect, rtol=1e-13)
    # the anisotropic one diverges exactly between its two fixed-frame frequencies (141 and 200 rad/s:
    # unstable at 170 rad/s, speed 3.4)
    an = oscillator(1.0, 2e4, 4e4, omega_ref).at_speed(rpm)
    assert an.stable == (not math.sqrt(2e4) < omega < math.sqrt(4e4))
