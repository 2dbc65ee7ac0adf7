"""Offline analysis of recorded sessions (no ROS needed): columnar CDR reading, summary, plots, CSV."""
