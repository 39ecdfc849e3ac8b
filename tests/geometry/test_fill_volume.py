"""A fluid box with ``fill: volume`` (mpsframe.geometry.lattice): the lattice layer that the
box's top cuts is filled at the part of it below the top, at evenly spread sites, so
that a depth between two layers (Case A's 0.75 m and 0.15 m at l0 = 0.02 m: 37.5 and
7.5 layers) holds its volume; ``fill: layers`` (the default) keeps whole layers only."""
from __future__ import annotations

import numpy as np
import pytest

from mpsframe.config.models import Scene
from mpsframe.geometry.lattice import FLUID, build_particles, evenly_filled, layers_held, top_layer

L0 = 0.02


def _fluid(dim, top, fill, width=0.4, l0=L0):
    lo, hi = [0.0] * dim, [width] * (dim - 1) + [top]
    sc = Scene.model_validate({"dimension": dim, "domain": {"min": [-0.1] * dim, "max": [width + 0.1] * (dim - 1) + [1.0]},
                               "fluid": [{"min": lo, "max": hi, "fill": fill}]})
    ps = build_particles(sc, l0, 2, 0)
    return ps.x[ps.type == FLUID]


@pytest.mark.parametrize("top, centre, part", [(0.15, 0.15, 0.5), (0.14, 0.13, 0.0), (0.135, 0.13, 0.75),
                                              (0.155, 0.15, 0.75), (0.145, 0.15, 0.25), (0.75, 0.75, 0.5)])
def test_the_layer_a_top_cuts_and_the_part_of_it_below_the_top(top, centre, part):
    c, f = top_layer(top, L0)
    assert c == pytest.approx(centre, abs=1e-12) and f == pytest.approx(part, abs=1e-9)


@pytest.mark.parametrize("fraction", [0.25, 0.5, 0.75, 0.35])
def test_the_sites_are_filled_evenly(fraction):
    """In a row of n sites, any k consecutive ones hold floor or ceil of k f filled: no gap
    or cluster wider than the fraction needs."""
    n = 200
    row = np.stack([(np.arange(n) + 0.5) * L0, np.full(n, 0.15)], axis=1)
    filled = evenly_filled(row, L0, fraction).astype(int)
    assert abs(filled.sum() - fraction * n) <= 1
    for k in (2, 3, 5, 10):
        window = np.convolve(filled, np.ones(k, int), mode="valid")
        assert window.min() >= np.floor(k * fraction) and window.max() <= np.ceil(k * fraction)
    # the choice is a site's own: asked about half the row, the same sites are filled
    assert np.array_equal(evenly_filled(row[50:150], L0, fraction), filled[50:150].astype(bool))


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("top", [0.15, 0.135, 0.145])
def test_a_box_filled_by_volume_holds_its_volume(dim, top):
    width = 0.4 if dim == 2 else 0.2
    x = _fluid(dim, top, "volume", width)
    volume = width ** (dim - 1) * top
    columns = round(width / L0) ** (dim - 1)
    assert abs(len(x) * L0**dim - volume) <= 0.02 * columns * L0**dim  # within 2 % of one layer's particles
    whole = _fluid(dim, top, "layers", width)
    assert len(whole) % columns == 0  # whole layers: 7 at 0.15 and 0.145 m, 7 at 0.135 m (rounded to the nearest)
    centre, part = top_layer(top, L0)
    top_row = np.abs(x[:, -1] - centre) < 1e-9
    assert np.all(x[:, -1] <= centre + 1e-9)  # nothing above the layer the top cuts
    assert top_row.sum() == pytest.approx(part * columns, abs=0.03 * columns + 1)
    below = x[~top_row]
    assert len(below) == len(x) - top_row.sum() and len(below) % columns == 0  # the layers below are whole


def test_in_3d_the_rows_of_a_half_filled_layer_do_not_line_up():
    x = _fluid(3, 0.15, "volume", 0.2)
    top = x[np.abs(x[:, 2] - 0.15) < 1e-9]
    i = np.round(top[:, 0] / L0 - 0.5).astype(int)
    j = np.round(top[:, 1] / L0 - 0.5).astype(int)
    rows = [frozenset(i[j == jj] % 2) for jj in np.unique(j)]
    assert all(len(r) == 1 for r in rows)  # every other site along each row
    assert len(set(rows)) == 2  # but not the same sites in every row


def test_fill_layers_is_unchanged_and_a_whole_depth_needs_no_part():
    assert np.array_equal(_fluid(2, 0.14, "layers"), _fluid(2, 0.14, "volume"))
    assert len(_fluid(2, 0.15, "layers")) == 20 * 7
    assert len(_fluid(2, 0.15, "volume")) == 20 * 7 + 10


@pytest.mark.parametrize("bottom, top, fill", [(0.0, 0.15, "volume"), (0.0, 0.15, "layers"), (0.0, 0.004, "volume"),
                                               (0.0, 0.004, "layers"), (0.013, 0.018, "volume"), (0.02, 0.135, "volume")])
def test_the_layers_a_box_holds_count_the_particles_it_is_filled_with(bottom, top, fill):
    """layers_held, which `check` and the no-fluid refusal read before any particle is
    built, against the built fluid: 20 sites a row times the layers held (a cut top layer
    at its part).  A box between the cut layer's centre and its top (0.013-0.018 m at
    l0 = 0.02 m: the centre at 0.01 m is below it) holds nothing."""
    sc = Scene.model_validate({"dimension": 2, "domain": {"min": [-0.1, -0.1], "max": [0.5, 1.0]},
                               "fluid": [{"min": [0.0, bottom], "max": [0.4, top], "fill": fill}]})
    held = layers_held(sc.fluid[0], L0)
    ps = build_particles(sc, L0, 2, 0)
    assert held[0] == 20
    assert int(np.count_nonzero(ps.type == FLUID)) == pytest.approx(held[0] * held[1], abs=0.5)
