"""fusegraph.plugins() as `fusegraph plugins TYPE`, and fusegraph.evaluate() as
`fusegraph evaluate --report`."""

import csv

import fusegraph
from conftest import REPO, cli


def test_plugins_list_types_ports_and_parameters():
    types = {t["type"]: t for t in fusegraph.plugins()}
    listed = cli("plugins").stdout.split("\n")
    for line in listed:
        if line.strip():
            assert line.split()[0] in types
    monitor = types["gravity_monitor"]
    shown = cli("plugins", "gravity_monitor").stdout
    for p in monitor["parameters"]:
        assert p["name"] in shown and p["doc"] in shown
        if p["unit"]:
            assert p["unit"] in shown
    assert {"accel"} <= {p["name"] for p in monitor["inputs"]}
    assert "qri" in {p["name"] for p in monitor["outputs"]}


def test_evaluate_metrics_as_the_cli(tmp_path, broad_trials):
    trial = broad_trials[0]
    config = REPO / "configs" / "orientation.yaml"
    run = cli("evaluate", config, "--data", trial, "--out", tmp_path, "--report",
              tmp_path / "report.csv", check=False)
    assert run.returncode == 0, run.stderr
    with open(tmp_path / "report.csv", newline="") as f:
        expected = next(csv.DictReader(f))
    est = tmp_path / ("orientation__" + expected["trial"] + ".csv")
    metrics = fusegraph.evaluate(str(est), trial)
    assert list(metrics) == list(expected)[4:]
    for name, value in metrics.items():
        assert ("" if value is None else "%.9g" % value) == expected[name], name
    assert 0 < metrics["incl RMSE"] < 5
