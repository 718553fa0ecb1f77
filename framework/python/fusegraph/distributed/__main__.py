"""python3 -m fusegraph.distributed compare|calibrate ... [--scheduler ADDRESS]

The command lines of `fusegraph compare` and `fusegraph calibrate`, run as Dask tasks: the same
tables printed, the same files written, the same exit codes (0; 1 when a run or a log failed;
2 for a usage error). Without --scheduler a LocalCluster is started on this machine's cores.
"""
import argparse
import os
import sys
import time

import fusegraph
from fusegraph import distributed


def _client(address):
    if not address:
        return None
    from distributed import Client

    return Client(address)


def _compare(args):
    start = time.monotonic()
    client = _client(args.scheduler)
    try:
        table = distributed.compare(args.configs, args.data, client=client, overrides=args.set,
                                    out_dir=args.out, nis_dof=args.nis_dof, yaw=args.yaw,
                                    send_data=args.send_data)
        workers = len(client.scheduler_info()["workers"]) if client else os.cpu_count()
    finally:
        if client is not None:
            client.close()
    failed = table[table["status"] != "ok"]
    print(table.attrs["ranking"], end="")
    for _, row in failed.iterrows():
        print("FAILED: %s on %s: %s" % (row["pipeline"], row["recording"], row["error"]),
              file=sys.stderr)
    print("%d runs (%d failed) on %d workers: wall %.2f s" % (
        len(table), len(failed), workers, time.monotonic() - start))
    print("tables: %s/results.{md,csv,json}" % args.out)
    return 1 if len(failed) else 0


def _calibrate(args):
    client = _client(args.scheduler)
    try:
        table = distributed.calibrate(args.jobs, client=client)
    finally:
        if client is not None:
            client.close()
    for job in args.jobs:
        print(table.attrs["summary"][job], end="")
    for _, row in table[table["status"] != "ok"].iterrows():
        print("fusegraph calibrate: %s: %s" % (row["log"], row["error"]), file=sys.stderr)
    return 1 if (table["status"] != "ok").any() else 0


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python3 -m fusegraph.distributed", description=(
        "fusegraph compare and calibrate as Dask tasks (fusegraph/distributed/__init__.py)"))
    parser.add_argument("--scheduler", metavar="ADDRESS",
                        help="a running dask-scheduler, e.g. tcp://host:8786 (default: a "
                             "LocalCluster on this machine's cores)")
    commands = parser.add_subparsers(dest="command", required=True)
    compare = commands.add_parser("compare", help="N pipelines on M recordings, one table")
    compare.add_argument("configs", nargs="+", help="pipeline YAML files")
    compare.add_argument("--data", "--dataset", nargs="+", required=True,
                         help="recordings (.csv, .csv.gz) or folders of them")
    compare.add_argument("--out", "-o", default="compare_out",
                         help="folder for the estimates and results.{md,csv,json}")
    compare.add_argument("--set", action="append", default=[],
                         metavar="[PIPELINE:]node.param=value", help="a parameter override")
    compare.add_argument("--nis-dof", type=int, help="measurement dimension of the NIS")
    compare.add_argument("--yaw", action="store_true", help="heading metrics for 6D pipelines")
    compare.add_argument("--send-data", action="store_true",
                         help="send the recordings to the workers as bytes (no shared path)")
    compare.add_argument("--scheduler", metavar="ADDRESS", default=argparse.SUPPRESS)
    calibrate = commands.add_parser("calibrate", help="every log of calibration jobs")
    calibrate.add_argument("jobs", nargs="+", help="calibration job YAML files")
    calibrate.add_argument("--scheduler", metavar="ADDRESS", default=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    try:
        return _compare(args) if args.command == "compare" else _calibrate(args)
    except fusegraph.ConfigError as error:
        print("fusegraph.distributed %s: %s" % (args.command, error), file=sys.stderr)
        return 1
    except ValueError as error:  # a usage error, as the CLI's exit code 2
        print("fusegraph.distributed %s: %s" % (args.command, error), file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
