# Two-link planar arm of the paper's Sec. IV-C/D: reach 1.5 m, home fully stretched at (1.5, 0).
name: planar_2dof
description: 2-DOF planar manipulator (links 0.75 m + 0.75 m), task xy
task: xy
base_frame: base_link
tip_frame: tool0
# Standard DH: a, d [m]; alpha, theta [rad]; limits [rad]; velocity [rad/s].
joints:
  - {name: joint1, a: 0.75, alpha: 0.0, d: 0.0, theta: 0.0, lower: -3.14159, upper: 3.14159, velocity: 10.0, acceleration: 100.0}
  - {name: joint2, a: 0.75, alpha: 0.0, d: 0.0, theta: 0.0, lower: -3.14159, upper: 3.14159, velocity: 10.0, acceleration: 100.0}
home: [0.0, 0.0]
