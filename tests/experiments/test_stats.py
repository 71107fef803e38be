"""scripts/experiment_stats.py on a made-up experiment whose answers are known by hand."""
import csv
import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

SCRIPT = os.path.join(os.environ.get("TRACKBENCH_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", "..")),
                      "scripts", "experiment_stats.py")
METRICS = ["max_error_norm_m", "rms_error_m", "final_x_m"]


def make_experiment(folder, values):
    """values: {entry: [max_error per trial]}; rms_error = max_error / 2."""
    entries = list(values)
    n = len(values[entries[0]])
    columns = ["cell", "grid_point", "trial", "seed", "entry", "plant.track_scale", "status"] + METRICS
    meta = {"scenario": "/x/made_up.yaml", "overrides": [], "seed": 5, "trials": n, "grid_points": 1, "cells": n,
            "keep_logs": "none", "grid": {}, "draws": {"plant.track_scale": {"dist": "uniform", "low": 0.9, "high": 1.1}},
            "entries": entries, "varied": ["plant.track_scale"], "columns": columns}
    with open(os.path.join(folder, "experiment.json"), "w") as f:
        json.dump(meta, f)
    with open(os.path.join(folder, "trials.csv"), "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(columns)
        for t in range(n):
            for e in entries:
                v = values[e][t]
                w.writerow([t, 0, t, 100 + t, e, repr(0.9 + 0.2 * t / n), "completed", repr(v), repr(v / 2), "0"])


def run(folder):
    return subprocess.run([sys.executable, SCRIPT, str(folder)], capture_output=True, text=True, check=True).stdout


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


def test_a_better_only_where_the_interval_excludes_zero(tmp_path):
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
    assert float(p["ci95_high"]) < 0
    p = pairs[("fast", "base", "max_error_norm_m")]
    assert float(p["mean_diff"]) == pytest.approx(-0.05, abs=1e-12)
    assert float(p["ci95_low"]) == pytest.approx(-0.05, abs=1e-12)  # every difference the same
    # 30 differences all of one sign: Wilcoxon's exact two-sided p is 2 / 2^30.
    assert float(p["wilcoxon_p"]) == pytest.approx(2.0 / 2 ** 30, rel=1e-6)
    p = pairs[("same", "base", "max_error_norm_m")]
    assert float(p["ci95_low"]) < 0 < float(p["ci95_high"])
    assert p["verdict"] == "no significant difference"
    # final_x_m describes a run, it does not score it: never compared.
    assert ("fast", "base", "final_x_m") not in pairs
    assert "fast vs base, max_error_norm_m: mean difference -0.05" in out
    assert "fast better" in out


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
