"""Measured reference data shipped with mpsframe (``mpsframe/data/``), with citations.

Each data folder carries a README with the experiment's citation, geometry, caveats and
the provenance of every file (repository, path, commit); this module only reads them.

Specs are ``"<dataset>:<series>"`` strings, e.g. ``"cadam_triangular_sill:G4"`` (depth in
m against time in s), ``"martin_moyce_1952:front_a2.25in_table"`` (dimensionless front).
``list_references()`` gives the valid ones.

Ordering and duplicates: every series is returned sorted by its first column with a
*stable* sort.  The CADAM files are points digitized along a curve, so their time is not
monotone and some times repeat (a near-vertical rise at the front).  Repeated times are
kept, in digitizing order (which follows the curve); metrics evaluate the simulation at
every measured point, so each digitized depth counts once.  ``np.interp`` over such a
series is still well defined (it picks one of the tied values).
"""
from __future__ import annotations

import csv
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

DATA_DIR = Path(__file__).parent / "data"

CADAM = "cadam_triangular_sill"
MARTIN_MOYCE = "martin_moyce_1952"
KOSHIZUKA_OKA = "koshizuka_oka_1996"
BUILDING = "soares_frazao_zech2007_isolated_building"
LOBOVSKY = "lobovsky_2014"
KLEEFSMAN = "kleefsman_2005"
BUCHNER = "buchner_2002"

_CITATIONS = {
    CADAM: (
        "CADAM dam break over a triangular bottom sill (EU CADAM project; usually cited as "
        "Hiver, 2000). Depths digitized (WebPlotDigitizer) from a figure in Gu et al. (2017), "
        "Water 9(6):387, doi:10.3390/w9060387, or Zhou et al. (2004), J. Hydraul. Eng. "
        "130(4):332, doi:10.1061/(ASCE)0733-9429(2004)130:4(332); data via "
        "patrickersing/paper-2024-es_hydrostatic_reconstruction (MIT)."
    ),
    MARTIN_MOYCE: (
        "J.C. Martin and W.J. Moyce (1952), Part IV. An experimental study of the collapse "
        "of liquid columns on a rigid horizontal plane, Phil. Trans. R. Soc. Lond. A "
        "244(882):312-324, doi:10.1098/rsta.1952.0006."
    ),
    KOSHIZUKA_OKA: (
        "S. Koshizuka and Y. Oka (1996), Moving-particle semi-implicit method for "
        "fragmentation of incompressible fluid, Nucl. Sci. Eng. 123(3):421-434, "
        "doi:10.13182/NSE96-A24205 (experimental points = Martin & Moyce 1952, n^2 = 2, re-plotted)."
    ),
    BUILDING: (
        "S. Soares-Frazao and Y. Zech (2007), Experimental study of dam-break flow against "
        "an isolated obstacle, J. Hydraul. Res. 45(sup1):27-36, "
        "doi:10.1080/00221686.2007.9521830 (IMPACT project, UCL); data via "
        "KratosMultiphysics/Examples."
    ),
    KLEEFSMAN: (
        "K.M.T. Kleefsman, G. Fekken, A.E.P. Veldman, B. Iwanowski and B. Buchner (2005), "
        "A volume-of-fluid based simulation method for wave impact problems, J. Comput. Phys. "
        "206(1):363-393, doi:10.1016/j.jcp.2004.12.007 (MARIN dam break with an obstacle, "
        "SPHERIC benchmark test 2); data via chaos-polymtl/lethe."
    ),
    LOBOVSKY: (
        "L. Lobovsky, E. Botia-Vera, F. Castellana, J. Mas-Soler and A. Souto-Iglesias (2014), "
        "Experimental investigation of dynamic pressure loads during dam break, J. Fluids "
        "Struct. 48:407-434, doi:10.1016/j.jfluidstructs.2014.03.009 (ETSIN, UPM); front "
        "curve via sanguinariojoe/aquagpusph."
    ),
    BUCHNER: (
        "B. Buchner (2002), Green water on ship-type offshore structures, PhD thesis, Delft "
        "University of Technology (MARIN); the dam break of Z.Q. Zhou, J.O. De Kat and "
        "B. Buchner (1999), A nonlinear 3-D approach to simulate green water dynamics on deck, "
        "Proc. 7th Int. Conf. Numer. Ship Hydrodyn., Nantes. Wall pressure P1 digitized; data "
        "via trixi-framework/TrixiParticles.jl (MIT)."
    ),
}

