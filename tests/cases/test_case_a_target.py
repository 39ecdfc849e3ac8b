"""Issue 3's arrival target for Case A (configs/cadam2d.yaml, l0 = 0.02 m): every gauge
within 0.2 s of the measured arrival.  Behind the ``validation`` marker (``python -m
pytest -m validation``), because it takes about 14 minutes (to 7.8 s) and because today
it fails (README "Validation", docs/validation/cadam2d.md).  Measured: -0.28 / -0.48 /
-0.43 / -0.01 s at P1-P4 with numba on two threads, and P4 +0.05 s on one (as in a
pytest-xdist worker; the threads' sums round differently; thirty-second session).  Its
own file, so that pytest-xdist runs it beside the building's target
(tests/cases/test_building_target.py)."""
from __future__ import annotations

import pytest

from _gauge_record import arrival_errors, missed


@pytest.mark.validation
@pytest.mark.timeout(3600)  # the suite's 900 s is for the default tests
def test_case_a_at_the_paper_resolution_reaches_every_gauge_within_0_2_s():
    errors = arrival_errors("cadam2d.yaml", 7.8, 0.02)  # P4 measured at 7.43 s
    assert not missed(errors, 0.2), errors
