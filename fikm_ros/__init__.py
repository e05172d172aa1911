"""fikm_ros: teleoperation inverse kinematics by the Fuzzy Inverse Kinematic Mapping (FIKM).

The core (kinematics, fuzzy, mapping, gain, controller, sim) imports numpy, PyYAML and yourdfpy
only. Every driver (the simulator, ``fikm solve``, and the ROS nodes still to come) steps
:class:`fikm_ros.controller.Controller`.
"""

__version__ = '0.1.0'
