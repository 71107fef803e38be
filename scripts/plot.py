#!/usr/bin/python3
"""Plots of trackbench runs and comparisons, for reports and papers.

    plot.py RUN_DIR... [--out DIR]      one or more run folders (trajectory.csv, metrics.json)
    plot.py COMPARISON_DIR [--out DIR]  a `trackbench compare` folder (comparison.json + runs)

Writes, as PNG and SVG: xy (paths over every distinct reference, start and end marked, equal
aspect), position_error (ex, ey, |e| over time), heading_error, wheels (measured and commanded
wheel speeds and motor inputs, runs overlaid in a fixed size, six runs per page: wheels,
wheels_2, ...), metrics (a grid of bar panels sized by the number of metrics and runs, the
paper's values beside ours when comparison.json has them) and sweep (each metric against the
swept value, when the folder has the sweep.csv of `trackbench compare --sweep`). Titles come
from the comparison's description or name. Default output: DIR/plots for one folder, else
plots/ next to the first folder.

In a notebook every plot is a function returning a matplotlib Figure:

    import sys; sys.path.insert(0, "scripts"); import plot
    runs, paper = plot.load_inputs(["runs/table1"], plot.load_matplotlib()[1])
    fig = plot.xy_figure(runs, "table1")       # also position_error_figure, heading_error_figure,
                                               # wheels_figures (a list), metrics_figure, sweep_figure
    figs = plot.all_figures(["runs/table1"])   # [(stem, Figure)] as the command line writes them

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
    # Its figures cover the whole run: the run_* metrics.
    ("run_axis_max_norm_m", "norm of axis maxima, whole run (Table I)", "m"),
    ("run_max_abs_ex_pct", "max |e_x|, whole run", "%"),
    ("run_max_abs_ey_pct", "max |e_y|, whole run", "%"),
]
# Shown as well when present (no paper value).
EXTRA_METRICS = [
    # Over the tracking window (docs/outputs.md): the approach from the start pose left out.
    ("max_error_norm_m", "max of |e|, tracking window", "m"),
    ("rms_error_m", "RMS position error, tracking window", "m"),
    ("max_heading_error_rad", "max heading error, tracking window", "rad"),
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


def _plt():
    return load_matplotlib()


def distinct_references(runs, np):
    """The runs' references, each once: [(x_ref, y_ref, [run names])]. Two runs share one when
    their reference columns agree to a micrometre (the same scenario under other controllers)."""
    refs = []
    for r in runs:
        x, y = r.col["x_ref"], r.col["y_ref"]
        for rx, ry, names in refs:
            if len(rx) == len(x) and np.allclose(rx, x, atol=1e-6, rtol=0) and np.allclose(ry, y, atol=1e-6, rtol=0):
                names.append(r.name)
                break
        else:
            refs.append((x, y, [r.name]))
    return refs


def run_colours(runs):
    return {r.name: f"C{i % 10}" for i, r in enumerate(runs)}


def xy_figure(runs, title=None):
    """Paths over every distinct reference (one black dashed line when all runs share it; else
    each reference dashed in the colour of its first run), start and end marked."""
    plt, np = _plt()
    fig, ax = plt.subplots(figsize=(7.2, 6.0))
    colour = run_colours(runs)
    refs = distinct_references(runs, np)
    for x, y, names in refs:
        if len(refs) == 1:
            ax.plot(x, y, "k--", lw=1.4, label="reference")
        else:
            shown = ", ".join(names) if len(names) <= 3 else f"{names[0]} and {len(names) - 1} more"
            ax.plot(x, y, "--", color=colour[names[0]], lw=1.2, alpha=0.9, label=f"reference of {shown}")
    for r in runs:
        c = colour[r.name]
        ax.plot(r.col["x"], r.col["y"], color=c, lw=1.6, label=r.name)
        ax.plot(r.col["x"][0], r.col["y"][0], "o", color=c, mec="k", ms=7)
        ax.plot(r.col["x"][-1], r.col["y"][-1], "s", color=c, mec="k", ms=7)
    # Marker legend entries, colour-neutral.
    ax.plot([], [], "o", color="w", mec="k", label="start")
    ax.plot([], [], "s", color="w", mec="k", label="end")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(f"{title}: paths in the XY plane" if title else "Paths in the XY plane")
    entries = len(runs) + len(refs) + 2
    if entries > 8:  # many runs: the legend goes beside the axes, the figure keeps its size
        ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize="x-small")
    else:
        ax.legend(loc="best")
    return fig


def _errors(r, np):
    ex = r.col["ex"] if r.has("ex") else r.col["x_ref"] - r.col["x"]
    ey = r.col["ey"] if r.has("ey") else r.col["y_ref"] - r.col["y"]
    en = r.col["e_norm"] if r.has("e_norm") else np.hypot(ex, ey)
    return ex, ey, en


def _legend(ax, n):
    ax.legend(loc="best", fontsize="x-small" if n > 6 else "small", ncol=1 if n <= 6 else 2)


def position_error_figure(runs, title=None):
    plt, np = _plt()
    fig, axes = plt.subplots(3, 1, figsize=(7.5, 7.0), sharex=True)
    colour = run_colours(runs)
    for r in runs:
        for ax, v in zip(axes, _errors(r, np)):
            ax.plot(r.col["t"], v, color=colour[r.name], lw=1.3, label=r.name)
    for ax, lab in zip(axes, ("e_x [m]", "e_y [m]", "|e| [m]")):
        ax.set_ylabel(lab)
    _legend(axes[0], len(runs))
    axes[-1].set_xlabel("time [s]")
    axes[0].set_title((f"{title}: " if title else "") + "position error (reference - actual, world frame)")
    return fig


def heading_error_figure(runs, title=None):
    plt, np = _plt()
    fig, ax = plt.subplots(figsize=(7.5, 3.6))
    colour = run_colours(runs)
    for r in runs:
        e = r.heading_error(np)
        if e is not None:
            ax.plot(r.col["t"], e, color=colour[r.name], lw=1.3, label=r.name)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("heading error [rad]")
    ax.set_title((f"{title}: " if title else "") + "heading error (reference - actual, wrapped)")
    _legend(ax, len(runs))
    return fig


WHEELS_PER_PAGE = 6  # runs overlaid in one wheels figure; more go to wheels_2, wheels_3, ...
WHEELS_SIZE = (11.0, 6.4)  # inches, whatever the number of runs


def wheels_figures(runs, title=None):
    """Wheel speeds (measured solid, commanded dashed) and motor inputs, left and right, the runs
    overlaid in their colours: one figure of a fixed size per WHEELS_PER_PAGE runs."""
    plt, np = _plt()
    colour = run_colours(runs)
    figs = []
    pages = [runs[i:i + WHEELS_PER_PAGE] for i in range(0, len(runs), WHEELS_PER_PAGE)]
    for page_no, page in enumerate(pages):
        fig, axes = plt.subplots(2, 2, figsize=WHEELS_SIZE, sharex=True)
        for col, (side, name) in enumerate((("l", "left"), ("r", "right"))):
            for r in page:
                c, t = colour[r.name], r.col["t"]
                if r.has(f"w{side}"):
                    axes[0][col].plot(t, r.col[f"w{side}"], color=c, lw=1.3, label=f"{r.name}")
                if r.has(f"w{side}_cmd"):
                    axes[0][col].plot(t, r.col[f"w{side}_cmd"], color=c, lw=1.0, ls="--")
                if r.has(f"u{side}"):
                    axes[1][col].plot(t, r.col[f"u{side}"], color=c, lw=1.2, label=r.name)
            axes[0][col].set_title(f"{name} wheel speed (dashed: commanded)")
            axes[0][col].set_ylabel("wheel speed [rad/s]")
            axes[1][col].set_title(f"{name} motor input")
            axes[1][col].set_ylabel("motor input u [rad/s]")  # the paper's normalised U1, U2
            axes[1][col].set_xlabel("time [s]")
        _legend(axes[0][0], len(page))
        head = (f"{title}: " if title else "") + "wheels"
        if len(pages) > 1:
            head += f" (runs {page_no * WHEELS_PER_PAGE + 1}-{page_no * WHEELS_PER_PAGE + len(page)} of {len(runs)})"
        fig.suptitle(head)
        figs.append(fig)
    return figs


def metrics_panels(runs):
    return [m for m in TABLE1 + EXTRA_METRICS if any(m[0] in r.metrics for r in runs)]


def metrics_figure(runs, paper=None, title=None):
    """A bar panel per metric, in a grid: each panel as wide as its runs need, as many columns
    as fit in about 16 inches. Table I's name is given to its metrics only when the paper's
    values are there. None when no run has a metric."""
    plt, np = _plt()
    panels = metrics_panels(runs)
    if not panels:
        return None
    names = [r.name for r in runs]
    have_paper = bool(paper)
    panel_w = max(3.0, 0.55 * len(runs) * (1.6 if have_paper else 1.0) + 1.4)
    # As many columns as fit in about 16 inches, then balanced: 6 panels in 2 x 3, not 5 + 1.
    max_cols = max(1, min(len(panels), int(16.0 // panel_w)))
    nrows = math.ceil(len(panels) / max_cols)
    ncols = math.ceil(len(panels) / nrows)
    long_names = max(len(n) for n in names) > 6 or len(runs) > 4
    fig, axes = plt.subplots(nrows, ncols, figsize=(panel_w * ncols, (3.6 + (0.6 if long_names else 0)) * nrows),
                             squeeze=False)
    x = np.arange(len(runs))
    width = 0.38 if have_paper else 0.6
    colours = [f"C{i % 10}" for i in range(len(runs))]
    for ax, (key, label, unit) in zip(axes.flat, panels):
        if not have_paper:
            label = label.replace(" (Table I)", "")
        ours = [float(r.metrics.get(key, np.nan)) for r in runs]
        theirs = [float((paper or {}).get(n, {}).get(key, np.nan)) for n in names]
        show_paper = have_paper and any(not math.isnan(v) for v in theirs)
        off = width / 2 if show_paper else 0.0
        bars = ax.bar(x - off, ours, width, color=colours, label="trackbench")
        ax.bar_label(bars, fmt="%.3g", fontsize="x-small")
        if show_paper:
            pb = ax.bar(x + off, theirs, width, color="w", edgecolor=colours, hatch="///", label="paper")
            ax.bar_label(pb, fmt="%.3g", fontsize="x-small")
            ax.legend(loc="best")
        ax.set_xticks(x, names, rotation=30 if long_names else 0, ha="right" if long_names else "center",
                      fontsize="small")
        ax.set_ylabel(f"[{unit}]")
        ax.set_title(label, fontsize="medium")
    for ax in list(axes.flat)[len(panels):]:
        ax.set_visible(False)
    head = (f"{title}: " if title else "") + "tracking metrics"
    fig.suptitle(head + (" (hatched: the paper's values)" if have_paper else ""))
    return fig


SWEEP_METRICS = [
    ("axis_max_norm_m", "norm of axis maxima, tracking window", "m"),
    ("max_error_norm_m", "max of |e|, tracking window", "m"),
    ("rms_error_m", "RMS position error", "m"),
]


def read_sweep(dirs):
    path = next((os.path.join(d, "sweep.csv") for d in dirs if os.path.isfile(os.path.join(d, "sweep.csv"))), None)
    if path is None:
        return None
    with open(path, newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        rows = [r for r in reader if r]
    return header, rows


def sweep_figure(dirs, title=None):
    """sweep.csv of `trackbench compare --sweep`: each metric against the swept value, a line
    per run. None when no folder has one."""
    plt, np = _plt()
    sweep = read_sweep(dirs)
    if sweep is None:
        return None
    header, rows = sweep
    key = header[1]
    lines = {}
    for r in rows:
        lines.setdefault(r[0], []).append(r)
    metrics = [m for m in SWEEP_METRICS if m[0] in header]
    fig, axes = plt.subplots(1, len(metrics), figsize=(5.0 * len(metrics), 4.0), squeeze=False)
    for ax, (name, label, unit) in zip(axes[0], metrics):
        col = header.index(name)
        for run, rs in lines.items():
            pts = sorted((float(r[1]), float(r[col]) if r[col] != "" else math.nan) for r in rs)
            ax.plot([p[0] for p in pts], [p[1] for p in pts], marker="o", label=run)
        ax.set_title(label)
        ax.set_xlabel(key)
        ax.set_ylabel(f"{label} [{unit}]")
        ax.grid(True, alpha=0.3)
        ax.legend()
    fig.suptitle((f"{title}: " if title else "") + f"tracking error against {key}")
    return fig


def title_of(dirs, runs):
    """The pictures' title: the comparison's description or name (comparison.json), else the
    one run's scenario name, else nothing."""
    for d in dirs:
        cjson = os.path.join(d, "comparison.json")
        if os.path.isfile(cjson):
            comp = read_json(cjson)
            t = comp.get("description") or comp.get("name")
            if t:
                return t
    if len(runs) == 1:
        return runs[0].metrics.get("scenario") or runs[0].name
    return None


