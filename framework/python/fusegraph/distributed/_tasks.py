"""The functions a Dask worker runs: module-level, so that they pickle by reference.

Each task calls one building block of the C++ extension (fusegraph.compare_run,
fusegraph.calibrate_log) and returns plain data (dicts, bytes), so nothing but the fusegraph
package itself has to be importable on the worker.
"""
import os
import tempfile


def recording_files(recording):
    """The files a run of `recording` reads: the recording itself, and those of the files that
    fusegraph looks for beside it which exist: `<stem>_truth.csv` (the truth, when the recording
    has no qw column; eval/trial.hpp truth_path_for) and `<stem>_calibration.yaml` (read by
    every imu_model; framework/evaluate/COMPARE.md)."""
    name = recording_name(recording)
    folder = os.path.dirname(recording)
    beside = [os.path.join(folder, name + s) for s in ("_truth.csv", "_calibration.yaml")]
    return [recording] + [p for p in beside if os.path.isfile(p)]


def read_payload(recording):
    """{file name: bytes} of a recording and the files beside it that a run reads."""
    payload = {}
    for path in recording_files(recording):
        with open(path, "rb") as f:
            payload[os.path.basename(path)] = f.read()
    return payload


def _client_paths(value, replacements):
    """`value` with every worker-local folder in it replaced by the client's folder."""
    if isinstance(value, str):
        for local, client in replacements:
            value = value.replace(local, client)
    return value


def compare_task(config, recording, pipeline, overrides, out_dir, nis_dof, payload):
    """One run of compare: the results.csv row (a dict) and the estimate's bytes or None.

    Without a payload the worker reads `recording` and writes the estimate into `out_dir`, both
    paths it shares with the client. With a payload (the recording and the files beside it, sent
    as bytes) they are written to a temporary folder on the worker, the estimate comes back as
    bytes for the client to write, and the row names the client's files, as a run on the client
    would."""
    import fusegraph

    if payload is None:
        row = fusegraph.compare_run(config, recording, pipeline=pipeline, overrides=list(overrides),
                                    out_dir=out_dir, nis_dof=nis_dof)
        return row, None
    with tempfile.TemporaryDirectory(prefix="fusegraph-task-") as tmp:
        local_data = os.path.join(tmp, "data")
        local_out = os.path.join(tmp, "out")
        os.mkdir(local_data)
        os.mkdir(local_out)
        for name, data in payload.items():
            with open(os.path.join(local_data, name), "wb") as f:
                f.write(data)
        row = fusegraph.compare_run(config, os.path.join(local_data, os.path.basename(recording)),
                                    pipeline=pipeline, overrides=list(overrides),
                                    out_dir=local_out, nis_dof=nis_dof)
        estimate = None
        if isinstance(row.get("estimate"), str) and os.path.isfile(row["estimate"]):
            with open(row["estimate"], "rb") as f:
                estimate = f.read()
        folder = os.path.dirname(recording)
        replacements = [(local_data + os.sep, folder + os.sep if folder else ""),
                        (local_out, out_dir)]
        return {k: _client_paths(v, replacements) for k, v in row.items()}, estimate


def calibrate_task(job, log):
    """One log of a calibration job: the outcome, the files it writes as bytes."""
    import fusegraph

    return fusegraph.calibrate_log(job, log)


def recording_name(recording):
    """The recording's name in the tables: its file name without .csv.gz or .csv."""
    name = os.path.basename(recording)
    for suffix in (".csv.gz", ".csv"):
        if name.endswith(suffix):
            return name[: -len(suffix)]
    return name
