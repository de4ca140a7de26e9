"""The documentation site (mkdocs.yml, docs/): built in strict mode with its tutorials executed
at a tiny size, every internal link and anchor of the built pages resolving, the API reference
covering `geardyn.__all__`, and the home page, an API page and a tutorial rendering in headless
Chromium without console errors.

Needs the docs extra (`make docs-deps`): without it these tests are skipped locally and fail in
CI (CI=true), which installs it. The browser tests need Chromium as tests/test_report_browser.py
does (`apt-get install chromium`)."""

from __future__ import annotations

import functools
import html as _html
import http.server
import importlib
import importlib.util
import json
import os
import re
import shutil
import subprocess
import sys
import threading
import time
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urlparse

import pytest

import geardyn

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
EXTRA = ("mkdocs", "material", "mkdocstrings_handlers.python", "mkdocs_jupyter", "ipykernel")
BROWSER = shutil.which("chromium") or shutil.which("chromium-browser")
TUTORIALS = sorted(p.stem for p in (DOCS / "tutorials").glob("*.py"))


def _missing_extra() -> list[str]:
    return [m for m in EXTRA if importlib.util.find_spec(m.split(".")[0]) is None
            or (m.count(".") and importlib.util.find_spec(m) is None)]


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    """The site built as `make docs` builds it (strict), the tutorials at GEARDYN_DOCS_SIZE=tiny."""
    missing = _missing_extra()
    if missing:
        msg = f"the docs extra is not installed ({', '.join(missing)} missing): make docs-deps"
        if os.environ.get("CI") == "true":
            pytest.fail(msg)
        pytest.skip(msg)
    out = tmp_path_factory.mktemp("site") / "site"
    env = {**os.environ, "GEARDYN_DOCS_SIZE": "tiny", "NO_MKDOCS_2_WARNING": "1", "PYTHONWARNINGS": ""}
    start = time.perf_counter()
    res = subprocess.run([sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(out)],
                         cwd=ROOT, env=env, capture_output=True, text=True, timeout=600)
    took = time.perf_counter() - start
    log = res.stdout + res.stderr
    assert res.returncode == 0, f"mkdocs build --strict failed:\n{log[-6000:]}"
    print(f"docs site built with the tutorials executed in {took:.1f} s")  # shown with pytest -s
    return out, log


def _page(site_dir: Path, rel: str) -> str:
    return (site_dir / rel).read_text(encoding="utf-8")


def test_strict_build_logs_no_warning(site):
    _, log = site
    bad = [line for line in log.splitlines() if re.match(r"(WARNING|ERROR)\b", line)]
    assert not bad, "\n".join(bad)


class _Refs(HTMLParser):
    def __init__(self):
        super().__init__()
        self.refs, self.ids = [], set()

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if a.get("id"):
            self.ids.add(a["id"])
        if tag == "a" and a.get("name"):
            self.ids.add(a["name"])
        for key in ("href", "src"):
            if a.get(key) and tag in ("a", "img", "script", "link"):
                self.refs.append(a[key])


def test_every_internal_link_and_anchor_resolves(site):
    site_dir, _ = site
    pages = {p: _Refs() for p in site_dir.rglob("*.html")}
    for p, parser in pages.items():
        parser.feed(p.read_text(encoding="utf-8"))
    broken, checked = [], 0
    for p, parser in pages.items():
        for ref in parser.refs:
            u = urlparse(ref)
            if u.scheme or ref.startswith("//") or ref.startswith("data:"):
                continue
            if not u.path:
                target = p
            elif u.path.startswith("/"):  # the 404 page's links are from the site's root
                target = (site_dir / unquote(u.path).lstrip("/")).resolve()
            else:
                target = (p.parent / unquote(u.path)).resolve()
            if target.is_dir():
                target = target / "index.html"
            checked += 1
            if not target.exists():
                broken.append(f"{p.relative_to(site_dir)}: {ref} (no such file)")
            elif u.fragment and target.suffix == ".html" and unquote(u.fragment) not in pages[target].ids:
                broken.append(f"{p.relative_to(site_dir)}: {ref} (no such anchor)")
    assert checked > 1000
    assert not broken, "\n".join(broken[:40])


