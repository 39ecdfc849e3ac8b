"""The report's discharge section (mpsframe/report/discharge_section.py): each section's
hydrograph is drawn, its peak and net volume are scored from the file (the volume is the
trapezoid integral, checked here against a flux whose integral is known), the file a
scene with sections writes on its own is found, a run without sections gets none, and an
inflow's prescribed rate is scored beside the sections."""
from __future__ import annotations

import csv

import numpy as np
import pytest

from mpsframe.report.build import make_report


def _run(tmp_path, run_dir_writer, outputs=(), file="discharge.csv", sections=("gate", "outlet"), dim=3):
    write_common, write_gauges = run_dir_writer
    run = tmp_path / "run"
    scene = {"name": "discharge_test", "dimension": dim, "gauges": [{"name": "G1", "position": [1.0] * (dim - 1)}],
             "sections": [{"name": s, "start": [1.0, -1.0], "end": [1.0, 1.0]} for s in sections]}
    write_common(run, {"scene": scene, "run": {"end_time": 4.0}, "numerics": {"l0": 0.05},
                       "outputs": list(outputs)}, "completed", 4.0, 4.0)
    t = np.arange(0.0, 4.0 + 1e-9, 0.01)
    write_gauges(run, t, {"G1": np.full(len(t), 0.1)})
    # gate: a hydrograph sin(pi t / 4) m^3/s, whose integral over 0-4 s is 8/pi m^3;
    # outlet: a flow back of -0.2 m^3/s after 3 s
    q = {"gate": np.sin(np.pi * t / 4.0), "outlet": np.where(t > 3.0, -0.2, 0.0)}
    unit = "m3ps" if dim == 3 else "m2ps"
    with open(run / file, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["t_s"] + [f"{s}_q_{unit}" for s in sections])
        for k, tk in enumerate(t):
            w.writerow([repr(float(tk))] + [repr(float(q[s][k])) for s in sections])
    return run


