"""calibration_job, calibrate_log and calibrate_report against `fusegraph calibrate` on the
shipped imucal job (configs/calibration/imucal.yaml), with a second, broken log."""

import os
import pathlib
import re

import pytest

import fusegraph
from conftest import REPO, cli

JOB = REPO / "configs" / "calibration" / "imucal.yaml"


def job_copy(folder, log, extra_logs=(), extra=""):
    """The shipped job with absolute logs and its output in `folder`/out (and `extra` lines)."""
    text = JOB.read_text() + extra
    logs = ", ".join(f'"{p}"' for p in [log, *extra_logs])
    text = re.sub(r"^logs: .*$", f"logs: [{logs}]", text, flags=re.M)
    text = re.sub(r"^output: .*$", f'output: "{folder / "out"}"', text, flags=re.M)
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / "job.yaml"
    path.write_text(text)
    return path


def without_created(text):
    """A calibration or noise file without its creation time (a clock reading)."""
    return re.sub(rb"^created: .*$", b"created: X", text, flags=re.M)


@pytest.fixture
def jobs(tmp_path, imucal_log):
    bad = tmp_path / "broken.csv"
    bad.write_text("samples,acc_x\n1,2\n")
    return (job_copy(tmp_path / "cli", imucal_log, [bad]),
            job_copy(tmp_path / "py", imucal_log, [bad]), imucal_log, bad)


def test_calibration_job(jobs):
    _, job, log, bad = jobs
    j = fusegraph.calibration_job(str(job))
    assert j["logs"] == [os.path.normpath(log), os.path.normpath(bad)]
    assert j["output"] == str(job.parent / "out")
    assert j["imu"] == ["imucal_annotated_session", "imucal_broken"]
    assert j["jobs"] == 2 and j["mode"] == "calibrate"


def test_calibrate_log_and_report_equal_the_cli(jobs):
    cli_job, py_job, log, bad = jobs
    run = cli("calibrate", cli_job, check=False)
    assert run.returncode == 1, run.stderr  # the broken log fails, the other is done
    cli_out, py_out = cli_job.parent / "out", py_job.parent / "out"
    good = fusegraph.calibrate_log(str(py_job), str(log))
    failed = fusegraph.calibrate_log(str(py_job), str(bad))
    assert not py_out.exists()  # nothing written by calibrate_log
    assert good["status"] == "ok" and good["error"] == "" and good["imu"] == "imucal_annotated_session"
    assert sorted(good["files"]) == ["imucal_annotated_session.yaml"]
    assert good["summary"]["accelerometer.residual_rms"] > 0
    assert failed["status"] == "failed" and "broken.csv" in failed["error"]
    assert failed["files"] == {} and failed["summary"] == {}
    text = fusegraph.calibrate_report(str(py_job), [failed, good])  # any order
    # The files: the same but for the creation time; summary.csv the same bytes.
    for name in ["imucal_annotated_session.yaml"]:
        assert without_created((py_out / name).read_bytes()) == without_created(
            (cli_out / name).read_bytes())
        assert (py_out / name).read_bytes() == good["files"][name]
    assert (py_out / "summary.csv").read_bytes() == (cli_out / "summary.csv").read_bytes().replace(
        str(cli_job.parent).encode(), str(py_job.parent).encode())
    summary_yaml = (cli_out / "summary.yaml").read_text().replace(str(cli_job.parent),
                                                                  str(py_job.parent))
    assert (py_out / "summary.yaml").read_text() == summary_yaml
    # The text: the CLI's stdout but for the times and folders.
    def plain(s, folder):
        s = s.replace(str(folder), "DIR")
        return re.sub(r" +\d+\.\d\d  ", " T  ", s)
    assert plain(text, py_job.parent) == plain(run.stdout, cli_job.parent)
    # The summary parameters are the numbers of summary.csv's row (shortest exact text).
    header, row = [line.split(",") for line in (cli_out / "summary.csv").read_text().splitlines()[:2]]
    for name, cell in zip(header[3:], row[3:]):
        assert (cell == "") == (name not in good["summary"])
        if cell:
            assert float(cell) == good["summary"][name], name


def test_calibrate_log_not_of_the_job(jobs):
    _, job, _, _ = jobs
    with pytest.raises(ValueError, match="not a log of"):
        fusegraph.calibrate_log(str(job), "/nonexistent.csv")
    with pytest.raises(ValueError, match="no outcome"):
        fusegraph.calibrate_report(str(job), [])


def test_batch_calibrate(jobs):
    _, job, _, _ = jobs
    result = fusegraph.calibrate(str(job), jobs=1)
    assert [r["status"] for r in result["logs"]] == ["ok", "failed"]
    assert pathlib.Path(result["logs"][0]["output"]).exists()
    assert pathlib.Path(result["summary_csv"]).exists()
    assert "1 of 2 logs done, 1 failed" in result["text"]


def test_noise_from_rest_files_equal_the_cli(tmp_path, imucal_log):
    extra = "noise_from_rest: true\n"
    cli_job = job_copy(tmp_path / "cli", imucal_log, extra=extra)
    py_job = job_copy(tmp_path / "py", imucal_log, extra=extra)
    run = cli("calibrate", cli_job, check=False)
    assert run.returncode == 0, run.stderr
    outcome = fusegraph.calibrate_log(str(py_job), str(imucal_log))
    assert outcome["status"] == "ok", outcome["error"]
    assert sorted(outcome["files"]) == ["imucal.noise.yaml", "imucal.yaml"]
    assert outcome["noise_output"] == str(py_job.parent / "out" / "imucal.noise.yaml")
    text = fusegraph.calibrate_report(str(py_job), [outcome])
    for name in outcome["files"]:
        assert without_created((py_job.parent / "out" / name).read_bytes()) == without_created(
            (cli_job.parent / "out" / name).read_bytes()), name
    assert (py_job.parent / "out" / "summary.csv").read_bytes() == (
        cli_job.parent / "out" / "summary.csv").read_bytes()
    assert "imucal: noise file " + str(py_job.parent / "out" / "imucal.noise.yaml") in text
