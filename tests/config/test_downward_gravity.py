"""``downward_g``: the one test of "gravity straight down the last axis" that Manning's
stage, the critical entry and the shallow-water model share."""
import pytest

from mpsframe.config.models import downward_g


@pytest.mark.parametrize("gravity, g", [([0.0, -9.8], 9.8), ([0.0, 0.0, -9.81], 9.81),
                                        ([0.5, -9.8], None), ([0.0, 0.0, 9.8], None),
                                        ([0.0, 0.0], None), ([-9.8, 0.0], None)])
def test_downward_g(gravity, g):
    assert downward_g(gravity) == g
