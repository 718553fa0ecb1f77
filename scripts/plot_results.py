#!/usr/bin/python3
"""Figures of a `fusegraph compare` run (the seed's result slides), drawn with matplotlib (Agg).

    python3 scripts/plot_results.py OUT/results.csv [--out DIR] [--start S] [--span S]
                                    [--pipelines a,b] [--recordings x,y] [--dpi N]

Reads results.csv (one row per pipeline x recording with the estimate and truth file paths) and
writes PNGs into DIR (default: figures/ beside results.csv):
  <recording>__euler.png     roll, pitch, yaw of every pipeline against the truth (C1)
  <recording>__<pipeline>.png one panel per available signal of that run:
      Euler errors; innovation covariance trace(S) (columns S.*) and NIS (C2);
      gyro compensation: drift estimate (drift.* = Euler-rate drift x_d, or gyro_bias.*) against
      the true bias of the simulator's truth file (E_12 b for the Euler-rate drift) (C3);
      QRI against the true quasi-static label (C4).
Panels whose columns are missing are left out. --start/--span cut a time window (s) so the gait
cycles stay visible. Estimate files are csv_sink outputs (t, <port>.<component>); truth files are
simulator <stem>_truth.csv or BROAD .csv.gz (qw..qz; no Euler columns, so they are derived).
"""
import argparse
import csv
import gzip
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

DEG = 180.0 / math.pi


def read_table(path):
    """Columns of a CSV (plain or .gz) as float arrays; empty cells are NaN."""
    opener = gzip.open if path.endswith(".gz") else open
    with opener(path, "rt", newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        rows = [[float(c) if c != "" else math.nan for c in row] for row in reader if row]
    data = np.array(rows, dtype=float).reshape(len(rows), len(header))
    return {name: data[:, i] for i, name in enumerate(header)}


def euler_from_quaternion(w, x, y, z):
    """ZYX Euler angles (rad) of sensor->world quaternions."""
    roll = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2 * (w * y - z * x), -1.0, 1.0))
    yaw = np.arctan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return roll, pitch, yaw


def truth_euler(truth):
    if "roll" in truth:
        return truth["roll"], truth["pitch"], truth["yaw"]
    return euler_from_quaternion(truth["qw"], truth["qx"], truth["qy"], truth["qz"])


def estimate_euler(est):
    for prefix in ("euler", "hybrid.euler", "kf.euler"):
        if prefix + ".roll" in est:
            return est[prefix + ".roll"], est[prefix + ".pitch"], est[prefix + ".yaw"]
    groups = [c[: -len(".w")] for c in est if c.endswith(".w")]
    if groups:
        g = groups[0]
        return euler_from_quaternion(est[g + ".w"], est[g + ".x"], est[g + ".y"], est[g + ".z"])
    return None


def match(t_est, t_truth):
    """Index into truth of each estimate time (-1 when there is no truth row at that time)."""
    i = np.clip(np.searchsorted(t_truth, t_est), 0, len(t_truth) - 1)
    j = np.clip(i - 1, 0, len(t_truth) - 1)
    best = np.where(np.abs(t_truth[j] - t_est) < np.abs(t_truth[i] - t_est), j, i)
    return np.where(np.abs(t_truth[best] - t_est) <= 1e-6, best, -1)


def wrap(a):
    return (a + math.pi) % (2 * math.pi) - math.pi


def columns(est, prefix):
    names = sorted(c for c in est if c.startswith(prefix + "."))
    return names


def window(t, args):
    """The samples of [t0 + start, t0 + start + span]; from t0 when the run is shorter."""
    t0 = t[0] + args.start
    if t0 > t[-1]:
        t0 = t[0]
    sel = t >= t0
    if args.span > 0:
        sel &= t <= t0 + args.span
    return sel


