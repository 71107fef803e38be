#!/usr/bin/python3
"""Statistics and plots of a trackbench experiment folder (trials.csv + experiment.json).

Writes, into the folder:
  summary.csv / .json / .md  per grid point, entry and metric: n, failed, mean, std, min, p5,
                             p50, p95, max and the 95 % confidence interval of the mean (Student t)
  paired.csv                 per grid point, metric and pair of entries (A, B): the mean of the
                             paired differences A - B over the trials both completed, its 95 %
                             bootstrap interval (BCa, 9999 resamples, seeded), the Wilcoxon
                             signed-rank p-value, the effect size (mean difference over the pooled
                             spread), the ratio of the means, the smallest difference that matters
                             (delta) and the verdict: A better or B better by more than delta,
                             equivalent within delta (two one-sided tests), or inconclusive (with
                             about how many trials would resolve it); censored metrics (a settling
                             time that never came) and yes/no outcomes are compared by ranks and
                             by the proportions (docs/experiments.md, "Verdicts")
  sensitivity.csv            per entry, metric and varied numeric key: Spearman's rank correlation,
                             its p-value, and the p-value after Holm's correction over the whole
                             table (`survives_holm`: yes where it is below 0.05)
  plots/                     box plots per entry, the empirical CDF of the max error, and each
                             metric against each varied key (PNG and SVG)
and prints the paired verdicts. The numbers are a function of trials.csv and the experiment's
seed only, so shards merged give the same files as one machine.

Usage: scripts/experiment_stats.py DIR [--quiet] [--min-effect METRIC=VALUE ...]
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

ALPHA = 0.05  # every test and interval of the verdicts: two-sided 5 %, TOST at 5 % each side
POWER_Z = 0.8416212335729143  # the 80 % power of the trials-to-resolve estimate: z of 0.8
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


def bootstrap_ci(d, seed):
    """95 % bootstrap interval of the mean of d (BCa, else percentile where BCa degenerates)."""
    if np.all(d == d[0]):
        return float(d[0]), float(d[0])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for method in ("BCa", "percentile"):
            res = stats.bootstrap((d,), np.mean, n_resamples=9999, confidence_level=0.95, method=method,
                                  random_state=np.random.default_rng(seed))
            lo, hi = float(res.confidence_interval.low), float(res.confidence_interval.high)
            if math.isfinite(lo) and math.isfinite(hi):
                return lo, hi
    return None, None


def wilcoxon_p(d):
    """Two-sided Wilcoxon signed-rank p of d (zeros dropped; exact for small n): 1 when all are 0."""
    if np.all(d == 0):
        return 1.0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return float(stats.wilcoxon(d).pvalue)


def mcnemar_p(b, c):
    """Exact two-sided McNemar p: b pairs where only A had the event, c where only B had."""
    if b + c == 0:
        return 1.0
    return float(stats.binomtest(b, b + c, 0.5).pvalue)


def fmt_delta(delta, unit):
    return "%.4g%s" % (delta, (" " + unit) if unit and unit != "%" else unit)


def trials_to_resolve(mean, sd, delta):
    """About how many paired trials would decide (80 % power, the mean and spread as measured):
    beyond delta when |mean| > delta (two-sided 5 %), within it (TOST, 5 % each side) when less."""
    gap = abs(abs(mean) - delta)
    if sd == 0 or gap == 0:
        return None
    z = stats.norm.ppf(1 - ALPHA / 2) if abs(mean) > delta else stats.norm.ppf(1 - ALPHA)
    # The exact Wilcoxon test cannot reach p < 0.05 with fewer than 6 pairs.
    return max(6, int(math.ceil(((z + POWER_Z) * sd / gap) ** 2)))


def compare_sizes(name_a, name_b, xa, xb, delta, unit, seed):
    """A lower-is-better metric over paired trials: difference, interval, tests, effect size, verdict."""
    xa, xb = np.asarray(xa, dtype=float), np.asarray(xb, dtype=float)
    d = xa - xb
    n = len(d)
    out = dict(n=n, mean_diff=float(np.mean(d)) if n else None, ci95_low=None, ci95_high=None, wilcoxon_p=None,
               tost_p=None, effect_size=None, ratio_of_means=None, min_effect=delta, trials_to_resolve=None)
    if n < 2:
        out["verdict"], out["words"] = "too few trials", "%d paired trial%s" % (n, "" if n == 1 else "s")
        return out
    m = float(np.mean(d))
    sd = float(np.std(d, ddof=1))
    out["ci95_low"], out["ci95_high"] = bootstrap_ci(d, seed)
    out["wilcoxon_p"] = wilcoxon_p(d)
    pooled = math.sqrt((float(np.var(xa, ddof=1)) + float(np.var(xb, ddof=1))) / 2)
    out["effect_size"] = m / pooled if pooled > 0 else None
    mb = float(np.mean(xb))
    out["ratio_of_means"] = float(np.mean(xa)) / mb if mb != 0 else None
    if delta is None or not math.isfinite(delta):
        out["verdict"], out["words"] = "inconclusive", "no smallest difference that matters is set for this metric"
        return out
    # Two one-sided t tests of |mean| < delta (Schuirmann): both must reject.
    se = sd / math.sqrt(n)
    if se > 0:
        p_low = float(stats.t.sf((m + delta) / se, n - 1))
        p_high = float(stats.t.cdf((m - delta) / se, n - 1))
        out["tost_p"] = max(p_low, p_high)
    else:
        out["tost_p"] = 0.0 if abs(m) < delta else 1.0
    lo, hi, p = out["ci95_low"], out["ci95_high"], out["wilcoxon_p"]
    dl = fmt_delta(delta, unit)
    how = "mean %s - %s = %.4g [95 %% CI %.4g, %.4g]" % (name_a, name_b, m, lo, hi) if lo is not None else ""
    if lo is not None and hi < -delta and p < ALPHA:
        out["verdict"], out["words"] = name_a + " better", "%s better by more than %s: %s" % (name_a, dl, how)
    elif lo is not None and lo > delta and p < ALPHA:
        out["verdict"], out["words"] = name_b + " better", "%s better by more than %s: %s" % (name_b, dl, how)
    elif out["tost_p"] < ALPHA:
        out["verdict"], out["words"] = "equivalent", "equivalent within %s (TOST p = %.3g): %s" % (
            dl, out["tost_p"], how)
    else:
        out["verdict"] = "inconclusive"
        need = trials_to_resolve(m, sd, delta)
        out["trials_to_resolve"] = need
        if lo is not None and (hi < 0 or lo > 0) and p < ALPHA:
            what = "%s better, but not surely by more than %s" % (name_a if hi < 0 else name_b, dl)
        elif lo is not None and (hi < 0 or lo > 0):
            what = "the interval excludes 0 but the Wilcoxon test does not agree (p = %.3g, %d trials)" % (p, n)
        else:
            what = "neither a difference beyond %s nor equivalence within it is shown" % dl
        out["words"] = "%s: %s%s" % (what, how, "; about %d trials would resolve it" % need if need else "")
    return out


def compare_censored(name_a, name_b, xa, xb, delta, unit, seed, event="settled"):
    """A time until an event, lower is better, NaN where it never came (censored): never ranks last."""
    xa, xb = np.asarray(xa, dtype=float), np.asarray(xb, dtype=float)
    n = len(xa)
    ha, hb = np.isfinite(xa), np.isfinite(xb)
    counts = "%s %s in %d/%d, %s in %d/%d" % (name_a, event, int(ha.sum()), n, name_b, int(hb.sum()), n)
    if n and ha.all() and hb.all():
        out = compare_sizes(name_a, name_b, xa, xb, delta, unit, seed)
        out["words"] = counts + "; " + out["words"]
        return out
    out = dict(n=n, mean_diff=None, ci95_low=None, ci95_high=None, wilcoxon_p=None, tost_p=None, effect_size=None,
               ratio_of_means=None, min_effect=delta, trials_to_resolve=None)
    both = ha & hb
    if both.sum() >= 1:
        out["mean_diff"] = float(np.mean(xa[both] - xb[both]))
    if n < 2:
        out["verdict"], out["words"] = "too few trials", counts
        return out
    # Ranks with the censored values last: a never-settled run is slower than any that settled, and
    # two never-settled runs tie.
    finite = np.concatenate([xa[ha], xb[hb]])
    big = (float(np.max(np.abs(finite))) * 4 + 1) if finite.size else 1.0
    d = np.where(ha, xa, big) - np.where(hb, xb, big)
    out["wilcoxon_p"] = wilcoxon_p(d)
    only_a, only_b = int((ha & ~hb).sum()), int((hb & ~ha).sum())
    out["mcnemar_p"] = mcnemar_p(only_a, only_b)
    p = out["wilcoxon_p"]
    if not ha.any() and not hb.any():
        # Null in every run of both: the event never came, or the run has none to measure (a
        # recovery time without a push, a goal time without a route).
        out["verdict"], out["words"] = "inconclusive", "no value in any trial (it never came, or the runs have none: " \
            "no push, no route): " + counts
    elif p < ALPHA:
        better = name_a if np.sum(np.sign(d)) < 0 else name_b
        out["verdict"] = better + " better"
        out["words"] = "%s better: %s (paired proportions: McNemar p = %.3g; ranks with never %s last: Wilcoxon p = %.3g)" % (
            better, counts, out["mcnemar_p"], event, p)
    else:
        out["verdict"] = "inconclusive"
        out["words"] = "%s (McNemar p = %.3g, Wilcoxon p = %.3g with never %s last)" % (counts, out["mcnemar_p"], p,
                                                                                       event)
    return out


def compare_outcomes(name_a, name_b, xa, xb):
    """A yes (1) / no (0) outcome, 1 is better: the paired proportions (exact McNemar)."""
    xa, xb = np.asarray(xa, dtype=float) > 0.5, np.asarray(xb, dtype=float) > 0.5
    n = len(xa)
    out = dict(n=n, mean_diff=float(np.mean(xa.astype(float) - xb.astype(float))) if n else None, ci95_low=None,
               ci95_high=None, wilcoxon_p=None, tost_p=None, effect_size=None, ratio_of_means=None, min_effect=None,
               trials_to_resolve=None)
    counts = "%s in %d/%d, %s in %d/%d" % (name_a, int(xa.sum()), n, name_b, int(xb.sum()), n)
    if n < 2:
        out["verdict"], out["words"] = "too few trials", counts
        return out
    only_a, only_b = int((xa & ~xb).sum()), int((xb & ~xa).sum())
    out["mcnemar_p"] = mcnemar_p(only_a, only_b)
    if only_a + only_b == 0:
        out["verdict"], out["words"] = "equivalent", "the same outcome in every trial: " + counts
    elif out["mcnemar_p"] < ALPHA:
        better = name_a if only_a > only_b else name_b
        out["verdict"], out["words"] = better + " better", "%s better: %s (McNemar p = %.3g)" % (better, counts,
                                                                                               out["mcnemar_p"])
    else:
        out["verdict"], out["words"] = "inconclusive", "%s (McNemar p = %.3g)" % (counts, out["mcnemar_p"])
    return out


def holm(pvalues):
    """Holm's step-down adjusted p-values (NaN stays NaN), in the input's order."""
    idx = [i for i, p in enumerate(pvalues) if math.isfinite(p)]
    order = sorted(idx, key=lambda i: pvalues[i])
    m = len(order)
    adjusted = [float("nan")] * len(pvalues)
    running = 0.0
    for rank, i in enumerate(order):
        running = max(running, min(1.0, (m - rank) * pvalues[i]))
        adjusted[i] = running
    return adjusted


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("dir", help="experiment folder (trials.csv, experiment.json)")
    parser.add_argument("--quiet", action="store_true", help="no verdict on stdout")
    parser.add_argument("--min-effect", action="append", default=[], metavar="METRIC=VALUE",
                        help="the smallest difference that matters for METRIC, in its unit (repeatable; "
                             "default: experiment.json's, from the metric table and experiment.min_effect)")
    args = parser.parse_args()
    folder = args.dir
    try:
        meta, rows = load(folder)
    except FileNotFoundError as e:
        print("experiment_stats: %s: missing (%s)" % (folder, e.filename), file=sys.stderr)
        return 2
    if "metrics" not in meta:
        print("experiment_stats: %s: experiment.json has no metric table (written by an older trackbench): "
              "run the experiment again into a new folder" % os.path.join(folder, "experiment.json"), file=sys.stderr)
        return 2
    info = {m["name"]: m for m in meta["metrics"]}
    for text in args.min_effect:
        name, _, value = text.partition("=")
        try:
            v = float(value)
        except ValueError:
            v = float("nan")
        if name not in info or info[name]["kind"] not in ("lower", "censored"):
            print("experiment_stats: --min-effect %s: not a metric compared by its size" % text, file=sys.stderr)
            return 2
        if not (math.isfinite(v) and v > 0):
            print("experiment_stats: --min-effect %s: expected a number > 0" % text, file=sys.stderr)
            return 2
        info[name]["min_effect"] = v
    entries = meta["entries"]
    grid_keys = list(meta["grid"].keys())
    varied = meta["varied"]
    columns = meta["columns"]
    metrics = columns[columns.index("status") + 1:]
    scored = [m for m in metrics if info.get(m, {}).get("kind", "described") != "described"]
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
                    kind, delta, unit = info[m]["kind"], info[m].get("min_effect"), info[m].get("unit", "")
                    xa = [as_float(ra[t][m]) for t in common]
                    xb = [as_float(rb[t][m]) for t in common]
                    if kind == "censored":
                        # Null is "never happened", not missing: every paired trial counts.
                        event = "reached the goal" if m == "goal_reached_s" else (
                            "recovered" if m == "recovery_time_s" else "settled")
                        p = compare_censored(a, b, xa, xb, delta, unit, seed_for(meta["seed"], g, a, b, m), event)
                    else:
                        keep = [k for k in range(len(common)) if math.isfinite(xa[k]) and math.isfinite(xb[k])]
                        xa, xb = [xa[k] for k in keep], [xb[k] for k in keep]
                        if kind == "higher":
                            p = compare_outcomes(a, b, xa, xb)
                        else:
                            p = compare_sizes(a, b, xa, xb, delta, unit, seed_for(meta["seed"], g, a, b, m))
                    pairs.append(dict(grid_point=g, **{k: v for k, v in zip(grid_keys, point_values[g])}, a=a, b=b,
                                      metric=m, kind=kind, **p))
    number_columns = ["mean_diff", "ci95_low", "ci95_high", "wilcoxon_p", "tost_p", "mcnemar_p", "effect_size",
                      "ratio_of_means", "min_effect"]
    with open(os.path.join(folder, "paired.csv"), "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["grid_point"] + grid_keys + ["a", "b", "metric", "kind", "n"] + number_columns +
                   ["trials_to_resolve", "verdict", "words"])
        for p in pairs:
            w.writerow([p["grid_point"]] + [p[k] for k in grid_keys] + [p["a"], p["b"], p["metric"], p["kind"], p["n"]] +
                       [number(p.get(k)) for k in number_columns] +
                       ["" if p["trials_to_resolve"] is None else p["trials_to_resolve"], p["verdict"], p["words"]])

    # Sensitivity: Spearman's rho of each metric with each varied numeric key, per entry; Holm's
    # correction over every p of the table (the family a reader scans for "what matters").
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
    for s_row, adj in zip(sens, holm([s_row["p"] for s_row in sens])):
        s_row["p_holm"] = adj
        s_row["survives_holm"] = "" if not math.isfinite(adj) else ("yes" if adj < ALPHA else "no")
    with open(os.path.join(folder, "sensitivity.csv"), "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["entry", "key", "metric", "n", "spearman_rho", "p", "p_holm", "survives_holm"])
        for s_row in sens:
            w.writerow([s_row["entry"], s_row["key"], s_row["metric"], s_row["n"], number(s_row["spearman_rho"]),
                        number(s_row["p"]), number(s_row["p_holm"]), s_row["survives_holm"]])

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
               "| grid point | A | B | metric | n | mean A - B | 95 % bootstrap CI | Wilcoxon p | effect size | "
               "A / B | delta | verdict |",
               "|---|---|---|---|---|---|---|---|---|---|---|---|"]
        for p in pairs:
            if p["metric"] not in headline:
                continue
            gp = ", ".join("%s=%s" % (k, p[k]) for k in grid_keys) or str(p["grid_point"])
            md.append("| %s | %s | %s | %s | %d | %s | [%s, %s] | %s | %s | %s | %s | %s |" % (
                gp, p["a"], p["b"], p["metric"], p["n"], fmt(p["mean_diff"]), fmt(p["ci95_low"]), fmt(p["ci95_high"]),
                fmt(p["wilcoxon_p"]), fmt(p["effect_size"]), fmt(p["ratio_of_means"]), fmt(p["min_effect"]),
                p["words"]))
        md += ["", "A verdict names a better entry only where the 95 % interval of the mean paired difference lies "
                   "beyond the smallest difference that matters (delta) and the Wilcoxon test agrees (p < 0.05); "
                   "\"equivalent\" where two one-sided tests put the difference within delta; otherwise "
                   "inconclusive, with about how many trials would resolve it. Effect size: the mean difference over "
                   "the pooled standard deviation of A and B. Settling and goal times that never came rank last "
                   "(docs/experiments.md, \"Verdicts\")."]
    if sens:
        survivors = [x for x in sens if x["survives_holm"] == "yes"]
        md += ["", "## Sensitivity (Spearman, Holm-corrected over %d tests)" % sum(
            1 for x in sens if math.isfinite(x["p"])), ""]
        if survivors:
            md += ["| entry | key | metric | rho | p | p (Holm) |", "|---|---|---|---|---|---|"]
            for x in survivors:
                md.append("| %s | %s | %s | %s | %s | %s |" % (x["entry"], x["key"], x["metric"], fmt(x["spearman_rho"]),
                                                           fmt(x["p"]), fmt(x["p_holm"])))
        else:
            md.append("No correlation survives Holm's correction at 5 %.")
    with open(os.path.join(folder, "summary.md"), "w") as f:
        f.write("\n".join(md) + "\n")

    plots(folder, entries, points, grid_keys, point_values, by, varied, headline)

    if not args.quiet:
        for p in pairs:
            if p["metric"] not in headline[:2] + ["settling_time_s"]:
                continue
            gp = (" at " + ", ".join("%s=%s" % (k, p[k]) for k in grid_keys)) if grid_keys else ""
            print("%s vs %s%s, %s over %d paired trials: %s" % (p["a"], p["b"], gp, p["metric"], p["n"], p["words"]))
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
