# The terms that make up one knee_assistance torque command (report §4.1, eqs. (3.7)-(3.8)).
#
# header.stamp: same stamp as the rehab_msgs/ActuatorCommand it explains.

std_msgs/Header header
string mode                             # off | transparent | assist
float64 compensation_torque_nm          # gravity + dry friction compensation [N*m]
float64 force_loop_torque_nm            # PI interaction-force loop [N*m]
float64 assist_torque_nm                # u_aug = K * u_hat_human, eq. (3.8) [N*m]
float64 total_torque_nm                 # commanded torque after limits [N*m]
bool clamped                            # torque limit active on this sample
bool rate_limited                       # torque-rate limit active on this sample
bool oscillator_stale                   # assist term dropped: oscillator stream stale
