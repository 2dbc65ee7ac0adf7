# Per-joint state of series elastic actuators (thesis eq. (2.3): tau_L = K (phi_A - phi_L)).
# Published by lopes_sim on /lopes/sea_state with the stamp of the matching /joint_states sample.
# Rotary joints use rad, rad/s, N*m; translational SEAs (pelvis_forward, pelvis_sideways) use
# m, m/s, N in the same fields. All quantities are on the joint side of the transmission.

std_msgs/Header header
string[] name                     # actuated joint names, as in sensor_msgs/JointState
float64[] motor_angle_rad         # drive-side spring end phi_A [rad] (m)
float64[] motor_velocity_rad_s    # motor velocity omega_A [rad/s] (m/s)
float64[] spring_deflection_rad   # phi_A - phi_L [rad] (m)
float64[] spring_torque_nm        # K (phi_A - phi_L), the torque on the joint [N*m] (N)
float64[] motor_torque_nm         # drive torque tau_A of the inner PI velocity loop [N*m] (N)
float64[] motor_velocity_ref_rad_s  # velocity reference the drive applied after clamping [rad/s] (m/s)
