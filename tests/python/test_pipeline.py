"""fusegraph.Pipeline: stepping sample by sample and run_arrays reproduce the pipeline run on the
same data (examples/embed/orientation.yaml is configs/orientation.yaml with an input node)."""

import numpy as np
import pytest

import fusegraph
from conftest import REPO

EMBED = str(REPO / "examples" / "embed" / "orientation.yaml")
CONFIG = str(REPO / "configs" / "orientation.yaml")


def walk(n=500, dt=0.005):
    t = np.arange(n) * dt
    gyro = np.column_stack([0.2 * np.sin(t), 0.1 * np.cos(2 * t), 0.05 + 0 * t])
    accel = np.column_stack([0.3 * np.sin(t), 0 * t, 9.81 + 0 * t])
    return t, gyro, accel


def test_run_arrays_and_steps_equal_the_in_memory_run():
    t, gyro, accel = walk()
    data = {"t": t, "gx": gyro[:, 0], "gy": gyro[:, 1], "gz": gyro[:, 2], "ax": accel[:, 0],
            "ay": accel[:, 1], "az": accel[:, 2]}
    expected = fusegraph.run(CONFIG, data=data)["out"]
    q_expected = expected[["quaternion.w", "quaternion.x", "quaternion.y", "quaternion.z"]]
    p = fusegraph.Pipeline(EMBED)
    out = p.run_arrays(t, {"imu.gyro": gyro, "imu.accel": accel},
                       ["attitude.quaternion", "attitude.gyro_bias"])
    assert out["attitude.quaternion"].shape == (len(t), 4)
    np.testing.assert_array_equal(out["attitude.quaternion"], q_expected.to_numpy())
    # Step by step, the same numbers.
    p2 = fusegraph.Pipeline(EMBED)
    g, a, q = p2.input("imu.gyro"), p2.input("imu.accel"), p2.output("attitude.quaternion")
    assert g.dim == 3 and q.dim == 4
    for k in range(len(t)):
        g.set(gyro[k])
        p2.set("imu.accel", accel[k], stamp=t[k])
        assert p2.step(t[k])
        v = q.value()
        if v is None:
            assert np.isnan(q_expected.iloc[k, 0])
        else:
            np.testing.assert_array_equal(v, q_expected.iloc[k].to_numpy())
    p2.finish()
    assert p2.summary()["samples"] == len(t)


def test_yaml_text_and_invalid_values():
    p = fusegraph.Pipeline("nodes:\n  u: {type: input, params: {outputs: {x: {size: 2}}}}\n"
                           "connections: []\n")
    assert p.input_names() == ["u.x"]
    out = p.output("u.x")
    p.set("u.x", [1.0, 2.0])
    p.step(0.0)
    np.testing.assert_array_equal(out.value(), [1.0, 2.0])
    p.step(0.1)  # not set again: invalid, never the old value
    assert out.value() is None
    p.set("u.x", [np.nan, 1.0])
    p.step(0.2)
    assert p.value("u.x") is None
    assert p.step(0.2) is False  # not after the previous step: skipped
    with pytest.raises(ValueError):
        p.set("u.x", [1.0, 2.0, 3.0])
    with pytest.raises(ValueError):
        p.set("u.nope", [1.0, 2.0])
    with pytest.raises(ValueError, match="shape"):
        p.run_arrays([1.0, 2.0], {"u.x": np.zeros((3, 2))}, ["u.x"])
    with pytest.raises(ValueError, match="shape"):
        p.run_arrays([1.0, 2.0], {"u.x": np.zeros((2, 3))}, ["u.x"])
    with pytest.raises(ValueError, match="1-D"):
        p.run_arrays(np.zeros((2, 2)), {}, ["u.x"])
    r = p.run_arrays([1.0, 2.0, 2.0], {"u.x": [[1, 2], [np.nan, 0], [5, 6]]}, ["u.x"])["u.x"]
    np.testing.assert_array_equal(r[0], [1, 2])
    assert np.isnan(r[1]).all() and np.isnan(r[2]).all()  # a NaN sample; a skipped step


def test_pipeline_config_errors():
    with pytest.raises(fusegraph.ConfigError) as e:
        fusegraph.Pipeline("nodes:\n  u: {type: input, params: {outputs: {x: {size: 2}}}}\n"
                           "  m: {type: gravity_monitor, params: {kapa: 1}}\n"
                           "connections: []\n")
    assert e.value.file == "<yaml>" and e.value.line == 3 and "kapa" in e.value.key
    with pytest.raises(fusegraph.ConfigError):
        fusegraph.Pipeline(CONFIG)  # its clock is a csv_source, not an input node
