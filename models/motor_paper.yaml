# The identified DC-motor model of Cornejo et al. 2018, section V, one per wheel:
#   x(k+1) = G x(k) + H u(k),  y(k) = C x(k) + D u(k),  sample time Ts.
# u: motor input, a normalised voltage expressed as a commanded wheel speed [rad/s].
# y: wheel speed [rad/s].
#
# C = [1 0], not the paper's printed C = [0 1]: with [0 1] the DC gain from u to y is zero
# ((I - G)^-1 H = [1, 0]'), so a step of voltage would leave the wheel at rest. G and H are,
# to the paper's rounding, the 10 ms zero-order-hold discretisation of
# wn^2 / (s^2 + 2 zeta wn s + wn^2) with wn = 87.7 rad/s, zeta = 0.049, whose first state is the
# speed (unit DC gain) and whose second is its derivative. So state 1 is the wheel speed.
# Any scenario can override these keys under motor: (see docs/scenario-keys.md).
G: [[0.6494, 0.0084], [-64.6204, 0.5769]]
H: [0.3506, 64.6204]
C: [1.0, 0.0]
D: 0.0
Ts_s: 0.01
