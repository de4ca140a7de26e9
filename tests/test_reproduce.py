"""The reproduction at a reduced size: every figure and report section exists,
verdicts are computed from the stored data, the report's numbers are the data's."""

import json
import re
import shutil

import pytest

import geardyn
from geardyn.reproduce import CLAIMS, TEST
from geardyn.reproduce.claims import evaluate_all, motion_fraction
from geardyn.reproduce.studies import STUDIES
from geardyn.sweep.store import open_sweep


@pytest.fixture(scope="module")
def run(tiny_reproduction_run):
    """The session's reproduction at the TEST size (tests/conftest.py), read only here."""
    return tiny_reproduction_run


@pytest.fixture(scope="module")
def rerun(run, tmp_path_factory):
    """A second reproduction into a copy of the first one's folder: (the copy, what it returned,
    the modification times of the copy's data files and of its branch store before it ran)."""
    out, _ = run
    copy = tmp_path_factory.mktemp("rerun") / "out"
    shutil.copytree(out, copy)
    stamps = {f: f.stat().st_mtime_ns for f in sorted((copy / "data").rglob("*"))
              if f.is_file() and f.name != "sensitivity.json"}
    branch = (copy / "data" / "fig5_branch.zarr").stat().st_mtime_ns
    return copy, geardyn.reproduce(copy, sizes=TEST, quiet=True), stamps, branch


def test_every_figure_and_section_exists(run):
    out, r = run
    for st in STUDIES:
        assert (out / f"{st.fig}.png").stat().st_size > 10_000, st.fig
    assert (out / "sensitivity.png").exists()
    md = (out / "report.md").read_text()
    html = (out / "report.html").read_text()
    for n in range(4, 13):
        assert f"## Fig. {n}:" in md
        assert f"Fig. {n}:" in html
    assert "## Sensitivity" in md and "data:image/png;base64," in html
    assert "<img src=\"http" not in html  # self-contained
    for c in CLAIMS:
        assert f"**Claim {c.claim_id}**" in md
    # the data behind every figure
    for st in STUDIES:
        if st.kind == "sweep":
            assert open_sweep(out / "data" / f"{st.fig}.zarr")["done"].all()
        elif st.kind == "point":
            assert (out / "data" / st.fig / "analysis.nc").exists()
    assert (out / "data" / "fig4.nc").exists()


def test_report_numbers_equal_the_stored_data(run):
    out, r = run
    md = (out / "report.md").read_text()
    ds = open_sweep(out / "data" / "fig5.zarr")
    frac, hit, n = motion_fraction(ds, 3.2e-5, 5.0e-5, "chaotic")
    m = re.search(r"Claim 5d\*\*.*?\n  - geardyn: (\d+) of (\d+) values", md)
    assert m and (int(m.group(1)), int(m.group(2))) == (hit, n)
    saved = {v["claim_id"]: v for v in json.loads((out / "verdicts.json").read_text())}
    for v in r["verdicts"]:
        assert saved[v.claim_id]["verdict"] == v.verdict
        assert f"**verdict: {v.verdict}**" in md


def test_verdicts_follow_the_data(run):
    out, r = run
    results = {st.fig: (open_sweep(out / "data" / f"{st.fig}.zarr") if st.kind == "sweep" else None) for st in STUDIES}
    for st in STUDIES:
        if st.kind == "point":
            results[st.fig] = json.loads((out / "data" / st.fig / "analysis.json").read_text())
    import xarray as xr

    results["fig4"] = xr.open_dataset(out / "data" / "fig4.nc")
    for probe in ("fig5_mesh", "fig9_mesh"):  # the claims that cite a probe need it: missing, it is an error
        results[probe] = json.loads((out / "data" / f"{probe}_section.json").read_text())
    results["sensitivity"] = json.loads((out / "data" / "sensitivity.json").read_text())
    base = {v.claim_id: v.verdict for v in evaluate_all(results)}
    assert base == {v.claim_id: v.verdict for v in r["verdicts"]}
    # make the whole Fig. 5 sweep chaotic: the chaos claim must hold, the quasi-periodic one must fail
    results["fig5"] = results["fig5"].copy()
    results["fig5"]["motion"][:] = 2
    changed = {v.claim_id: v.verdict for v in evaluate_all(results)}
    assert changed["5d"] == "reproduced" and changed["5b"] == "not reproduced"
    results["fig5"]["motion"][:] = 1
    assert {v.claim_id: v.verdict for v in evaluate_all(results)}["5d"] == "not reproduced"


