# An example permanent-magnet DC gear motor in physical parameters (not the paper's motor: a
# 12 V hobby gear motor of the size that drives a 0.06 m wheel). trackbench discretises it with
# the zero-order hold at control.period_s. The input keeps the paper's meaning, a normalised
# voltage in rad/s of commanded wheel speed: V = u N (R b + Kt Ke) / Kt, so the model has unit DC
# gain, and the supply limit becomes |u| <= voltage_limit_V Kt / (N (R b + Kt Ke)) = 11.9 rad/s
# here (docs/identification.md). States: x1 = wheel speed [rad/s], x2 = armature current [A].
form: dc_motor
R_ohm: 2.0           # armature resistance
L_H: 0.0005          # armature inductance
Kt_Nm_per_A: 0.05    # torque constant
Ke_V_s_per_rad: 0.05 # back-EMF constant
J_kg_m2: 2.0e-5      # rotor + wheel and gearbox reflected to the motor shaft
b_N_m_s: 1.0e-5      # viscous friction at the motor shaft
gear_ratio: 20.0
voltage_limit_V: 12.0
