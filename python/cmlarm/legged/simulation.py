"""The A1 in PyBullet, headless (the ``sim`` extra): a plane, the robot from pybullet_data's ``a1/a1.urdf``, its
twelve leg joints under position control, the trunk's pose and the feet read back, frames rendered offscreen.

The joints are driven as an open-loop trot of the A1 walks in PyBullet: position control with a force of
33.5 N m, a position gain of 0.5 and a velocity gain of 1. The trunk's frame is the URDF's ``trunk`` link
(PyBullet reports a base at its centre of mass: the link's own frame is put back).
"""

from __future__ import annotations

from typing import List, Optional, Sequence, Tuple

import numpy as np

from .cpg import LEGS, number

FORCE = 33.5  #: N m, each joint motor's
POSITION_GAIN = 0.5
VELOCITY_GAIN = 1.0
START_HEIGHT = 0.32  #: m, the trunk's at the start, above the plane
MAX_FRAME_SIDE = 4096  #: pixels, a frame's width or height (the tiny renderer's image is held in memory)


def require_pybullet():
    """The pybullet module, or MissingPackage (a ValueError) naming the package and its install command."""
    from ..io.packages import MissingPackage

    try:
        import pybullet
        import pybullet_data  # noqa: F401 - the A1's URDF
    except ImportError:
        raise MissingPackage("sim: a simulated walk needs PyBullet, which is not installed: pip install 'cmlarm[sim]' "
                             "(pybullet, with numpy beside it)") from None
    return pybullet


class A1World:
    """One PyBullet world (DIRECT mode) with the A1 at rest on a plane; `physics_hz` its step rate."""

    def __init__(self, joint_names: Sequence[str], physics_hz: float = 500.0, friction: Optional[float] = None):
        p = require_pybullet()
        import pybullet_data

        number(physics_hz, "physics_hz", unit=" Hz")
        if friction is not None:
            number(friction, "friction", closed=True)
        self.p = p
        self.client = p.connect(p.DIRECT)
        c = self.client
        p.setAdditionalSearchPath(pybullet_data.getDataPath(), physicsClientId=c)
        p.setGravity(0, 0, -9.81, physicsClientId=c)
        p.setTimeStep(1.0 / physics_hz, physicsClientId=c)
        self.plane = p.loadURDF("plane.urdf", physicsClientId=c)
        self.robot = p.loadURDF("a1/a1.urdf", [0, 0, START_HEIGHT], physicsClientId=c)
        if friction is not None:
            p.changeDynamics(self.plane, -1, lateralFriction=friction, physicsClientId=c)
        by_name, links = {}, {}
        for j in range(p.getNumJoints(self.robot, physicsClientId=c)):
            info = p.getJointInfo(self.robot, j, physicsClientId=c)
            by_name[info[1].decode()] = j
            links[info[12].decode()] = j
        missing = [n for n in joint_names if n not in by_name]
        if missing:  # pragma: no cover - the leg models are read from the same file
            raise ValueError(f"the simulator's A1 has no joints {missing}")
        self.joints = [by_name[n] for n in joint_names]
        self.toes = [links[f"{leg}_toe"] for leg in LEGS]
        pos, orn = p.getDynamicsInfo(self.robot, -1, physicsClientId=c)[3:5]
        self._com_to_link = p.invertTransform(pos, orn)
        self.dt = 1.0 / physics_hz

    def reset(self, joint_targets: Sequence[float]) -> None:
        """The joints set to `joint_targets` (radians) at rest, the trunk back at its start."""
        p, c = self.p, self.client
        p.resetBasePositionAndOrientation(self.robot, [0, 0, START_HEIGHT], [0, 0, 0, 1], physicsClientId=c)
        for j, q in zip(self.joints, joint_targets):
            p.resetJointState(self.robot, j, float(q), 0.0, physicsClientId=c)
        self.command(joint_targets)

    def command(self, joint_targets: Sequence[float]) -> None:
        """The twelve joints' position targets (radians, in the order of the names given)."""
        n = len(self.joints)
        self.p.setJointMotorControlArray(self.robot, self.joints, self.p.POSITION_CONTROL,
                                         targetPositions=[float(q) for q in joint_targets], forces=[FORCE] * n,
                                         positionGains=[POSITION_GAIN] * n, velocityGains=[VELOCITY_GAIN] * n,
                                         physicsClientId=self.client)

    def step(self, n: int = 1) -> None:
        for _ in range(n):
            self.p.stepSimulation(physicsClientId=self.client)

    def trunk(self) -> Tuple[np.ndarray, np.ndarray, Tuple]:
        """(position (3,), roll-pitch-yaw (3,), the quaternion) of the trunk's frame in the world."""
        p = self.p
        com, orn = p.getBasePositionAndOrientation(self.robot, physicsClientId=self.client)
        pos, orn = p.multiplyTransforms(com, orn, *self._com_to_link)
        return np.array(pos), np.array(p.getEulerFromQuaternion(orn)), orn

    def speed(self) -> float:
        """The trunk's forward speed in the world's x, m/s."""
        return float(self.p.getBaseVelocity(self.robot, physicsClientId=self.client)[0][0])

    def feet(self) -> np.ndarray:
        """(4, 3) the toes' frames in the trunk's frame (FR, FL, RR, RL)."""
        p = self.p
        pos, _, orn = self.trunk()
        inv = p.invertTransform(pos.tolist(), orn)
        states = p.getLinkStates(self.robot, self.toes, computeForwardKinematics=True, physicsClientId=self.client)
        return np.array([p.multiplyTransforms(inv[0], inv[1], s[4], [0, 0, 0, 1])[0] for s in states])

    def frame(self, width: int = 320, height: int = 240) -> np.ndarray:
        """(height, width, 3) uint8: the robot from its side and a little ahead, the camera following the trunk."""
        for name, v in (("width", width), ("height", height)):
            if isinstance(v, bool) or not isinstance(v, int) or not 1 <= v <= MAX_FRAME_SIDE:
                raise ValueError(f"{name}: is {v!r}; a frame's side is an integer of 1..{MAX_FRAME_SIDE} pixels")
        p = self.p
        pos, _, _ = self.trunk()
        view = p.computeViewMatrixFromYawPitchRoll([float(pos[0]), float(pos[1]), 0.2], 1.1, 40, -20, 0, 2,
                                                   physicsClientId=self.client)
        proj = p.computeProjectionMatrixFOV(60, width / height, 0.05, 10, physicsClientId=self.client)
        img = p.getCameraImage(width, height, view, proj, renderer=p.ER_TINY_RENDERER, physicsClientId=self.client)
        return np.reshape(np.asarray(img[2], dtype=np.uint8), (height, width, 4))[:, :, :3]

    def close(self) -> None:
        if self.client is not None:
            self.p.disconnect(physicsClientId=self.client)
            self.client = None

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def write_gif(frames: List[np.ndarray], path: str, fps: float) -> None:
    """Frames (h, w, 3) uint8 as an animated GIF at `fps` (Pillow, which matplotlib brings)."""
    from PIL import Image

    if not frames:
        raise ValueError("video: no frames to write")
    fps = number(fps, "fps", unit=" frames a second")
    images = [Image.fromarray(f) for f in frames]
    try:
        images[0].save(path, format="GIF", save_all=True, append_images=images[1:],
                       duration=max(10, int(round(1000 / fps))), loop=0)
    except OSError as err:
        raise ValueError(f"video: cannot write {path}: {err.strerror or err}") from None
