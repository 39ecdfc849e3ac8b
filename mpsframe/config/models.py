"""Pydantic models of a scene file: scene, physics, numerics, run, outputs.

Pure data: strict (unknown keys are errors), SI units, physically meaningless values
refused.  Stage and sink choices are validated here only as ``{type: name, ...}``; the
chosen implementation's own ``Params`` are checked in a second phase by the assembly,
which knows the registries.
"""
from __future__ import annotations

from typing import Annotated, Any, ClassVar, Literal, Union

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, PrivateAttr, field_validator, model_validator

from mpsframe.config.report import ReportConfig
from mpsframe.config.strict import Strict

Vector = list[float]
# a gauge's, section's, probe's or inflow's name heads a CSV column and labels a ROS 2
# array, both comma-separated, and names an entity path in rerun: no commas, spaces or slashes
NAME_PATTERN = r"^[A-Za-z0-9_.-]+$"
SiteName = Annotated[str, Field(min_length=1, pattern=NAME_PATTERN,
                                description="letters, digits, '_', '-' and '.' (a CSV column and a ROS 2 label)")]


# -- geometry ------------------------------------------------------------------------------
class MinMax(Strict):
    """An axis-aligned box [min, max] (m)."""

    min: Vector
    max: Vector

    @model_validator(mode="after")
    def _ordered(self):
        if len(self.min) != len(self.max):
            raise ValueError("min and max need the same number of coordinates")
        if any(a >= b for a, b in zip(self.min, self.max)):
            raise ValueError(f"min {self.min} must be below max {self.max} in every coordinate")
        return self


class BoxSolid(MinMax):
    """Solid axis-aligned box [min, max] (m)."""

    type: Literal["box"]


class TankSolid(MinMax):
    """Walls around the open-topped interior [min, max] (m): the solid is everything
    outside the interior extended upwards, so only the bottom and sides are walls."""

    type: Literal["tank"]


class BedProfileSolid(Strict):
    """2D bed: the solid lies below the polyline ``points`` [[x, z], ...] (m), x increasing;
    beyond its ends the profile continues flat."""

    type: Literal["bed_profile"]
    points: list[Annotated[list[float], Field(min_length=2, max_length=2)]] = Field(min_length=2)

    @field_validator("points")
    @classmethod
    def _increasing(cls, pts):
        xs = [p[0] for p in pts]
        if any(b <= a for a, b in zip(xs, xs[1:])):
            raise ValueError("bed profile x coordinates must increase strictly")
        return pts


class ExtrusionSolid(Strict):
    """3D prism: the plane polygon ``polygon`` [[a, b], ...] (m) extruded along ``axis``
    over ``range`` [lo, hi] (m).  The polygon's coordinates are the two other axes in
    order (axis z: (x, y); axis y: (x, z); axis x: (y, z))."""

    type: Literal["extrusion"]
    polygon: list[Annotated[list[float], Field(min_length=2, max_length=2)]] = Field(min_length=3)
    axis: Literal["x", "y", "z"] = "z"
    range: Annotated[list[float], Field(min_length=2, max_length=2)]

    @field_validator("range")
    @classmethod
    def _range(cls, r):
        if r[0] >= r[1]:
            raise ValueError(f"range {r} must be [lo, hi] with lo < hi")
        return r


class UnionSolid(Strict):
    type: Literal["union"]
    parts: list["Solid"] = Field(min_length=1)


class DifferenceSolid(Strict):
    """``base`` minus every solid of ``subtract``."""

    type: Literal["difference"]
    base: "Solid"
    subtract: list["Solid"] = Field(min_length=1)


Solid = Annotated[
    Union[BoxSolid, TankSolid, BedProfileSolid, ExtrusionSolid, UnionSolid, DifferenceSolid],
    Field(discriminator="type"),
]
UnionSolid.model_rebuild()
DifferenceSolid.model_rebuild()


