description: "Sec. IV-D.2 (Eq. 34-35): two turns of a circle r = 0.289 m about (0.75, 0), mid-reach, 3.63 m in 3 s"
# The paper gives the length and duration only. The circle is centred at half the 1.5 m reach
# and stays 0.46 to 1.04 m from the base. That keeps it clear of the base, where the arm must
# fold, and of the reach boundary, where no joint moves the tip radially. Sec. V-A says curved
# paths are easier to track than straight lines. Two turns give the length. The path starts at
# the point nearest the base, with joints 2-4 bent the same way (seed_q). README, "Reproducing
# the paper", shows how ē varies with the start and placement. The circle used before, r = 0.6 m
# about (0.5, 0.5), passed 0.11 m and 1.31 m from the base; it gave ē 2.2 cm.
robot: planar_4dof
seed_q: [-0.6, 0.6, 0.6, 0.6]
path: {type: arc, center: [0.75, 0.0], u: [1, 0], v: [0, 1], radius: 0.289, start_angle: 3.14159265, sweep: 12.5606}
duration: 3.0
paper: {e_max_cm: 3.49, e_avg_cm: 1.06, e_ss_cm: 0.00}
