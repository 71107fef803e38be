#!/usr/bin/python3
"""Statistics and plots of a trackbench experiment folder (trials.csv + experiment.json).

Writes, into the folder:
  summary.csv / .json / .md  per grid point, entry and metric: n, failed, mean, std, min, p5,
                             p50, p95, max and the 95 % confidence interval of the mean (Student t)
  paired.csv                 per grid point, metric and pair of entries (A, B): the mean of the
                             paired differences A - B over the trials both completed, its 95 %
                             bootstrap interval (BCa, 9999 resamples, seeded), the Wilcoxon
                             signed-rank p-value, and the verdict: "A better" only where the
                             interval lies below zero (every scored metric is lower-is-better)
  sensitivity.csv            per entry, metric and varied numeric key: Spearman's rank correlation
  plots/                     box plots per entry, the empirical CDF of the max error, and each
                             metric against each varied key (PNG and SVG)
and prints the paired verdicts. The numbers are a function of trials.csv and the experiment's
seed only, so shards merged give the same files as one machine.

Usage: scripts/experiment_stats.py DIR [--quiet]
"""
import argparse
import csv
import json
import math
import os
import sys
import warnings

import numpy as np
from scipy import stats

# Metrics that describe a run rather than score it: summarised, never compared.
NOT_SCORED = {"final_x_m", "final_y_m", "final_theta_rad", "sim_time_s", "control_ticks", "physics_steps"}
# The metrics of the printed verdict and of the plots, when present.
HEADLINE = ["max_error_norm_m", "rms_error_m", "axis_max_norm_m", "max_heading_error_rad", "control_effort"]


def number(x):
    """Shortest text that reads back to the same float; empty for NaN."""
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return ""
    return repr(float(x))


