# State of the adaptive-oscillator movement estimator of one joint.
# Report eqs. (2.1)-(2.3) (frequency learning) and (3.2)-(3.6) (offset, amplitude, estimates).
#
# header.stamp: stamp of the joint-state sample the estimate was computed from.

std_msgs/Header header
string joint_name                       # joint whose angle is the teaching signal
float64[] frequency_rad_s               # learned frequency omega_i of each oscillator [rad/s]
float64[] amplitude_rad                 # learned amplitude alpha_i of each oscillator [rad]
float64 offset_rad                      # learned offset alpha_0 [rad]
float64 phase_rad                       # phase of the first oscillator, in [0, 2*pi) [rad]
float64 estimated_angle_rad             # theta_hat, eq. (3.4) [rad]
float64 estimated_velocity_rad_s        # d(theta_hat)/dt, eq. (3.5) [rad/s]
float64 estimated_acceleration_rad_s2   # d2(theta_hat)/dt2, eq. (3.6) [rad/s^2]