def test_no_page_loads_anything_from_outside(site):
    """The site renders offline: no web fonts, scripts or styles from another host."""
    site_dir, _ = site
    for p in site_dir.rglob("*.html"):
        text = p.read_text(encoding="utf-8")
        ext = re.findall(r'<(?:script|link|img)\b[^>]*(?:src|href)="(?:https?:)?//[^"]+"', text)
        assert not ext, f"{p.relative_to(site_dir)} loads {ext[:3]}"


def _api_entries() -> list[tuple[str, str, str]]:
    """(page, object path, heading) of every `::: path` entry of docs/api/*.md."""
    out = []
    for page in sorted((DOCS / "api").glob("*.md")):
        for path, heading in re.findall(r"^::: (\S+)\n    options:\n      heading: \"([^\"]+)\"", page.read_text(), re.M):
            out.append((page.stem, path, heading))
    return out


def _resolve(path: str):
    parts = path.split(".")
    for k in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:k]))
        except ImportError:
            continue
        for name in parts[k:]:
            obj = getattr(obj, name)
        return obj
    raise ImportError(path)


def test_api_reference_covers_every_public_name():
    entries = _api_entries()
    by_heading = {h: p for _, p, h in entries}
    missing = []
    for name in geardyn.__all__:
        if name == "__version__":
            continue
        path = by_heading.get(f"geardyn.{name}")
        if path is None or _resolve(path) is not getattr(geardyn, name):
            missing.append(name)
    assert not missing, f"public names without their API entry: {missing}"
    # every public name and the packages geardyn.geometry and geardyn.rotor
    assert len(entries) == len(geardyn.__all__) - 1 + 2


def test_api_pages_render_signatures_units_and_descriptions(site):
    site_dir, _ = site
    sim = _page(site_dir, "api/simulation.html")
    assert 'id="geardyn.analysis.simulate.simulate"' in sim and "transient_revolutions" in sim
    text = _html.unescape(re.sub(r"<[^>]+>", " ", sim))
    # the docstring's `t_end : absolute end time (s) ...` is the description; the type is the signature's
    row = re.search(r"t_end\s+float\s*\|\s*None\s+absolute end time \(s\)", text)
    assert row, "t_end's row: the type from the signature, the description with its unit"
    text = re.sub(r"\s+", " ", text)
    # `rtol, atol : ...` share a line: each keeps its own default from the signature
    assert re.search(r" atol Sequence ?\[ ?float ?\] ?\| ?ndarray ?\| ?None the adaptive methods' [^|]*? None samples_per_mesh ", text)
    for stem, path, _ in _api_entries():
        assert f'id="{path}"' in _page(site_dir, f"api/{stem}.html"), path


def test_cli_reference_is_generated_from_the_parser(site):
    site_dir, _ = site
    text = _html.unescape(_page(site_dir, "guide/cli.html"))
    from geardyn.cli import make_parser

    import argparse

    sub = next(a for a in make_parser()._actions if isinstance(a, argparse._SubParsersAction))
    for name in sub.choices:
        assert f"usage: geardyn {name}" in text, name


@pytest.mark.parametrize("name", TUTORIALS)
def test_tutorial_executed_with_its_figures(site, name):
    site_dir, _ = site
    page = _page(site_dir, f"tutorials/{name}.html")
    figures = re.findall(r'<img[^>]+src="data:image/png;base64,', page)
    assert len(figures) >= 1, "its figures are embedded"
    assert "Traceback" not in page and "jp-OutputArea-output" in page
    prompts = re.findall(r"In&nbsp;\[(\d+)\]", page) or re.findall(r"In\s*\[(\d+)\]", page)
    assert prompts and all(p.strip() for p in prompts), "every code cell executed"


def test_tutorials_show_notebook_tables_and_progress(site):
    site_dir, _ = site
    seed = _html.unescape(_page(site_dir, "tutorials/seed_pair.html"))
    assert "GearParams: model 'gear8'" in seed and "Trajectory: 8-DOF model" in seed and "Analysis of y1" in seed
    assert re.search(r"sweep: 3/3 points, [\d.]+ points/s", seed), "the sweep's progress bar in the notebook"
    assert "sweep: 0/3 points" not in seed, "of the bar's updates the page keeps the last, as the notebook shows it"
    box = _html.unescape(_page(site_dir, "tutorials/two_stage_gearbox.html"))
    assert "System: 6 bodies, 2 meshes" in box and "Modes: 10 modes of 10 DOF" in box


# -- in a browser ------------------------------------------------------------------------------

