description: "Sec. IV-D.3 (Eq. 38-39): half a circle of r = 0.1 m in the x-z plane from home, 31.55 cm in 4 s"
robot: arm_7dof
path: {type: arc, center: [0.3, -0.6, 0.6], u: [1, 0, 0], v: [0, 0, 1], radius: 0.1, start_angle: 3.14159265, sweep: -3.155}
duration: 4.0
paper: {e_max_cm: 0.71, e_avg_cm: 0.45, e_ss_cm: 0.09}
