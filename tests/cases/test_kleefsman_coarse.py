"""The 3D dam break against a box (Kleefsman et al. 2005, MARIN; configs/kleefsman3d.yaml,
measured heights in mpsframe/data/kleefsman_2005/) at l0 = 0.05 m for 1.2 s: every gauge
sees the front within 0.3 s of the measured arrival, the building case's target.

In the default suite (about half a minute on two cores). Measured at this l0 over the
whole 6 s (README, Validation): arrival errors +0.05 / +0.04 / -0.21 / +0.01 s at
H1-H4, nRMS 0.13 / 0.09 / 0.11 / 0.05.
"""
from __future__ import annotations

from _gauge_record import arrival_errors

T_END = 1.2  # s: after the last measured arrival (H3, behind the box, 0.92 s)


def test_coarse_3d_dam_break_reaches_every_gauge_on_time():
    errors = arrival_errors("kleefsman3d.yaml", T_END, 0.01, "numerics.l0=0.05")
    assert all(e is not None and abs(e) <= 0.3 for e in errors.values()), errors
