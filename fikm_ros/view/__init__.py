"""fikm_view's ROS-free parts: the URDF's visuals, the 3D scene, the control panel."""
