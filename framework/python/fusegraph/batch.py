"""evaluate, compare, calibrate and plugins: the CLI's jobs from Python."""

import os
import shutil
import tempfile
from concurrent.futures import ThreadPoolExecutor

import pandas as pd

from . import _core


def evaluate(estimate_csv, truth_csv, **options):
    """Scores an estimate file against a truth file as ``fusegraph evaluate`` does; returns
    {metric: value or None} with the metric names of ``fusegraph evaluate --report`` (angles in
    degrees). Options: quaternion, euler, qri, nis, nis_gate (column names), nis_dof,
    confidence, time_tolerance."""
    return _core.evaluate(os.fspath(estimate_csv), os.fspath(truth_csv), **options)


def compare(configs, recordings, overrides=(), out_dir=None, jobs=2, *, nis_dof=None, yaw=False):
    """``fusegraph compare``: every config on every recording, ``jobs`` runs at a time (threads;
    each run releases the GIL). Returns a DataFrame with one row per pipeline × recording, the
    columns and numbers of results.csv's run rows. With ``out_dir``, the estimates and
    results.md/csv/json are written there; without, into a temporary folder that is removed."""
    if isinstance(overrides, str):
        raise TypeError("overrides: a list of '[PIPELINE:]node.param=value', not one string")
    configs = [os.fspath(c) for c in configs]
    if isinstance(recordings, (str, os.PathLike)):
        recordings = [recordings]
    overrides = [str(o) for o in overrides]
    names = _core.compare_pipeline_names(configs)
    _core.check_compare_overrides(overrides, names)
    recs = _core.find_recordings([os.fspath(r) for r in recordings])
    folder = os.fspath(out_dir) if out_dir is not None else tempfile.mkdtemp(prefix="fusegraph_")
    try:
        tasks = [(c, n, r) for c, n in zip(configs, names) for r in recs]

        def one(task):
            config, name, rec = task
            return _core.compare_run(config, rec, pipeline=name, overrides=overrides,
                                     out_dir=folder, nis_dof=nis_dof)

        with ThreadPoolExecutor(max_workers=max(1, min(int(jobs), len(tasks)))) as pool:
            rows = list(pool.map(one, tasks))
        if out_dir is not None:
            _core.compare_report(rows, folder, yaw=yaw, pipelines=names, recordings=recs)
    finally:
        if out_dir is None:
            shutil.rmtree(folder, ignore_errors=True)
    return pd.DataFrame(rows, columns=_core.compare_columns())


def calibrate(job, jobs=None):
    """``fusegraph calibrate JOB``: every log (``jobs`` workers, default the job's), the same
    files. Returns {logs: [{log, imu, status, error, output, noise_output, seconds, summary,
    figures, notes}], text (what the CLI prints), summary_csv, summary_yaml}."""
    return _core.calibrate(os.fspath(job), jobs)


def plugins(plugin_path=()):
    """Every node type on the plugin search path (``plugin_path`` first, then
    $FUSEGRAPH_PLUGIN_PATH, then the folder beside libfusegraph): [{type, description, origin,
    inputs, outputs: [{name, type, dim, doc, optional}], parameters: [{name, type, default,
    required, unit, doc}]}], as ``fusegraph plugins TYPE`` shows them."""
    return _core.plugins([os.fspath(p) for p in plugin_path])
