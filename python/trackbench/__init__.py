"""trackbench from Python: the C++ testbed's faces, one to one and with the C++ names.

    import trackbench
    sc = trackbench.load_scenario("scenarios/paper/circle_polar.yaml", overrides={"duration_s": 20})
    result = trackbench.run(sc)                 # the GIL is released; Ctrl-C stops it
    result.status, result.metrics["max_error_norm_m"], result.log["x"]   # numpy float64 arrays

    sim = trackbench.Simulation(sc)             # tick by tick
    while not sim.done:
        rec = sim.tick()

A controller written in Python subclasses Controller (below); a scenario lists its file under
`plugins:` and names it like a built-in (`controller: {name: py_polar, k_rho: 0.2}`), in
`trackbench run`, `compare` and `--sweep` as well as here. See docs/writing-a-controller.md.

The compiled part is trackbench._trackbench (python/bindings.cpp). From the build tree:
    PYTHONPATH=build/python /usr/bin/python3 -c 'import trackbench'
"""

from ._trackbench import (  # noqa: F401  (the module's API)
    ControllerError,
    ControllerSetup,
    DiffDriveGeometry,
    MotorInputs,
    Observation,
    Param,
    ParamType,
    PlantMeasurement,
    Pose2,
    ReferenceSample,
    RunResult,
    Scenario,
    ScenarioError,
    SelectedSection,
    Simulation,
    TickRecord,
    TrackingError,
    Twist,
    WheelSpeeds,
    WheelTorques,
    controller_names,
    controller_params,
    load_plugin,
    load_scenario,
    load_scenario_text,
    run,
    scenario_keys_markdown,
    trajectory_columns,
)


class Controller:
    """Base class of a controller written in Python (the C++ trackbench::Controller).

    Class attributes read when the file is loaded:
      name     the controller's name in scenarios (`controller: {name: ...}`); a class without one
               is not registered (a base class of your own, say)
      summary  one line for listings
      params   a list of Param specs: the scenario keys of the controller section, validated by the
               loader like a built-in's (type, unit, default, rule, doc)
      check    optional classmethod check(params) -> "key: message" or None: a rule across keys
      preview_horizon_s  how far ahead of t the controller sees the reference [s] (a float, or a
               method returning one; read once when the controller is made)

    An instance is made per run as cls(params, setup): params a dict of the section's validated
    values, setup a ControllerSetup (geometry.wheel_radius_m, geometry.half_track_m, period_s).
    Each tick calls step(obs) with an Observation; it must return a Twist(v, omega) or
    WheelSpeeds(left, right) with finite values. An exception, another type or a non-finite value
    ends the run with status "controller_error" and a message naming the file and line.
    """

    name = None
    summary = ""
    params = []
    preview_horizon_s = 0.0

    def __init__(self, params, setup):
        self.params = params
        self.setup = setup

    def reset(self, obs):
        """Called once before the first step with the first Observation."""

    def step(self, obs):
        raise NotImplementedError(f"{type(self).__name__}.step(obs) must return a trackbench.Twist or WheelSpeeds")


from .env import Box, TrackingEnv  # noqa: E402,F401

__all__ = [n for n in dir() if not n.startswith("_")]
