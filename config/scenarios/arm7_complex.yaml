description: "Sec. IV-D.3 (Eq. 36-37): a 0.30 x 0.36 m rectangle in the x-z plane, four laps with sharp corners, 5.28 m in 12.6 s"
robot: arm_7dof
path: {type: polyline, from: start, points: [[0.5, -0.6, 0.6], [0.5, -0.6, 0.24], [0.2, -0.6, 0.24], [0.2, -0.6, 0.6]], repeat: 4}
duration: 12.6
paper: {e_max_cm: 1.98, e_avg_cm: 0.70, e_ss_cm: 0.08}
