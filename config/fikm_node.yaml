# fikm_node parameters: the defaults the node declares, and their documentation.
# Use with: ros2 run fikm_ros fikm_node --ros-args --params-file config/fikm_node.yaml
fikm_node:
  ros__parameters:
    # Robot: a bundled name (arm_7dof, planar_2dof, planar_4dof, puma560) or a DH .yaml path,
    # or leave it empty and set robot_description (URDF XML) with base_link and tip_link,
    # or leave both empty to take the URDF from robot_description_topic.
    robot: arm_7dof             # a bundled name or a DH .yaml / .urdf path
    robot_description: ''       # URDF XML, as robot_state_publisher takes it
    robot_description_topic: robot_description  # with robot and robot_description empty: the URDF from this topic (std_msgs/String, transient local)
    base_link: base_link        # the chain's base link (targets are in its frame by default)
    tip_link: tool0             # the chain's tip link (the end-effector)
    task: ''                    # xy | xyz | pose; empty: the robot's default
    rules_path: ''              # a `fikm rules -o` file; empty: generate at start-up
    # Loop
    preset: ''                  # paper: the paper's configuration, for reproduction (mode indirect, one step a cycle with the Sec. II-F gain read as average, the measured loop, no feed-forward, acceleration limits, error cap or stall hold); a parameter given another value than its default wins
    rate_hz: 50.0               # control rate f_c [Hz] (Eq. 31)
    thread_priority: 50         # the cycle's thread under SCHED_FIFO at this priority, as ros2_control's controller_manager (needs CAP_SYS_NICE or an rtprio limit, else a warning); 0: normal scheduling
    mode: indirect              # indirect (Eq. 28-30) | direct (Eq. 14-15) | indirect-rules | dls | pinv | transpose
    iterations: 50              # mode indirect, beyond the paper: iterate the mapping up to this many times a cycle on the arm's model, within the joint limits, to converge (fikm_ros/converge.py); 1: the paper's one step a cycle with the adaptive gain
    wrist_band_rad: 0.2         # with iterations, the pose task: the hand's orientation may trail the target's by up to this [rad] where turning it exactly would take a joint faster than wrist_speed, as near a wrist singularity (the wrist then passes through it instead of spinning round it; fikm_ros/converge.py); 0: exact every cycle
    wrist_speed: 0.5            # [rad/s] that bound
    adaptive_gain: true         # Sec. II-F gain (Table I)
    oscillation_suppression: true   # Fig. 6
    filters: true               # Eq. 26-27 low-pass filters
    gain_reading: relative      # Fig. 5 read as: relative (e / ten-cycle mean: scale-free) | average (the mean in metres on fixed peaks: paper mode) | relative-present | above-mean
    feedforward: false          # beyond the paper: the target's velocity (a twist's, or a pose stream's) as feed-forward
    anticipate_s: 0.0           # with feedforward: aim this far ahead along the target's velocity [s]; about the arm's tau + 2 latency (0: off); auto: the arm's delay as measured on line (arm_latency_s + arm_lag_s, at most 0.5 s)
    # Beyond the paper, for arms that lag and answer late (README "Real arms").
    loop: commanded             # commanded: step from the last command, re-synced to the arm | measured: from the measured joints (the paper's)
    settle_gain: 2.0            # commanded: once converged and the arm at rest, its measured tip's error shifts the goal at this rate [1/s], so an arm that sags (a physics arm without gravity compensation) settles on the target (0: off)
    max_lead_s: 0.5             # commanded: the command leads the measured joints by at most this at each joint's velocity limit [s] (0: no bound)
    acceleration_limits: [10.0] # [rad/s^2] one for all joints or one per joint; a robot file's limit wins; [] or [0.0]: off
    position_limits: true       # keep commands inside the joint limits less limit_margin
    velocity_limits: true       # scale steps under each joint's velocity limit, keeping direction
    limit_margin: 0.01          # [rad] or [m]
    converged_tolerance: 0.0005 # [m]: below this the status says CONVERGED
    damping: 0.05               # lambda of the dls mode
    max_error_m: 0.1            # beyond the paper: error fed to the mapping capped at this [m] (0: off)
    stall_cycles: 25            # beyond the paper: hold as UNREACHABLE after this many cycles without progress (0: off)
    # Collisions (README "Collisions"): the arm keeps clear of itself and of the scene
    collision: auto             # auto: a URDF's <collision> shapes (a DH robot has none) | true: also capsules along a DH robot's links | false: off
    collision_mode: approach    # approach: only motion toward an obstacle is limited | scale: MoveIt Servo's law, the whole motion slowed near one
    collision_detection_distance: 0.1  # pairs nearer than this are checked [m]
    scene_min_distance: 0.02    # the arm keeps this far from the scene's objects [m] (scale: MoveIt's scene_collision_proximity_threshold)
    self_min_distance: 0.01     # and its links this far from each other [m] (scale: MoveIt's self_collision_proximity_threshold)
    collision_gain: 10.0        # approach: a pair's gap beyond its minimum closes by at most this fraction per second [1/s]
    collision_deceleration: 2.0 # approach: and no faster than it can brake at this [m/s^2]
    collision_allow: []         # link pairs never checked, besides the generated matrix's: ["panda_hand panda_link5", ...] (fikm collisions ROBOT prints the matrix)
    collision_scene_file: ''    # a YAML of scene objects (config/scenes/*.yaml), for a fixed cell; the collision_objects topic (visualization_msgs/MarkerArray) adds to it
    collision_capsule_radius: 0.05  # collision: true on a DH robot: the capsules' radius [m]
    # Inputs
    target_timeout_s: 0.5       # a pose target older than this holds [s]
    twist_timeout_s: 0.1        # a twist or joystick stream older than this brakes [s], as MoveIt Servo's incoming_command_timeout (0: target_timeout_s)
    joint_state_timeout_s: 0.5  # joint states older than this stop the commands [s]
    twist_max_lead_m: 0.05      # an integrated twist target stays this close to the arm [m]
    stamp_check: stamp          # stamp: a target's age counts from its header stamp | receive: from when it arrived (unsynchronised hosts)
    speed_scale: 1.0            # in (0, 1], settable while the node runs: scales the joystick, spacemouse and twist velocities and the joint velocity limits
    motion_scale: 1.0           # device_pose: while the clutch is engaged the target moves this many times the device's displacement since engagement
    rotation_scale: 1.0         # device_pose: ... and turns this many times the device's turn (the pose task; 0: position only)
    clutch_button: -1           # a joy button that works the clutch of device_pose (-1: only the clutch topic, std_msgs/Bool)
    # Outputs
    commands_topic: ''          # also publish positions as std_msgs/Float64MultiArray here (ros2_control forward_position_controller)
    command_joint_names: []     # the controller's joint order for commands_topic and trajectory_topic; empty: the chain's
    trajectory_topic: ''        # also publish trajectory_msgs/JointTrajectory here (joint_trajectory_controller): one point a cycle ahead
    diagnostics_period_s: 1.0   # publish diagnostic_msgs/DiagnosticArray on /diagnostics this often [s] (0: off)
    record_path: ''             # MCAP file or directory to record the run to; empty: off
    record_split_mb: 0.0        # start a new file <name>_NNNN.mcap when this one passes this size [MB] (0: never)
    record_split_s: 0.0         # ... or this duration [s] (0: never); fikm bag info / replay / compare read the folder as one run
    # Joystick (sensor_msgs/Joy), like teleop_twist_joy; -1 = not used. Xbox-style layout.
    joy:
      profile: ''               # '': the axes and buttons below (an Xbox layout) | spacenav: a 3D mouse under spacenav_node (axes 0-5, no deadman, turbo on button 1)
      deadband: 0.0             # deflections below this (of 1) count as zero, the rest rescaled (spacenav: 0.1 unless set)
      axis_linear: {x: 1, y: 0, z: 4}          # the axis index moving along x, y, z (-1: none)
      axis_angular: {roll: 6, pitch: 7, yaw: 3}  # the axis index turning about x, y, z (-1: none)
      scale_linear: 0.2         # [m/s] at full deflection
      scale_angular: 0.5        # [rad/s] at full deflection
      scale_linear_turbo: 0.6   # [m/s] at full deflection with the turbo button
      scale_angular_turbo: 1.5  # [rad/s] at full deflection with the turbo button
      enable_button: 4          # deadman (LB): released means hold
      enable_turbo_button: 5    # RB
      frame: base               # base: the stick (and spacenav/twist) moves along the base axes | tip: along the tool's own
