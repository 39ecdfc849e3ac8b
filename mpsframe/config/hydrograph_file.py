"""A hydrograph read from a file: an inflow's ``discharge`` given as the name of a CSV
table (relative to the scene file) instead of an inline ``[[t, Q], ...]``.

The file holds one ``t, Q`` pair a row (s; m^2/s in 2D, m^3/s in 3D), comma
separated; a first row that is not numbers is a header, ``#`` starts a comment, blank
lines are skipped, columns after the second are ignored (a gauging station's export
with a quality flag reads as it is).  The loader puts the rows into the config in place
of the name (mpsframe/config/loader.py), so the resolved config of a run carries the
hydrograph itself and a resumed run does not need the file.
"""
from __future__ import annotations

import csv
from pathlib import Path

from mpsframe.config.files import read_text


class HydrographFileError(ValueError):
    """The file cannot be read as a hydrograph; ``str()`` says where and why."""


def read_hydrograph(path: Path) -> list[list[float]]:
    """``[[t, Q], ...]`` from the CSV file ``path`` (module docstring)."""
    path = Path(path)
    text = read_text(path, "the hydrograph file", HydrographFileError)
    rows: list[list[float]] = []
    first_row_seen = False  # a header may only stand before every other row
    for number, cells in enumerate(csv.reader(text.splitlines()), start=1):
        cells = [c.strip() for c in cells]
        if not cells or not any(cells) or cells[0].startswith("#"):
            continue
        try:
            if len(cells) < 2:
                raise ValueError
            rows.append([float(cells[0]), float(cells[1])])
        except ValueError:
            if not first_row_seen:  # the header
                first_row_seen = True
                continue
            raise HydrographFileError(f"{path}, line {number}: expected two numbers 't, Q', got "
                                      f"{','.join(cells)!r}") from None
        first_row_seen = True
    if not rows:
        raise HydrographFileError(f"the hydrograph file {path} holds no 't, Q' rows")
    return rows
