# sim_arm_node parameters: the defaults the node declares, and their documentation.
sim_arm_node:
  ros__parameters:
    robot: arm_7dof             # bundled name or DH .yaml path; or robot_description below; both empty: from the topic
    robot_description: ''       # URDF XML
    robot_description_topic: robot_description  # with robot and robot_description empty: the URDF from this topic (std_msgs/String, transient local)
    base_link: base_link        # the chain's base link
    tip_link: tool0             # the chain's tip link
    rate_hz: 100.0              # joint_states rate [Hz]
    initial_positions: []       # [rad | m] per joint; empty: the robot's home
    dynamics: ideal             # ideal (follows the command) | lag (first order)
    tau_s: 0.05                 # time constant of the lag [s]
    latency_s: 0.0              # transport delay [s] on the commands received and on the joint_states published
    markers: true               # publish ~/markers (visualization_msgs/MarkerArray)