_SHORT = {
    CADAM: "CADAM triangular sill (Hiver 2000), digitized",
    MARTIN_MOYCE: "Martin & Moyce (1952)",
    KOSHIZUKA_OKA: "Koshizuka & Oka (1996)",
    BUILDING: "Soares-Frazão & Zech (2007), measured",
    LOBOVSKY: "Lobovský et al. (2014)",
    KLEEFSMAN: "Kleefsman et al. (2005), measured",
    BUCHNER: "Buchner (2002), digitized",
}

# Datasets whose records read exactly 0 before the front although the bed was wet
# (the building case's 0.02 m layer): leading zeros mean "not recorded" (folder README).
LEADING_ZEROS_NOT_RECORDED = frozenset({BUILDING})

_CADAM_GAUGES = {"G4": 19.5, "G10": 25.5, "G13": 28.5, "G20": 35.5}  # x from upstream wall, m
_CADAM_BED = {"G4": 0.0, "G10": 0.0, "G13": 0.4, "G20": 0.0}  # local bed elevation, m
_CADAM_ALIASES = {"P1": "G4", "P2": "G10", "P3": "G13", "P4": "G20"}  # project SPEC names
_BUILDING_GAUGES = ("G1", "G2", "G3", "G4", "G5", "G6")
_VELOCITY_GAUGES = {BUILDING: _BUILDING_GAUGES[:5]}  # datasets with measured plan velocities
# measured wall pressures: dataset -> probe -> (file; t s and p Pa columns, derived from the
# source's t sqrt(g/H) and p / (rho g H) with H = 0.6 m, g = 9.81 m/s^2, rho = 1000 kg/m^3)
_PRESSURES = {BUCHNER: {"P1": ("pressure_P1_digitized.csv", "t_s_derived", "p_Pa_derived")}}
# measured datasets kept as one table each: gauges_depth.csv (t_s, <gauge>_h_m) and
# gauge_positions.csv (gauge, x_m, y_m)
_TABLE_GAUGES = {BUILDING: _BUILDING_GAUGES, KLEEFSMAN: ("H1", "H2", "H3", "H4")}

# short name -> (dataset, file, x column, y column)
_FRONTS = {
    "a2.25in_table": (MARTIN_MOYCE, "mm_n2_2_a2.25in_front_table.csv", "T_nd", "Z_nd"),
    "a2.25in_fig3": (MARTIN_MOYCE, "mm_n2_2_a2.25in_front_fig3_digitized.csv", "T_nd", "Z_nd"),
    "a1.125in_fig3": (MARTIN_MOYCE, "mm_n2_2_a1.125in_front_fig3_digitized.csv", "T_nd", "Z_nd"),
    "a2.25in_lobovsky2014": (MARTIN_MOYCE, "mm_n2_2_a2.25in_front_lobovsky2014_fig12.csv",
                             "T_nd_derived", "Z_nd_derived"),
    "a1.125in_lobovsky2014": (MARTIN_MOYCE, "mm_n2_2_a1.125in_front_lobovsky2014_fig12.csv",
                              "T_nd_derived", "Z_nd_derived"),
    "pysph": (KOSHIZUKA_OKA, "ko_front_digitized_pysph.csv", "T_nd", "Z_nd"),
    # L = 1 m re-dimensioning, so the front in m equals Z (folder README).
    "dualsphysics": (KOSHIZUKA_OKA, "ko_front_dualsphysics_L1m.csv",
                     "T_nd_derived_g9.81", "x_front_m_scaled_L1m"),
    # computed, not measured: the original MPS paper's own simulated front (folder README)
    "mps_computed": (KOSHIZUKA_OKA, "ko_mps_front_computed_pysph.csv", "T_nd", "Z_nd"),
    # a wide column (H/L = 0.5), converted to Martin & Moyce's variables (folder README)
    "h300mm_etsin": (LOBOVSKY, "front_h300mm_etsin.csv", "T_nd_derived", "Z_nd_derived"),
}


@dataclass(frozen=True)
class GaugeReference:
    """Metadata of one measured gauge series (positions in the experiment's own frame)."""

    spec: str
    dataset: str
    series: str
    nature: str  # "digitized" or "measured"
    position: tuple[float, ...]  # CADAM: (x from upstream wall,); building: (x, y) from the gate
    bed_m: float | None  # local bed elevation, m (None where the source does not give it)
    leading_zeros_not_recorded: bool
    citation: str
    label: str  # short legend label


