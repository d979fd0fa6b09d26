"""Obstacles: a planar arm's scene file (:mod:`.planar`), the spheres and boxes about a 3D arm (:mod:`.spatial`),
and a 3D scene's sections by the plane an arm moves in (:mod:`.sections`)."""
