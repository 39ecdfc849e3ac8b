"""Packaged reference data: sorted, correctly scaled, cited; bad specs fail clearly."""
import numpy as np
import pytest

from mpsframe import references as ref
from mpsframe.report.metrics import arrival_time

CADAM, BUILDING = ref.CADAM, ref.BUILDING


@pytest.mark.parametrize("spec", ref.list_references("all"))
def test_every_series_loads_sorted_and_finite(spec):
    x, y = ref.load_reference(spec)
    assert len(x) == len(y) > 5
    assert np.all(np.diff(x) >= 0)
    assert np.all(np.isfinite(x)) and np.all(np.isfinite(y))


def test_cadam_arrivals_and_peaks_match_readme():
    # CADAM README: arrivals about 1.34, 3.4, 4.5, 7.4 s; peaks 0.49, 0.58, 0.15, 0.53 m.
    expect = {"G4": (0.0, 1.34, 0.49), "G10": (0.0, 3.4, 0.58), "G13": (0.0, 4.5, 0.15), "G20": (0.15, 7.4, 0.53)}
    for g, (h0, arrival, peak) in expect.items():
        t, h = ref.load_gauge_reference(f"{CADAM}:{g}")
        assert arrival_time(t, h, 0.01, baseline=h0) == pytest.approx(arrival, abs=0.1)
        assert h.max() == pytest.approx(peak, abs=1e-9)
        assert 38.5 < t[-1] < 40.0


def test_cadam_sorting_keeps_duplicates_in_digitizing_order():
    t, h = ref.load_gauge_reference(f"{CADAM}:G4")
    assert len(t) == 88  # nothing dropped
    assert t[0] == pytest.approx(1.34) and list(h[:2]) == [0.02, 0.03]  # tie at 1.34 s kept in file order
    t20, h20 = ref.load_gauge_reference(f"{CADAM}:G20")
    assert t20[0] == pytest.approx(0.32) and h20[0] == pytest.approx(0.15)  # starts in the 0.15 m pool


def test_spec_aliases_and_metadata():
    assert ref.check_spec(f"{CADAM}:P3") == f"{CADAM}:G13"
    info = ref.gauge_reference_info(f"{CADAM}:P3")
    assert info.bed_m == 0.4 and info.position == (28.5,) and info.nature == "digitized"
    b = ref.gauge_reference_info(f"{BUILDING}:G6")
    assert b.position == (-1.87, 1.10) and b.leading_zeros_not_recorded and b.nature == "measured"


def test_building_records_and_leading_zeros():
    t, h = ref.load_gauge_reference(f"{BUILDING}:G6")
    assert t[0] == 0.0 and h[0] == pytest.approx(0.40) and h[-1] < 0.40  # reservoir drains
    assert len(t) == 3001 and np.allclose(np.diff(t), 0.01)
    t1, h1 = ref.load_gauge_reference(f"{BUILDING}:G1")
    assert h1[0] == 0.0
    t1d, h1d = ref.load_gauge_reference(f"{BUILDING}:G1", drop_leading_zeros=True)
    assert t1d[0] == pytest.approx(1.09) and h1d[0] == pytest.approx(0.023)
    # the report's loader follows report.drop_leading_zeros for this dataset
    info, t1r, h1r = ref.load_gauge_reference_for_report(f"{BUILDING}:G1", drop_leading_zeros=True)
    assert info.series == "G1" and t1r[0] == pytest.approx(1.09)
    _, t1k, _ = ref.load_gauge_reference_for_report(f"{BUILDING}:G1", drop_leading_zeros=False)
    assert t1k[0] == 0.0
    tv, u, v = ref.load_building_velocity("G2")
    assert len(tv) > 10 and np.all(np.isfinite(u)) and np.all(np.diff(tv) >= 0)
    # as a velocity reference: the same samples, (u, v) side by side; G6 has none
    tr, uv = ref.load_velocity_reference(f"{BUILDING}:G2")
    assert np.array_equal(tr, tv) and np.array_equal(uv, np.column_stack([u, v]))
    assert ref.list_references("velocity") == [f"{BUILDING}:G{k}" for k in range(1, 6)]
    with pytest.raises(ValueError, match="unknown velocity reference"):
        ref.load_velocity_reference(f"{BUILDING}:G6")


