description: "Sec. IV-C.2: large step from the stretched (1.5, 0) to (0, 1.0), two redundant DOF"
robot: planar_4dof
start_q: [0.0, 0.0, 0.0, 0.0]
path: {type: step, to: [0.0, 1.0]}
duration: 1.0
settle: 0.0
