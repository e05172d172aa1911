"""Recording runs to MCAP (ROS 2 bags), reading them back, replay and comparison."""
