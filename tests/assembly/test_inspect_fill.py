"""`check`'s fill lines (assembly/inspect.py): what each fluid box holds of its volume on
the lattice, as the particles are built (geometry.lattice.layers_held)."""
from __future__ import annotations

from mpsframe.assembly.inspect import fill_lines
from mpsframe.config.models import Scene


def _scene(box):
    return Scene.model_validate({"dimension": 2, "domain": {"min": [0.0, 0.0], "max": [0.5, 0.5]}, "fluid": [box]})


def test_a_box_by_volume_between_a_cut_layer_and_its_top_holds_nothing():
    """0.013-0.018 m at l0 = 0.02 m: the layer the top cuts has its centre at 0.01 m,
    below the box, so nothing is filled; the line said the box held its top layer at
    90 % of its sites, 0.018 m, +260 %."""
    (line,) = fill_lines(_scene({"min": [0.2, 0.013], "max": [0.4, 0.018], "fill": "volume"}), 0.02)
    assert "holds 10 x 0 layers of l0 = 0.2 x 0 m: -100.0 % of its volume" in line, line
    assert "fill: volume fills" not in line  # the box already asks for that


def test_a_box_by_layers_is_told_of_fill_volume():
    (line,) = fill_lines(_scene({"min": [0.0, 0.0], "max": [0.1, 0.0125]}), 0.005)
    assert "-20.0 % of its volume" in line and "(fill: volume fills the top layer in part)" in line, line
