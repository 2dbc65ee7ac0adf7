# Simulation ground truth of the knee orthosis and its wearer that hardware cannot measure.
# Published by knee_sim under sim/ for evaluation only; controllers must not subscribe to it.

std_msgs/Header header
float64 human_torque_nm                 # wearer's voluntary knee torque u_h [N*m]
float64 desired_angle_rad               # wearer's intended knee angle [rad]
float64 movement_frequency_rad_s        # true frequency of the intended movement [rad/s]
float64 movement_phase_rad              # true phase of the intended movement, [0, 2*pi) [rad]
float64 shank_angle_rad                 # shank angle (differs from the orthosis by cuff strain) [rad]
float64 interaction_force_true_n        # cuff force without sensor noise [N]
float64 motor_torque_applied_nm         # joint torque the motor applied after saturation [N*m]
