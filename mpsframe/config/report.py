"""The ``report:`` section of a run config: what ``mpsframe report`` draws and measures.

Pure data (pydantic only).  Lengths in m, times in s.  ``None`` means "choose from the run"
(the default of each field says how).
"""
from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, field_validator, model_validator

from mpsframe.config.strict import Strict

PlanPoint = Annotated[list[float], Field(min_length=2, max_length=2)]


class SpeedMapConfig(Strict):
    """Plan view of the speed of the topmost fluid particles (3D runs)."""

    time: float | None = Field(None, ge=0.0, description="snapshot time, s; None = last snapshot")
    region: list[PlanPoint] | None = Field(
        None, description="[[xmin, ymin], [xmax, ymax]] plan window, m; None = all particles"
    )
    cell_m: float | None = Field(None, gt=0.0, description="plan grid cell, m; None = 2 l0")
    top_layer_m: float | None = Field(
        None, gt=0.0, description="particles within this of a cell's highest fluid particle count as surface, m; None = 1.5 l0"
    )

    @field_validator("region")
    @classmethod
    def _region_ordered(cls, v):
        if v is None:
            return v
        if len(v) != 2 or not (v[0][0] < v[1][0] and v[0][1] < v[1][1]):
            raise ValueError("region must be [[xmin, ymin], [xmax, ymax]] with xmin < xmax, ymin < ymax")
        return v


class ShallowWaterConfig(Strict):
    """The depth-averaged (de Saint-Venant) model of the run's scene, drawn beside its
    gauges (mpsframe/report/shallow_water.py)."""

    manning: float | None = Field(
        None, ge=0.0, le=0.1, description="Manning n, s m^-1/3; None = the run's manning friction n, else 0"
    )
    cell_m: float = Field(0.05, gt=0.0, description="cell width of the model's grid, m")


class FrontConfig(Strict):
    """The surge front of a collapsing 2D column against a measured front, in Martin &
    Moyce's variables: Z = x/a (distance from the back wall over the column's width a)
    against T = n t sqrt(g/a), n^2 = height/a; optionally also the residual height at
    the back wall (mpsframe/report/front.py)."""

    reference: str = Field(
        min_length=1, description="measured front, 'dataset:front_name' (e.g. martin_moyce_1952:front_a2.25in_table)"
    )
    T_min: float = Field(0.0, ge=0.0, description="score the measured points with T >= this (dimensionless)")
    T_max: float | None = Field(
        None, gt=0.0, description="... and T <= this; None = up to the end of the record"
    )
    tolerance: float = Field(0.10, gt=0.0, description="largest |Z error| at or below this is flagged ok (a fraction)")
    height_reference: str | None = Field(
        None, min_length=1,
        description="measured residual height at the back wall, 'dataset:height_name' (H = h/height against "
                    "tau = t sqrt(g/a); e.g. martin_moyce_1952:height_a2.25in_table), scored over the whole "
                    "record with the same tolerance; None = not scored",
    )
    body_depths_a: list[Annotated[float, Field(gt=0.0)]] = Field(
        default_factory=list,
        description="also score the front of the surge's body, where the water first stands less than d a deep "
                    "(front.front_at_depth), for each d, against the same measured front: a diagnosis of how "
                    "much of the lead is the surge's thin tip (metrics.md 'Front of the surge's body', "
                    "body_front_errors.csv); the front above stays the metric",
    )

    @model_validator(mode="after")
    def _range_ordered(self):
        if self.T_max is not None and self.T_max <= self.T_min:
            raise ValueError(f"T_max ({self.T_max:g}) must exceed T_min ({self.T_min:g})")
        return self


class ReportConfig(Strict):
    """Figures and gauge metrics of ``mpsframe report`` (see mpsframe/report/)."""

    profile_times: list[Annotated[float, Field(ge=0.0)]] | None = Field(
        None, description="snapshot times for free-surface (2D) / centre-line (3D) figures, s; None = 4 spread over the record, [] = none"
    )
    centreline: list[PlanPoint] | None = Field(
        None, description="plan polyline [[x, y], ...] for the 3D centre-line water level, m; None = no profile"
    )
    centreline_radius_m: float | None = Field(
        None, gt=0.0, description="plan radius of the particle sample around each station, m; None = 2 l0"
    )
    centreline_spacing_m: float | None = Field(
        None, gt=0.0, description="station spacing along the polyline, m; None = l0"
    )
    level_estimator: Literal["volume", "quantile"] = Field(
        "volume",
        description="depth from particle volume per plan area (hat-weighted, robust to splashes) or a high quantile of fluid z",
    )
    level_quantile: float = Field(0.95, gt=0.0, le=1.0, description="quantile of fluid z for level_estimator=quantile")
    speed_map: SpeedMapConfig | None = Field(
        None, description="3D surface-speed map; None = last snapshot, whole plan"
    )
    gauge_threshold_m: float = Field(
        0.01, gt=0.0, description="arrival = first time |h - h(0)| exceeds this, m"
    )
    arrival_persist_s: float = Field(
        0.0, ge=0.0, description="the exceedance must last this long to count as arrival, s (filters one-sample spikes)"
    )
    initial_window_s: float = Field(
        0.5, ge=0.0,
        description="a record starting within this of t = 0 gives its own h(0); a later-starting record uses the simulated h(0), s",
    )
    arrival_tolerance_s: float = Field(0.3, ge=0.0, description="|arrival error| at or below this is flagged ok, s")
    metrics_until_s: float | None = Field(
        None, gt=0.0,
        description="compute the metrics over t <= this only, s (e.g. before a reflection from a truncated channel reaches the gauges); None = the whole record",
    )
    drop_leading_zeros: bool = Field(
        True, description="drop leading zeros of references whose zeros mean 'not recorded' (isolated-building case)"
    )
    shallow_water: ShallowWaterConfig | None = Field(
        None, description="draw the shallow-water model of the scene beside the gauges; None = not drawn"
    )
    front: FrontConfig | None = Field(
        None, description="score the surge front of a 2D collapsing column against a measured one; None = not scored"
    )
    clock_gauge: str | None = Field(
        None, min_length=1,
        description="a gauge with a measured reference that records the release itself (a reservoir's drawdown): "
                    "the report gives the shift of the simulated clock that fits it best and every arrival error "
                    "with that shift (mpsframe/report/metrics.py clock_offset); None = no clock check",
    )
    clock_max_shift_s: float = Field(0.5, gt=0.0, description="largest shift the clock check tries, s")
    clock_until_s: float | None = Field(
        None, gt=0.0,
        description="the clock check fits the measured samples up to this time only (the release), s; "
                    "None = the whole scored record")
    arrival_thresholds_m: list[Annotated[float, Field(gt=0.0)]] = Field(
        default_factory=list,
        description="further thresholds at which every arrival is scored again, as a diagnosis of how much an "
                    "arrival depends on its threshold (metrics.md 'Arrival at other thresholds', "
                    "arrival_thresholds.csv), m; the metrics use gauge_threshold_m",
    )
    pressure_mean_s: float | None = Field(
        None, gt=0.0,
        description="also score each probe's pressure averaged over this centred window (a sensor's finite "
                    "response; MPS pressure is spiky), s; None = the raw record only")
    dpi: int = Field(120, ge=30, le=600, description="PNG resolution, dots per inch")

    @model_validator(mode="after")
    def _centreline_long_enough(self):
        if self.centreline is not None and len(self.centreline) < 2:
            raise ValueError("centreline needs at least two [x, y] points")
        return self
