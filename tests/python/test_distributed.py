"""fusegraph.distributed against the CLI (issue 12 item 3).

The reference is `fusegraph compare` and `fusegraph calibrate` run by the built executable on the
same data: the distributed batch must give the same rows and write the same files, on a
LocalCluster of 2 worker processes, on a real dask-scheduler with two dask-worker processes, and
with one worker killed in the middle of the batch.
"""
import csv
import io
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import time

import pytest

from conftest import BROAD, CLI, DATA, REPO
from fusegraph import distributed

CONFIGS = [str(REPO / "configs" / "orientation.yaml"), str(REPO / "configs" / "hybrid.yaml")]
BROAD = str(BROAD)
CLI = str(CLI)
# Columns that legitimately differ between two runs of the same batch: the wall time of a run,
# and the estimate's path (each batch writes into its own folder).
VOLATILE = {"seconds", "estimate"}

needs_broad = pytest.mark.skipif(not os.path.isdir(BROAD),
                                 reason="the BROAD recordings are absent (../shared/data)")


def broad_trials():
    return sorted(os.path.join(BROAD, f) for f in os.listdir(BROAD) if f.endswith(".csv.gz"))


def read_results(path):
    """results.csv's run rows, keyed by (pipeline, recording): {column: text}."""
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return {(r["pipeline"], r["recording"]): r for r in rows
            if r["recording"] != "mean" and not r["recording"].startswith("group:")}


def cell(value):
    """A DataFrame cell as results.csv writes it (%.9g, empty = not available)."""
    if value is None or (isinstance(value, float) and value != value):
        return ""
    if isinstance(value, float):
        return "%.9g" % value
    return str(value)


def expect_rows_equal(table, reference):
    """The DataFrame holds exactly the CLI's run rows, every column equal to the last digit."""
    assert list(table.columns) == distributed.COMPARE_COLUMNS
    got = {(r["pipeline"], r["recording"]): r for r in table.to_dict("records")}
    assert sorted(got) == sorted(reference)
    for key, ref in reference.items():
        for column in distributed.COMPARE_COLUMNS:
            if column in VOLATILE:
                continue
            assert cell(got[key][column]) == ref[column], (key, column)


def expect_files_equal(ours, theirs):
    """Two results.csv files: the same text but for the volatile columns."""
    a, b = (list(csv.reader(io.StringIO(open(p).read()))) for p in (ours, theirs))
    assert a[0] == b[0]
    keep = [i for i, c in enumerate(a[0]) if c not in VOLATILE]
    assert [[r[i] for i in keep] for r in a] == [[r[i] for i in keep] for r in b]


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """`fusegraph compare` on the 15 dev BROAD trials with the two pipelines."""
    out = tmp_path_factory.mktemp("cli")
    run = subprocess.run([CLI, "compare", *CONFIGS, "--data", BROAD, "--out", str(out)],
                         capture_output=True, text=True, check=False)
    assert run.returncode == 0, run.stderr
    return out, read_results(out / "results.csv"), run.stdout


@pytest.fixture
def local_cluster():
    from distributed import Client, LocalCluster

    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                           dashboard_address=None)
    client = Client(cluster)
    try:
        yield client
    finally:
        client.close()
        cluster.close()


@needs_broad
def test_local_cluster_equals_cli(reference, local_cluster, tmp_path):
    cli_out, rows, _ = reference
    assert len(rows) == 30
    table = distributed.compare(CONFIGS, [BROAD], client=local_cluster, out_dir=tmp_path)
    expect_rows_equal(table, rows)
    expect_files_equal(tmp_path / "results.csv", cli_out / "results.csv")
    for name in ("results.md", "results.json"):
        assert (tmp_path / name).is_file()
    # The estimates the workers wrote are the CLI's, byte for byte.
    for key in [("orientation", "07_undisturbed_fast_rotation_B"), ("hybrid", "25_disturbed_tapping_B")]:
        name = "%s__%s.csv" % key
        assert (tmp_path / name).read_bytes() == (cli_out / name).read_bytes()


