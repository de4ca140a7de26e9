import pytest

import geardyn


@pytest.fixture
def preset():
    return geardyn.presets.zhou2015()


@pytest.fixture(scope="session")
def tiny_reproduction(tmp_path_factory):
    """One reproduction at the TEST size, shared by the tests that only read it
    (copy it before changing it)."""
    from geardyn.reproduce import TEST

    out = tmp_path_factory.mktemp("tiny_reproduction") / "out"
    geardyn.reproduce(out, sizes=TEST, quiet=True)
    return out
