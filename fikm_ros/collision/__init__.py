"""Collision avoidance: the arm's shapes, the allowed-collision matrix, the scene, the damper.

ROS-free, over coal (distances and witness points). The controller's guard stage
(:mod:`fikm_ros.collision.guard`) limits each step so that only motion toward an obstacle
is slowed.
"""
