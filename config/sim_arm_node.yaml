# sim_arm_node parameters: the defaults the node declares, and their documentation.
sim_arm_node:
  ros__parameters:
    robot: arm_7dof             # bundled name or DH .yaml path; or robot_description below
    robot_description: ''       # URDF XML
    base_link: base_link
    tip_link: tool0
    rate_hz: 100.0              # joint_states rate [Hz]
    initial_positions: []       # [rad | m] per joint; empty: the robot's home
    dynamics: ideal             # ideal (follows the command) | lag (first order)
    tau_s: 0.05                 # time constant of the lag [s]
    latency_s: 0.0              # transport delay [s] on the commands received and on the joint_states published
    markers: true               # publish ~/markers (visualization_msgs/MarkerArray)