def test_martin_moyce_and_koshizuka_fronts():
    T, Z = ref.load_martin_moyce_front()
    assert (T[0], Z[0]) == (0.41, 1.11) and len(T) == 15
    # Lobovsky re-plot converted to M&M variables: T = 2 t sqrt(g/H), Z = 1 + 2 (x - a)/H.
    T2, Z2 = ref.load_martin_moyce_front("a2.25in_lobovsky2014")
    assert (T2[0], Z2[0]) == (1.16, 1.44)
    tau, H = ref.load_martin_moyce_height()
    assert H[0] == 0.94 and np.all(np.diff(H) <= 0)
    Tk, Zk = ref.load_koshizuka_oka_front("dualsphysics")
    # K&O's experimental points are Martin & Moyce re-plotted (README): within 0.04 in Z.
    assert np.allclose(Zk, Z, atol=0.04)
    # the original MPS paper's computed front starts at the column's face and leads the
    # measured one (its release is instantaneous)
    Tc, Zc = ref.load_koshizuka_oka_front("mps_computed")
    assert len(Tc) == 18 and Zc[0] == pytest.approx(1.0, abs=0.01)
    assert np.all(np.interp(T[1:13], Tc, Zc) > Z[1:13])


def test_lobovsky_front_in_martin_moyce_variables():
    # T = (H/L) t sqrt(g/H), Z = x/L with H = 0.3 m, L = 0.6 m; the record starts at the
    # column's face and ends where the front meets the far wall at x = 1.61 m (README)
    T, Z = ref.load_lobovsky_front()
    assert len(T) == 137 and (T[0], Z[0]) == (0.0, 1.0)
    assert Z[-1] == pytest.approx(1.61 / 0.6, abs=1e-3) and np.all(np.diff(Z) >= 0)
    tau, disp = ref.load_reference(f"{ref.LOBOVSKY}:front_h300mm_etsin")
    assert np.allclose(T, tau)  # the loader returns the derived columns
    raw = np.loadtxt(ref.data_path(ref.LOBOVSKY, "front_h300mm_etsin.csv"), delimiter=",", skiprows=1)
    assert np.allclose(raw[:, 2], raw[:, 0] * 0.5, atol=1e-5) and np.allclose(raw[:, 3], 1 + raw[:, 1] * 0.5, atol=1e-5)


def test_kleefsman_records_positions_and_arrival_order():
    # 7,395 samples at about 1 kHz; the column H4 starts in the water, the others dry;
    # the fronts pass the gauges in the order of their distance from the column (README)
    arrivals = {}
    for g, x in (("H1", 1.488), ("H2", 0.992), ("H3", 0.496), ("H4", 2.638)):
        spec = f"{ref.KLEEFSMAN}:{g}"
        t, h = ref.load_gauge_reference(spec)
        assert len(t) == 7395 and t[-1] == pytest.approx(7.394, abs=1e-3)
        assert ref.gauge_reference_info(spec).position == (x, 0.0)
        arrivals[g] = arrival_time(t, h, 0.01, baseline=h[0])
    t4, h4 = ref.load_gauge_reference(f"{ref.KLEEFSMAN}:H4")
    assert h4[0] == pytest.approx(0.5467, abs=1e-4)
    assert arrivals["H4"] < arrivals["H1"] < arrivals["H2"] < arrivals["H3"]
    assert arrivals["H2"] == pytest.approx(0.359, abs=1e-3)
    assert "10.1016/j.jcp.2004.12.007" in ref.citation(ref.KLEEFSMAN)


def test_buchner_wall_pressure_in_si_units():
    # the source's t sqrt(g/H) and p / (rho g H), H = 0.6 m (folder README): the pressure
    # rises at t sqrt(g/H) = 2.47-2.49 and peaks at 0.687 rho g H at 2.774
    t, p = ref.load_pressure_reference(f"{ref.BUCHNER}:P1")
    assert len(t) == 98
    k = int(np.argmax(p[t < 0.875]))
    assert t[k] * np.sqrt(9.81 / 0.6) == pytest.approx(2.77411, abs=1e-4)
    assert p[k] / (1000.0 * 9.81 * 0.6) == pytest.approx(0.68698, abs=1e-4)
    assert ref.list_references("pressure") == [f"{ref.BUCHNER}:P1"]
    with pytest.raises(ValueError, match=f"{ref.BUCHNER}:P1"):
        ref.load_pressure_reference(f"{ref.BUCHNER}:P9")


def test_unknown_specs_name_the_valid_ones():
    with pytest.raises(ValueError, match=f"{CADAM}:G4"):
        ref.load_gauge_reference(f"{CADAM}:G7")
    with pytest.raises(ValueError, match="dataset>:<series"):
        ref.load_gauge_reference("G4")
    with pytest.raises(ValueError, match="a2.25in_table"):
        ref.load_martin_moyce_front("nope")
    with pytest.raises(ValueError, match="valid"):
        ref.citation("nope")


def test_citations_carry_dois_and_readmes_ship():
    assert "10.1098/rsta.1952.0006" in ref.citation(ref.MARTIN_MOYCE)
    assert "10.1080/00221686.2007.9521830" in ref.citation(f"{BUILDING}:G1")
    assert "Hiver" in ref.citation(CADAM)
    assert "10.1016/j.jfluidstructs.2014.03.009" in ref.citation(ref.LOBOVSKY)
    for ds in ref.list_datasets():
        assert ref.data_path(ds).is_file()
