#!/usr/bin/python3
"""Plots of trackbench runs and comparisons, for reports and papers.

    plot.py RUN_DIR... [--out DIR]      one or more run folders (trajectory.csv, metrics.json)
    plot.py COMPARISON_DIR [--out DIR]  a `trackbench compare` folder (comparison.json + runs)

Writes, as PNG and SVG: xy (paths over the reference, start and end marked, equal aspect),
position_error (ex, ey, |e| over time), heading_error, wheels (measured and commanded wheel
speeds and motor inputs per run) and metrics (the Table I metrics, the paper's values beside
ours when comparison.json has them), and sweep (each metric against the swept value, when the
folder has the sweep.csv of `trackbench compare --sweep`). Default output: DIR/plots for one folder, else plots/
next to the first folder.

Needs matplotlib and numpy for /usr/bin/python3: apt-get install python3-matplotlib
"""
import argparse
import csv
import json
import math
import os
import sys

INSTALL_HINT = "apt-get install python3-matplotlib python3-numpy"
FORMATS = ("png", "svg")

# Table I of the paper: the metrics with the paper's values, in the order of its columns.
TABLE1 = [
    # Table I's "max norm of error vector" reads as hypot(max |e_x|, max |e_y|) (docs/outputs.md).
    ("axis_max_norm_m", "norm of axis maxima (Table I)", "m"),
    ("max_abs_ex_pct", "max |e_x|", "%"),
    ("max_abs_ey_pct", "max |e_y|", "%"),
]
# Shown as well when present (no paper value).
EXTRA_METRICS = [
    ("max_error_norm_m", "max over time of |e|", "m"),
    ("rms_error_m", "RMS position error", "m"),
    ("max_heading_error_rad", "max heading error", "rad"),
]
REQUIRED_COLUMNS = ["t", "x", "y", "x_ref", "y_ref"]


def load_matplotlib():
    try:
        import matplotlib
        matplotlib.use("Agg")  # no display here
        import matplotlib.pyplot as plt
        import numpy as np
    except ImportError as e:
        sys.exit(f"plot.py: {e.name or 'matplotlib'} is not available for {sys.executable}: {INSTALL_HINT} "
                 "(and run the script with /usr/bin/python3)")
    # Reproducible SVG files: no date, fixed ids.
    matplotlib.rcParams["svg.hashsalt"] = "trackbench"
    matplotlib.rcParams.update({"figure.dpi": 110, "savefig.dpi": 150, "axes.grid": True,
                                "grid.alpha": 0.35, "legend.fontsize": "small"})
    return plt, np


def refuse(message):
    """Bad input (a missing folder, a file that is not a run's): one line and exit code 2, as
    trackbench itself says it; 1 is left for a bug."""
    print(message, file=sys.stderr)
    sys.exit(2)


def read_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except json.JSONDecodeError as e:
        refuse(f"plot.py: {path}:{e.lineno}: not valid JSON: {e.msg}")


class Run:
    def __init__(self, name, path, np, metrics=None):
        self.name, self.path = name, path
        csv_path = os.path.join(path, "trajectory.csv")
        if not os.path.isfile(csv_path):
            refuse(f"plot.py: {csv_path}: no such file (is {path} a run folder?)")
        with open(csv_path, newline="") as f:
            reader = csv.reader(f)
            header = [h.strip() for h in next(reader)]
            rows = [r for r in reader if r]
        missing = [c for c in REQUIRED_COLUMNS if c not in header]
        if missing:
            refuse(f"plot.py: {csv_path}: missing column(s) {', '.join(missing)}")
        try:
            # An empty cell is a value the run did not have (a real robot without odometry).
            data = np.array([[float(v) if v != "" else math.nan for v in r] for r in rows],
                            dtype=float).reshape(-1, len(header))
        except ValueError as e:
            refuse(f"plot.py: {csv_path}: {e}")
        if len(data) == 0:
            refuse(f"plot.py: {csv_path}: no rows")
        self.col = {h: data[:, i] for i, h in enumerate(header)}
        self.metrics = metrics
        if self.metrics is None:
            mpath = os.path.join(path, "metrics.json")
            self.metrics = read_json(mpath) if os.path.isfile(mpath) else {}

    def has(self, *names):
        return all(n in self.col for n in names)

    def heading_error(self, np):
        if self.has("e_heading"):
            return self.col["e_heading"]
        if self.has("theta", "theta_ref"):
            d = self.col["theta_ref"] - self.col["theta"]
            return (d + math.pi) % (2 * math.pi) - math.pi  # wrapped to [-pi, pi)
        return None


