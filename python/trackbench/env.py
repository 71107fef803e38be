"""A Gymnasium-style environment on a trackbench scenario (no dependency on Gymnasium).

    env = trackbench.TrackingEnv(trackbench.load_scenario("scenarios/line.yaml"), action="twist")
    obs, info = env.reset(seed=3)
    while True:
        obs, reward, terminated, truncated, info = env.step(policy(obs))
        if terminated or truncated:
            break

The API follows Gymnasium's Env exactly (reset(seed=, options=) -> (obs, info); step(action) ->
(obs, reward, terminated, truncated, info); observation_space and action_space with low, high,
shape and dtype), so it plugs into RL libraries where Gymnasium is installed (wrap the spaces in
gymnasium.spaces.Box(low, high, dtype=...) if a library insists on Gymnasium's own classes).

Observation (np.float32, shape (7,), Gymnasium's convention for Box observations), what a
controller of the scenario sees at the tick, sensor noise included:
    [ex, ey, e_heading, wl, wr, v_ref, omega_ref]
    ex, ey      [m]     reference position - measured position, in the robot frame (ex ahead)
    e_heading   [rad]   reference heading - measured heading, wrapped to (-pi, pi]
    wl, wr      [rad/s] measured wheel speeds
    v_ref       [m/s], omega_ref [rad/s]: the reference twist
Action (np.float64, shape (2,)), held for one control period (scenario period_s):
    action="twist":  [v (m/s), omega (rad/s)], within what the wheel-speed limit allows
    action="wheels": [left, right] wheel speeds [rad/s], within +-control.max_wheel_speed_radps
    Actions outside the space are clipped to it (the testbed clamps wheel speeds anyway).
Reward, from the true pose (not the noisy one) after the action's period:
    reward = -(ex^2 + ey^2) - heading_weight * e_heading^2       (heading_weight 0.1 by default)
or reward(record_error) with your own function of a trackbench.TrackingError.
Episode: never terminated (the testbed has no failure state); truncated at the scenario's end
(duration_s) or after max_episode_steps steps. The final observation at the scenario's end is the
plant's true measurement (there is no next tick to draw its noise).

Seeding: reset(seed=s) runs the scenario with seed s (its sensor noise); the same seed gives the
same episode bit for bit, another seed other noise. reset() without a seed uses the scenario's
own seed on the first episode and then seeds drawn from the generator of the last seed.

How it works: the scenario runs in trackbench.Simulation with a Python controller that returns the
action given to step(); the simulation advances on a helper thread that waits inside the
controller's step() for the next action, so the observation the agent gets is exactly the one a
controller would get.
"""

import math
import queue
import threading

import numpy as np

from . import _trackbench as _tb


class Box:
    """A box in R^n: low, high, shape, dtype (the attributes of gymnasium.spaces.Box)."""

    def __init__(self, low, high, dtype):
        self.dtype = np.dtype(dtype)
        self.low = np.asarray(low, dtype=self.dtype)
        self.high = np.asarray(high, dtype=self.dtype)
        self.shape = self.low.shape
        self._rng = np.random.default_rng()

    def seed(self, seed=None):
        self._rng = np.random.default_rng(seed)
        return [seed]

    def sample(self):
        low = np.where(np.isfinite(self.low), self.low, -1.0)
        high = np.where(np.isfinite(self.high), self.high, 1.0)
        return self._rng.uniform(low, high).astype(self.dtype)

    def contains(self, x):
        x = np.asarray(x)
        return x.shape == self.shape and bool(np.all(x >= self.low) and np.all(x <= self.high))

    __contains__ = contains

    def __repr__(self):
        return f"Box({self.low}, {self.high}, {self.shape}, {self.dtype})"


class _Closed(Exception):
    """Raised inside the helper thread's controller when the episode is abandoned."""


class _ActionController:
    """Stands in for the scenario's controller: hands each observation to the env, returns its action."""

    def __init__(self, link):
        self._link = link

    def step(self, obs):
        self._link.to_env.put(("obs", obs, self._link.sim.measurement()))
        command = self._link.to_sim.get()
        if command is None:
            raise _Closed()
        return command


def _wrap(a):
    """To (-pi, pi], as trackbench's wrap_angle (core/kinematics.cpp)."""
    w = math.remainder(a, 2.0 * math.pi)
    return w + 2.0 * math.pi if w <= -math.pi else w


