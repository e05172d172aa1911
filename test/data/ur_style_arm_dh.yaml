# The UR e-series DH table of the same geometry as ur_style_arm.urdf (base_link_inertia frame).
name: ur_style_arm_dh
task: pose
joints:
  - {name: shoulder_pan_joint, a: 0.0, alpha: 1.570796327, d: 0.1625, lower: -6.28, upper: 6.28, velocity: 3.14}
  - {name: shoulder_lift_joint, a: -0.425, alpha: 0.0, d: 0.0, lower: -6.28, upper: 6.28, velocity: 3.14}
  - {name: elbow_joint, a: -0.3922, alpha: 0.0, d: 0.0, lower: -3.14, upper: 3.14, velocity: 3.14}
  - {name: wrist_1_joint, a: 0.0, alpha: 1.570796327, d: 0.1333, lower: -6.28, upper: 6.28, velocity: 6.28}
  - {name: wrist_2_joint, a: 0.0, alpha: -1.570796327, d: 0.0997, lower: -6.28, upper: 6.28, velocity: 6.28}
  - {name: wrist_3_joint, a: 0.0, alpha: 0.0, d: 0.0996, lower: -6.28, upper: 6.28, velocity: 6.28}