def load_inputs(dirs, np):
    """Runs and the paper's reference values (or None) from the command-line folders."""
    runs, paper = [], None
    for d in dirs:
        cjson = os.path.join(d, "comparison.json")
        if os.path.isfile(cjson):
            comp = read_json(cjson)
            paper = comp.get("paper_reference") or paper
            for r in comp.get("runs", []):
                runs.append(Run(r["name"], os.path.join(d, r.get("dir", r["name"])), np, r.get("metrics")))
        elif os.path.isdir(d):
            runs.append(Run(os.path.basename(os.path.normpath(d)), d, np))
        else:
            refuse(f"plot.py: {d}: no such folder")
    if not runs:
        refuse("plot.py: no runs found")
    return runs, paper


def save(fig, out_dir, stem, written):
    fig.tight_layout()
    for ext in FORMATS:
        path = os.path.join(out_dir, f"{stem}.{ext}")
        fig.savefig(path, metadata={"Date": None} if ext == "svg" else None)
        written.append(path)


def plot_xy(plt, runs, out_dir, written):
    fig, ax = plt.subplots(figsize=(6.4, 6.0))
    ref = runs[0]
    ax.plot(ref.col["x_ref"], ref.col["y_ref"], "k--", lw=1.4, label="reference")
    for i, r in enumerate(runs):
        c = f"C{i}"
        ax.plot(r.col["x"], r.col["y"], color=c, lw=1.6, label=r.name)
        ax.plot(r.col["x"][0], r.col["y"][0], "o", color=c, mec="k", ms=7)
        ax.plot(r.col["x"][-1], r.col["y"][-1], "s", color=c, mec="k", ms=7)
    # Marker legend entries, colour-neutral.
    ax.plot([], [], "o", color="w", mec="k", label="start")
    ax.plot([], [], "s", color="w", mec="k", label="end")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title("Paths in the XY plane")
    ax.legend(loc="best")
    save(fig, out_dir, "xy", written)
    plt.close(fig)


def plot_position_error(plt, np, runs, out_dir, written):
    fig, axes = plt.subplots(3, 1, figsize=(7.5, 7.0), sharex=True)
    for i, r in enumerate(runs):
        t = r.col["t"]
        ex = r.col["ex"] if r.has("ex") else r.col["x_ref"] - r.col["x"]
        ey = r.col["ey"] if r.has("ey") else r.col["y_ref"] - r.col["y"]
        en = r.col["e_norm"] if r.has("e_norm") else np.hypot(ex, ey)
        for ax, v in zip(axes, (ex, ey, en)):
            ax.plot(t, v, color=f"C{i}", lw=1.3, label=r.name)
    for ax, lab in zip(axes, ("e_x [m]", "e_y [m]", "|e| [m]")):
        ax.set_ylabel(lab)
        ax.legend(loc="best")
    axes[-1].set_xlabel("time [s]")
    axes[0].set_title("Position error (reference - actual, world frame)")
    save(fig, out_dir, "position_error", written)
    plt.close(fig)


def plot_heading_error(plt, np, runs, out_dir, written):
    fig, ax = plt.subplots(figsize=(7.5, 3.6))
    for i, r in enumerate(runs):
        e = r.heading_error(np)
        if e is not None:
            ax.plot(r.col["t"], e, color=f"C{i}", lw=1.3, label=r.name)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("heading error [rad]")
    ax.set_title("Heading error (reference - actual, wrapped)")
    ax.legend(loc="best")
    save(fig, out_dir, "heading_error", written)
    plt.close(fig)


def plot_wheels(plt, runs, out_dir, written):
    fig, axes = plt.subplots(len(runs), 2, figsize=(11, 3.2 * len(runs)), squeeze=False, sharex=True)
    for row, r in zip(axes, runs):
        t = r.col["t"]
        ax = row[0]
        for side, c in (("l", "C0"), ("r", "C3")):
            name = "left" if side == "l" else "right"
            if r.has(f"w{side}"):
                ax.plot(t, r.col[f"w{side}"], color=c, lw=1.3, label=f"{name} measured")
            if r.has(f"w{side}_cmd"):
                ax.plot(t, r.col[f"w{side}_cmd"], color=c, lw=1.0, ls="--", label=f"{name} commanded")
        ax.set_ylabel("wheel speed [rad/s]")
        ax.set_title(f"{r.name}: wheel speeds")
        ax.legend(loc="best", ncol=2)
        ax = row[1]
        for side, c in (("l", "C0"), ("r", "C3")):
            if r.has(f"u{side}"):
                ax.plot(t, r.col[f"u{side}"], color=c, lw=1.2, label="left" if side == "l" else "right")
        ax.set_ylabel("motor input u [rad/s]")  # the paper's normalised U1, U2
        ax.set_title(f"{r.name}: motor inputs")
        ax.legend(loc="best")
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    save(fig, out_dir, "wheels", written)
    plt.close(fig)


