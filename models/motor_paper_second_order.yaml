# The paper's motor (Cornejo et al. 2018, section V) as a second-order speed response,
#   y/u = dc_gain wn^2 / (s^2 + 2 zeta wn s + wn^2),
# discretised with the zero-order hold at whatever control.period_s the scenario runs
# (models/motor_paper.yaml is the same motor sampled at 10 ms). wn and zeta are printed in
# paper-notes as 87.7 rad/s and 0.049; 87.715 and 0.04916, which round to those, give all six
# printed entries of G and H at 10 ms to their four decimals (tests/core/motor_forms_test.cpp).
# u: the commanded wheel speed [rad/s] (a normalised voltage); y: the wheel speed [rad/s];
# states: x1 = wheel speed, x2 = its time derivative, C = [1 0].
form: second_order
wn_radps: 87.715
zeta: 0.04916
dc_gain: 1.0