def load(folder):
    with open(os.path.join(folder, "experiment.json")) as f:
        meta = json.load(f)
    with open(os.path.join(folder, "trials.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    return meta, rows


def as_float(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return float("nan")


def describe(values):
    v = np.asarray(values, dtype=float)
    n = len(v)
    if n == 0:
        return dict(n=0, mean=None, std=None, min=None, p5=None, p50=None, p95=None, max=None, ci95_low=None, ci95_high=None)
    mean = float(np.mean(v))
    std = float(np.std(v, ddof=1)) if n > 1 else 0.0
    half = float(stats.t.ppf(0.975, n - 1) * std / math.sqrt(n)) if n > 1 else float("nan")
    p5, p50, p95 = (float(x) for x in np.percentile(v, [5, 50, 95]))
    return dict(n=n, mean=mean, std=std, min=float(np.min(v)), p5=p5, p50=p50, p95=p95, max=float(np.max(v)),
                ci95_low=mean - half if n > 1 else None, ci95_high=mean + half if n > 1 else None)


def seed_for(base, *parts):
    """A seed for one bootstrap from the experiment's seed and what it is about (stable across runs)."""
    h = 1469598103934665603
    for ch in ("/".join(str(p) for p in parts)).encode():
        h = ((h ^ ch) * 1099511628211) % (1 << 64)
    return (int(base) ^ h) % (1 << 63)


def paired(a, b, seed):
    d = np.asarray(a, dtype=float) - np.asarray(b, dtype=float)
    n = len(d)
    out = dict(n=n, mean_diff=float(np.mean(d)) if n else None, ci95_low=None, ci95_high=None, wilcoxon_p=None)
    if n < 2:
        return out
    if np.all(d == d[0]):
        out["ci95_low"] = out["ci95_high"] = float(d[0])
    else:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            for method in ("BCa", "percentile"):
                res = stats.bootstrap((d,), np.mean, n_resamples=9999, confidence_level=0.95, method=method,
                                      random_state=np.random.default_rng(seed))
                lo, hi = float(res.confidence_interval.low), float(res.confidence_interval.high)
                if math.isfinite(lo) and math.isfinite(hi):
                    out["ci95_low"], out["ci95_high"] = lo, hi
                    break
    if np.all(d == 0):
        out["wilcoxon_p"] = 1.0
    else:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            out["wilcoxon_p"] = float(stats.wilcoxon(d).pvalue)
    return out


def verdict(name_a, name_b, p):
    lo, hi = p["ci95_low"], p["ci95_high"]
    if lo is None or hi is None:
        return "too few trials"
    if hi < 0:
        return name_a + " better"
    if lo > 0:
        return name_b + " better"
    return "no significant difference"


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("dir", help="experiment folder (trials.csv, experiment.json)")
    parser.add_argument("--quiet", action="store_true", help="no verdict on stdout")
    args = parser.parse_args()
    folder = args.dir
    try:
        meta, rows = load(folder)
    except FileNotFoundError as e:
        print("experiment_stats: %s: missing (%s)" % (folder, e.filename), file=sys.stderr)
        return 2
    entries = meta["entries"]
    grid_keys = list(meta["grid"].keys())
    varied = meta["varied"]
    columns = meta["columns"]
    metrics = columns[columns.index("status") + 1:]
    scored = [m for m in metrics if m not in NOT_SCORED]
    points = sorted({int(r["grid_point"]) for r in rows})

    # Per grid point and entry: the completed rows, by trial.
    by = {}
    failed = {}
    point_values = {}
    for r in rows:
        g, e = int(r["grid_point"]), r["entry"]
        point_values[g] = [r[k] for k in grid_keys]
        if r["status"] == "completed":
            by.setdefault((g, e), {})[int(r["trial"])] = r
        else:
            failed[(g, e)] = failed.get((g, e), 0) + 1

    summary = []
    for g in points:
        for e in entries:
            done = by.get((g, e), {})
            for m in metrics:
                values = [as_float(r[m]) for r in done.values()]
                values = [v for v in values if math.isfinite(v)]
                s = describe(values)
                summary.append(dict(grid_point=g, **{k: v for k, v in zip(grid_keys, point_values[g])}, entry=e,
                                    metric=m, failed=failed.get((g, e), 0), **s))
    stat_keys = ["n", "failed", "mean", "std", "min", "p5", "p50", "p95", "max", "ci95_low", "ci95_high"]
    with open(os.path.join(folder, "summary.csv"), "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["grid_point"] + grid_keys + ["entry", "metric"] + stat_keys)
        for s in summary:
            w.writerow([s["grid_point"]] + [s[k] for k in grid_keys] + [s["entry"], s["metric"]] +
                       [s[k] if k in ("n", "failed") else number(s[k]) for k in stat_keys])
    with open(os.path.join(folder, "summary.json"), "w") as f:
        json.dump(summary, f, indent=1, allow_nan=False, default=str)
        f.write("\n")

    pairs = []
    for g in points:
        for i, a in enumerate(entries):
            for b in entries[i + 1:]:
                ra, rb = by.get((g, a), {}), by.get((g, b), {})
                common = sorted(set(ra) & set(rb))
                for m in scored:
                    xa = [as_float(ra[t][m]) for t in common]
                    xb = [as_float(rb[t][m]) for t in common]
                    keep = [k for k in range(len(common)) if math.isfinite(xa[k]) and math.isfinite(xb[k])]
                    p = paired([xa[k] for k in keep], [xb[k] for k in keep], seed_for(meta["seed"], g, a, b, m))
                    pairs.append(dict(grid_point=g, **{k: v for k, v in zip(grid_keys, point_values[g])}, a=a, b=b,
                                      metric=m, verdict=verdict(a, b, p), **p))
    with open(os.path.join(folder, "paired.csv"), "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["grid_point"] + grid_keys + ["a", "b", "metric", "n", "mean_diff", "ci95_low", "ci95_high",
                                                 "wilcoxon_p", "verdict"])
        for p in pairs:
            w.writerow([p["grid_point"]] + [p[k] for k in grid_keys] + [p["a"], p["b"], p["metric"], p["n"]] +
                       [number(p[k]) for k in ("mean_diff", "ci95_low", "ci95_high", "wilcoxon_p")] + [p["verdict"]])

    # Sensitivity: Spearman's rho of each metric with each varied numeric key, per entry.
    sens = []
    for e in entries:
        erows = [r for g in points for r in by.get((g, e), {}).values()]
        for key in varied:
            x = np.array([as_float(r[key]) for r in erows])
            if len(x) < 3 or not np.all(np.isfinite(x)) or np.all(x == x[0]):
                continue
            for m in scored:
                y = np.array([as_float(r[m]) for r in erows])
                if not np.all(np.isfinite(y)) or np.all(y == y[0]):
                    rho, pv = float("nan"), float("nan")
                else:
                    res = stats.spearmanr(x, y)
                    rho, pv = float(res.correlation), float(res.pvalue)
                sens.append(dict(entry=e, key=key, metric=m, n=len(x), spearman_rho=rho, p=pv))
    with open(os.path.join(folder, "sensitivity.csv"), "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["entry", "key", "metric", "n", "spearman_rho", "p"])
        for s in sens:
            w.writerow([s["entry"], s["key"], s["metric"], s["n"], number(s["spearman_rho"]), number(s["p"])])

    headline = [m for m in HEADLINE if m in scored] or scored[:3]
    md = ["# Experiment: %s" % os.path.basename(meta["scenario"]), "",
          "%d trials x %d grid points x %d entries (%s); seed %d." % (meta["trials"], meta["grid_points"], len(entries),
                                                                    ", ".join(entries), meta["seed"]), ""]
    if varied:
        md += ["Varied: " + ", ".join("`%s`" % k for k in varied) + ".", ""]
    md += ["## Summary", "", "| grid point | entry | metric | n | failed | mean | 95 % CI of the mean | p5 | p50 | p95 | max |",
           "|---|---|---|---|---|---|---|---|---|---|---|"]
    fmt = lambda x: "" if x is None else "%.4g" % x
    for s in summary:
        if s["metric"] not in headline:
            continue
        gp = ", ".join("%s=%s" % (k, s[k]) for k in grid_keys) or str(s["grid_point"])
        md.append("| %s | %s | %s | %d | %d | %s | [%s, %s] | %s | %s | %s | %s |" % (
            gp, s["entry"], s["metric"], s["n"], s["failed"], fmt(s["mean"]), fmt(s["ci95_low"]), fmt(s["ci95_high"]),
            fmt(s["p5"]), fmt(s["p50"]), fmt(s["p95"]), fmt(s["max"])))
    if pairs:
        md += ["", "## Paired comparison (A - B over the trials both completed; lower is better)", "",
               "| grid point | A | B | metric | n | mean A - B | 95 % bootstrap CI | Wilcoxon p | verdict |",
               "|---|---|---|---|---|---|---|---|---|"]
        for p in pairs:
            if p["metric"] not in headline:
                continue
            gp = ", ".join("%s=%s" % (k, p[k]) for k in grid_keys) or str(p["grid_point"])
            md.append("| %s | %s | %s | %s | %d | %s | [%s, %s] | %s | %s |" % (
                gp, p["a"], p["b"], p["metric"], p["n"], fmt(p["mean_diff"]), fmt(p["ci95_low"]), fmt(p["ci95_high"]),
                fmt(p["wilcoxon_p"]), p["verdict"]))
        md += ["", "A verdict names a better entry only where the 95 % interval of the mean paired difference "
                   "excludes zero; otherwise it says no significant difference."]
    with open(os.path.join(folder, "summary.md"), "w") as f:
        f.write("\n".join(md) + "\n")

    plots(folder, entries, points, grid_keys, point_values, by, varied, headline)

    if not args.quiet:
        for p in pairs:
            if p["metric"] not in headline[:2]:
                continue
            gp = (" at " + ", ".join("%s=%s" % (k, p[k]) for k in grid_keys)) if grid_keys else ""
            print("%s vs %s%s, %s: mean difference %s [95%% CI %s, %s], Wilcoxon p = %s over %d paired trials: %s" % (
                p["a"], p["b"], gp, p["metric"], fmt(p["mean_diff"]), fmt(p["ci95_low"]), fmt(p["ci95_high"]),
                fmt(p["wilcoxon_p"]), p["n"], p["verdict"]))
        print("results in %s (summary.md, paired.csv, sensitivity.csv, plots/)" % folder)
    return 0


def plots(folder, entries, points, grid_keys, point_values, by, varied, headline):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    plt.rcParams["svg.hashsalt"] = "trackbench"
    out = os.path.join(folder, "plots")
    os.makedirs(out, exist_ok=True)

    def save(fig, name):
        fig.tight_layout()
        fig.savefig(os.path.join(out, name + ".png"), dpi=120, metadata={"Software": None})
        fig.savefig(os.path.join(out, name + ".svg"), metadata={"Date": None})
        plt.close(fig)

    def label(g, e):
        if len(points) == 1:
            return e
        return e + "\n" + ", ".join("%s=%s" % (k.split(".")[-1], v) for k, v in zip(grid_keys, point_values[g]))

    groups = [(g, e) for g in points for e in entries]
    for m in headline:
        fig, ax = plt.subplots(figsize=(max(4.0, 1.1 * len(groups) + 1.5), 3.6))
        data = [[as_float(r[m]) for r in by.get(k, {}).values()] for k in groups]
        data = [[v for v in d if math.isfinite(v)] for d in data]
        ax.boxplot([d if d else [float("nan")] for d in data], showfliers=True)
        ax.set_xticks(range(1, len(groups) + 1), [label(*k) for k in groups], fontsize=8)
        ax.set_ylabel(m)
        ax.set_title("%s per entry (%s trials)" % (m, "/".join(str(len(d)) for d in data)), fontsize=10)
        ax.grid(True, axis="y", alpha=0.3)
        save(fig, "box_" + m)

    if "max_error_norm_m" in headline:
        fig, ax = plt.subplots(figsize=(5.5, 3.6))
        for k in groups:
            v = np.sort([as_float(r["max_error_norm_m"]) for r in by.get(k, {}).values()])
            if len(v):
                ax.step(v, np.arange(1, len(v) + 1) / len(v), where="post", label=label(*k).replace("\n", " "))
        ax.set_xlabel("max_error_norm_m [m]")
        ax.set_ylabel("fraction of trials")
        ax.set_title("Empirical CDF of the max tracking error", fontsize=10)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
        save(fig, "ecdf_max_error_norm_m")

    for key in varied:
        fig, axes = plt.subplots(1, len(headline[:3]), figsize=(4.2 * len(headline[:3]), 3.4), squeeze=False)
        for ax, m in zip(axes[0], headline[:3]):
            for e in entries:
                rs = [r for g in points for r in by.get((g, e), {}).values()]
                x = [as_float(r[key]) for r in rs]
                y = [as_float(r[m]) for r in rs]
                ax.plot(x, y, ".", alpha=0.6, label=e)
            ax.set_xlabel(key)
            ax.set_ylabel(m)
            ax.grid(True, alpha=0.3)
        axes[0][0].legend(fontsize=8)
        fig.suptitle("Metrics against %s" % key, fontsize=10)
        save(fig, "vs_" + key.replace("/", "_"))


if __name__ == "__main__":
    sys.exit(main())