def plot_metrics(plt, np, runs, paper, out_dir, written):
    panels = [m for m in TABLE1 + EXTRA_METRICS if any(m[0] in r.metrics for r in runs)]
    if not panels:
        return False
    fig, axes = plt.subplots(1, len(panels), figsize=(3.1 * len(panels) + 0.6, 3.8), squeeze=False)
    names = [r.name for r in runs]
    x = np.arange(len(runs))
    have_paper = bool(paper)
    width = 0.38 if have_paper else 0.6
    for ax, (key, label, unit) in zip(axes[0], panels):
        ours = [float(r.metrics.get(key, np.nan)) for r in runs]
        theirs = [float((paper or {}).get(n, {}).get(key, np.nan)) for n in names]
        show_paper = have_paper and any(not math.isnan(v) for v in theirs)
        off = width / 2 if show_paper else 0.0
        bars = ax.bar(x - off, ours, width, color=[f"C{i}" for i in range(len(runs))], label="trackbench")
        ax.bar_label(bars, fmt="%.3g", fontsize="x-small")
        if show_paper:
            pb = ax.bar(x + off, theirs, width, color="w", edgecolor=[f"C{i}" for i in range(len(runs))],
                        hatch="///", label="paper")
            ax.bar_label(pb, fmt="%.3g", fontsize="x-small")
            ax.legend(loc="best")
        ax.set_xticks(x, names)
        ax.set_ylabel(f"{label} [{unit}]")
        ax.set_title(label)
    fig.suptitle("Tracking metrics, Table I first" + (" (hatched: the paper's values)" if have_paper else ""))
    save(fig, out_dir, "metrics", written)
    plt.close(fig)
    return True


SWEEP_METRICS = [
    ("axis_max_norm_m", "norm of axis maxima (Table I)", "m"),
    ("max_error_norm_m", "max over time of |e|", "m"),
    ("rms_error_m", "RMS position error", "m"),
]


def plot_sweep(plt, dirs, out_dir, written):
    """sweep.csv of `trackbench compare --sweep`: each metric against the swept value, a line
    per run. Returns False when no folder has one."""
    path = next((os.path.join(d, "sweep.csv") for d in dirs if os.path.isfile(os.path.join(d, "sweep.csv"))), None)
    if path is None:
        return False
    with open(path, newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        rows = [r for r in reader if r]
    key = header[1]
    lines = {}
    for r in rows:
        lines.setdefault(r[0], []).append(r)
    metrics = [m for m in SWEEP_METRICS if m[0] in header]
    fig, axes = plt.subplots(1, len(metrics), figsize=(5.0 * len(metrics), 4.0), squeeze=False)
    for ax, (name, label, unit) in zip(axes[0], metrics):
        col = header.index(name)
        for run, rs in lines.items():
            pts = sorted((float(r[1]), float(r[col])) for r in rs)
            ax.plot([p[0] for p in pts], [p[1] for p in pts], marker="o", label=run)
        ax.set_title(label)
        ax.set_xlabel(key)
        ax.set_ylabel(f"{label} [{unit}]")
        ax.grid(True, alpha=0.3)
        ax.legend()
    fig.suptitle(f"Tracking error against {key}")
    save(fig, out_dir, "sweep", written)
    plt.close(fig)
    return True


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("dirs", nargs="+", metavar="DIR", help="run folders, or one comparison folder")
    p.add_argument("--out", help="output folder (created if needed)")
    args = p.parse_args(argv)
    plt, np = load_matplotlib()
    runs, paper = load_inputs(args.dirs, np)
    out = args.out or (os.path.join(args.dirs[0], "plots") if len(args.dirs) == 1
                       else os.path.join(os.path.dirname(os.path.normpath(args.dirs[0])) or ".", "plots"))
    os.makedirs(out, exist_ok=True)
    written = []
    plot_xy(plt, runs, out, written)
    plot_position_error(plt, np, runs, out, written)
    plot_heading_error(plt, np, runs, out, written)
    plot_wheels(plt, runs, out, written)
    plot_sweep(plt, args.dirs, out, written)
    if not plot_metrics(plt, np, runs, paper, out, written):
        print("plot.py: no metrics.json values, no metrics chart", file=sys.stderr)
    for w in written:
        print(w)
    return 0


if __name__ == "__main__":
    sys.exit(main())
