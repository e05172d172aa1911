# fikm_view parameters: the defaults the node declares, and their documentation.
# Use with: ros2 run fikm_ros fikm_view --ros-args --params-file config/fikm_view.yaml
fikm_view:
  ros__parameters:
    # Robot, as fikm_node takes it: a bundled name or a DH .yaml / .urdf path, or leave it
    # empty and set robot_description, or leave both empty to take it from the topic.
    robot: arm_7dof             # a bundled name or a DH .yaml / .urdf path
    robot_description: ''       # URDF XML, as robot_state_publisher takes it
    robot_description_topic: robot_description  # with robot and robot_description empty: the URDF from this topic (std_msgs/String, transient local)
    base_link: base_link        # the chain's base link (the scene's world frame)
    tip_link: tool0             # the chain's tip link (where the gizmo starts)
    task: ''                    # xy | xyz | pose; empty: the robot's default (pose: the gizmo turns too)
    # The web page
    host: 127.0.0.1             # the address to serve on (0.0.0.0: every interface)
    port: 8080                  # http://host:port/
    fikm_node: /fikm_node       # the fikm_node whose ~/target, ~/status, ~/pause and ~/reset the view uses
    view_rate_hz: 30.0          # redraw the arm at most this often [Hz] (joint_states may come faster)
    trail_length: 250           # the tip's trail: this many of the last drawn tip positions
