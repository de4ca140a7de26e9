import pytest

import geardyn


@pytest.fixture
def preset():
    return geardyn.presets.zhou2015()