def test_rerun_reuses_the_stores(run, rerun):
    _, r = run
    _, r2, stamps, _ = rerun
    assert len(stamps) > 1000  # every study's stores: 1328 files at the TEST size
    assert [v.verdict for v in r2["verdicts"]] == [v.verdict for v in r["verdicts"]]
    # nothing was recomputed: the stored data files are untouched
    assert {f: f.stat().st_mtime_ns for f in stamps} == stamps


def test_mesh_section_probe_is_reported(run):
    out, r = run
    v = {x.claim_id: x for x in r["verdicts"]}
    for cid, probe in (("5b", "fig5_mesh_section.json"), ("9b", "fig9_mesh_section.json")):
        data = json.loads((out / "data" / probe).read_text())
        assert data["mesh"]["samples"] == 60
        assert f"shows {data['mesh']['distinct_points']} distinct points of 60" in v[cid].evidence


def test_interrupted_reproduction_resumes_to_the_uninterrupted_result(run, tmp_path, monkeypatch):
    import sys

    import numpy as np

    from geardyn.errors import Interrupted

    out, r = run
    sw = sys.modules["geardyn.sweep.run"]
    real, calls = sw.run_points, []

    def interrupted(*a, **k):
        calls.append(1)
        if len(calls) == 3:  # the third sweep, as its first point comes in
            raise KeyboardInterrupt
        yield from real(*a, **k)

    monkeypatch.setattr(sw, "run_points", interrupted)
    with pytest.raises(Interrupted):
        geardyn.reproduce(tmp_path, sizes=TEST, quiet=True)
    assert not (tmp_path / "report.md").exists()
    assert len(calls) == 3
    monkeypatch.setattr(sw, "run_points", real)
    again = geardyn.reproduce(tmp_path, sizes=TEST, quiet=True)
    assert [(v.claim_id, v.verdict, v.evidence) for v in again["verdicts"]] == \
        [(v.claim_id, v.verdict, v.evidence) for v in r["verdicts"]]
    for st in STUDIES:
        if st.kind == "sweep":
            a, b = open_sweep(out / "data" / f"{st.fig}.zarr"), open_sweep(tmp_path / "data" / f"{st.fig}.zarr")
            for v in ("poincare", "amplitude", "motion", "final_state", "rms", "K"):
                assert np.array_equal(a[v].values, b[v].values, equal_nan=True), (st.fig, v)
    assert json.loads((tmp_path / "data" / "sensitivity.json").read_text()) == \
        json.loads((out / "data" / "sensitivity.json").read_text())


def test_the_periodic_orbit_finding_is_the_stored_branch(run, rerun):
    """The report's periodic-orbit section states the grazing point of the stored branch
    and the sweep's onset of chaos, and a rerun reuses the branch store."""
    import numpy as np

    from geardyn.analysis.periodic.store import open_continuation

    out, r = run
    ds = open_continuation(out / "data" / "fig5_branch.zarr")
    f = json.loads((out / "data" / "fig5_branch.json").read_text())
    graze = ds["bifurcation_param"].values[ds["bifurcation_kind"].values == "grazing"]
    assert graze.size == 1 and f["grazing_er"] == float(graze[0])  # measured 1.562e-5 m, inside TEST's range
    sweep = open_sweep(out / "data" / "fig5.zarr")
    chaotic = sweep["er"].values[sweep["motion"].values == 2]
    assert f["sweep_onset_er"] == (float(chaotic.min()) if chaotic.size else None)
    md, html = (out / "report.md").read_text(), (out / "report.html").read_text()
    assert "## Periodic orbits: the Fig. 5 branch continued in e_r" in md and "fig5_branch.png" in md
    assert f"(grazing: contact loss begins) at e_r = {f['grazing_er'] * 1e6:.4g} um" in md
    assert "id='periodic-orbits'" in html
    assert (out / "fig5_branch.png").stat().st_size > 10_000
    copy, _, _, mtime = rerun
    assert (copy / "data" / "fig5_branch.zarr").stat().st_mtime_ns == mtime  # reused, not recomputed
    assert np.isfinite(ds["param"].values).all()


