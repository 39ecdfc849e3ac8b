"""Case A at l0 = 0.05 m for 8 s: the surge reaches P1 within 0.3 s of the measured
arrival (CADAM, digitized; mpsframe/data/cadam_triangular_sill/).

In the default suite (about 3 minutes on two cores).  With the shipped config (stable
set, Manning bed friction n = 0.0125, collision between fluid particles only) the surge
reaches P1 at 1.18 s against 1.34 s measured, 0.16 s early (fifteenth session). It was
1.10 s before the collision at one l0 was added, and 1.04 s without the friction
(README, Validation).
"""
from __future__ import annotations

from _gauge_record import arrival_errors


def test_coarse_case_a_reaches_p1_on_time():
    error = arrival_errors("cadam2d.yaml", 8.0, 0.02, "numerics.l0=0.05")["P1"]
    assert error is not None and abs(error) <= 0.3, error
