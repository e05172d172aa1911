description: "Sec. IV-D.3 (Eq. 40-41, Table III): straight line (0.2, -0.6, 0.6) -> (0.7, -0.35, -0.15), 93.5 cm in 10.0 s"
robot: arm_7dof
path: {type: line, from: start, to: [0.7, -0.35, -0.15]}
duration: 10.0
paper: {e_max_cm: 1.10, e_avg_cm: 0.59, e_ss_cm: 0.09}