def all_figures(dirs):
    """(stem, figure) for every plot of the folders, for a notebook or the report page."""
    _, np = _plt()
    runs, paper = load_inputs(dirs, np)
    title = title_of(dirs, runs)
    figs = [("xy", xy_figure(runs, title)), ("position_error", position_error_figure(runs, title)),
            ("heading_error", heading_error_figure(runs, title))]
    for i, f in enumerate(wheels_figures(runs, title)):
        figs.append(("wheels" if i == 0 else f"wheels_{i + 1}", f))
    sweep = sweep_figure(dirs, title)
    if sweep is not None:
        figs.append(("sweep", sweep))
    metrics = metrics_figure(runs, paper, title)
    if metrics is not None:
        figs.append(("metrics", metrics))
    return figs


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("dirs", nargs="+", metavar="DIR", help="run folders, or one comparison folder")
    p.add_argument("--out", help="output folder (created if needed)")
    args = p.parse_args(argv)
    plt, np = load_matplotlib()
    out = args.out or (os.path.join(args.dirs[0], "plots") if len(args.dirs) == 1
                       else os.path.join(os.path.dirname(os.path.normpath(args.dirs[0])) or ".", "plots"))
    figs = all_figures(args.dirs)
    os.makedirs(out, exist_ok=True)
    written = []
    for stem, fig in figs:
        save(fig, out, stem, written)
        plt.close(fig)
    if not any(stem == "metrics" for stem, _ in figs):
        print("plot.py: no metrics.json values, no metrics chart", file=sys.stderr)
    for w in written:
        print(w)
    return 0


if __name__ == "__main__":
    sys.exit(main())
