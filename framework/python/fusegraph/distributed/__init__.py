"""Batch runs on a Dask cluster: `fusegraph compare` and `fusegraph calibrate` across machines.

    import fusegraph.distributed as fd

    # 2 pipelines x every recording of a folder, on a LocalCluster of this machine's cores:
    table = fd.compare(["configs/orientation.yaml", "configs/hybrid.yaml"],
                       ["/data/broad"], out_dir="compare_out")
    table.groupby("pipeline")["incl RMSE"].mean()

    # the same batch on a cluster (dask-scheduler + dask-worker processes elsewhere):
    from distributed import Client
    table = fd.compare(configs, recordings, client=Client("tcp://host:8786"), send_data=True)

    # batch calibration: every log of every job, the files `fusegraph calibrate JOB` writes
    outcome = fd.calibrate(["configs/calibration/imucal.yaml"])

One task is one pipeline on one recording (or one log of a calibration job), run by the C++
building blocks `fusegraph.compare_run` and `fusegraph.calibrate_log` in the worker; the client
writes the tables with `fusegraph.compare_report` and `fusegraph.calibrate_report`, the code
`fusegraph compare` and `fusegraph calibrate` use, so the numbers and files are theirs.

What the workers need: the fusegraph package importable (installed, or on PYTHONPATH) with its
plugins, and the configs and calibration jobs at the same paths as on the client. Recordings are
either read from a path the workers share with the client (the default; the estimates are then
written by the workers into `out_dir`, which must be shared too), or sent to them as bytes with
`send_data=True` (with the truth and calibration files beside each; the estimates come back as
bytes and the client writes them).

Failures: a run that fails (bad recording, bad config) is a row with status `failed` and the
message, and the batch goes on. The tasks of a worker that dies are rescheduled on the others by
the scheduler; a task that raises is retried `retries` times, then becomes an error row.
"""
import contextlib
import os
import sys
import tempfile
import time
import uuid

from fusegraph import _core
from fusegraph.distributed import _tasks

__all__ = ["compare", "calibrate", "COMPARE_COLUMNS"]

# results.csv's columns (framework/evaluate/COMPARE.md), the DataFrame's columns.
COMPARE_COLUMNS = list(_core.compare_columns())


@contextlib.contextmanager
def _connected(client):
    """`client`, or a LocalCluster of one single-threaded worker process per core."""
    if client is not None:
        yield client, False
        return
    from distributed import Client, LocalCluster

    cluster = LocalCluster(n_workers=os.cpu_count() or 1, threads_per_worker=1, processes=True,
                           dashboard_address=None)
    try:
        with Client(cluster) as local:
            yield local, True
    finally:
        cluster.close()


class _Progress:
    """A one-line bar on stderr (by default only when stderr is a terminal), or a callback
    progress(done, total) when `progress` is callable."""

    def __init__(self, what, total, progress):
        self.what, self.total, self.done, self.start = what, total, 0, time.monotonic()
        self.callback = progress if callable(progress) else None
        self.draw = (progress is None and sys.stderr.isatty()) or progress is True

    def step(self):
        self.done += 1
        if self.callback is not None:
            self.callback(self.done, self.total)
        if self.draw:
            width = 30
            filled = width * self.done // max(self.total, 1)
            sys.stderr.write("\r%s [%s%s] %d/%d  %.1f s" % (
                self.what, "#" * filled, "." * (width - filled), self.done, self.total,
                time.monotonic() - self.start))
            if self.done == self.total:
                sys.stderr.write("\n")
            sys.stderr.flush()


def _gather(client, futures, progress):
    """{future key: (result, None) or (None, message)} as they complete."""
    from distributed import as_completed

    outcomes = {}
    for future in as_completed(futures):
        try:
            outcomes[future.key] = (future.result(), None)
        except Exception as error:  # noqa: BLE001 - any task failure becomes an error row
            outcomes[future.key] = (None, "%s: %s" % (type(error).__name__, error))
        progress.step()
    return outcomes


def _write_atomically(path, data):
    tmp = "%s.tmp.%d" % (path, os.getpid())
    with open(tmp, "wb") as f:
        f.write(data)
    os.replace(tmp, path)


