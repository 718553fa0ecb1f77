"""compare_pipeline_names, find_recordings, compare_run and compare_report against
`fusegraph compare` (its results.csv, .md and .json)."""

import csv
import json
import os

import pytest

import fusegraph
from conftest import REPO, TRIALS, cli

CONFIGS = [str(REPO / "configs" / "orientation.yaml"), str(REPO / "configs" / "hybrid.yaml")]
# Columns that legitimately differ between two compares of the same runs: the run time, and the
# estimate paths (each compare writes its own out folder).
VARYING = {"seconds", "estimate"}


def test_pipeline_names_as_compare():
    assert fusegraph.compare_pipeline_names(["a/x.yaml", "b/x.yaml", "y.yml", "c/x.yaml"]) == [
        "x", "x_2", "y", "x_3"]
    assert fusegraph.compare_pipeline_names([]) == []


def test_find_recordings(tmp_path):
    for name in ["b.csv", "a.csv.gz", "a_truth.csv", "p__a.csv", "notes.txt"]:
        (tmp_path / name).write_text("t\n")
    assert fusegraph.find_recordings([str(tmp_path)]) == [
        str(tmp_path / "a.csv.gz"), str(tmp_path / "b.csv")]
    assert fusegraph.find_recordings([str(tmp_path / "b.csv"), str(tmp_path / "a.csv.gz")]) == [
        str(tmp_path / "b.csv"), str(tmp_path / "a.csv.gz")]
    try:
        fusegraph.find_recordings([str(tmp_path / "missing")])
    except (RuntimeError, ValueError) as e:
        assert "missing" in str(e)
    else:
        raise AssertionError("a missing recording must raise")


def csv_rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def normalised(text, cli_out, py_out):
    return text.replace(str(cli_out), "OUT").replace(str(py_out), "OUT")


def test_compare_run_and_report_equal_the_cli(tmp_path, broad_trials):
    cli_out, py_out = tmp_path / "cli", tmp_path / "py"
    run = cli("compare", *CONFIGS, "--data", *broad_trials, "--out", cli_out, check=False)
    assert run.returncode == 0, run.stderr
    names = fusegraph.compare_pipeline_names(CONFIGS)
    recordings = fusegraph.find_recordings(broad_trials)
    rows = [fusegraph.compare_run(c, r, pipeline=n, out_dir=str(py_out))
            for c, n in zip(CONFIGS, names) for r in recordings]
    # Keys: exactly results.csv's columns.
    with open(cli_out / "results.csv", newline="") as f:
        header = next(csv.reader(f))
    for row in rows:
        assert list(row) == header
        assert row["status"] == "ok", row["error"]
        assert isinstance(row["incl RMSE"], float) and isinstance(row["samples"], float)
    # Any order in, the CLI's order out.
    text = fusegraph.compare_report(list(reversed(rows)), str(py_out), pipelines=names,
                                    recordings=recordings)
    assert text.startswith("Ranking by incl RMSE (degrees, mean over recordings):\n")
    assert text in run.stdout
    # results.csv equal byte for byte but for the varying columns; numbers %.9g as written.
    expected, got = csv_rows(cli_out / "results.csv"), csv_rows(py_out / "results.csv")
    assert len(got) == len(expected) > 4  # 4 runs, then the means (overall, per BROAD group)
    for e, g in zip(expected, got):
        assert {k: v for k, v in e.items() if k not in VARYING} == {
            k: v for k, v in g.items() if k not in VARYING}
        assert bool(e["estimate"]) == bool(g["estimate"])
    # The rows' numbers are the full doubles: formatted as results.csv does, the CLI's cells.
    counts = ("samples", "missing_estimate", "unmatched_rows")
    metrics = header[header.index("unmatched_rows") + 1:header.index("config")]
    for e, row in zip(expected, rows):
        for key in counts:
            assert str(int(row[key])) == e[key], key
        for key in metrics:
            assert ("" if row[key] is None else "%.9g" % row[key]) == e[key], key
    # results.md equal but for the estimate paths; results.json but for seconds and estimates.
    md_cli = normalised((cli_out / "results.md").read_text(), cli_out, py_out)
    md_py = normalised((py_out / "results.md").read_text(), cli_out, py_out)
    assert md_py == md_cli
    j_cli, j_py = json.loads((cli_out / "results.json").read_text()), json.loads(
        (py_out / "results.json").read_text())
    for r in j_cli["runs"] + j_py["runs"]:
        r.pop("seconds"), r.pop("estimate")
    assert j_py == j_cli
    # The estimates themselves: the same bytes.
    for row in rows:
        name = os.path.basename(row["estimate"])
        assert (py_out / name).read_bytes() == (cli_out / name).read_bytes()