#: Put first in a copy of a page: records console errors, uncaught errors and failed loads, then
#: after load what the images decoded to, into a <pre id="browser-probe"> that --dump-dom shows.
PROBE = """<script>
(() => {
  const errors = [];
  const err = console.error.bind(console);
  console.error = (...a) => { errors.push('console.error: ' + a.map(String).join(' ')); err(...a); };
  window.addEventListener('error', e => errors.push(e.message ? 'error: ' + e.message
      : 'failed to load: ' + ((e.target && (e.target.src || e.target.href)) || '?')), true);
  window.addEventListener('unhandledrejection', e => errors.push('unhandled rejection: ' + e.reason));
  window.addEventListener('load', () => setTimeout(() => {
    const imgs = [...document.images].map(i => ({w: i.naturalWidth, h: i.naturalHeight, ok: i.complete,
                                                 alt: i.alt || ''}));
    const pre = document.createElement('pre');
    pre.id = 'browser-probe';
    pre.textContent = JSON.stringify({errors, imgs, title: document.title,
                                      search: !!document.querySelector('.md-search__input')});
    document.body.appendChild(pre);
  }, 1500));
})();
</script>"""

PAGES = ("index.html", "api/simulation.html", "tutorials/seed_pair.html")


@pytest.fixture(scope="module")
def browser():
    if BROWSER is None:
        if os.environ.get("CI") == "true":
            pytest.fail("chromium is not installed (apt-get install -y chromium): the site must be tested in a browser")
        pytest.skip("chromium not installed (apt-get install -y chromium)")
    return BROWSER


@pytest.fixture(scope="module")
def served(site):
    """The built site over HTTP on the loopback interface, as a reader's browser gets it."""
    site_dir, _ = site
    handler = functools.partial(http.server.SimpleHTTPRequestHandler, directory=str(site_dir))
    handler.log_message = lambda *a, **k: None
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    yield site_dir, f"http://127.0.0.1:{server.server_address[1]}"
    server.shutdown()
    server.server_close()


def _chromium(browser, *args, timeout=120):
    cmd = [browser, "--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--no-first-run",
           "--enable-logging=stderr", "--v=0", *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)


@pytest.mark.parametrize("page", PAGES)
def test_page_renders_in_chromium_without_console_errors(browser, served, page):
    site_dir, base = served
    src = site_dir / page
    probe = src.with_name("probe-" + src.name)  # beside the page: its relative links mean the same
    probe.write_text(src.read_text(encoding="utf-8").replace("<head>", "<head>" + PROBE, 1), encoding="utf-8")
    try:
        res = _chromium(browser, "--virtual-time-budget=15000", "--window-size=1280,1000", "--dump-dom",
                        f"{base}/{probe.relative_to(site_dir).as_posix()}")
    finally:
        probe.unlink()
    m = re.search(r'<pre id="browser-probe">(.*?)</pre>', res.stdout, re.S)
    assert m, f"the page did not finish loading in chromium: {res.stderr[-2000:]}"
    found = json.loads(_html.unescape(m.group(1)))
    uncaught = [line for line in res.stderr.splitlines() if "CONSOLE" in line and "Uncaught" in line]
    assert found["errors"] == [] and uncaught == [], found["errors"] + uncaught
    assert found["search"], "the search box is on the page"
    assert found["imgs"] or page.startswith("api/"), "the page's figures"
    for im in found["imgs"]:
        assert im["ok"] and im["w"] > 200 and im["h"] > 150, im


@pytest.mark.parametrize("page", PAGES)
def test_page_screenshot(browser, served, page, tmp_path):
    _, base = served
    shot = tmp_path / (page.replace("/", "_") + ".png")
    res = _chromium(browser, f"--screenshot={shot}", "--window-size=1280,1600", "--virtual-time-budget=10000",
                    f"{base}/{page}")
    assert shot.exists(), res.stderr[-2000:]
    keep = os.environ.get("GEARDYN_DOCS_SCREENSHOTS")  # a folder to keep them in, to look at
    if keep:
        Path(keep).mkdir(parents=True, exist_ok=True)
        shutil.copy(shot, Path(keep) / shot.name)
    import numpy as np
    from PIL import Image

    im = np.asarray(Image.open(shot).convert("L"))
    assert np.unique(im).size > 50  # text, navigation and figures: many grey levels, not a blank page
    dark = (im < 128).mean()
    assert 0.01 < dark < 0.5, f"dark fraction {dark:.3f}: the page is drawn (text on a light background)"