class TrackingEnv:
    """A Gymnasium-style environment on a trackbench scenario (see the module's documentation)."""

    metadata = {"render_modes": []}
    render_mode = None

    def __init__(self, scenario, action="twist", max_episode_steps=None, heading_weight=0.1, reward=None):
        if action not in ("twist", "wheels"):
            raise ValueError(f"action: expected 'twist' or 'wheels', got {action!r}")
        self.scenario = scenario
        self.action = action
        self.max_episode_steps = max_episode_steps
        self.heading_weight = heading_weight
        self._reward = reward
        w = scenario.max_wheel_speed_radps
        g = scenario.geometry
        if action == "twist":
            v_max = g.wheel_radius_m * w
            omega_max = g.wheel_radius_m * w / g.half_track_m
            self.action_space = Box([-v_max, -omega_max], [v_max, omega_max], np.float64)
        else:
            self.action_space = Box([-w, -w], [w, w], np.float64)
        self.observation_space = Box(np.full(7, -np.inf), np.full(7, np.inf), np.float32)
        self.np_random = None
        self._seed = None
        self._link = None
        self._steps = 0

    # ---- Gymnasium API ----------------------------------------------------------------------------

    def reset(self, *, seed=None, options=None):
        self._close_episode()
        if seed is not None:
            self._seed = int(seed)
        elif self.np_random is not None:
            self._seed = int(self.np_random.integers(0, 2**31 - 1))
        if self._seed is not None:
            self.np_random = np.random.default_rng(self._seed)
            self.action_space.seed(self._seed)
        scenario = self.scenario
        if self._seed is not None and self._seed != scenario.seed:
            scenario = _tb.load_scenario_text(scenario.resolved_yaml, overrides={"seed": self._seed})
        elif self.np_random is None:
            self.np_random = np.random.default_rng(scenario.seed)

        link = _Link()
        link.controller = _ActionController(link)
        link.sim = _tb.Simulation(scenario, controller=_Adapter(link.controller))
        link.thread = threading.Thread(target=_drive, args=(link,), daemon=True)
        self._link = link
        self._steps = 0
        link.thread.start()
        obs, _ = self._receive(link)
        return obs, {"t": link.last_obs.t}

    def step(self, action):
        link = self._link
        if link is None or link.ended:
            raise RuntimeError("TrackingEnv.step: call reset() first (the episode has ended)")
        a = np.asarray(action, dtype=np.float64).reshape(-1)
        if a.shape != (2,) or not np.all(np.isfinite(a)):
            raise ValueError(f"action: expected 2 finite numbers, got {action!r}")
        a = np.clip(a, self.action_space.low, self.action_space.high)
        command = _tb.Twist(float(a[0]), float(a[1])) if self.action == "twist" else _tb.WheelSpeeds(float(a[0]), float(a[1]))
        link.to_sim.put(command)
        obs, true_error = self._receive(link)
        self._steps += 1
        reward = self._reward(true_error) if self._reward else -(true_error.ex**2 + true_error.ey**2) - \
            self.heading_weight * true_error.heading**2
        truncated = link.ended or (self.max_episode_steps is not None and self._steps >= self.max_episode_steps)
        info = {"t": link.last_obs.t, "error": true_error, "record": link.sim.record}
        return obs, float(reward), False, bool(truncated), info

    def close(self):
        self._close_episode()

    # ---- internals --------------------------------------------------------------------------------

    def _receive(self, link):
        kind, obs, measured = link.to_env.get()
        if kind == "error":
            link.ended = True
            raise obs
        if kind == "end":  # no next tick: the plant's true measurement at the end
            measured = link.sim.measurement()
            obs = _tb.Observation()
            obs.t = link.sim.time
            obs.pose = measured.pose
            obs.wheel_speeds = measured.wheel_speeds
            obs.reference = link.sim.reference_at(obs.t)
            obs.preview = obs.reference
            link.ended = True
        link.last_obs = obs
        ref = obs.reference.pose
        true_error = _tb.TrackingError()
        true_error.ex = ref.x - measured.pose.x
        true_error.ey = ref.y - measured.pose.y
        true_error.norm = math.hypot(true_error.ex, true_error.ey)
        true_error.heading = _wrap(ref.theta - measured.pose.theta)
        return self._vector(obs), true_error

    @staticmethod
    def _vector(obs):
        p, r = obs.pose, obs.reference
        dx, dy = r.pose.x - p.x, r.pose.y - p.y
        c, s = math.cos(p.theta), math.sin(p.theta)
        return np.array([c * dx + s * dy, -s * dx + c * dy, _wrap(r.pose.theta - p.theta), obs.wheel_speeds.left,
                         obs.wheel_speeds.right, r.twist.v, r.twist.omega], dtype=np.float32)

    def _close_episode(self):
        link, self._link = self._link, None
        if link is None:
            return
        link.closed = True
        link.to_sim.put(None)
        link.thread.join(timeout=10)


class _Link:
    def __init__(self):
        self.to_env = queue.Queue()
        self.to_sim = queue.Queue()
        self.sim = None
        self.thread = None
        self.controller = None
        self.closed = False
        self.ended = False
        self.last_obs = None


def _drive(link):
    try:
        while not link.sim.done:
            link.sim.tick()
        link.to_env.put(("end", None, None))
    except Exception as e:  # noqa: BLE001  (handed to the env's thread)
        if not link.closed:
            link.to_env.put(("error", e, None))


# Subclass of trackbench.Controller defined lazily (the package imports this module first).
def _Adapter(inner):
    from . import Controller

    class _EnvController(Controller):
        def __init__(self):
            pass

        def step(self, obs):
            return inner.step(obs)

    return _EnvController()
