"""Issue 3's arrival target for the building (configs/building3d.yaml, l0 = 0.0571 m):
every gauge within 0.3 s of the measured arrival.  Behind the ``validation`` marker
(``python -m pytest -m validation``), because it takes about 5 minutes (to 3.1 s) and
because today it fails (README "Validation", docs/validation/building3d.md).  Measured:
+0.36 / +0.55 / +0.25 / +0.59 s at G1-G4, -0.02 s at G6, and G5 dry at 3.1 s (its first
stray particle comes at 4.8-5.2 s; measured 2.71 s), as the 30 s run gave."""
from __future__ import annotations

import pytest

from _gauge_record import arrival_errors, missed


@pytest.mark.validation
@pytest.mark.timeout(1800)
def test_building_reaches_every_gauge_within_0_3_s():
    errors = arrival_errors("building3d.yaml", 3.1, 0.05)  # G5 measured at 2.71 s
    assert not missed(errors, 0.3), errors
