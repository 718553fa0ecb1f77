"""fusegraph.run against `fusegraph run`: the file path (same sinks, same files) and the
in-memory path (a DataFrame or numpy arrays in, the CSV's columns and numbers out), exactly."""

import csv
import gzip
import math

import numpy as np
import pandas as pd
import pytest

import fusegraph
from conftest import REPO, cli

CONFIG = str(REPO / "configs" / "orientation.yaml")


def cli_estimate(tmp_path, trial):
    out = tmp_path / "cli.csv"
    run = cli("run", CONFIG, "--set", f"imu.path={trial}", "--set", f"out.path={out}")
    assert run.returncode == 0
    return out


def assert_equals_csv(frame, path):
    """Every cell of the CSV file parsed by Python's float() equals the frame's double exactly
    (an empty cell: NaN); the header is the frame's columns."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    assert list(frame.columns) == rows[0]
    assert len(frame) == len(rows) - 1
    values = frame.to_numpy()
    for k, row in enumerate(rows[1:]):
        for j, cell in enumerate(row):
            v = values[k, j]
            if cell == "":
                assert math.isnan(v), (k, j)
            else:
                assert float(cell) == v, (k, j, cell, repr(v))


def test_file_run_is_the_cli(tmp_path, broad_trials):
    trial = broad_trials[0]
    expected = cli_estimate(tmp_path, trial)
    mine = tmp_path / "py.csv"
    frames = fusegraph.run(CONFIG, [f"imu.path={trial}", f"out.path={mine}"])
    assert list(frames) == ["out"]
    assert mine.read_bytes() == expected.read_bytes()  # same code path, same file
    assert_equals_csv(frames["out"], expected)


def test_in_memory_run_equals_the_cli_to_the_last_digit(tmp_path, broad_trials):
    trial = broad_trials[0]
    expected = cli_estimate(tmp_path, trial)
    # The recording read by pandas (Python's own float parser): independent of fusegraph.
    with gzip.open(trial, "rt") as f:
        data = pd.read_csv(f, float_precision="round_trip")
    frames = fusegraph.run(CONFIG, data=data)
    assert list(frames) == ["out"]
    assert_equals_csv(frames["out"], expected)
    # A dict of numpy arrays gives the same; nothing was written.
    arrays = {c: data[c].to_numpy() for c in ["t", "gx", "gy", "gz", "ax", "ay", "az"]}
    again = fusegraph.run(CONFIG, data=arrays)["out"]
    pd.testing.assert_frame_equal(again, frames["out"])
    # fusegraph.read_csv reads the recording to the same doubles.
    mine = fusegraph.read_csv(trial)
    np.testing.assert_array_equal(mine["gx"].to_numpy(), data["gx"].to_numpy())


def walk(n=400, dt=0.01):
    t = np.arange(n) * dt
    return pd.DataFrame({"t": t, "gx": 0.01 * np.sin(t), "gy": 0.0, "gz": 0.02, "ax": 0.0,
                         "ay": 0.0, "az": 9.81})


def test_in_memory_missing_cells_and_stamps_as_the_csv_reader(tmp_path):
    data = walk()
    data.loc[50, "gx"] = np.nan            # a missing cell: the gyro invalid for that row
    data.loc[60, "t"] = np.nan             # a missing stamp: the row skipped
    data.loc[70, "t"] = data.loc[69, "t"]  # a repeated stamp: skipped
    recording = tmp_path / "rec.csv"
    text = data.to_csv(index=False, float_format="%.17g", na_rep="")
    recording.write_text(text)
    expected = tmp_path / "est.csv"
    run = cli("run", CONFIG, "--set", f"imu.path={recording}", "--set", f"out.path={expected}")
    assert run.returncode == 0
    frames = fusegraph.run(CONFIG, data=fusegraph.read_csv(recording))
    assert_equals_csv(frames["out"], expected)
    assert len(frames["out"]) == len(data) - 2


def test_too_many_skipped_rows_name_each_kind_and_its_first_row_as_the_csv_reader(tmp_path):
    data = walk()
    data.loc[70:79, "t"] = data.loc[69, "t"]  # 10 stamps that do not increase
    data.loc[200, "t"] = np.nan               # 1 missing: 11 of 400 rows, over the 1 % allowed
    with pytest.raises(RuntimeError) as e:
        fusegraph.run(CONFIG, data=data)
    message = str(e.value)
    assert message.startswith("imu: 11 rows skipped (")
    assert "of 400 data rows, above max_skipped_share 1 %" in message
    assert "10 with a time that does not increase, the first at row 70" in message
    assert "1 with the time missing, the first at row 200" in message
    # The same rows as a file: the CSV reader names lines (the header is line 1, row k line k+2).
    recording = tmp_path / "rec.csv"
    recording.write_text(data.to_csv(index=False, float_format="%.17g", na_rep=""))
    run = cli("run", CONFIG, "--set", f"imu.path={recording}", "--set",
              f"out.path={tmp_path / 'est.csv'}", check=False)
    assert run.returncode == 1
    assert "11 rows skipped (" in run.stderr
    assert "10 with a time that does not increase, the first at line 72" in run.stderr
    assert "1 with the time missing, the first at line 202" in run.stderr


def test_bad_data_raises_clear_errors():
    data = walk()
    with pytest.raises(fusegraph.ConfigError) as e:
        fusegraph.run(CONFIG, data=data.drop(columns=["ay"]))
    assert e.value.key == "nodes.imu.params.outputs.accel.columns"
    assert e.value.file.endswith("orientation.yaml") and e.value.line > 0
    assert "'ay'" in str(e.value)
    with pytest.raises(ValueError, match="rows"):
        fusegraph.run(CONFIG, data={"t": np.arange(3.0), "gx": np.zeros(2)})
    with pytest.raises(ValueError, match="1-D"):
        fusegraph.run(CONFIG, data={"t": np.zeros((3, 2))})
    with pytest.raises(ValueError, match="numeric"):
        fusegraph.run(CONFIG, data={"t": ["a", "b"]})
    with pytest.raises(TypeError):
        fusegraph.run(CONFIG, data=42)
    with pytest.raises(ValueError, match="not a csv_source"):
        fusegraph.run(CONFIG, data={"nope": data})
    with pytest.raises(ValueError, match="outputs"):
        fusegraph.run(CONFIG, data=data, outputs=["nope"])
    empty = fusegraph.run(CONFIG, data=data.iloc[:0])["out"]
    assert len(empty) == 0 and list(empty.columns)[0] == "t"


def test_config_error_keeps_file_line_and_key(tmp_path):
    config = tmp_path / "bad.yaml"
    config.write_text("nodes:\n  imu:\n    type: csv_source\n    params:\n      path: x.csv\n"
                      "      outputs: {g: {type: vector3, columns: [a, b, c]}}\n"
                      "  m:\n    type: gravity_monitor\n    params: {kapa: 3}\n"
                      "connections: []\n")
    with pytest.raises(fusegraph.ConfigError) as e:
        fusegraph.run(str(config))
    err = e.value
    assert isinstance(err, ValueError)
    assert err.file == str(config) and err.line == 9 and "kapa" in err.key
    assert err.message == str(err) and "bad.yaml:9" in err.message
