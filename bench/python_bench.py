#!/usr/bin/env python3
"""The Python package against the CLI on one BROAD trial (docs/PERFORMANCE.md "Python"):
wall seconds, median of N runs, of `fusegraph run configs/orientation.yaml` (a process: load,
plugin scan, read the .csv.gz, run, write the CSV), fusegraph.run on the file (the same work in
this process), fusegraph.read_csv of the recording, fusegraph.run in memory (DataFrame in,
DataFrame out), and Pipeline.run_arrays on the embedded config (no source or sink nodes).

  PYTHONPATH=build/python /usr/bin/python3 bench/python_bench.py [--trial FILE] [--repeat N]
"""

import argparse
import os
import pathlib
import statistics
import subprocess
import sys
import tempfile
import time

import fusegraph

REPO = pathlib.Path(__file__).resolve().parents[1]


def median_seconds(fn, repeat):
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--trial", default=str(REPO.parent / "shared" / "data" / "broad" /
                                           "07_undisturbed_fast_rotation_B.csv.gz"))
    ap.add_argument("--cli", default=str(REPO / "build" / "bin" / "fusegraph"))
    ap.add_argument("--repeat", type=int, default=5)
    a = ap.parse_args()
    if not os.path.exists(a.trial):
        sys.exit(f"{a.trial}: not found (the BROAD recordings are in ../shared/data)")
    config = str(REPO / "configs" / "orientation.yaml")
    embed = str(REPO / "examples" / "embed" / "orientation.yaml")
    out = os.path.join(tempfile.mkdtemp(), "est.csv")
    sets = [f"imu.path={a.trial}", f"out.path={out}"]
    data = fusegraph.read_csv(a.trial)
    n = len(data)
    t = data["t"].to_numpy()
    gyro, accel = data[["gx", "gy", "gz"]].to_numpy(), data[["ax", "ay", "az"]].to_numpy()

    def arrays():
        fusegraph.Pipeline(embed).run_arrays(t, {"imu.gyro": gyro, "imu.accel": accel},
                                             ["attitude.quaternion", "attitude.gyro_bias"])

    rows = [
        ("`fusegraph run` (a process)", lambda: subprocess.run(
            [a.cli, "-q", "run", config, "--set", sets[0], "--set", sets[1]], check=True)),
        ("`fusegraph.run(config, overrides)` (files)", lambda: fusegraph.run(config, sets)),
        ("`fusegraph.read_csv(trial)`", lambda: fusegraph.read_csv(a.trial)),
        ("`fusegraph.run(config, data=frame)` (in memory)",
         lambda: fusegraph.run(config, data=data)),
        ("`Pipeline(embed).run_arrays(...)`", arrays),
    ]
    print(f"{os.path.basename(a.trial)}: {n} rows, median of {a.repeat}, load "
          f"{os.getloadavg()[0]:.1f}\n\n| what | s | ns per row |\n|---|---:|---:|")
    for name, fn in rows:
        s = median_seconds(fn, a.repeat)
        print(f"| {name} | {s:.3f} | {1e9 * s / n:.0f} |")


if __name__ == "__main__":
    main()
