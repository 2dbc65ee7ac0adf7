# Per-joint actuator command. A driver (or lopes_sim / knee_sim) applies it until the next one
# arrives; a stale stream (older than the driver's command timeout) puts the joint in MODE_OFF.
#
# header.stamp: stamp of the state sample this command answers (the lockstep key).
# header.frame_id: unused (joint space).

uint8 MODE_OFF=0              # safe state: zero joint torque; value ignored
uint8 MODE_TORQUE=1           # value: joint torque reference [N*m]
uint8 MODE_MOTOR_VELOCITY=2   # value: motor velocity reference, joint side [rad/s] (SEA drives)

std_msgs/Header header
string[] name                 # joint names, same spelling as sensor_msgs/JointState
uint8[] mode                  # one MODE_* per joint
float64[] value               # one value per joint, unit given by mode
