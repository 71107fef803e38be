"""The paper's polar-coordinates law (Cornejo et al. 2018, eqs 18-23) written in Python.

A line-for-line port of controllers/polar.cpp and wrap_angle (core/kinematics.cpp), with the same
arithmetic in the same order and the same C library functions (math.remainder and math.atan2 give
the C library's results; hypot is taken from numpy, see below), so a run with it gives the built-in `polar`'s trajectory.csv
(tests/python/test_cli.py compares the two byte for byte on the paper's circle).

Use it from a scenario (examples/python/circle_py_polar.yaml):

    plugins: [polar.py]
    controller: {name: py_polar, k_rho: 0.2, k_alpha: 0.39, k_beta: -0.1}
"""

import math

import numpy as np

import trackbench

# std::hypot is glibc's hypot; Python's math.hypot is its own algorithm and differs from it in the
# last bit for about 0.6 % of arguments (enough to move a pose by 1e-15 m after a few hundred ticks).
# numpy.hypot calls the C library's, so the port's arithmetic is the built-in's bit for bit.
_hypot = np.hypot


def wrap_angle(angle_rad):
    # remainder() maps to [-pi, pi]; fold -pi onto +pi so the range is (-pi, pi].
    wrapped = math.remainder(angle_rad, 2.0 * math.pi)
    if wrapped <= -math.pi:
        wrapped += 2.0 * math.pi
    return wrapped


def polar_coordinates(robot, target):
    """Eqs 18-20 with the goal frame at the target: (rho, alpha, beta)."""
    dx = target.x - robot.x
    dy = target.y - robot.y
    rho = float(_hypot(dx, dy))
    if rho == 0.0:
        return rho, 0.0, wrap_angle(target.theta - robot.theta)
    bearing = math.atan2(dy, dx)
    return rho, wrap_angle(bearing - robot.theta), wrap_angle(target.theta - bearing)


def polar_law(rho, alpha, beta, k_rho, k_alpha, k_beta, reverse):
    """Eqs 22, 23: v = k_rho rho, omega = k_alpha alpha + k_beta beta (backwards when asked)."""
    if reverse and abs(alpha) > math.pi / 2.0:
        alpha_back = wrap_angle(alpha - math.pi)
        beta_back = wrap_angle(beta + math.pi)
        return -k_rho * rho, k_alpha * alpha_back + k_beta * beta_back
    return k_rho * rho, k_alpha * alpha + k_beta * beta


class PyPolar(trackbench.Controller):
    name = "py_polar"
    summary = "the paper's polar-coordinates law (eqs 18-23) in Python, a port of the built-in polar"
    params = [
        trackbench.Param.number("k_rho", 0.2, "1/s", "v = k_rho rho (eq 22); paper eq 30: 0.2. Must be > 0"),
        trackbench.Param.number("k_alpha", 0.39, "1/s",
                                "weight of the bearing alpha in omega (eq 23); paper: 0.39. Must exceed k_rho"),
        trackbench.Param.number("k_beta", -0.1, "1/s",
                                "weight of beta (the target heading) in omega (eq 23); paper: -0.1. Must be < 0"),
        trackbench.Param.boolean("reverse", False,
                                 "drive backwards when the target is behind (|alpha| > pi/2) instead of turning "
                                 "round; off in the paper"),
    ]

    @classmethod
    def check(cls, p):
        """Siegwart's local stability conditions, worded as the built-in's."""
        if not p["k_rho"] > 0.0:
            return f"k_rho: Siegwart's stability condition k_rho > 0 fails ({p['k_rho']:g})"
        if not p["k_beta"] < 0.0:
            return f"k_beta: Siegwart's stability condition k_beta < 0 fails ({p['k_beta']:g})"
        if not p["k_alpha"] - p["k_rho"] > 0.0:
            return (f"k_alpha: Siegwart's stability condition k_alpha - k_rho > 0 fails "
                    f"({p['k_alpha']:g} - {p['k_rho']:g})")
        return None

    def __init__(self, params, setup):
        super().__init__(params, setup)
        self.gains = (params["k_rho"], params["k_alpha"], params["k_beta"])
        self.reverse = params["reverse"]

    def step(self, obs):
        rho, alpha, beta = polar_coordinates(obs.pose, obs.reference.pose)
        v, omega = polar_law(rho, alpha, beta, *self.gains, self.reverse)
        return trackbench.Twist(v, omega)