class Gate(MinMax):
    """A plate [min, max] (m) that holds the fluid until it is pulled up: from ``start``
    (s) its wall particles rise at ``lift_speed`` (m/s) along the vertical (the last
    axis) until they have risen ``travel`` (m; default the plate's own height).  The
    experiments' dam breaks are released this way; a solid in ``solids`` is removed at
    once or never."""

    lift_speed: float = Field(gt=0, description="speed of the lift, m/s")
    start: float = Field(0.0, ge=0, description="time the lift begins, s")
    travel: float | None = Field(None, gt=0, description="how far the plate rises, m (default: its height)")

    def rise_at(self, t: float) -> float:
        """Height (m) the plate has risen by time ``t`` (s): lift_speed (t - start),
        between 0 and ``travel``."""
        travel = self.travel if self.travel is not None else self.max[-1] - self.min[-1]
        return min(max(t - self.start, 0.0) * self.lift_speed, travel)


class Inflow(Strict):
    """Water entering through a plane face of the scene (an inlet).

    The face is the plane ``axis = at`` (m), bounded across by [min, max] (m, the other
    axes in order: 2D [z]; 3D [y, z] for an x face, [x, z] for a y face); the water
    enters along ``direction``.  Either ``velocity`` (m/s, normal to the face) or
    ``discharge`` (m^3/s in 3D, m^2/s per unit width in 2D) is given: a constant, or a
    hydrograph [[t, Q], ...] (s, increasing t) taken piecewise linear and held beyond
    its ends (the loader reads a CSV file named here into that list,
    mpsframe/config/hydrograph_file.py).  Upstream of the face a buffer of wall layers moves at that speed, a
    piston that feeds the scene one lattice layer at a time (mpsframe/assembly/inflows.py).
    """

    name: SiteName
    direction: Literal["+x", "-x", "+y", "-y"] = Field(description="the way the water enters: along +x, -x (or +y, -y in 3D)")
    at: float = Field(description="coordinate of the face along the direction's axis, m")
    min: Vector = Field(description="lower corner of the face across the flow, m (the other axes in order)")
    max: Vector = Field(description="upper corner of the face across the flow, m")
    velocity: float | None = Field(None, ge=0, description="speed of the water through the face, m/s")
    discharge: float | list[Annotated[list[float], Field(min_length=2, max_length=2)]] | None = Field(
        None, description="water through the face: m^3/s (3D) or m^2/s (2D), a constant, [[t, Q], ...] or the name "
                          "of a CSV file of t, Q rows (relative to the scene file)")
    _table: Any = PrivateAttr(default=None)  # hydrograph_table's arrays and the list they came from
    entry: Literal["face", "critical"] = Field(
        "face", description="face: through the whole face; critical: through its lowest rows, the critical depth "
                            "of the discharge or the water standing downstream if deeper (needs discharge)")

    @model_validator(mode="after")
    def _one_rate(self):
        if (self.velocity is None) == (self.discharge is None):
            raise ValueError(f"inflow '{self.name}' needs exactly one of velocity (m/s) or discharge")
        if self.entry == "critical" and self.velocity is not None:
            raise ValueError(f"inflow '{self.name}': entry 'critical' sets the speed from the discharge; give "
                             "discharge instead of velocity, or entry 'face'")
        if len(self.min) != len(self.max):
            raise ValueError(f"inflow '{self.name}': min and max need the same number of coordinates")
        if any(a >= b for a, b in zip(self.min, self.max)):
            raise ValueError(f"inflow '{self.name}': min {self.min} must be below max {self.max} in every coordinate")
        q = self.discharge
        if isinstance(q, list):
            if not q:
                raise ValueError(f"inflow '{self.name}': the discharge hydrograph is empty")
            ts = [p[0] for p in q]
            back = next((k for k in range(1, len(ts)) if ts[k] <= ts[k - 1]), None)
            if back is not None:
                raise ValueError(f"inflow '{self.name}': the hydrograph's times must increase strictly; point {back + 1} "
                                 f"is at t = {ts[back]:g} s after t = {ts[back - 1]:g} s")
            negative = next((k for k, p in enumerate(q) if p[1] < 0), None)
            if negative is not None:
                raise ValueError(f"inflow '{self.name}': the discharge at point {negative + 1} (t = {ts[negative]:g} s) "
                                 f"is {q[negative][1]:g}, negative; an inflow only brings water in")
        elif q is not None and q < 0:
            raise ValueError(f"inflow '{self.name}': discharge {q} is negative; an inflow only brings water in")
        return self

    @property
    def axis(self) -> int:
        """Index of the axis the water enters along (0 = x, 1 = y)."""
        return "xy".index(self.direction[1])

    @property
    def sign(self) -> float:
        return 1.0 if self.direction[0] == "+" else -1.0

    def rate_at(self, t: float, area: float) -> float:
        """Volume entering per unit time at time ``t`` (s), m^3/s (m^2/s in 2D), through a
        face of ``area`` (m^2 in 3D, m in 2D)."""
        if self.velocity is not None:
            return self.velocity * area
        if not isinstance(self.discharge, list):
            return float(self.discharge)
        ts, qs, _ = self.hydrograph_table()
        return float(np.interp(t, ts, qs))

    def volume_by(self, t: float, area: float) -> float:
        """Volume (m^3; m^2 in 2D) that has entered from t = 0 to ``t`` (s): the exact
        integral of the piecewise-linear rate."""
        if not isinstance(self.discharge, list):
            return self.rate_at(0.0, area) * t
        return self._integral_to(t) - self._integral_to(0.0)

    def first_rate_difference(self, other: "Inflow", until: float) -> float | None:
        """The earliest knot of either rate, or end, in [0, ``until``] (s) at which ``other``
        feeds at another rate than this inflow, or None where the two agree over the whole
        interval (a hydrograph may change past a resumed run's time).  Both rates are
        piecewise linear, so agreeing at every knot and at both ends they agree throughout."""
        if (self.velocity is None) != (other.velocity is None):
            return 0.0
        knots = [0.0, until] + [float(t) for f in (self, other) for t in f.hydrograph_table()[0] if 0.0 < t < until]
        for t in sorted(set(knots)):
            a, b = self.rate_at(t, 1.0), other.rate_at(t, 1.0)
            if abs(a - b) > 1e-12 * max(abs(a), abs(b), 1e-300):
                return t
        return None

    def hydrograph_table(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(t, Q, the volume since the first point at each t) of the hydrograph as arrays,
        built once while ``discharge`` is the same list (a long station record is then read
        in microseconds a step)."""
        q = self.discharge if isinstance(self.discharge, list) else [[0.0, float(self.discharge or 0.0)]]
        cached = self._table
        if cached is None or cached[0] is not q:
            ts, qs = (np.array(c, float) for c in zip(*q))
            passed = np.concatenate(([0.0], np.cumsum(0.5 * (qs[1:] + qs[:-1]) * np.diff(ts))))
            self._table = cached = (q, ts, qs, passed)
        return cached[1], cached[2], cached[3]

    def _integral_to(self, t: float) -> float:
        """The rate's integral from the hydrograph's first point to ``t`` (s), held beyond its
        ends (negative before the first point)."""
        ts, qs, passed = self.hydrograph_table()
        if t <= ts[0]:
            return (t - ts[0]) * qs[0]
        if t >= ts[-1]:
            return passed[-1] + (t - ts[-1]) * qs[-1]
        k = int(np.searchsorted(ts, t, side="right")) - 1
        q_t = qs[k] + (qs[k + 1] - qs[k]) * (t - ts[k]) / (ts[k + 1] - ts[k])
        return passed[k] + 0.5 * (qs[k] + q_t) * (t - ts[k])


class FluidBox(MinMax):
    """Fluid filling the box [min, max] (m) on the lattice, minus any solid; optional
    initial velocity (m/s)."""

    type: Literal["box"] = "box"
    velocity: Vector | None = None
    fill: Literal["layers", "volume"] = Field(
        "layers", description="'layers': whole layers of l0 only, so a depth between two layers is rounded "
        "to the nearer (0.15 m holds 7 layers of 0.02 m, 0.14 m); 'volume': the layer that the box's top "
        "cuts is filled at the part of it below the top (half its sites for 0.15 m), spread evenly, so the "
        "box holds its volume")


class Gauge(Strict):
    """Water-depth (and velocity) gauge at a plan position (m): [x] in 2D, [x, y] in 3D."""

    name: SiteName
    position: Vector
    reference: str | None = Field(None, description="measured series, 'dataset:series'")
    velocity_reference: str | None = Field(
        None, description="measured plan velocity, 'dataset:gauge' (mpsframe report, with the gauge_velocity_csv sink)")
    bed: float | None = Field(None, description="local bed elevation, m (for reports)")


class Probe(Strict):
    """Pressure probe at a point (m): [x, y] in 2D, [x, y, z] in 3D; a wall's pressure
    sensor stands on the wall's face (mpsframe/core/probes.py)."""

    name: SiteName
    position: Vector
    reference: str | None = Field(None, description="measured pressure series, 'dataset:series' (mpsframe report)")


class Section(Strict):
    """Cross-section whose discharge is measured (m): in 2D the vertical line at plan
    ``position`` [x]; in 3D the vertical plane over the plan segment ``start`` -> ``end``
    ([x, y] each).  Positive flow is along +x in 2D, and in 3D to the right of
    start -> end seen from above (start [5, -1], end [5, 1]: along +x)."""

    name: SiteName
    position: Vector | None = Field(None, description="2D: [x] of the vertical line, m")
    start: Vector | None = Field(None, description="3D: plan [x, y] where the section starts, m")
    end: Vector | None = Field(None, description="3D: plan [x, y] where it ends, m")


class Domain(MinMax):
    """Box (m) that holds the fluid.  A fluid particle leaving it stops the run, or,
    with ``remove_outside``, is removed (an open outlet).  Wall layers may extend
    beyond it."""

    remove_outside: bool = Field(False, description="remove fluid particles that leave the domain instead of stopping")


class Scene(Strict):
    name: str = Field("scene", min_length=1, pattern=NAME_PATTERN)
    dimension: Literal[2, 3]
    domain: Domain
    fluid: list[FluidBox] = Field(default_factory=list, description="fluid at the start; may be empty when inflows bring it")
    solids: list[Solid] = Field(default_factory=list)
    gates: list[Gate] = Field(default_factory=list, description="plates pulled up to release the fluid")
    inflows: list[Inflow] = Field(default_factory=list, description="faces through which water enters")
    gauges: list[Gauge] = Field(default_factory=list)
    # below l0 a window can fall between two lattice columns and read nothing (README "Gauges")
    gauge_window: float = Field(2.0, ge=1.0, description="half-width of the gauge window, in l0 (at least 1; a whole "
                                "number reads a resting layer exactly)")
    sections: list[Section] = Field(default_factory=list, description="cross-sections for the discharge")
    section_window: float = Field(2.0, ge=1.0, description="half-width of a section's window across it, in l0 (at "
                                  "least 1; a whole number reads a uniform flow exactly)")
    probes: list[Probe] = Field(default_factory=list, description="points where the pressure is recorded")
    # from 1 l0 on, every point has a lattice site within reach (the farthest is sqrt(D)/2 l0 away)
    probe_radius: float = Field(2.0, ge=1.0, description="radius of a probe's window, in l0 (at least 1)")

    @model_validator(mode="after")
    def _consistent(self):
        d = self.dimension

        need = self._require_coordinates
        need(self.domain.min, "domain.min")
        need(self.domain.max, "domain.max")
        for k, f in enumerate(self.fluid):
            need(f.min, f"fluid[{k}].min")
            need(f.max, f"fluid[{k}].max")
            need(f.velocity, f"fluid[{k}].velocity")
            # the lattice fills the domain only: the water beyond it would be dropped unsaid
            for c, (lo, hi, a, b) in enumerate(zip(self.domain.min, self.domain.max, f.min, f.max)):
                if a < lo or b > hi:
                    raise ValueError(f"fluid[{k}] [{a}, {b}] along {'xyz'[c]} leaves the domain [{lo}, {hi}]; the "
                                     "particles are filled inside the domain only, so its water there would be lost")
        for k, s in enumerate(self.solids):
            _check_solid_dimension(s, d, f"solids[{k}]")
        for k, gate in enumerate(self.gates):
            need(gate.min, f"gates[{k}].min")
            need(gate.max, f"gates[{k}].max")
            for c, (lo, hi, a, b) in enumerate(zip(self.domain.min, self.domain.max, gate.min, gate.max)):
                if b <= lo or a >= hi:  # it would build no particle, and hold nothing back
                    raise ValueError(f"gates[{k}] [{a}, {b}] along {'xyz'[c]} lies outside the domain [{lo}, {hi}]")
        _require_unique("gauge", self.gauges)
        for g in self.gauges:
            need(g.position, f"gauge '{g.name}' position", d - 1)
            self._require_inside(f"gauge '{g.name}' at {g.position}", g.position)
        self._check_sections()
        self._check_probes()
        self._check_inflows()
        if not self.fluid and not self.inflows:
            raise ValueError("the scene has no fluid: give at least one fluid block or an inflow")
        return self

    def _check_inflows(self) -> None:
        d = self.dimension
        axis_names = "xz" if d == 2 else "xyz"  # a 2D scene's second axis is the vertical
        _require_unique("inflow", self.inflows)
        for f in self.inflows:
            if d == 2 and f.axis != 0:
                raise ValueError(f"inflow '{f.name}': direction {f.direction} is for a 3D scene; a 2D scene's "
                                 "water enters along +x or -x")
            across = [k for k in range(d) if k != f.axis]
            if len(f.min) != d - 1:
                raise ValueError(f"inflow '{f.name}' min and max have {len(f.min)} coordinates; a {d}D scene's "
                                 f"face needs {d - 1} ({', '.join(axis_names[k] for k in across)})")
            lo, hi = self.domain.min, self.domain.max
            if not lo[f.axis] <= f.at <= hi[f.axis]:
                raise ValueError(f"inflow '{f.name}' at {f.at} lies outside the domain "
                                 f"({'xyz'[f.axis]} must be within [{lo[f.axis]}, {hi[f.axis]}])")
            for k, a, b in zip(across, f.min, f.max):
                if a < lo[k] or b > hi[k]:
                    raise ValueError(f"inflow '{f.name}': its face [{a}, {b}] along {axis_names[k]} leaves the domain "
                                     f"[{lo[k]}, {hi[k]}]")

    def _require_coordinates(self, vec, what: str, n: int | None = None) -> None:
        """ValueError naming ``what`` unless ``vec`` (if given) has ``n`` coordinates
        (default the scene's dimension)."""
        n = self.dimension if n is None else n
        if vec is not None and len(vec) != n:
            raise ValueError(f"{what} has {len(vec)} coordinates; a {self.dimension}D scene needs {n}")

    def _require_inside(self, what: str, point) -> None:
        """ValueError naming ``what`` unless ``point`` (its leading coordinates: a plan
        position has D - 1) lies inside the domain, its faces included."""
        for c, (lo, hi, v) in enumerate(zip(self.domain.min, self.domain.max, point)):
            if not lo <= v <= hi:
                raise ValueError(f"{what} lies outside the domain ({'xyz'[c]} must be within [{lo}, {hi}])")

    def _check_probes(self) -> None:
        _require_unique("probe", self.probes)
        for p in self.probes:
            self._require_coordinates(p.position, f"probe '{p.name}' position")
            self._require_inside(f"probe '{p.name}' at {p.position}", p.position)

    def _check_sections(self) -> None:
        d = self.dimension
        _require_unique("section", self.sections)
        for s in self.sections:
            given = {"position": s.position, "start": s.start, "end": s.end}
            needed = ("position",) if d == 2 else ("start", "end")
            for key, value in given.items():
                if key in needed and value is None:
                    raise ValueError(f"section '{s.name}' needs {' and '.join(needed)} in a {d}D scene")
                if key not in needed and value is not None:
                    raise ValueError(f"section '{s.name}': {key} is for a {5 - d}D scene; a {d}D scene takes "
                                     f"{' and '.join(needed)}")
            for key in needed:
                point = given[key]
                if len(point) != d - 1:
                    raise ValueError(f"section '{s.name}' {key} has {len(point)} coordinates; a {d}D scene "
                                     f"needs {d - 1}")
                self._require_inside(f"section '{s.name}' {key} {point}", point)
            if d == 3 and list(s.start) == list(s.end):
                raise ValueError(f"section '{s.name}': start and end are the same point")


def _require_unique(kind: str, sites) -> None:
    """ValueError unless the ``name`` of every gauge (section, probe) in ``sites`` is its own."""
    names = [s.name for s in sites]
    if len(set(names)) != len(names):
        raise ValueError(f"{kind} names must be unique, got {names}")


def _check_solid_dimension(s, d: int, where: str) -> None:
    if isinstance(s, (BoxSolid, TankSolid)):
        if len(s.min) != d:
            raise ValueError(f"{where} ({s.type}) has {len(s.min)} coordinates; a {d}D scene needs {d}")
    elif isinstance(s, BedProfileSolid) and d != 2:
        raise ValueError(f"{where}: bed_profile is a 2D solid; use an extrusion in 3D")
    elif isinstance(s, ExtrusionSolid) and d != 3:
        raise ValueError(f"{where}: extrusion is a 3D solid; use bed_profile or box in 2D")
    elif isinstance(s, UnionSolid):
        for k, p in enumerate(s.parts):
            _check_solid_dimension(p, d, f"{where}.parts[{k}]")
    elif isinstance(s, DifferenceSolid):
        _check_solid_dimension(s.base, d, f"{where}.base")
        for k, p in enumerate(s.subtract):
            _check_solid_dimension(p, d, f"{where}.subtract[{k}]")


# -- physics and numerics ------------------------------------------------------------------
def downward_g(gravity) -> float | None:
    """g (m/s^2) when ``gravity`` points straight down the last axis, else None.  The
    models that stand water in columns on a bed (Manning's bed stress, the critical
    entry of an inflow, the shallow-water model) need it so."""
    *plan, vertical = (float(c) for c in gravity)
    return -vertical if vertical < 0 and not any(plan) else None


class Physics(Strict):
    rho: float = Field(1000.0, gt=0, description="density, kg/m^3")
    nu: float = Field(1.01e-6, ge=0, description="kinematic viscosity, m^2/s")
    gravity: Vector | None = Field(None, description="m/s^2; default (0, -9.8) in 2D, (0, 0, -9.8) in 3D")


def _section_or_bare_name(schema: dict[str, Any], model: type) -> None:
    """The JSON schema of a choice: its section, or the bare name of what it chooses
    (``kernel: koshizuka``); a stage slot's section may leave out ``type``
    (:class:`Stages` keeps the default method then)."""
    section = {k: v for k, v in schema.items() if k not in ("title", "description")}
    if getattr(model, "type_may_be_left_out", False):
        section.pop("required", None)
    bare = {"type": "string", "description": "the name alone: {type: name} with its default parameters"}
    for key in [k for k in schema if k not in ("title", "description")]:
        del schema[key]
    schema["anyOf"] = [section, bare]


class NamedChoice(BaseModel):
    """A stage or sink chosen by name: ``{type: name, <its own parameters>}``, or the bare
    name for ``{type: name}``. The parameters are validated against the chosen one in
    the second phase (mpsframe/assembly/resolve.py)."""

    model_config = ConfigDict(extra="allow", json_schema_extra=_section_or_bare_name)
    type: str

    @model_validator(mode="before")
    @classmethod
    def _bare_name(cls, data):
        return {"type": data} if isinstance(data, str) else data

    def params(self) -> dict[str, Any]:
        return dict(self.model_extra or {})


class StageChoice(NamedChoice):
    """``{type: name, <the stage's own parameters>}``, or ``name``."""

    type_may_be_left_out: ClassVar[bool] = True


def _choice(name: str):
    return Field(default_factory=lambda: StageChoice(type=name))


STAGE_DEFAULTS = {
    "kernel": "singularity_free",
    "free_surface": "asymmetry",
    "ppe_source": "mixed",
    "gradient": "conservative",
    "solver": "cg",
    "collision": "pairwise",
    "shifting": "none",
    "friction": "none",
}


class Stages(Strict):
    """The stage chosen for each slot, by its section or its bare name; a slot given
    without ``type`` keeps the default method and takes the other keys as its parameters."""

    @model_validator(mode="before")
    @classmethod
    def _default_types(cls, data):
        if isinstance(data, dict):
            data = dict(data)
            for slot, value in data.items():
                if isinstance(value, dict) and "type" not in value and slot in STAGE_DEFAULTS:
                    data[slot] = {"type": STAGE_DEFAULTS[slot], **value}
        return data

    kernel: StageChoice = _choice("singularity_free")
    free_surface: StageChoice = _choice("asymmetry")
    ppe_source: StageChoice = _choice("mixed")
    gradient: StageChoice = _choice("conservative")
    solver: StageChoice = _choice("cg")
    collision: StageChoice = _choice("pairwise")
    shifting: StageChoice = _choice("none")
    friction: StageChoice = _choice("none")


class Numerics(Strict):
    l0: float = Field(gt=0, description="initial particle spacing, m")
    dt: float = Field(gt=0, description="time step (the largest one when courant is set), s")
    courant: float | None = Field(None, gt=0, le=1, description="limit max|v| dt / l0; None = fixed dt")
    re_number_density: float = Field(2.1, gt=1, description="influence radius of n (eq. 5) and free surface, in l0")
    re_gradient: float = Field(2.1, gt=1, description="influence radius of the gradient (eq. 4) and divergence, in l0")
    re_laplacian: float | None = Field(None, gt=1, description="influence radius of the Laplacian (eq. 6), in l0; default 4.0 in 2D, 3.1 in 3D")
    wall_layers: int | None = Field(None, ge=1, description="wall particle layers inside solids; default floor of the largest influence radius")
    dummy_layers: int = Field(0, ge=0, description="extra outer layers (type dummy) beyond the wall layers")
    wall_clearance: float = Field(0.3, ge=0, le=0.5, description="closest approach of a fluid particle to a solid surface, in l0 (a resting particle sits at 0.5)")
    laplacian: Literal["standard", "corrected", "corrected_limited"] = Field(
        "standard", description="PPE Laplacian: eq. (6) as written, first-order-consistent (needs a non-symmetric solver, e.g. pbicgstab), or consistent with the correction limited so that no coupling turns negative"
    )
    compressibility: float = Field(1e-12, ge=0, description="quasi-compressibility alpha on the PPE diagonal, 1/Pa")
    clamp_negative_pressure: bool = Field(True, description="set negative PPE pressures to 0")
    stages: Stages = Field(default_factory=Stages)

    @model_validator(mode="after")
    def _radii(self):
        for key in ("re_number_density", "re_gradient", "re_laplacian"):
            v = getattr(self, key)
            if v is not None and v < 1.0:
                raise ValueError(f"{key} = {v} is below l0; an influence radius must reach the nearest neighbours")
        return self


class Run(Strict):
    end_time: float = Field(gt=0, description="simulated end time, s")
    start_time: float = Field(0.0, ge=0, description="simulated start time, s")
    gauge_interval: float = Field(0.01, gt=0, description="gauge sampling interval of simulated time, s")
    max_steps: int | None = Field(None, gt=0, description="stop after this many steps")
    progress: bool = Field(True, description="show a progress bar")
    compile_ahead: bool = Field(
        True, description="with two cores or more, a helper process compiles the step's later numba kernels while "
        "the run compiles its first ones (a first run on a machine, whose numba cache is empty); the run stops it "
        "after its first step")
    checkpoint_every_wall_s: float | None = Field(
        600.0, gt=0, description="wall seconds between saves of the resumable state (final_state.npz) while the "
        "run goes, so that a killed run can be continued with 'mpsframe resume'; null: saved only when the run ends")

    @model_validator(mode="after")
    def _order(self):
        if self.end_time <= self.start_time:
            raise ValueError(f"end_time ({self.end_time}) must be after start_time ({self.start_time})")
        return self


class OutputChoice(NamedChoice):
    """``{type: sink-name, every_s: ..., <the sink's own parameters>}``, or ``sink-name``."""


class Config(Strict):
    """A whole scene file."""

    scene: Scene
    physics: Physics = Field(default_factory=Physics)
    numerics: Numerics
    run: Run
    outputs: list[OutputChoice] = Field(default_factory=list)
    parameters: dict[str, float] = Field(default_factory=dict, description="named numbers usable as '=expression' values elsewhere")
    plugins: list[str] = Field(default_factory=list, description="Python files that register stages or sinks; relative to the config file")
    report: ReportConfig = Field(default_factory=ReportConfig)

    @model_validator(mode="after")
    def _defaults_by_dimension(self):
        d = self.scene.dimension
        if self.physics.gravity is None:
            self.physics.gravity = [0.0] * (d - 1) + [-9.8]
        elif len(self.physics.gravity) != d:
            raise ValueError(f"physics.gravity has {len(self.physics.gravity)} components; a {d}D scene needs {d}")
        n = self.numerics
        if n.re_laplacian is None:
            n.re_laplacian = 4.0 if d == 2 else 3.1
        if n.wall_layers is None:
            n.wall_layers = max(1, int(max(n.re_number_density, n.re_gradient, n.re_laplacian) + 1e-9))
        return self
