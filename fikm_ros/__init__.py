"""fikm_ros: teleoperation inverse kinematics by the Fuzzy Inverse Kinematic Mapping (FIKM).

The core (kinematics, fuzzy, mapping, gain, controller, sim) imports numpy, PyYAML and yourdfpy
only; the ROS nodes in ``fikm_ros.nodes`` are thin drivers over
:class:`fikm_ros.controller.Controller`.
"""

__version__ = '0.1.0'
