# Four-link planar arm of the paper's Sec. IV-C/D: two redundant DOF, reach 1.5 m.
name: planar_4dof
description: 4-DOF planar manipulator (4 links of 0.375 m), task xy
task: xy
base_frame: base_link
tip_frame: tool0
joints:
  - {name: joint1, a: 0.375, alpha: 0.0, d: 0.0, theta: 0.0, lower: -3.14159, upper: 3.14159, velocity: 10.0, acceleration: 100.0}
  - {name: joint2, a: 0.375, alpha: 0.0, d: 0.0, theta: 0.0, lower: -3.14159, upper: 3.14159, velocity: 10.0, acceleration: 100.0}
  - {name: joint3, a: 0.375, alpha: 0.0, d: 0.0, theta: 0.0, lower: -3.14159, upper: 3.14159, velocity: 10.0, acceleration: 100.0}
  - {name: joint4, a: 0.375, alpha: 0.0, d: 0.0, theta: 0.0, lower: -3.14159, upper: 3.14159, velocity: 10.0, acceleration: 100.0}
home: [0.0, 0.0, 0.0, 0.0]
