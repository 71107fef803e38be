"""The trackbench Python module: scenarios, runs, Simulation, Python controllers, Param specs."""
import csv
import importlib.util
import json
import os
import signal
import subprocess
import sys
import threading

import numpy as np
import pytest

import trackbench as tb
from conftest import CIRCLE_POLAR, FIXTURES, PY_POLAR, SOURCE_DIR, cli


def short(**more):
    return tb.load_scenario(str(CIRCLE_POLAR), overrides={"duration_s": 5, **more})


def load_example(path):
    spec = importlib.util.spec_from_file_location("example_" + path.stem, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


# ---- scenarios ----------------------------------------------------------------------------------


def test_load_scenario_applies_overrides_like_set():
    sc = tb.load_scenario(str(CIRCLE_POLAR), overrides={"reference.period_s": 100, "duration_s": 5})
    assert sc.name == "circle_polar"
    assert sc.duration_s == 5.0 and sc.period_s == 0.01 and sc.ticks == 500
    assert sc.controller.choice == "polar"
    assert sc.controller.params == {"k_rho": 0.2, "k_alpha": 0.39, "k_beta": -0.1, "reverse": False}
    assert sc.reference.params["period_s"] == 100.0
    assert "period_s: 100" in sc.resolved_yaml


def test_a_bad_key_raises_scenario_error_with_file_line_and_key(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text("name: bad\ncontroller:\n  name: polar\n  k_rho: -0.2\n")
    with pytest.raises(tb.ScenarioError) as err:
        tb.load_scenario(str(path))
    e = err.value
    assert isinstance(e, ValueError)
    assert (e.file, e.line, e.key) == (str(path), 4, "controller.k_rho")
    assert e.message == "Siegwart's stability condition k_rho > 0 fails (-0.2)"
    assert str(e) == f"{path}:4: controller.k_rho: {e.message}"


def test_a_bad_override_names_the_set():
    with pytest.raises(tb.ScenarioError) as err:
        short(**{"controller.k_rho": "fast"})
    e = err.value
    assert (e.file, e.line, e.key) == ("--set controller.k_rho=fast", None, "controller.k_rho")
    assert "expected a number" in e.message


def test_load_scenario_text_resolves_against_base_dir_and_names_the_text():
    text = CIRCLE_POLAR.read_text()
    sc = tb.load_scenario_text(text, overrides={"duration_s": 1}, base_dir=str(CIRCLE_POLAR.parent))
    assert sc.name != "" and sc.duration_s == 1.0 and sc.source_path == "<text>"
    with pytest.raises(tb.ScenarioError) as err:
        tb.load_scenario_text("name: t\nduration_s: -1\n")
    assert (err.value.file, err.value.line, err.value.key) == ("<text>", 2, "duration_s")
    # No temporary file is left behind.
    assert not [p for p in os.listdir(CIRCLE_POLAR.parent) if p.startswith(".trackbench-text")]


def test_a_python_plugin_is_loaded_from_python_too(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text(f"name: s\nplugins: [{FIXTURES / 'gains.py'}]\nduration_s: 1\ncontroller: {{name: py_gains, mode: b, n: 4}}\n")
    with pytest.raises(tb.ScenarioError) as err:
        tb.load_scenario(str(path))
    assert (err.value.line, err.value.key, err.value.message) == (4, "controller.n", "must be odd when mode is b")
    sc = tb.load_scenario(str(path), overrides={"controller.n": 5})
    assert sc.controller.params == {"v": 0.1, "n": 5, "flip": False, "mode": "b", "w": [0.0, 0.5]}
    assert "py_gains" in tb.controller_names()
    assert [p.key for p in tb.controller_params("py_gains")] == ["v", "n", "flip", "mode", "w"]
    r = tb.run(sc)
    assert r.status == "completed"
    np.testing.assert_allclose(r.log["v_cmd"][-1], 0.1, atol=1e-12)


# ---- runs ---------------------------------------------------------------------------------------


def read_csv(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def test_run_returns_one_float64_array_per_csv_column_equal_to_trajectory_csv(tmp_path):
    r = tb.run(short(), out=str(tmp_path))
    assert r.status == "completed" and r.ticks == 500
    header, rows = read_csv(tmp_path / "trajectory.csv")
    assert list(r.log) == header == tb.trajectory_columns()
    for i, name in enumerate(header):
        column = r.log[name]
        assert column.dtype == np.float64 and column.shape == (500,)
        # trajectory.csv writes the shortest text that reads back exactly: equality, not closeness.
        assert column[-1] == float(rows[-1][i]), name
        assert np.array_equal(column, np.array([float(row[i]) for row in rows])), name
    metrics = json.loads((tmp_path / "metrics.json").read_text())
    assert r.metrics["max_error_norm_m"] == metrics["max_error_norm_m"]


def test_run_with_out_writes_what_the_cli_writes(tmp_path):
    assert cli("run", CIRCLE_POLAR, "--set", "duration_s=5", "--out", tmp_path / "cli", "-q").returncode == 0
    tb.run(short(), out=str(tmp_path / "py"))
    for name in ("trajectory.csv", "scenario.resolved.yaml"):
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
    a = json.loads((tmp_path / "py" / "metrics.json").read_text())
    b = json.loads((tmp_path / "cli" / "metrics.json").read_text())
    # Wall-clock figures differ from run to run: the run's and its controller steps'.
    timing = {"wall_time_s", "real_time_factor", "step_time_p50_s", "step_time_p99_s", "step_time_max_s",
              "step_deadline_misses"}
    assert a.keys() == b.keys()
    same = [k for k in a if k not in timing]
    assert {k: a[k] for k in same} == {k: b[k] for k in same}


def test_ctrl_c_stops_a_run_and_raises_keyboard_interrupt(tmp_path):
    sc = tb.load_scenario(str(CIRCLE_POLAR))  # 200 s: several seconds of wall time
    timer = threading.Timer(0.5, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    with pytest.raises(KeyboardInterrupt):
        tb.run(sc, out=str(tmp_path / "o"))
    timer.join()
    assert not (tmp_path / "o" / "trajectory.csv").exists()  # an interrupted run leaves no outputs


# ---- tick by tick ----------------------------------------------------------------------------------


def test_simulation_tick_by_tick_equals_run():
    sc = short()
    log = tb.run(sc).log
    sim = tb.Simulation(sc)
    assert sim.record is None and sim.observation.t == 0.0 and sim.time == 0.0
    xs, wl = [], []
    while not sim.done:
        rec = sim.tick()
        xs.append(rec.pose.x)
        wl.append(rec.wheels_cmd.left)
    assert sim.ticks_done == 500 and sim.time == pytest.approx(5.0)
    assert sim.record.k == 499 and sim.observation.t == pytest.approx(4.99)
    assert np.array_equal(xs, log["x"]) and np.array_equal(wl, log["wl_cmd"])
    with pytest.raises(StopIteration):
        sim.tick()


@pytest.mark.parametrize("name", ["mpc_ltv", "nmpc", "mppi", "regulated_pure_pursuit", "graceful"])
def test_the_modern_controllers_run_from_python_as_from_the_cli(tmp_path, name):
    # Issue 22: the same run from the module and from the command line gives the same log.
    sets = {"controller": {"name": name}, "duration_s": 3}
    r = tb.run(tb.load_scenario(str(CIRCLE_POLAR), overrides=sets), out=str(tmp_path / "py"))
    assert r.status == "completed" and r.ticks == 300
    assert cli("run", CIRCLE_POLAR, "--set", "controller={name: %s}" % name, "--set", "duration_s=3",
               "--out", tmp_path / "cli", "-q").returncode == 0
    assert (tmp_path / "py" / "trajectory.csv").read_bytes() == (tmp_path / "cli" / "trajectory.csv").read_bytes()
    assert r.metrics["step_time_max_s"] > 0


def test_a_python_controller_instance_drives_a_simulation_like_the_builtin():
    sc = short()
    polar = load_example(PY_POLAR).PyPolar
    setup = tb.ControllerSetup()
    setup.geometry, setup.period_s = sc.geometry, sc.period_s
    sim = tb.Simulation(sc, controller=polar(sc.controller.params, setup))
    xs = []
    while not sim.done:
        xs.append(sim.tick().pose.x)
    assert np.array_equal(xs, tb.run(sc).log["x"])  # the port is bit-exact


class Boom(tb.Controller):
    def step(self, obs):
        if obs.t > 0.05:
            raise RuntimeError("boom")
        return tb.Twist(0.0, 0.0)


def test_a_failing_python_controller_raises_controller_error_naming_file_and_line():
    sim = tb.Simulation(short(), controller=Boom({}, tb.ControllerSetup()))
    with pytest.raises(tb.ControllerError) as err:
        while not sim.done:
            sim.tick()
    assert f"controller 'Boom' ({__file__}:" in str(err.value)
    assert "in step): RuntimeError: boom" in str(err.value)


def test_simulation_refuses_what_is_not_a_controller():
    with pytest.raises(TypeError):
        tb.Simulation(short(), controller=object())


# ---- value types and specs ------------------------------------------------------------------------


def test_value_types_are_plain_values_with_reprs():
    t = tb.Twist(0.5, -1.0)
    assert (t.v, t.omega) == (0.5, -1.0)
    assert repr(t) == "trackbench.Twist(v=0.5, omega=-1.0)"
    w = tb.WheelSpeeds(left=1.0, right=2.0)
    w.left = 3.0
    assert repr(w) == "trackbench.WheelSpeeds(left=3.0, right=2.0)"
    assert repr(tb.Pose2(1, 2, 3)) == "trackbench.Pose2(x=1.0, y=2.0, theta=3.0)"


def test_param_specs_carry_the_rules_of_the_cpp_specs():
    p = tb.Param.number("k", 0.2, "1/s", "a gain", greater_than=0.0)
    assert (p.key, p.default, p.unit, p.doc, p.rule) == ("k", 0.2, "1/s", "a gain", "> 0")
    assert p.check(0.5) is None and p.check(-1.0) == "expected a number (> 0), got -1"
    s = tb.Param.string("mode", "a", choices=["a", "b"])
    assert s.rule == "one of: a, b" and s.check("c") is not None
    assert tb.Param.number_list("w", None, length=2).default is None  # required
    polar = {p.key: p for p in tb.controller_params("polar")}
    assert polar["k_rho"].doc.startswith("v = k_rho rho")  # docstrings are the C++ docs


def test_a_python_step_past_its_deadline_ends_the_run_and_the_interpreter_still_exits_cleanly(tmp_path):
    # In a child interpreter, which must exit 0 after run() and Simulation.tick() each met a step
    # that never returns: the stuck steps are made to raise SystemExit before Python finalises
    # (python/module.cpp), instead of crashing it.
    scenario = tmp_path / "loops.yaml"
    scenario.write_text(f"name: loops\nplugins: [{FIXTURES / 'loops.py'}]\nduration_s: 2\n"
                        "control: {step_timeout_s: 0.3}\ncontroller: {name: py_loops}\n")
    script = f"""
import trackbench as tb
sc = tb.load_scenario({str(scenario)!r})
r = tb.run(sc)
print(r.status, r.ticks)
sim = tb.Simulation(sc)
try:
    while not sim.done:
        sim.tick()
except RuntimeError as e:
    print(sim.ticks_done, e)
"""
    r = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    deadline = f"controller 'py_loops' ({FIXTURES / 'loops.py'}): step() did not return within " \
               "control.step_timeout_s = 0.3 s at tick 100 (t = 1 s)"
    assert r.stdout == f"controller_timeout 100\n100 {deadline}\n"
    assert r.stderr == ""
