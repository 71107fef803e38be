"""scripts/experiment_stats.py on a made-up experiment whose answers are known by hand."""
import csv
import importlib.util
import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

SCRIPT = os.path.join(os.environ.get("TRACKBENCH_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", "..")),
                      "scripts", "experiment_stats.py")
METRICS = ["max_error_norm_m", "rms_error_m", "final_x_m", "settling_time_s", "route_complete"]
# As trackbench writes them into experiment.json (sim/metrics.cpp, metric_table()).
TABLE = [{"name": "max_error_norm_m", "unit": "m", "kind": "lower", "min_effect": 0.001},
         {"name": "rms_error_m", "unit": "m", "kind": "lower", "min_effect": 0.001},
         {"name": "final_x_m", "unit": "m", "kind": "described", "min_effect": None},
         {"name": "settling_time_s", "unit": "s", "kind": "censored", "min_effect": 1.0},
         {"name": "route_complete", "unit": "", "kind": "higher", "min_effect": None}]


def make_experiment(folder, values, settling=None, complete=None, table=True):
    """values: {entry: [max_error per trial]}; rms_error = max_error / 2; settling and complete:
    {entry: [settling time (nan: never) / route_complete per trial]}, nan and 1 when not given."""
    entries = list(values)
    n = len(values[entries[0]])
    columns = ["cell", "grid_point", "trial", "seed", "entry", "plant.track_scale", "status"] + METRICS
    meta = {"scenario": "/x/made_up.yaml", "overrides": [], "seed": 5, "trials": n, "grid_points": 1, "cells": n,
            "keep_logs": "none", "grid": {}, "draws": {"plant.track_scale": {"dist": "uniform", "low": 0.9, "high": 1.1}},
            "entries": entries, "varied": ["plant.track_scale"], "columns": columns}
    if table:
        meta["metrics"] = TABLE
    cell = lambda v: "" if isinstance(v, float) and math.isnan(v) else repr(v)  # noqa: E731
    with open(os.path.join(folder, "experiment.json"), "w") as f:
        json.dump(meta, f)
    with open(os.path.join(folder, "trials.csv"), "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(columns)
        for t in range(n):
            for e in entries:
                v = values[e][t]
                st = settling[e][t] if settling else float("nan")
                rc = complete[e][t] if complete else 1
                w.writerow([t, 0, t, 100 + t, e, repr(0.9 + 0.2 * t / n), "completed", repr(v), repr(v / 2), "0",
                            cell(st), rc])


def run(folder, *extra):
    return subprocess.run([sys.executable, SCRIPT, str(folder), *extra], capture_output=True, text=True,
                          check=True).stdout


def load_script():
    spec = importlib.util.spec_from_file_location("experiment_stats", SCRIPT)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def read(folder, name):
    with open(os.path.join(folder, name), newline="") as f:
        return list(csv.DictReader(f))


def test_summary_is_the_sample_statistics_with_a_student_t_interval(tmp_path):
    rng = np.random.default_rng(1)
    a = list(0.2 + 0.01 * rng.standard_normal(20))
    make_experiment(tmp_path, {"a": a, "b": [x + 0.05 for x in a]})
    run(tmp_path)
    row = next(r for r in read(tmp_path, "summary.csv") if r["entry"] == "a" and r["metric"] == "max_error_norm_m")
    assert int(row["n"]) == 20 and int(row["failed"]) == 0
    assert float(row["mean"]) == pytest.approx(np.mean(a), rel=1e-12)
    assert float(row["std"]) == pytest.approx(np.std(a, ddof=1), rel=1e-12)
    # t(0.975, 19) = 2.093024 (tables).
    half = 2.093024 * np.std(a, ddof=1) / math.sqrt(20)
    assert float(row["ci95_low"]) == pytest.approx(np.mean(a) - half, rel=1e-6)
    assert float(row["ci95_high"]) == pytest.approx(np.mean(a) + half, rel=1e-6)
    assert float(row["p50"]) == pytest.approx(np.median(a), rel=1e-12)


def test_a_better_only_by_more_than_delta_and_equivalent_within_it(tmp_path):
    rng = np.random.default_rng(2)
    base = list(0.3 + 0.02 * rng.standard_normal(30))
    make_experiment(tmp_path, {
        "fast": [x - 0.05 for x in base],                                  # always 0.05 lower
        "same": [x + 0.001 * s for x, s in zip(base, rng.standard_normal(30))],  # no real difference
        "base": base})
    out = run(tmp_path)
    pairs = {(p["a"], p["b"], p["metric"]): p for p in read(tmp_path, "paired.csv")}
    p = pairs[("fast", "same", "max_error_norm_m")]
    assert p["verdict"] == "fast better"
    assert float(p["ci95_high"]) < -0.001
    p = pairs[("fast", "base", "max_error_norm_m")]
    assert float(p["mean_diff"]) == pytest.approx(-0.05, abs=1e-12)
    assert float(p["ci95_low"]) == pytest.approx(-0.05, abs=1e-12)  # every difference the same
    # 30 differences all of one sign: Wilcoxon's exact two-sided p is 2 / 2^30.
    assert float(p["wilcoxon_p"]) == pytest.approx(2.0 / 2 ** 30, rel=1e-6)
    # Effect size: -0.05 over the pooled sd of two samples with the same spread (the sd of base).
    assert float(p["effect_size"]) == pytest.approx(-0.05 / np.std(base, ddof=1), rel=1e-9)
    assert float(p["ratio_of_means"]) == pytest.approx((np.mean(base) - 0.05) / np.mean(base), rel=1e-12)
    assert float(p["min_effect"]) == 0.001
    # A difference of about 1e-4 m with a spread of 1e-3 m over 30 trials: well inside 1 mm, and
    # the two one-sided tests show it (t = (0.001 -+ mean) / (0.001 / sqrt(30)) > 4).
    p = pairs[("same", "base", "max_error_norm_m")]
    assert float(p["ci95_low"]) < 0 < float(p["ci95_high"])
    assert p["verdict"] == "equivalent", p
    assert float(p["tost_p"]) < 1e-3
    assert "equivalent within 0.001 m" in p["words"]
    # final_x_m describes a run, it does not score it: never compared.
    assert ("fast", "base", "final_x_m") not in pairs
    assert "fast vs base, max_error_norm_m over 30 paired trials: fast better by more than 0.001 m" in out


def test_a_significant_difference_smaller_than_delta_is_not_a_better_verdict(tmp_path):
    # The heading case of issue 18: one entry lower by 0.000136 in every trial (p tiny) on a
    # metric whose smallest difference that matters is 0.01 (here 0.001 m): equivalent.
    rng = np.random.default_rng(4)
    base = list(1.5 + 0.0002 * rng.standard_normal(40))
    make_experiment(tmp_path, {"a": [x - 0.000136 for x in base], "b": base})
    run(tmp_path)
    p = {(r["a"], r["b"], r["metric"]): r for r in read(tmp_path, "paired.csv")}[("a", "b", "max_error_norm_m")]
    assert float(p["ci95_high"]) < 0 and float(p["wilcoxon_p"]) < 1e-6
    assert p["verdict"] == "equivalent"


def test_four_trials_never_decide_because_the_wilcoxon_p_cannot_go_below_0_125(tmp_path):
    make_experiment(tmp_path, {"a": [0.10, 0.11, 0.12, 0.13], "b": [0.20, 0.22, 0.21, 0.25]})
    run(tmp_path)
    p = {(r["a"], r["b"], r["metric"]): r for r in read(tmp_path, "paired.csv")}[("a", "b", "max_error_norm_m")]
    assert float(p["ci95_high"]) < -0.001          # the interval alone would say "a better"
    assert float(p["wilcoxon_p"]) == pytest.approx(0.125)  # 2 / 2^4: the exact test's floor
    assert p["verdict"] == "inconclusive"
    assert int(p["trials_to_resolve"]) >= 6
    assert "Wilcoxon test does not agree" in p["words"]


def test_min_effect_on_the_command_line_changes_the_verdict(tmp_path):
    base = [0.3 + 0.01 * t for t in range(20)]
    make_experiment(tmp_path, {"fast": [x - 0.05 for x in base], "base": base})
    run(tmp_path, "--min-effect", "max_error_norm_m=0.1")
    p = {(r["a"], r["b"], r["metric"]): r for r in read(tmp_path, "paired.csv")}[("fast", "base", "max_error_norm_m")]
    # Always exactly 0.05 lower: within 0.1, so equivalent, not "fast better".
    assert p["verdict"] == "equivalent" and float(p["min_effect"]) == 0.1
    bad = subprocess.run([sys.executable, SCRIPT, str(tmp_path), "--min-effect", "final_x_m=1"], capture_output=True,
                         text=True)
    assert bad.returncode == 2 and "--min-effect final_x_m=1: not a metric compared by its size" in bad.stderr


def test_a_folder_without_the_metric_table_is_refused_in_one_line(tmp_path):
    make_experiment(tmp_path, {"a": [0.1, 0.2], "b": [0.2, 0.3]}, table=False)
    res = subprocess.run([sys.executable, SCRIPT, str(tmp_path)], capture_output=True, text=True)
    assert res.returncode == 2
    assert res.stderr.count("\n") == 1 and "experiment.json has no metric table" in res.stderr


def test_a_settling_time_that_never_came_ranks_last_and_is_said_in_words(tmp_path):
    n = 20
    nan = float("nan")
    make_experiment(tmp_path, {"polar": [0.15] * n, "lqr": [0.12] * n},
                    settling={"polar": [nan] * n, "lqr": [23.0 + 0.1 * t for t in range(n)]})
    out = run(tmp_path)
    p = {(r["a"], r["b"], r["metric"]): r for r in read(tmp_path, "paired.csv")}[("polar", "lqr", "settling_time_s")]
    assert p["kind"] == "censored" and int(p["n"]) == n  # every paired trial counts, not only the settled
    assert p["verdict"] == "lqr better"
    assert "polar settled in 0/20, lqr in 20/20" in p["words"]
    # 20 discordant pairs, all one way: McNemar's exact p = 2 / 2^20.
    assert float(p["mcnemar_p"]) == pytest.approx(2.0 / 2 ** 20, rel=1e-9)
    assert "settling_time_s over 20 paired trials: lqr better" in out
    # Both settled in every trial: compared by size as usual (1 s matters; 3 s is more).
    make_experiment(tmp_path, {"a": [0.1] * n, "b": [0.1] * n},
                    settling={"a": [20.0 + 0.01 * t for t in range(n)], "b": [23.0 + 0.02 * t for t in range(n)]})
    run(tmp_path)
    p = {(r["a"], r["b"], r["metric"]): r for r in read(tmp_path, "paired.csv")}[("a", "b", "settling_time_s")]
    assert p["verdict"] == "a better" and "a settled in 20/20, b in 20/20" in p["words"]


def test_route_complete_compares_the_paired_proportions(tmp_path):
    n = 12
    make_experiment(tmp_path, {"a": [0.1] * n, "b": [0.1] * n},
                    complete={"a": [1] * n, "b": [0] * 10 + [1] * 2})
    run(tmp_path)
    p = {(r["a"], r["b"], r["metric"]): r for r in read(tmp_path, "paired.csv")}[("a", "b", "route_complete")]
    assert p["verdict"] == "a better"
    assert float(p["mcnemar_p"]) == pytest.approx(2.0 / 2 ** 10, rel=1e-9)
    assert "a in 12/12, b in 2/12" in p["words"]


def test_holm_correction_matches_the_step_down_by_hand():
    # Sorted 0.005, 0.01, 0.03, 0.04 -> 4 * 0.005, 3 * 0.01, 2 * 0.03, max(0.06, 1 * 0.04).
    adjusted = load_script().holm([0.01, 0.04, 0.03, 0.005, float("nan")])
    assert adjusted[:4] == pytest.approx([0.03, 0.06, 0.06, 0.02])
    assert math.isnan(adjusted[4])


def test_the_same_trials_give_the_same_bytes(tmp_path):
    rng = np.random.default_rng(3)
    values = {"a": list(rng.random(15)), "b": list(rng.random(15))}
    for d in ("one", "two"):
        os.makedirs(tmp_path / d)
        make_experiment(tmp_path / d, values)
        run(tmp_path / d)
    for name in ("summary.csv", "summary.json", "summary.md", "paired.csv", "sensitivity.csv"):
        assert (tmp_path / "one" / name).read_bytes() == (tmp_path / "two" / name).read_bytes(), name


def test_sensitivity_is_spearmans_rank_correlation(tmp_path):
    # max_error rises with track_scale (monotone but not linear): rho = 1.
    n = 12
    make_experiment(tmp_path, {"a": [math.exp(0.9 + 0.2 * t / n) for t in range(n)], "b": [0.5] * n})
    run(tmp_path)
    rows = {(r["entry"], r["metric"]): r for r in read(tmp_path, "sensitivity.csv") if r["key"] == "plant.track_scale"}
    assert float(rows[("a", "max_error_norm_m")]["spearman_rho"]) == pytest.approx(1.0)
    assert rows[("b", "max_error_norm_m")]["spearman_rho"] == ""  # a constant has no rank correlation
    # Holm over every p of the table: never below the raw p, and rho = 1 over 12 trials survives.
    for r in read(tmp_path, "sensitivity.csv"):
        if r["p"]:
            assert float(r["p_holm"]) >= float(r["p"])
    assert rows[("a", "max_error_norm_m")]["survives_holm"] == "yes"