def list_datasets() -> list[str]:
    """Names of the packaged data folders."""
    return sorted(_CITATIONS)


def list_references(kind: str = "gauge") -> list[str]:
    """Valid specs of one kind: ``"gauge"`` (t_s, h_m), ``"front"``, ``"height"``,
    ``"velocity"`` (t_s, plan velocity; the same names as the gauges), ``"pressure"``
    (t_s, p_Pa at a probe) or ``"all"``."""
    gauge = [f"{CADAM}:{g}" for g in _CADAM_GAUGES] + [f"{ds}:{g}" for ds, gs in _TABLE_GAUGES.items() for g in gs]
    front = [f"{ds}:front_{name}" for name, (ds, *_rest) in _FRONTS.items()]
    height = [f"{MARTIN_MOYCE}:height_a2.25in_table"]
    velocity = [f"{ds}:{g}" for ds, gs in _VELOCITY_GAUGES.items() for g in gs]
    pressure = [f"{ds}:{p}" for ds, ps in _PRESSURES.items() for p in ps]
    kinds = {"gauge": gauge, "front": front, "height": height, "velocity": velocity, "pressure": pressure,
             "all": gauge + front + height + pressure}
    if kind not in kinds:
        raise ValueError(f"unknown reference kind {kind!r}; valid: {', '.join(kinds)}")
    return kinds[kind]


def citation(dataset: str) -> str:
    """Full citation of a dataset (name as in ``list_datasets()``, or a spec)."""
    return _CITATIONS[_dataset_name(dataset)]


def short_citation(dataset: str) -> str:
    """Short label for legends, e.g. ``"Martin & Moyce (1952)"``."""
    return _SHORT[_dataset_name(dataset)]


def data_path(dataset: str, filename: str = "README.md") -> Path:
    """Path of a packaged data file."""
    return DATA_DIR / _dataset_name(dataset) / filename


def check_spec(spec: str) -> str:
    """Return the canonical gauge spec (aliases P1..P4 resolved) or raise ValueError."""
    dataset, series = _split_gauge_spec(spec)
    return f"{dataset}:{series}"


def gauge_reference_info(spec: str) -> GaugeReference:
    """Metadata (nature, position, bed, caveats, citation) of a gauge spec."""
    dataset, series = _split_gauge_spec(spec)
    if dataset == CADAM:
        pos, bed, nature = (_CADAM_GAUGES[series],), _CADAM_BED[series], "digitized"
    else:
        pos = _gauge_positions(dataset).get(series, ())
        bed, nature = None, "measured"
    return GaugeReference(
        spec=f"{dataset}:{series}", dataset=dataset, series=series, nature=nature,
        position=pos, bed_m=bed, leading_zeros_not_recorded=dataset in LEADING_ZEROS_NOT_RECORDED,
        citation=_CITATIONS[dataset], label=f"{_SHORT[dataset]} {series}",
    )


