"""`mpsframe report` through argparse: exit codes and a clear one-paragraph error."""
import argparse

import yaml

from mpsframe.report.cli_commands import register_commands


def _run(argv):
    parser = argparse.ArgumentParser(prog="mpsframe")
    register_commands(parser.add_subparsers(dest="command"))
    args = parser.parse_args(argv)
    return args.func(args)


def _one_paragraph(err):
    assert "Traceback" not in err and err.startswith("mpsframe report: error:")
    assert err.strip().count("\n") == 0


def test_missing_directory(tmp_path, capsys):
    assert _run(["report", str(tmp_path / "nope")]) == 2
    err = capsys.readouterr().err
    _one_paragraph(err)
    assert "does not exist" in err


def test_directory_that_is_not_a_run(tmp_path, capsys):
    assert _run(["report", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    _one_paragraph(err)
    assert "config.resolved.yaml" in err


def test_invalid_report_section(run2d, capsys):
    cfg = yaml.safe_load((run2d / "config.resolved.yaml").read_text())
    cfg["report"] = {"profile_time": [1.0]}
    (run2d / "config.resolved.yaml").write_text(yaml.safe_dump(cfg))
    assert _run(["report", str(run2d)]) == 2
    err = capsys.readouterr().err
    _one_paragraph(err)
    assert "report.profile_time" in err


def test_a_report_key_is_named_as_a_scene_file_key_is(run2d, capsys):
    """A misspelled key gets the closest valid one, and each refused key names where it
    came from: the --set that gave it, or its line in config.resolved.yaml."""
    assert _run(["report", str(run2d), "--set", "report.arrival_tolerence_s=0.2"]) == 2
    err = capsys.readouterr().err
    _one_paragraph(err)
    assert "report.arrival_tolerence_s (from --set 'report.arrival_tolerence_s=0.2'): unknown key" in err
    assert "did you mean 'arrival_tolerance_s'?" in err
    cfg = yaml.safe_load((run2d / "config.resolved.yaml").read_text())
    cfg.setdefault("report", {})["arrival_tolerance_s"] = -1
    text = yaml.safe_dump(cfg)
    (run2d / "config.resolved.yaml").write_text(text)
    line = text.splitlines().index("  arrival_tolerance_s: -1") + 1
    assert _run(["report", str(run2d)]) == 2
    err = capsys.readouterr().err
    _one_paragraph(err)
    assert f"report.arrival_tolerance_s (config.resolved.yaml, line {line}): Input should be greater than" in err


def test_stopped_run_succeeds_and_says_partial(run2d_stopped, tmp_path, capsys):
    assert _run(["report", str(run2d_stopped), "--out", str(tmp_path / "r")]) == 0
    assert "PARTIAL" in capsys.readouterr().out
    assert (tmp_path / "r" / "metrics.md").is_file()


def test_set_changes_the_report_section_only(run2d, tmp_path, capsys):
    """P1 of the synthetic run arrives 0.2 s late: ok at the default 0.3 s, not at 0.1 s;
    the run's own config.resolved.yaml is left as it was."""
    import csv

    before = (run2d / "config.resolved.yaml").read_text()
    for tol, ok in (("0.3", "True"), ("0.1", "False")):
        out = tmp_path / f"r{tol}"
        assert _run(["report", str(run2d), "--out", str(out), "-q", "--set", f"report.arrival_tolerance_s={tol}"]) == 0
        with open(out / "metrics.csv") as fh:
            rows = {r["gauge"]: r for r in csv.DictReader(fh)}
        assert rows["P1"]["arrival_ok"] == ok
    assert (run2d / "config.resolved.yaml").read_text() == before


def test_set_outside_the_report_section_is_refused(run2d, capsys):
    assert _run(["report", str(run2d), "--set", "numerics.l0=0.01"]) == 2
    err = capsys.readouterr().err
    _one_paragraph(err)
    assert "numerics.l0=0.01" in err and "report section" in err
    assert _run(["report", str(run2d), "--set", "report.arrival_tolerance_s=-1"]) == 2
    err = capsys.readouterr().err
    _one_paragraph(err)
    assert "report.arrival_tolerance_s" in err


def test_metrics_until_limits_the_window_of_every_metric(run2d, tmp_path):
    """report.metrics_until_s=5: the overlap ends at 5 s and the nRMS is that of 0-5 s;
    the figure still shows the whole record."""
    import csv

    outs = {}
    for label, extra in (("all", []), ("w5", ["--set", "report.metrics_until_s=5"])):
        out = tmp_path / label
        assert _run(["report", str(run2d), "--out", str(out), "-q", *extra]) == 0
        with open(out / "metrics.csv") as fh:
            outs[label] = {r["gauge"]: r for r in csv.DictReader(fh)}
        outs[label + "_md"] = (out / "metrics.md").read_text()
    assert float(outs["w5"]["P1"]["overlap_end_s"]) <= 5.0 < float(outs["all"]["P1"]["overlap_end_s"])
    assert outs["w5"]["P1"]["nrms"] != outs["all"]["P1"]["nrms"]
    assert outs["w5"]["P1"]["arrival_sim_s"] == outs["all"]["P1"]["arrival_sim_s"]  # P1 arrives before 5 s
    assert "t ≤ 5 s only" in outs["w5_md"] and "only (report.metrics_until_s)" not in outs["all_md"]


def test_an_out_folder_that_cannot_be_made_is_named(run2d, tmp_path, capsys):
    (tmp_path / "a_file").write_text("")
    assert _run(["report", str(run2d), "--out", str(tmp_path / "a_file" / "report")]) == 2
    err = capsys.readouterr().err
    _one_paragraph(err)
    assert f"the report's folder {tmp_path / 'a_file' / 'report'} cannot be created" in err
    assert "Not a directory" in err


def test_a_full_disk_while_writing_is_one_paragraph(run2d, tmp_path, capsys, monkeypatch):
    import errno

    from matplotlib.figure import Figure

    def full(self, path, *args, **kwargs):
        raise OSError(errno.ENOSPC, "No space left on device", str(path))

    monkeypatch.setattr(Figure, "savefig", full)
    assert _run(["report", str(run2d), "--out", str(tmp_path / "r"), "-q"]) == 2
    err = capsys.readouterr().err
    _one_paragraph(err)
    assert f"writing the report into {tmp_path / 'r'} failed" in err and "No space left on device" in err


def test_a_reader_that_stops_early_does_not_stop_the_report(run2d, tmp_path, mps):
    """`mpsframe report RUN | head -1`: the log's next line met the closed pipe, and the
    report stopped after its first figure, exit 2, "writing the report ... failed
    (Broken pipe)".  Its files are all written now, exit 0, nothing on stderr."""
    proc = mps.popen_cli("report", run2d, "--out", tmp_path / "rep")
    first = proc.stdout.readline()
    proc.stdout.close()
    _, err = proc.communicate(timeout=300)
    assert first.startswith(("PARTIAL record", "Complete record")) and proc.returncode == 0 and err == ""
    assert (tmp_path / "rep" / "metrics.md").is_file() and (tmp_path / "rep" / "gauges.png").is_file()


def test_a_closed_pipe_ends_the_command_quietly(mps):
    """`mpsframe schema | head -1` said "a file could not be read or written: Broken pipe"
    and exited 2, as if the input were bad: the reader only had what it wanted."""
    proc = mps.popen_cli("schema")
    proc.stdout.close()  # before it writes (the 70 kB schema fits a pipe's buffer and a read of its start)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 141 and err == ""
