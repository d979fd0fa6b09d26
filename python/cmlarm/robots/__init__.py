"""Arms read from URDF: a file's chain and its forward kinematics (:mod:`.urdf`), the arm built on that chain
(:mod:`.urdf_arm`, :func:`from_urdf`) and the named models (:mod:`.models`: UR5, Panda, the A1's legs)."""