def plot_euler(recording, runs, args, out_dir):
    truth = read_table(runs[0]["truth"])
    t_truth = truth["t"]
    sel_t = window(t_truth, args)
    fig, axes = plt.subplots(3, 1, figsize=(9, 6.5), sharex=True)
    for k, (ax, label) in enumerate(zip(axes, ("roll", "pitch", "yaw"))):
        ax.plot(t_truth[sel_t], DEG * truth_euler(truth)[k][sel_t], "k-", lw=1.6, label="truth")
        for run in runs:
            est = read_table(run["estimate"])
            angles = estimate_euler(est)
            if angles is None:
                continue
            sel = window(est["t"], args)
            ax.plot(est["t"][sel], DEG * angles[k][sel], lw=0.9, label=run["pipeline"])
        ax.set_ylabel(label + " (deg)")
        ax.grid(alpha=0.3)
    axes[0].legend(loc="upper right", fontsize=8, ncol=len(runs) + 1)
    axes[-1].set_xlabel("t (s)")
    fig.suptitle(recording + ": Euler angles against truth")
    fig.tight_layout()
    path = os.path.join(out_dir, recording + "__euler.png")
    fig.savefig(path, dpi=args.dpi)
    plt.close(fig)
    return path


def true_euler_rate_drift(truth, idx):
    """E_12(theta) b: the Euler-rate (roll, pitch) drift a gyro bias b causes (ALGORITHM §1.2)."""
    r, p = truth["roll"][idx], truth["pitch"][idx]
    bx, by, bz = truth["bias_x"][idx], truth["bias_y"][idx], truth["bias_z"][idx]
    roll_rate = bx + np.sin(r) * np.tan(p) * by + np.cos(r) * np.tan(p) * bz
    pitch_rate = np.cos(r) * by - np.sin(r) * bz
    return roll_rate, pitch_rate


