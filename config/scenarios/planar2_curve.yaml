description: "Sec. IV-D.1 (Eq. 32-33): 1.27 turns of a circle r = 0.5 m about (0.55, 0.45), 3.99 m in 6 s"
robot: planar_2dof
seed_q: [-0.4, 1.8]
path: {type: arc, center: [0.55, 0.45], u: [1, 0], v: [0, 1], radius: 0.5, start_angle: -1.5708, sweep: 7.98}
duration: 6.0
paper: {e_max_cm: 2.27, e_avg_cm: 0.61, e_ss_cm: 0.00}
