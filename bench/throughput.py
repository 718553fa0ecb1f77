#!/usr/bin/env python3
"""End-to-end throughput of `fusegraph run` on CSV logs (DESIGN "Performance": >= 1 million
samples/s, streamed, memory independent of the log length). docs/PERFORMANCE.md has the figures.

Runs a pipeline (default configs/broad/hybrid_robust.yaml: csv_source -> gravity_monitor ->
hybrid_filter -> csv_sink with 15 output columns; --config configs/orientation.yaml for the
recommended orientation pipeline) under /usr/bin/time -v on
  (a) a BROAD trial as shipped (.csv.gz, ~50 000 rows),
  (b) a long log: that trial's rows replicated N times with the time shifted (plain .csv),
  (c) the same long log gzip-compressed (level 6, as the BROAD files),
and prints samples per second by wall-clock and by CPU time (user + system) and the peak resident
memory. The long logs go to a temporary folder (never the repository) and are removed after.

  bench/throughput.py [--fusegraph build/bin/fusegraph] [--config CONFIG] [--trial 07]
                      [--copies 40] [--runs 3] [--baseline OTHER/bin/fusegraph]

--baseline measures another build (e.g. an older commit's) on the same inputs, run for run
interleaved with --fusegraph so that both see the same machine load.
"""
import argparse
import gzip
import os
import re
import shutil
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BROAD = os.path.join(os.path.dirname(ROOT), "shared", "data", "broad")
CONFIG = os.path.join(ROOT, "configs", "broad", "hybrid_robust.yaml")


def replicate(trial, copies, out_csv):
    """Writes the trial's rows `copies` times, t shifted by the trial's length each time."""
    with gzip.open(trial, "rt") as f:
        header = f.readline()
        rows = [line.rstrip("\n").split(",", 1) for line in f]
    times = [float(r[0]) for r in rows]
    period = times[-1] - times[0] + (times[1] - times[0])
    with open(out_csv, "w") as o:
        o.write(header)
        for k in range(copies):
            shift = k * period
            o.write("".join("%.6f,%s\n" % (t + shift, r[1]) for t, r in zip(times, rows)))
    return len(rows) * copies


def run_once(fusegraph, log, out, config=CONFIG):
    if os.path.exists(out):
        os.remove(out)  # replacing a large old file costs the rename its unlink
    cmd = ["/usr/bin/time", "-v", fusegraph, "run", config, "--set", "imu.path=" + log,
           "--set", "out.path=" + out, "-q"]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit("fusegraph run failed:\n" + p.stderr)

    def field(name):
        return re.search(re.escape(name) + r":\s*([0-9.:]+)", p.stderr).group(1)

    wall = field("Elapsed (wall clock) time (h:mm:ss or m:ss)").split(":")
    wall_s = sum(float(x) * 60 ** i for i, x in enumerate(reversed(wall)))
    cpu_s = float(field("User time (seconds)")) + float(field("System time (seconds)"))
    rss_mb = int(field("Maximum resident set size (kbytes)")) / 1024.0
    return wall_s, cpu_s, rss_mb


def measure(name, builds, log, samples, out, runs, config):
    results = {label: [] for label, _ in builds}
    for _ in range(runs):
        for label, fusegraph in builds:
            results[label].append(run_once(fusegraph, log, out, config))
    for label, _ in builds:
        r = results[label]
        wall = min(x[0] for x in r)
        cpu = min(x[1] for x in r)
        rss = max(x[2] for x in r)
        print("| %s | %s | %d | %.3f | %.3f | %.2f | %.2f | %.1f |" %
              (name, label, samples, wall, cpu, samples / wall / 1e6, samples / cpu / 1e6, rss),
              flush=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--fusegraph", default=os.path.join(ROOT, "build", "bin", "fusegraph"))
    ap.add_argument("--config", default=CONFIG, help="the pipeline (nodes imu and out)")
    ap.add_argument("--trial", default="07", help="BROAD trial number (file name prefix)")
    ap.add_argument("--copies", type=int, default=40, help="replicas in the long log")
    ap.add_argument("--runs", type=int, default=3, help="runs per case (best wall/CPU, max RSS)")
    ap.add_argument("--baseline", help="another fusegraph binary to measure alongside")
    a = ap.parse_args()
    builds = [("this build", a.fusegraph)] + ([("baseline", a.baseline)] if a.baseline else [])
    if not os.path.isdir(BROAD):
        sys.exit("BROAD data not found at %s (../shared/data/broad)" % BROAD)
    trial = next(os.path.join(BROAD, f) for f in sorted(os.listdir(BROAD))
                 if f.startswith(a.trial + "_") and f.endswith(".csv.gz"))
    tmp = tempfile.mkdtemp(prefix="fusegraph_throughput_")
    try:
        out = os.path.join(tmp, "out.csv")
        with gzip.open(trial, "rt") as f:
            trial_rows = sum(1 for _ in f) - 1
        long_csv = os.path.join(tmp, "long.csv")
        long_rows = replicate(trial, a.copies, long_csv)
        with open(long_csv, "rb") as src, gzip.open(long_csv + ".gz", "wb", 6) as dst:
            shutil.copyfileobj(src, dst, 1 << 20)
        print("| input | build | samples | wall (s) | CPU (s) | M samples/s (wall) | "
              "M samples/s (CPU) | peak RSS (MB) |")
        print("|---|---|---:|---:|---:|---:|---:|---:|")
        measure("BROAD " + os.path.basename(trial), builds, trial, trial_rows, out, a.runs,
                a.config)
        measure("%d× trial, plain .csv" % a.copies, builds, long_csv, long_rows, out, a.runs,
                a.config)
        measure("%d× trial, .csv.gz" % a.copies, builds, long_csv + ".gz", long_rows, out,
                a.runs, a.config)
        print("\nload average while measuring: %.1f %.1f %.1f (on %d cores)" %
              (os.getloadavg() + (os.cpu_count(),)))
    finally:
        shutil.rmtree(tmp)


if __name__ == "__main__":
    main()