def compare(configs, recordings, client=None, overrides=(), *, out_dir=None, nis_dof=None,
            yaw=False, send_data=False, progress=None, retries=2):
    """Every config on every recording, one task each; a pandas DataFrame with one row per
    pipeline x recording (pipeline-major, as results.csv), the columns COMPARE_COLUMNS.

    configs, recordings, overrides, nis_dof and yaw are those of `fusegraph compare` (recordings
    may be folders; overrides `[PIPELINE:]node.param=value`). With `out_dir`, the estimates and
    results.md, results.csv, results.json are written there as `fusegraph compare --out` writes
    them, and the ranking table it prints is in `table.attrs["ranking"]`; without, the
    estimates go to a temporary folder that is removed (the `estimate` column is then empty).
    client: a distributed.Client; None starts a LocalCluster on this machine's cores.
    """
    import pandas

    import fusegraph

    if isinstance(overrides, str):
        raise TypeError("overrides: a list of '[PIPELINE:]node.param=value', not one string")
    if isinstance(recordings, (str, os.PathLike)):
        recordings = [recordings]
    configs = [os.fspath(c) for c in configs]
    overrides = [str(o) for o in overrides]
    names = fusegraph.compare_pipeline_names(configs)
    _core.check_compare_overrides(overrides, names)  # the CLI's usage error, before anything runs
    recordings = fusegraph.find_recordings([os.fspath(r) for r in recordings])
    keep = out_dir is not None
    out = os.fspath(out_dir) if keep else tempfile.mkdtemp(prefix="fusegraph-compare-")
    os.makedirs(out, exist_ok=True)
    try:
        with _connected(client) as (dask, _):
            payloads = {}
            if send_data:
                for recording in recordings:
                    payloads[recording] = dask.scatter(_tasks.read_payload(recording))
            # Each task gets a key of its own: the scheduler hands back a finished task's result
            # for a key it still holds, so a batch reusing keys could get an earlier batch's rows.
            futures, runs = [], []
            for config, name in zip(configs, names):
                for recording in recordings:
                    futures.append(dask.submit(
                        _tasks.compare_task, config, recording, name, overrides, out, nis_dof,
                        payloads.get(recording), pure=False, retries=retries,
                        key="compare-%s-%s" % (name, uuid.uuid4().hex)))
                    runs.append((config, name, recording))
            done = _gather(dask, futures, _Progress("compare", len(futures), progress))
        rows = []
        for future, (config, name, recording) in zip(futures, runs):
            result, failure = done[future.key]
            if failure is not None:
                row = dict.fromkeys(COMPARE_COLUMNS)
                row.update(pipeline=name, recording=_tasks.recording_name(recording),
                           status="failed", config=config, error=failure)
            else:
                row, estimate = result
                if estimate is not None and row.get("estimate"):
                    _write_atomically(row["estimate"], estimate)
            if not keep:
                row["estimate"] = None
            rows.append(row)
        table = pandas.DataFrame(rows, columns=COMPARE_COLUMNS)
        if keep:
            table.attrs["ranking"] = fusegraph.compare_report(
                rows, out, yaw=yaw, pipelines=names, recordings=recordings)
        return table
    finally:
        if not keep:
            import shutil

            shutil.rmtree(out, ignore_errors=True)


def calibrate(jobs, client=None, *, progress=None, retries=2):
    """Every log of every calibration job, one task each; the files `fusegraph calibrate JOB`
    writes (each log's calibration, summary.csv and summary.yaml in the job's output folder),
    written by the client. Returns a pandas DataFrame with one row per log: job, log, imu,
    status, error, seconds, then the log's summary parameters
    ("<sensor>.<channel>.<gain|offset|...>"). The summary tables `fusegraph calibrate` prints
    are in `table.attrs["summary"]` ({job: text}). A job file that cannot be read raises
    fusegraph.ConfigError before anything runs, as the CLI exits.
    client: a distributed.Client; None starts a LocalCluster on this machine's cores.
    """
    import pandas

    import fusegraph

    jobs = [os.fspath(j) for j in jobs]
    described = {job: fusegraph.calibration_job(job) for job in jobs}
    with _connected(client) as (dask, _):
        futures, tasks = [], []
        for job in jobs:
            for log, imu in zip(described[job]["logs"], described[job]["imu"]):
                futures.append(dask.submit(_tasks.calibrate_task, job, log, pure=False,
                                           retries=retries,
                                           key="calibrate-%s" % uuid.uuid4().hex))
                tasks.append((job, log, imu))
        done = _gather(dask, futures, _Progress("calibrate", len(futures), progress))
    outcomes = {job: [] for job in jobs}
    for future, (job, log, imu) in zip(futures, tasks):
        result, failure = done[future.key]
        if failure is not None:  # the task itself failed (its worker died too often, ...)
            result = {"log": log, "imu": imu, "status": "failed", "error": failure,
                      "seconds": 0.0, "files": {}, "summary": {}, "output": "",
                      "noise_output": "", "figures": {}, "notes": []}
        outcomes[job].append(result)
    summaries, rows = {}, []
    for job in jobs:
        summaries[job] = fusegraph.calibrate_report(job, outcomes[job])
        for o in outcomes[job]:
            row = {"job": job, "log": o["log"], "imu": o["imu"], "status": o["status"],
                   "error": o["error"], "seconds": o["seconds"]}
            row.update(o["summary"])
            rows.append(row)
    table = pandas.DataFrame(rows)
    table.attrs["summary"] = summaries
    return table
