"""ROS-free teleoperation loop: inputs, joystick mapping, and the one Teleop object."""
