# sim_arm_node parameters: the defaults the node declares, and their documentation.
sim_arm_node:
  ros__parameters:
    robot: arm_7dof             # bundled name or DH .yaml path; or robot_description below; both empty: from the topic
    robot_description: ''       # URDF XML
    robot_description_topic: robot_description  # with robot and robot_description empty: the URDF from this topic (std_msgs/String, transient local)
    base_link: base_link        # the chain's base link
    tip_link: tool0             # the chain's tip link
    rate_hz: 100.0              # joint_states rate [Hz]
    thread_priority: 50         # the node's loop (its executor's thread) under SCHED_FIFO at this priority, as a real arm's controller runs (needs CAP_SYS_NICE or an rtprio limit, else a warning); 0: normal scheduling
    initial_positions: []       # [rad | m] per joint; empty: the robot's home
    dynamics: ideal             # ideal (follows the command) | lag (first order) | physics (the URDF in MuJoCo under position servos; collision_objects become static bodies)
    tau_s: 0.05                 # time constant of the lag [s]
    latency_s: 0.0              # transport delay [s] on the commands received and on the joint_states published
    markers: true               # publish ~/markers (visualization_msgs/MarkerArray)
    servo_kp: []                # physics: position gain [N m/rad] one for all joints or one per joint; empty: effort / 0.05 rad
    servo_kd: []                # physics: damping [N m s/rad]; empty: critical for each joint's inertia at the start
    gravity_compensation: true  # physics: the servos' controller holds the links' weight (as Franka's and UR's do)
