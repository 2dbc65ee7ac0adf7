"""Command-line tools of rehab_control (ROS-free)."""
