description: "Sec. IV-D.2 (Eq. 34-35): 0.96 of a circle r = 0.6 m about (0.5, 0.5), 3.63 m in 3 s"
robot: planar_4dof
seed_q: [-0.6, 0.6, 0.6, 0.6]
path: {type: arc, center: [0.5, 0.5], u: [1, 0], v: [0, 1], radius: 0.6, start_angle: -1.5708, sweep: 6.05}
duration: 3.0
paper: {e_max_cm: 3.49, e_avg_cm: 1.06, e_ss_cm: 0.00}