def plot_run(run, args, out_dir):
    est = read_table(run["estimate"])
    truth = read_table(run["truth"])
    idx = match(est["t"], truth["t"])
    ok = idx >= 0
    sel = window(est["t"], args) & ok
    t = est["t"][sel]
    ti = idx[sel]
    panels = []
    angles = estimate_euler(est)
    if angles is not None:
        panels.append("errors")
    s_cols = [c for c in columns(est, "S") if c.split(".")[-1] in ("0", "3", "00", "11")]
    nis_col = next((c for c in est if c == "nis" or c.endswith(".nis")), None)
    if s_cols or nis_col:
        panels.append("innovation")
    drift = columns(est, "drift")
    bias = columns(est, "gyro_bias")
    if (drift and "bias_x" in truth and "roll" in truth) or (bias and "bias_x" in truth):
        panels.append("drift")
    qri_col = next((c for c in est if c == "qri" or c.endswith(".qri")), None)
    if qri_col:
        panels.append("qri")
    fig, axes = plt.subplots(len(panels), 1, figsize=(9, 2.2 * len(panels) + 0.6), sharex=True,
                             squeeze=False)
    axes = axes[:, 0]
    for ax, panel in zip(axes, panels):
        if panel == "errors":
            true = truth_euler(truth)
            for k, label in enumerate(("roll", "pitch")):
                ax.plot(t, DEG * wrap(angles[k][sel] - true[k][ti]), lw=0.8, label=label + " error")
            ax.set_ylabel("error (deg)")
            ax.legend(loc="upper right", fontsize=8)
        elif panel == "innovation":
            if s_cols:
                trace = sum(est[c][sel] for c in s_cols)
                ax.semilogy(t, trace, lw=0.8, color="C0", label="trace S")
                p_cols = [c for c in columns(est, "P_theta") if c.split(".")[-1] in ("00", "11")]
                if p_cols:
                    p_trace = sum(est[c][sel] for c in p_cols)
                    ax.semilogy(t, p_trace, lw=0.8, color="C2", label="trace P_θ")
                    trace = np.concatenate([trace, p_trace])
                # Scale to the run after its first second (the initial P would squash it).
                settled = np.concatenate([t, t])[: len(trace)] > t[0] + 1.0
                finite = trace[settled & np.isfinite(trace) & (trace > 0)]
                if finite.size:
                    ax.set_ylim(np.percentile(finite, 0.5) / 1.5, np.percentile(finite, 99.5) * 1.5)
                ax.set_ylabel("rad²")
                ax.legend(loc="upper left", fontsize=8)
            if nis_col:
                ax2 = ax.twinx() if s_cols else ax
                gate = est.get("gamma_theta")
                nis = est[nis_col][sel].copy()
                if gate is not None:
                    nis[gate[sel] < 0.5] = np.nan
                ax2.plot(t, nis, ".", ms=1.5, color="C3", label="NIS (updates)")
                ax2.axhline(2.0, color="C3", ls="--", lw=0.8)
                ax2.set_ylabel("NIS")
                ax2.set_yscale("log")
                ax2.legend(loc="upper right", fontsize=8)
        elif panel == "drift":
            if drift and "roll" in truth:
                true_rates = true_euler_rate_drift(truth, ti)
                for k, c in enumerate(drift[:2]):
                    ax.plot(t, est[c][sel], lw=0.9, color="C%d" % k, label="x̂_d[%d]" % k)
                    ax.plot(t, true_rates[k], "--", lw=0.9, color="C%d" % k,
                            label="true E₁₂b[%d]" % k)
            else:
                for k, c in enumerate(bias[:3]):
                    axis = "xyz"[k]
                    ax.plot(t, est[c][sel], lw=0.9, color="C%d" % k, label="estimate " + axis)
                    ax.plot(t, truth["bias_" + axis][ti], "--", lw=0.9, color="C%d" % k,
                            label="true bias " + axis)
            ax.set_ylabel("rad/s")
            ax.legend(loc="upper right", fontsize=7, ncol=2)
        elif panel == "qri":
            ax.step(t, est[qri_col][sel], where="post", lw=0.8, label="QRI")
            if "quasi_static" in truth:
                ax.step(t, truth["quasi_static"][ti] * 0.9 + 0.05, where="post", lw=0.8,
                        color="k", alpha=0.6, label="true quasi-static (offset)")
            ax.set_ylabel("QRI")
            ax.set_ylim(-0.1, 1.1)
            ax.legend(loc="upper right", fontsize=8)
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("t (s)")
    fig.suptitle("%s on %s" % (run["pipeline"], run["recording"]))
    fig.tight_layout()
    path = os.path.join(out_dir, "%s__%s.png" % (run["recording"], run["pipeline"]))
    fig.savefig(path, dpi=args.dpi)
    plt.close(fig)
    return path


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("results", help="results.csv of fusegraph compare")
    parser.add_argument("--out", help="folder for the PNGs (default: figures/ beside results)")
    parser.add_argument("--start", type=float, default=0.0, help="window start after t0 (s)")
    parser.add_argument("--span", type=float, default=0.0, help="window length (s); 0 = all")
    parser.add_argument("--pipelines", default="", help="comma-separated subset")
    parser.add_argument("--recordings", default="", help="comma-separated subset")
    parser.add_argument("--no-detail", action="store_true", help="only the Euler comparison")
    parser.add_argument("--dpi", type=int, default=80)
    args = parser.parse_args()
    out_dir = args.out or os.path.join(os.path.dirname(args.results) or ".", "figures")
    os.makedirs(out_dir, exist_ok=True)
    with open(args.results, newline="") as f:
        rows = [r for r in csv.DictReader(f) if r["status"] == "ok"]
    if args.pipelines:
        rows = [r for r in rows if r["pipeline"] in args.pipelines.split(",")]
    if args.recordings:
        rows = [r for r in rows if r["recording"] in args.recordings.split(",")]
    if not rows:
        sys.exit("plot_results: no successful runs selected in " + args.results)
    by_recording = {}
    for r in rows:
        by_recording.setdefault(r["recording"], []).append(r)
    for recording, runs in by_recording.items():
        print(plot_euler(recording, runs, args, out_dir))
        if not args.no_detail:
            for run in runs:
                print(plot_run(run, args, out_dir))


if __name__ == "__main__":
    main()