def test_each_section_is_drawn_and_scored(tmp_path, run_dir_writer):
    run = _run(tmp_path, run_dir_writer)  # no discharge_csv in outputs: the file the run added on its own
    result = make_report(run, tmp_path / "rep", log=lambda m: None)
    assert (tmp_path / "rep" / "discharge.png").stat().st_size > 10_000
    gate, outlet = result.discharge
    assert (gate.section, gate.samples) == ("gate", 401)
    assert gate.peak == pytest.approx(1.0) and gate.t_peak == pytest.approx(2.0)
    assert gate.volume == pytest.approx(8 / np.pi, rel=1e-4)  # the trapezoid rule at 0.01 s
    assert outlet.lowest == pytest.approx(-0.2) and outlet.t_lowest == pytest.approx(3.01)
    assert outlet.volume == pytest.approx(-0.2 * 0.99 - 0.5 * 0.2 * 0.01, rel=1e-9)
    with open(tmp_path / "rep" / "discharge_metrics.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert float(rows[0]["volume_m3"]) == pytest.approx(gate.volume)
    md = (tmp_path / "rep" / "metrics.md").read_text()
    assert "## Discharge through the sections" in md and "| gate | discharge.csv | 401 | 1 at 2.00 |" in md


def test_a_named_output_and_the_metrics_window(tmp_path, run_dir_writer):
    run = _run(tmp_path, run_dir_writer, outputs=[{"type": "discharge_csv", "file": "q.csv"}], file="q.csv")
    result = make_report(run, tmp_path / "rep", log=lambda m: None, overrides=["report.metrics_until_s=2.0"])
    gate = result.discharge[0]
    assert gate.file == "q.csv" and gate.samples == 201
    assert gate.volume == pytest.approx(4 / np.pi, rel=1e-4)


def test_no_sections_no_section(tmp_path, run_dir_writer):
    run = _run(tmp_path, run_dir_writer, sections=())
    result = make_report(run, tmp_path / "rep", log=lambda m: None)
    assert result.discharge == [] and not (tmp_path / "rep" / "discharge.png").exists()
    assert "Discharge" not in (tmp_path / "rep" / "metrics.md").read_text()


@pytest.mark.parametrize("gauges", [True, False])
def test_the_shallow_water_reference_passes_its_discharge_beside_the_runs(tmp_path, run_dir_writer, gauges):
    """report.shallow_water adds the depth-averaged model's discharge through the same
    sections: fed with that model's own discharge as 'the run', the two rows agree, in a
    scene with gauges or with sections only."""
    from pathlib import Path

    from mpsframe.assembly.resolve import resolve_file
    from mpsframe.geometry.sections import SectionGeometry
    from mpsframe.report.shallow_water import grid_from_scene, section_samples, simulate

    write_common, write_gauges = run_dir_writer
    cfg = resolve_file(Path(__file__).resolve().parents[2] / "configs" / "ritter2d.yaml",
                       ["scene.gauges=[{name: G, position: [1.0]}]" if gauges else "scene.gauges=[]"]
                       ).config  # its section: the gate, x = 0
    config = cfg.model_dump(mode="json")
    config["report"]["shallow_water"] = {"cell_m": 0.05}
    run = tmp_path / "ritter_swe"
    write_common(run, config, "completed", 1.5, 1.5)
    grid = grid_from_scene(cfg.scene, cfg.physics.gravity, 0.05)
    geo = SectionGeometry(cfg.scene)
    t, h, q = simulate(grid, 9.8, 0.0, 1.5, [[1.0]], sections=[section_samples(grid, geo.origin[0], geo.normal[0], 0.0)])
    if gauges:
        write_gauges(run, t, {"G": h[:, 0]})
    with open(run / "discharge.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["t_s", "gate_q_m2ps"])
        w.writerows([repr(float(a)), repr(float(b))] for a, b in zip(t, q[:, 0]))
    result = make_report(run, log=lambda m: None)
    ours, swe = result.discharge
    assert (ours.file, swe.file) == ("discharge.csv", "shallow water")
    assert swe.volume == pytest.approx(ours.volume, rel=1e-9)
    assert swe.volume > 0.3  # m^2: the gate passed water (Ritter's: 0.352 m^2 in 1.5 s)
    assert "| gate | shallow water |" in (run / "report" / "metrics.md").read_text()


def test_an_inflows_prescribed_hydrograph_is_drawn_beside_the_sections(tmp_path, run_dir_writer):
    """With scene.inflows the rate each inflow was fed at is a row of its own: its volume
    is the hydrograph's integral over the record (through the face's lattice area)."""
    import inflow_scenes
    from mpsframe.assembly.resolve import resolve_file

    write_common, write_gauges = run_dir_writer
    data = inflow_scenes.channel(2, 0.02, velocity=None, discharge=[[0.0, 0.0], [2.0, 0.06], [4.0, 0.0]],
                                 end_time=4.0, sections=(0.5,))
    config = resolve_file(inflow_scenes.write(tmp_path / "channel.yaml", data)).as_dict()
    run = tmp_path / "run"
    write_common(run, config, "completed", 4.0, 4.0)
    t = np.arange(0.0, 4.0 + 1e-9, 0.02)
    with open(run / "discharge.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["t_s", "x0.5_q_m2ps"])
        w.writerows([repr(float(a)), "0.01"] for a in t)
    result = make_report(run, tmp_path / "rep", log=lambda m: None)
    section, inflow = result.discharge
    assert (inflow.section, inflow.file) == ("inflow inlet", "prescribed")
    assert inflow.peak == pytest.approx(0.06) and inflow.t_peak == pytest.approx(2.0)
    assert inflow.volume == pytest.approx(0.12, rel=1e-9)  # 0.5 x 4 s x 0.06 m^2/s
    assert section.volume == pytest.approx(0.04)
    assert "| inflow inlet | prescribed |" in (tmp_path / "rep" / "metrics.md").read_text()
