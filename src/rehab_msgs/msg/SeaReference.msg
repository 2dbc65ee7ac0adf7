# Per-joint reference for the SEA torque controller (rehab_control sea_torque_controller).
# Produced by joint_impedance (or any reference generator); the controller echoes the reference
# it actually applied (after clamping and fallbacks) on ~/applied_reference with the same type.
#
# Control law per mode (thesis eq. (2.5)-(2.6), Fig. 2.4):
#   MODE_ZERO_TORQUE: tau_L,ref = 0 (transparent); all values ignored.
#   MODE_TORQUE:      tau_L,ref = torque_nm.
#   MODE_IMPEDANCE:   tau_L,ref = torque_nm + stiffness (angle_ref - angle)
#                                 + damping (velocity_ref - velocity).
# Joints of the controller that are not named here get MODE_ZERO_TORQUE.
#
# header.stamp: the (sim) time the reference is meant for. The controller uses the newest
#   reference stamped at or before the state it answers; one older than its
#   reference_timeout_s counts as stale and every joint falls back to zero torque.
# header.frame_id: unused (joint space).

uint8 MODE_ZERO_TORQUE=0
uint8 MODE_TORQUE=1
uint8 MODE_IMPEDANCE=2

std_msgs/Header header
string[] name                  # joint names, same spelling as sensor_msgs/JointState
uint8[] mode                   # one MODE_* per joint
float64[] torque_nm            # torque reference or impedance feedforward [N*m]
float64[] angle_ref_rad        # impedance reference angle [rad]
float64[] velocity_ref_rad_s   # impedance reference velocity [rad/s]
float64[] stiffness_nm_rad     # impedance stiffness P [N*m/rad]
float64[] damping_nm_s_rad     # impedance damping D [N*m*s/rad]