def test_first_loss_of_stability_is_the_first_bifurcation_into_unstable_orbits():
    import numpy as np
    import xarray as xr

    from geardyn.reproduce.branch import first_loss_of_stability

    ds = xr.Dataset({"stable": ("point", np.array([1, 1, 1, 0, 0, 1, 0], bool)),
                     "bifurcation_kind": ("bifurcation", np.array(["grazing", "fold", "neimark_sacker", "fold"])),
                     "bifurcation_after": ("bifurcation", np.array([0, 4, 2, 5])),
                     "bifurcation_param": ("bifurcation", np.array([1.0, 2.0, 3.0, 4.0]))})
    # grazing changes no stability; the Neimark-Sacker point between points 2 and 3 is the first loss
    assert first_loss_of_stability(ds) == {"kind": "neimark_sacker", "er": 3.0}
    assert first_loss_of_stability(ds.assign(stable=("point", np.ones(7, bool)))) is None


def test_the_geometry_stiffness_finding_is_the_stored_sweeps(run):
    """The report's geometry-stiffness section states the onsets of the two stored sweeps
    (the seed system as a train on the rectangular wave and on the geometry's table), the
    two sweeps differ only in the mesh stiffness, and the geometry's contact ratio is the
    seed's (1.557 in the paper's Table 1, computed here from the tooth geometry)."""
    import numpy as np

    from geardyn._rules import dim_name
    from geardyn.reproduce.geometry_onset import PARAM

    out, r = run
    f = json.loads((out / "data" / "geometry_onset.json").read_text())
    rect, geo = (open_sweep(out / "data" / f"fig5_{n}_train.zarr") for n in ("rectangular", "geometry"))
    for ds, row in ((rect, f["rectangular"]), (geo, f["table"])):
        assert ds["done"].all()
        chaotic = ds[dim_name(PARAM)].values[ds["motion"].values == 2]
        assert row["onset_er"] == (float(chaotic.min()) if chaotic.size else None)
        assert row["chaotic_fraction"] == float(np.mean(ds["motion"].values == 2))
    assert abs(f["geometry"]["eps"] - 1.557) < 5e-4  # measured 1.55684
    # the same sweep on another stiffness shape: the responses differ (by about 0.3 um at these sizes)
    assert not np.allclose(rect["poincare"].values, geo["poincare"].values, rtol=0, atol=1e-9)
    md, html = (out / "report.md").read_text(), (out / "report.html").read_text()
    assert "## Mesh stiffness from the gear geometry: onset of chaos at 800 r/min" in md and "geometry_onset.png" in md
    assert f"| {f['geometry']['eps']:.3f} | {f['geometry']['kd_ks']:.2f} |" in md
    assert "id='geometry-stiffness'" in html and "<th>mesh stiffness</th>" in html
    assert (out / "geometry_onset.png").stat().st_size > 10_000


def test_geometry_finding_counts_grid_steps():
    from geardyn.reproduce.geometry_onset import finding_lines

    f = {"geometry": {"module": 0.0106, "eps": 1.557, "kd_ks": 1.68, "mean_stiffness": 5.06e8},
         "er_values": [0.0, 2.5e-6, 5e-6, 7.5e-6], "rectangular": {"onset_er": 2.5e-6, "chaotic_fraction": 0.75},
         "table": {"onset_er": 7.5e-6, "chaotic_fraction": 0.25}}
    text = "\n".join(finding_lines(f))
    assert "2 grid steps (5 um) later than with the assumed rectangular wave" in text
    f["table"] = {"onset_er": None, "chaotic_fraction": 0.0}
    assert "| no chaos in the range | 0.00 |" in "\n".join(finding_lines(f))
