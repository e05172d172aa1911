# PUMA 560, standard DH (Corke's Robotics Toolbox values): only a2, a3, d3, d4 are non-zero.
name: puma560
description: PUMA 560 (6-DOF), full pose task, for the Table IV comparison
task: pose
base_frame: base_link
tip_frame: tool0
joints:
  - {name: joint1, a: 0.0, alpha: 1.570796326795, d: 0.0, theta: 0.0, lower: -2.7925, upper: 2.7925, velocity: 3.0}
  - {name: joint2, a: 0.4318, alpha: 0.0, d: 0.0, theta: 0.0, lower: -0.7854, upper: 3.9270, velocity: 3.0}
  - {name: joint3, a: 0.0203, alpha: -1.570796326795, d: 0.15005, theta: 0.0, lower: -3.9270, upper: 0.7854, velocity: 3.0}
  - {name: joint4, a: 0.0, alpha: 1.570796326795, d: 0.4318, theta: 0.0, lower: -1.9199, upper: 2.9671, velocity: 4.0}
  - {name: joint5, a: 0.0, alpha: -1.570796326795, d: 0.0, theta: 0.0, lower: -1.7453, upper: 1.7453, velocity: 4.0}
  - {name: joint6, a: 0.0, alpha: 0.0, d: 0.0, theta: 0.0, lower: -4.6426, upper: 4.6426, velocity: 4.0}
home: [0.0, 0.7854, -2.3562, 0.0, 0.7854, 0.0]
