description: "Sec. IV-C.1: large step from the stretched (1.5, 0) to the singular (0, 1.5)"
robot: planar_2dof
start_q: [0.0, 0.0]
path: {type: step, to: [0.0, 1.5]}
duration: 1.0
settle: 0.0
