# A fixed cell for the Panda of example-robot-data (collision_scene_file): the same objects as
# visualization_msgs/Marker, in the base frame (panda_link0) unless frame_id says otherwise.
# type: CUBE (scale: the sides), SPHERE (scale x = y = z: the diameter) or CYLINDER (scale x = y:
# the diameter, z: the height, along the object's z); position [m]; orientation x, y, z, w.
objects:
  - {ns: bench, id: 0, type: CUBE, position: [0.5, 0.0, -0.03], scale: [0.8, 1.2, 0.06]}
  - {ns: wall, id: 0, type: CUBE, position: [-0.45, 0.0, 0.5], orientation: [0, 0, 0, 1], scale: [0.05, 1.2, 1.0]}
  - {ns: bin, id: 0, type: CYLINDER, position: [0.45, 0.4, 0.1], scale: [0.2, 0.2, 0.2]}
