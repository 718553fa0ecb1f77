#!/usr/bin/env python3
"""fusegraph.distributed against `fusegraph compare`: wall time of one batch (4 pipelines x the
15 dev BROAD trials) with 1 and with 2 worker processes, the speed-up, and the overhead per task
(bench/python_bench.py times the in-memory run against the CLI).

    PYTHONPATH=build/python /usr/bin/python3 bench/distributed_bench.py [--repeat 3]

The overhead per task, two ways: (workers x wall - the sum of the runs' own `seconds`) / tasks,
what a task costs beyond its run (scheduling, pickling, the row sent back); and the wall time of
200 empty tasks / 200 (the scheduler's round trip alone). The cluster's start-up is reported
apart: it is paid once per call when no client is given. Results go in
docs/PERFORMANCE.md.
"""
import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.path.dirname(HERE)


def best_of(repeat, fn):
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return min(times), statistics.median(times)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--data", default=os.path.join(SOURCE, "..", "shared", "data", "broad"))
    parser.add_argument("--build", default=os.path.join(SOURCE, "build"))
    args = parser.parse_args()

    import pandas
    from distributed import Client, LocalCluster

    import fusegraph
    from fusegraph import distributed

    configs = [os.path.join(SOURCE, "configs", c) for c in (
        "orientation.yaml", "orientation_offline.yaml", "hybrid.yaml", "ekf.yaml")]
    cli = os.path.join(args.build, "bin", "fusegraph")
    n_tasks = len(configs) * len(fusegraph.find_recordings([args.data]))
    print("batch: %d pipelines x %d recordings = %d tasks" % (
        len(configs), n_tasks // len(configs), n_tasks))

    with tempfile.TemporaryDirectory() as out:
        def cli_run(jobs):
            subprocess.run([cli, "compare", *configs, "--data", args.data, "--out", out,
                            "--jobs", str(jobs)], check=True, capture_output=True)
        for jobs in (1, 2):
            best, median = best_of(args.repeat, lambda: cli_run(jobs))
            print("fusegraph compare --jobs %d: best %.2f s, median %.2f s" % (jobs, best, median))

        walls = {}
        for workers in (1, 2):
            start = time.perf_counter()
            cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                   dashboard_address=None)
            client = Client(cluster)
            client.wait_for_workers(workers)
            startup = time.perf_counter() - start
            tables = []

            def batch():
                tables.append(distributed.compare(configs, [args.data], client=client,
                                                  out_dir=out, progress=False))
            best, median = best_of(args.repeat, batch)
            noop = best_of(args.repeat, lambda: client.gather(
                [client.submit(int, k, pure=False) for k in range(200)]))[0] / 200
            client.close()
            cluster.close()
            walls[workers] = best
            busy = float(pandas.to_numeric(tables[-1]["seconds"]).sum())
            print("distributed, %d worker(s): best %.2f s, median %.2f s (cluster start-up "
                  "%.2f s); runs' own time %.2f s; (workers x wall - runs) / tasks %.1f ms; "
                  "an empty task %.2f ms" % (
                      workers, best, median, startup, busy,
                      1000.0 * (workers * best - busy) / n_tasks, 1000.0 * noop))
        print("speed-up 1 -> 2 workers: %.2fx" % (walls[1] / walls[2]))

    return 0


if __name__ == "__main__":
    sys.exit(main())