@needs_broad
def test_a_second_batch_on_the_same_client_runs_again(local_cluster, tmp_path):
    """Two batches that differ only in an override, on one client, give their own rows (the
    tasks are not taken for the earlier batch's)."""
    trial = os.path.join(BROAD, "07_undisturbed_fast_rotation_B.csv.gz")
    whole = distributed.compare(CONFIGS[:1], [trial], client=local_cluster)
    short = distributed.compare(CONFIGS[:1], [trial], client=local_cluster,
                                overrides=["imu.stop=60"])
    assert whole["samples"].iloc[0] > short["samples"].iloc[0] > 0


@needs_broad
def test_killed_worker_is_retried_and_the_batch_completes(reference, local_cluster, tmp_path):
    _, rows, _ = reference
    pids = local_cluster.run(os.getpid)
    killed = []

    def kill_one(done, total):
        if done == 3 and not killed:
            victim = sorted(pids.values())[0]
            os.kill(victim, signal.SIGKILL)
            killed.append(victim)

    table = distributed.compare(CONFIGS, [BROAD], client=local_cluster, out_dir=tmp_path,
                                progress=kill_one)
    assert killed
    assert (table["status"] == "ok").all(), table[table["status"] != "ok"]["error"].tolist()
    expect_rows_equal(table, rows)


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def real_cluster(tmp_path):
    """dask-scheduler and two dask-worker processes on 127.0.0.1, each in its own process
    group, all killed at the end (also when the test fails); yields the scheduler's address."""
    port = free_port()
    address = "tcp://127.0.0.1:%d" % port
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path))
    logs = []
    procs = []

    def start(*argv):
        log = open(tmp_path / ("%s-%d.log" % (argv[0], len(procs))), "w")
        logs.append(log)
        procs.append(subprocess.Popen(argv, stdout=log, stderr=subprocess.STDOUT, env=env,
                                      cwd=tmp_path, start_new_session=True))

    try:
        start(shutil.which("dask-scheduler") or "dask-scheduler", "--host", "127.0.0.1",
              "--port", str(port), "--dashboard-address", ":0", "--no-show")
        for _ in range(2):
            start(shutil.which("dask-worker") or "dask-worker", address, "--nworkers", "1",
                  "--nthreads", "1", "--no-dashboard", "--local-directory", str(tmp_path))
        yield address, procs
    finally:
        for p in procs:
            if p.poll() is None:
                os.killpg(p.pid, signal.SIGTERM)
        deadline = time.monotonic() + 10
        for p in procs:
            try:
                p.wait(timeout=max(0.1, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait()
        for log in logs:
            log.close()


@needs_broad
def test_real_scheduler_and_workers_with_data_sent_as_bytes(reference, real_cluster, tmp_path):
    from distributed import Client

    address, procs = real_cluster
    _, rows, _ = reference
    with Client(address, timeout=30) as client:
        client.wait_for_workers(2, timeout=60)
        table = distributed.compare(CONFIGS, [BROAD], client=client, out_dir=tmp_path / "out",
                                    send_data=True)
    expect_rows_equal(table, rows)
    # The rows name the client's files, and the client wrote the estimates the workers sent.
    for row in table.to_dict("records"):
        assert row["truth"].startswith(BROAD)
        assert os.path.dirname(row["estimate"]) == str(tmp_path / "out")
        assert os.path.isfile(row["estimate"])
    assert all(p.poll() is None for p in procs)  # the cluster was up the whole batch


@needs_broad
def test_a_bad_recording_is_an_error_row_and_the_batch_goes_on(local_cluster, tmp_path):
    bad = tmp_path / "broken.csv"
    bad.write_text("t,gx,gy,gz,ax,ay,az\n0,1,2\n")  # a short row, and no truth
    good = os.path.join(BROAD, "07_undisturbed_fast_rotation_B.csv.gz")
    table = distributed.compare(CONFIGS[:1], [good, str(bad)], client=local_cluster,
                                out_dir=tmp_path / "out")
    status = dict(zip(table["recording"], table["status"]))
    assert status == {"07_undisturbed_fast_rotation_B": "ok", "broken": "failed"}
    error = table.loc[table["recording"] == "broken", "error"].iloc[0]
    assert "broken.csv" in error


@needs_broad
def test_command_line_prints_the_cli_table(reference, tmp_path):
    _, _, cli_stdout = reference
    run = subprocess.run([sys.executable, "-m", "fusegraph.distributed", "compare", *CONFIGS,
                          "--data", BROAD, "--out", str(tmp_path)],
                         capture_output=True, text=True, check=False, timeout=300)
    assert run.returncode == 0, run.stderr
    table = "".join(line + "\n" for line in cli_stdout.splitlines()
                    if line.startswith("|") or line.startswith("Ranking"))
    assert table and table in run.stdout
    expect_files_equal(tmp_path / "results.csv", reference[0] / "results.csv")


def test_unknown_pipeline_prefix_is_a_usage_error(tmp_path):
    run = subprocess.run([sys.executable, "-m", "fusegraph.distributed", "compare", *CONFIGS,
                          "--data", str(tmp_path), "--set", "nosuch:monitor.rate=1"],
                         capture_output=True, text=True, check=False, timeout=120)
    assert run.returncode == 2
    assert "nosuch" in run.stderr


STAMP = r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ"  # when the file was written
IMUCAL = str(DATA / "calibration" / "imucal" / "annotated_session.csv")


@pytest.mark.skipif(not os.path.isfile(IMUCAL), reason="no ../shared/data/calibration/imucal")
def test_batch_calibration_writes_the_cli_files(local_cluster, tmp_path):
    """A job of three logs (two copies of the imucal session and a broken log) calibrated by the
    CLI, by distributed.calibrate and by `python3 -m fusegraph.distributed calibrate`: the same
    files and printed table, and the broken log an error row."""
    logs = tmp_path / "logs"
    logs.mkdir()
    for name in ("left", "right"):
        shutil.copyfile(IMUCAL, logs / ("%s.csv" % name))
    (logs / "broken.csv").write_text("samples,acc_x\n1,2\n")
    job = (REPO / "configs" / "calibration" / "imucal.yaml").read_text()
    job = job.replace("logs: [../../../shared/data/calibration/imucal/annotated_session.csv]",
                      "logs: [logs/broken.csv, logs/left.csv, logs/right.csv]")
    outputs = {}
    for who in ("cli", "dask", "main"):
        text = job.replace("output: ../../out/calibration", "output: out_%s" % who)
        assert text != job
        (tmp_path / ("%s.yaml" % who)).write_text(text)
    run = subprocess.run([CLI, "calibrate", str(tmp_path / "cli.yaml")], capture_output=True,
                         text=True, check=False)
    assert run.returncode == 1  # the broken log
    table = distributed.calibrate([str(tmp_path / "dask.yaml")], client=local_cluster)
    main = subprocess.run([sys.executable, "-m", "fusegraph.distributed", "calibrate",
                           str(tmp_path / "main.yaml")], capture_output=True, text=True,
                          check=False, timeout=300)
    assert main.returncode == 1, main.stderr
    # The same table but for the time_s column, the wall time of each log.
    assert untimed(main.stdout, "main") == untimed(run.stdout, "cli")
    assert sorted(table["status"]) == ["failed", "ok", "ok"]
    assert "broken.csv" in table.loc[table["status"] == "failed", "log"].iloc[0]
    for who in ("cli", "dask", "main"):
        outputs[who] = sorted(p.name for p in (tmp_path / ("out_%s" % who)).iterdir())
    assert outputs["dask"] == outputs["main"] == outputs["cli"] and len(outputs["cli"]) == 4
    for name in outputs["cli"]:
        text = {}
        for who in ("cli", "dask", "main"):  # the files name their job, folder and time
            text[who] = re.sub(STAMP, "STAMP", (tmp_path / ("out_%s" % who) / name).read_text()
                               .replace(str(tmp_path / ("%s.yaml" % who)), "JOB")
                               .replace("out_%s" % who, "OUT"))
        assert text["dask"] == text["main"] == text["cli"], name


def untimed(table, who):
    """calibrate's printed table with its time_s column blanked and the output folder and the
    job file of `who` named WHO."""
    header, *lines = table.replace("out_" + who, "out_WHO").replace(who + ".yaml",
                                                                    "WHO.yaml").splitlines()
    start = header.index("time_s") - 2
    end = header.index("time_s") + len("time_s")
    return [header] + [line[:start] + " " * (end - start) + line[end:] if len(line) > end
                       else line for line in lines]
