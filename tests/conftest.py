"""Shared fixtures, and the order and grouping of the tests for a parallel run.

`make test` runs pytest on every core with pytest-xdist (`-n auto --dist loadgroup`): each test
file is one group, sent whole to one worker, so a module-scoped fixture is computed once; the files
that share the session's tiny reproduction are one group, so it is computed once too. The slowest
groups go first: a worker that is free takes the next group, and the long ones do not end the run
alone. In a run without workers (`pytest tests/test_x.py`) the groups do nothing."""

import pytest

import geardyn

#: The files sent to the workers first, slowest first: the seconds of their tests in one parallel
#: run on the 2-core machine crowded by other work (load 5 to 7; `pytest -n 2 --durations=0`, setup
#: and calls of a file added; 3250 s in all). The order only balances the workers: a file not
#: listed follows them in the usual order.
SLOW_FIRST = (
    "test_reproduce.py",  # 600 s, with test_readme.py (450 s) and test_report_browser.py (15 s): one group
    "test_readme.py",
    "test_report_browser.py",
    "test_readme_cli.py",  # 130 s on an idle machine (apart from test_readme.py, so on the other worker)
    "test_four_panel_trains.py",  # 255 s
    "test_reliability_store.py",  # 250 s
    "test_sweep.py",  # 230 s
    "test_class_invariance.py",  # 120 s
    "test_docs_site.py",  # 120 s
    "test_rattle.py",  # 115 s
    "test_store_holes.py",  # 115 s
    "test_figures.py",  # 110 s
    "test_analysis.py",  # 75 s
    "test_continuation_store.py",  # 65 s
    "test_progress_calls.py",  # 65 s
    "test_cli.py",  # 60 s
)

#: The fixtures of one reproduction shared between files: the files using them form one group.
SHARED_REPRODUCTION = {"tiny_reproduction", "tiny_reproduction_run"}


@pytest.fixture
def preset():
    return geardyn.presets.zhou2015()


@pytest.fixture(scope="session")
def tiny_reproduction_run(tmp_path_factory):
    """One reproduction at the TEST size, shared by the tests that only read it (copy the
    folder before changing it): (the output folder, what `geardyn.reproduce` returned)."""
    from geardyn.reproduce import TEST

    out = tmp_path_factory.mktemp("tiny_reproduction") / "out"
    return out, geardyn.reproduce(out, sizes=TEST, quiet=True)


@pytest.fixture(scope="session")
def tiny_reproduction(tiny_reproduction_run):
    """The output folder of the shared reproduction at the TEST size (copy it before changing it)."""
    return tiny_reproduction_run[0]


def pytest_configure(config):
    config.addinivalue_line("markers", "xdist_group(name): run the tests of one group on one worker (pytest-xdist)")


def pytest_collection_modifyitems(config, items):
    """Each file one xdist group (those sharing the reproduction one group together), the slowest first."""
    sharing = {item.path for item in items if SHARED_REPRODUCTION & set(getattr(item, "fixturenames", ()))}
    for item in items:
        group = "tiny_reproduction" if item.path in sharing else item.path.name
        item.add_marker(pytest.mark.xdist_group(group))
    rank = {name: k for k, name in enumerate(SLOW_FIRST)}
    # a stable sort on the file: each file's tests stay together and in their order
    items.sort(key=lambda item: rank.get(item.path.name, len(SLOW_FIRST)))