def test_compare_report_order_without_hints_is_first_appearance(tmp_path, broad_trials):
    rows = [fusegraph.compare_run(CONFIGS[0], r, pipeline="orientation", out_dir=str(tmp_path))
            for r in broad_trials]
    fusegraph.compare_report(rows[::-1], str(tmp_path))
    got = [r["recording"] for r in csv_rows(tmp_path / "results.csv")][:2]
    assert got == [TRIALS[1].removesuffix(".csv.gz"), TRIALS[0].removesuffix(".csv.gz")]


def test_overrides_target_their_pipeline(tmp_path, broad_trials):
    rec = broad_trials[0]
    plain = fusegraph.compare_run(CONFIGS[0], rec, pipeline="orientation", out_dir=str(tmp_path))
    other = fusegraph.compare_run(CONFIGS[0], rec, pipeline="orientation", out_dir=str(tmp_path),
                                  overrides=["hybrid:attitude.no_such=1"])
    assert other["status"] == "ok" and other["incl RMSE"] == plain["incl RMSE"]
    bad = fusegraph.compare_run(CONFIGS[0], rec, pipeline="orientation", out_dir=str(tmp_path),
                                overrides=["orientation:attitude.no_such=1"])
    assert bad["status"] == "failed" and "no_such" in bad["error"]


def test_bad_recording_is_a_failed_row_naming_the_file(tmp_path):
    bad = tmp_path / "broken.csv"
    bad.write_text("t,gx,gy,gz,ax,ay,az,qw,qx,qy,qz\n0,1,2\n")
    row = fusegraph.compare_run(CONFIGS[0], str(bad), pipeline="orientation",
                                out_dir=str(tmp_path / "out"))
    assert row["status"] == "failed"
    assert "broken.csv" in row["error"]
    assert row["incl RMSE"] is None and row["samples"] is None and row["estimate"] == ""
    # The error compare records for the same file.
    run = cli("compare", CONFIGS[0], "--data", bad, "--out", tmp_path / "cli", check=False)
    assert run.returncode == 1
    (cli_row,) = csv_rows(tmp_path / "cli" / "results.csv")[:1]
    assert cli_row["status"] == "failed"
    assert cli_row["error"] == row["error"].replace("\n", " ").replace("|", " ")
    missing = fusegraph.compare_run(CONFIGS[0], str(tmp_path / "gone.csv"), pipeline="p",
                                    out_dir=str(tmp_path / "out"))
    assert missing["status"] == "failed" and "gone.csv" in missing["error"]
    text = fusegraph.compare_report([row, missing], str(tmp_path / "out"))
    assert "orientation" in text
    assert "failed" in (tmp_path / "out" / "results.csv").read_text()


def test_compare_dataframe_equals_results_csv(tmp_path, broad_trials):
    frame = fusegraph.compare(CONFIGS, broad_trials, out_dir=str(tmp_path / "py"), jobs=2)
    assert len(frame) == 4
    expected = csv_rows(tmp_path / "py" / "results.csv")[:4]
    for (_, row), e in zip(frame.iterrows(), expected):
        assert row["pipeline"] == e["pipeline"] and row["recording"] == e["recording"]
        assert "%.9g" % row["incl RMSE"] == e["incl RMSE"]
    assert list(frame.columns) == list(expected[0].keys())
    # The DataFrame's records (NaN for missing) back through compare_report: the same files.
    names = fusegraph.compare_pipeline_names(CONFIGS)
    fusegraph.compare_report(frame.sample(frac=1, random_state=1).to_dict("records"),
                             str(tmp_path / "again"), pipelines=names,
                             recordings=fusegraph.find_recordings(broad_trials))
    for name in ["results.csv", "results.md", "results.json"]:
        assert (tmp_path / "again" / name).read_bytes() == (tmp_path / "py" / name).read_bytes()
    with pytest.raises(TypeError):
        fusegraph.compare_report([1], str(tmp_path / "bad"))
    with pytest.raises(ValueError, match="status"):
        fusegraph.compare_report([{"pipeline": "p", "recording": "r", "status": "?"}],
                                 str(tmp_path / "bad"))
