"""fusegraph.run and read_csv: pipelines on files or on tables in memory, results as DataFrames."""

import os
import warnings

import numpy as np
import pandas as pd

from . import _core


def read_csv(path):
    """A CSV or .csv.gz file read by fusegraph's own reader, as a DataFrame of floats (NaN where
    a cell is empty): the exact doubles the pipelines read."""
    header, values = _core.read_csv(os.fspath(path))
    return pd.DataFrame(values, columns=header)


def _columns(table, what):
    """{column: 1-D float array} from a DataFrame or a dict of 1-D arrays."""
    if isinstance(table, pd.DataFrame):
        items = [(str(c), table[c]) for c in table.columns]
    elif isinstance(table, dict):
        items = [(str(c), v) for c, v in table.items()]
    else:
        raise TypeError(f"{what}: expected a pandas DataFrame or a dict of 1-D arrays, "
                        f"not {type(table).__name__}")
    out = {}
    for name, values in items:
        try:
            array = np.asarray(values, dtype=np.float64)
        except (TypeError, ValueError):
            if isinstance(table, pd.DataFrame):
                continue  # a text column: not readable as numbers, like an unused CSV column
            raise ValueError(f"{what}: column '{name}' is not numeric") from None
        if array.ndim != 1:
            raise ValueError(f"{what}: column '{name}' must be 1-D, not of shape {array.shape}")
        out[name] = np.ascontiguousarray(array)
    return out


def _tables(data):
    """{csv_source node or "" (the only one): {column: array}}."""
    if isinstance(data, dict) and data and all(
            isinstance(v, (pd.DataFrame, dict)) for v in data.values()):
        return {str(node): _columns(t, f"data['{node}']") for node, t in data.items()}
    return {"": _columns(data, "data")}


def _warn_skipped(summary):
    """Skipped rows are data that did not get in (as `fusegraph run` says on stderr)."""
    for node, lines in summary["reports"].items():
        for name, count, note in lines:
            if count > 0 and "skipped" in name:
                warnings.warn(f"{node}: {name}: {count}" + (f" — {note}" if note else ""))


def run(config, overrides=(), data=None, outputs=None):
    """Runs a pipeline file; returns {csv_sink name: DataFrame of what it wrote}.

    data=None: exactly ``fusegraph run CONFIG --set ...`` (every sink writes its file, which is
    read back with read_csv; a sink streaming to stdout gives None). data = a DataFrame or a dict
    of 1-D arrays (columns as the csv_source reads them, NaN = missing), or {node: table} for
    several csv_sources: the csv_source is fed from memory and the csv_sinks' rows are kept in
    memory (no file is read or written), with the columns and numbers of the CSV files.
    outputs: the sink names to return (None: all)."""
    config = os.fspath(config)
    if isinstance(overrides, str):
        raise TypeError("overrides: a list of 'node.param=value', not one string")
    overrides = [str(o) for o in overrides]
    wanted = None if outputs is None else set(outputs)
    frames = {}
    if data is None:
        result = _core.run_file(config, overrides)
        _warn_skipped(result["summary"])
        for name, path in result["sinks"].items():
            if wanted is not None and name not in wanted:
                continue
            frames[name] = read_csv(path) if os.path.isfile(path) else None
    else:
        captured = _core.run_memory(config, overrides, _tables(data))
        for name, (header, values) in captured.items():
            if wanted is None or name in wanted:
                frames[name] = pd.DataFrame(values, columns=header)
    if wanted is not None and wanted - set(frames):
        raise ValueError(f"outputs: no csv_sink {sorted(wanted - set(frames))} in {config} "
                         f"(its sinks: {sorted(frames) or 'none'})")
    return frames
