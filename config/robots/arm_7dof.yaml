# A 7-DOF arm (shoulder 3 DOF, elbow, wrist 3 DOF) for the paper's Sec. IV-D.3: the theta
# offsets put the end-effector at (0.2, -0.6, 0.6) m with every joint at zero, elbow bent.
# Eq. 8 reach bound: 0.3 + 0.5 + 0.5 + 0.2 = 1.5 m.
name: arm_7dof
description: 7-DOF redundant arm, position task xyz (4 redundant DOF)
task: xyz
base_frame: base_link
tip_frame: tool0
joints:
  - {name: joint1, a: 0.0, alpha: -1.570796326795, d: 0.3, theta: -1.249045770000, lower: -2.9, upper: 2.9, velocity: 2.5}
  - {name: joint2, a: 0.0, alpha: 1.570796326795, d: 0.0, theta: -0.023692310000, lower: -2.0, upper: 2.0, velocity: 2.5}
  - {name: joint3, a: 0.0, alpha: -1.570796326795, d: 0.5, theta: 0.0, lower: -2.9, upper: 2.9, velocity: 2.5}
  - {name: joint4, a: 0.0, alpha: 1.570796326795, d: 0.0, theta: 1.727077500000, lower: -2.0, upper: 2.0, velocity: 2.5}
  - {name: joint5, a: 0.0, alpha: -1.570796326795, d: 0.5, theta: 0.0, lower: -2.9, upper: 2.9, velocity: 3.0}
  - {name: joint6, a: 0.0, alpha: 1.570796326795, d: 0.0, theta: 0.6, lower: -2.0, upper: 2.0, velocity: 3.0}
  - {name: joint7, a: 0.0, alpha: 0.0, d: 0.2, theta: 0.0, lower: -2.9, upper: 2.9, velocity: 3.0}
home: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
