"""Legged robots: the central pattern generator (:mod:`.cpg`), the A1's legs as CML arms (:mod:`.quadruped`),
the walk (:mod:`.walk`) and its PyBullet simulation (:mod:`.simulation`)."""