def load_gauge_reference(spec: str, *, drop_leading_zeros: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """Measured depth at a gauge: ``(t_s, h_m)``, stable-sorted by time (duplicates kept).

    t = 0 is gate removal; h is the depth above the local bed in m.  With
    ``drop_leading_zeros`` the samples before the first non-zero depth are removed — use it
    for datasets in ``LEADING_ZEROS_NOT_RECORDED`` (building case: zeros = not recorded).
    """
    dataset, series = _split_gauge_spec(spec)
    if dataset == CADAM:
        cols = _read_csv(DATA_DIR / CADAM / f"{series}_depth_digitized.csv")
        t, h = cols["t_s"], cols["h_m"]
    else:
        cols = _read_csv(DATA_DIR / dataset / "gauges_depth.csv")
        t, h = cols["t_s"], cols[f"{series}_h_m"]
    t, h = _sorted_finite(t, h)
    if drop_leading_zeros:
        t, h = strip_leading_zeros(t, h)
    return t, h


def load_gauge_reference_for_report(spec: str, *, drop_leading_zeros: bool) -> tuple[GaugeReference, np.ndarray, np.ndarray]:
    """Metadata and measured ``(t_s, h_m)`` of a gauge spec, as the report compares them.

    ``drop_leading_zeros`` is the report's setting (``report.drop_leading_zeros``): the
    leading zeros are dropped only where the dataset says they were not recorded.
    """
    info = gauge_reference_info(spec)
    drop = drop_leading_zeros and info.leading_zeros_not_recorded
    t, h = load_gauge_reference(spec, drop_leading_zeros=drop)
    return info, t, h


def strip_leading_zeros(t: np.ndarray, h: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Drop the samples before the first non-zero ``h`` (all of them if h is all zero)."""
    nz = np.flatnonzero(h != 0.0)
    start = nz[0] if nz.size else len(h)
    return t[start:], h[start:]


def load_reference(spec: str) -> tuple[np.ndarray, np.ndarray]:
    """Any packaged series by spec (see ``list_references("all")``), sorted by column 0."""
    dataset, _, series = spec.partition(":")
    if series.startswith("front_"):
        name = series[len("front_"):]
        if name in _FRONTS and _FRONTS[name][0] == dataset:
            return load_front(name)
    if spec == f"{MARTIN_MOYCE}:height_a2.25in_table":
        return load_martin_moyce_height()
    if _is_gauge_spec(spec):
        return load_gauge_reference(spec)
    if spec in list_references("pressure"):
        return load_pressure_reference(spec)
    raise ValueError(f"unknown reference spec {spec!r}; valid: {', '.join(list_references('all'))}")


def load_front(which: str) -> tuple[np.ndarray, np.ndarray]:
    """Surge front ``(T, Z)`` in Martin & Moyce's variables: Z = x/a, T = n t sqrt(g/a) with
    n^2 = height/width (a = the column's width; T = t sqrt(2g/a) for n^2 = 2)."""
    if which not in _FRONTS:
        raise ValueError(f"unknown front series {which!r}; valid: {', '.join(_FRONTS)}")
    dataset, fname, xcol, ycol = _FRONTS[which]
    cols = _read_csv(DATA_DIR / dataset / fname)
    return _sorted_finite(cols[xcol], cols[ycol])


def load_martin_moyce_front(which: str = "a2.25in_table") -> tuple[np.ndarray, np.ndarray]:
    """Martin & Moyce (1952) n^2 = 2 front ``(T_nd, Z_nd)``.

    ``which``: ``a2.25in_table`` (Tables 2/6), ``a2.25in_fig3``, ``a1.125in_fig3``
    (digitized Fig. 3), ``a2.25in_lobovsky2014``, ``a1.125in_lobovsky2014`` (converted from
    Lobovsky et al. 2014: T = 2 t sqrt(g/H), Z = 1 + 2 (x - a)/H).
    """
    if which not in _FRONTS or _FRONTS[which][0] != MARTIN_MOYCE:
        valid = [k for k, v in _FRONTS.items() if v[0] == MARTIN_MOYCE]
        raise ValueError(f"unknown Martin & Moyce front {which!r}; valid: {', '.join(valid)}")
    return load_front(which)


def load_koshizuka_oka_front(which: str = "dualsphysics") -> tuple[np.ndarray, np.ndarray]:
    """Koshizuka & Oka (1996) front ``(T_nd, Z_nd)``: the experimental curve of their figure
    (``pysph`` or ``dualsphysics``), or ``mps_computed``, their MPS simulation's front
    (a code-to-code reference, not a measurement)."""
    valid = ("pysph", "dualsphysics", "mps_computed")
    if which not in valid:
        raise ValueError(f"unknown Koshizuka & Oka front {which!r}; valid: {', '.join(valid)}")
    return load_front(which)


def load_lobovsky_front() -> tuple[np.ndarray, np.ndarray]:
    """Lobovsky et al. (2014) front of the H = 0.3 m, L = 0.6 m column ``(T_nd, Z_nd)``, in
    Martin & Moyce's variables: T = (H/L) t sqrt(g/H) = t sqrt(g/H) / 2, Z = x/L."""
    return load_front("h300mm_etsin")


def load_martin_moyce_height() -> tuple[np.ndarray, np.ndarray]:
    """Martin & Moyce (1952) residual column height ``(tau, H)``: tau = t sqrt(g/a), H = h/(2a)."""
    cols = _read_csv(DATA_DIR / MARTIN_MOYCE / "mm_n2_2_a2.25in_height_table.csv")
    return _sorted_finite(cols["tau_nd"], cols["H_nd"])


def load_building_velocity(gauge: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Soares-Frazão & Zech (2007) velocity at G1..G5: ``(t_s, u_mps, v_mps)``, empty cells dropped."""
    if gauge not in _BUILDING_GAUGES[:5]:
        raise ValueError(f"no velocity for {gauge!r}; valid: {', '.join(_BUILDING_GAUGES[:5])}")
    cols = _read_csv(DATA_DIR / BUILDING / "gauges_velocity.csv")
    t, u, v = cols["t_s"], cols[f"{gauge}_u_mps"], cols[f"{gauge}_v_mps"]
    keep = np.isfinite(t) & np.isfinite(u) & np.isfinite(v)
    order = np.argsort(t[keep], kind="stable")
    return t[keep][order], u[keep][order], v[keep][order]


def load_velocity_reference(spec: str) -> tuple[np.ndarray, np.ndarray]:
    """Measured plan velocity at a gauge, ``'<dataset>:<gauge>'``: ``(t_s, uv)`` with uv
    of shape (n, 2), m/s along x and y, samples with both components only."""
    dataset, _, gauge = str(spec).partition(":")
    if gauge not in _VELOCITY_GAUGES.get(dataset, ()):
        raise ValueError(f"unknown velocity reference {spec!r}; valid: {', '.join(list_references('velocity'))}")
    t, u, v = load_building_velocity(gauge)
    return t, np.column_stack([u, v])


def load_pressure_reference(spec: str) -> tuple[np.ndarray, np.ndarray]:
    """Measured pressure at a probe, ``'<dataset>:<probe>'``: ``(t_s, p_Pa)``, stable-sorted
    by time; t = 0 is the release."""
    dataset, _, probe = str(spec).partition(":")
    if probe not in _PRESSURES.get(dataset, {}):
        raise ValueError(f"unknown pressure reference {spec!r}; valid: {', '.join(list_references('pressure'))}")
    fname, tcol, pcol = _PRESSURES[dataset][probe]
    cols = _read_csv(DATA_DIR / dataset / fname)
    return _sorted_finite(cols[tcol], cols[pcol])


def load_building_gauge_positions() -> dict[str, tuple[float, float]]:
    """Gauge plan positions (x downstream from the gate, y across), m."""
    return _gauge_positions(BUILDING)


def _gauge_positions(dataset: str) -> dict[str, tuple[float, float]]:
    """Plan positions (x, y) in m of a table dataset's gauges, in its own frame (README)."""
    cols = _read_csv(DATA_DIR / dataset / "gauge_positions.csv", text_cols=("gauge",))
    return {g: (float(x), float(y)) for g, x, y in zip(cols["gauge"], cols["x_m"], cols["y_m"])}


# -- helpers ----------------------------------------------------------------------------

def _dataset_name(name: str) -> str:
    ds = name.partition(":")[0]
    if ds not in _CITATIONS:
        raise ValueError(f"unknown dataset {name!r}; valid: {', '.join(list_datasets())}")
    return ds


def _is_gauge_spec(spec: str) -> bool:
    try:
        _split_gauge_spec(spec)
    except ValueError:
        return False
    return True


def _split_gauge_spec(spec: str) -> tuple[str, str]:
    dataset, sep, series = str(spec).partition(":")
    if dataset == CADAM:
        series = _CADAM_ALIASES.get(series, series)
        ok = series in _CADAM_GAUGES
    else:
        ok = series in _TABLE_GAUGES.get(dataset, ())
    if not (sep and ok):
        raise ValueError(
            f"unknown gauge reference {spec!r}; expected '<dataset>:<series>', one of: "
            f"{', '.join(list_references('gauge'))} (P1..P4 are accepted for the CADAM gauges)"
        )
    return dataset, series


def _sorted_finite(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    keep = np.isfinite(x) & np.isfinite(y)
    x, y = x[keep], y[keep]
    order = np.argsort(x, kind="stable")
    return x[order].copy(), y[order].copy()


def _read_csv(path: Path, text_cols: tuple[str, ...] = ()) -> dict[str, np.ndarray]:
    """Columns of a packaged CSV (numeric, empty cell -> NaN); cached, returned as copies."""
    return {k: v.copy() for k, v in _read_csv_cached(str(path), text_cols).items()}


@lru_cache(maxsize=32)
def _read_csv_cached(path: str, text_cols: tuple[str, ...]) -> dict[str, np.ndarray]:
    with open(path, newline="", encoding="utf-8") as fh:
        rows = list(csv.reader(fh))
    header, body = rows[0], [r for r in rows[1:] if r]
    out: dict[str, np.ndarray] = {}
    for j, name in enumerate(header):
        cells = [r[j] if j < len(r) else "" for r in body]
        if name in text_cols:
            out[name] = np.array(cells, dtype=object)
        else:
            out[name] = np.array([float(c) if c.strip() else np.nan for c in cells], dtype=float)
    return out
