"""Robot models by name: arms read from URDF files that wheels on PyPI ship (:func:`cmlarm.from_urdf`).

| name | model | file (wheel) | chain | locked |
|---|---|---|---|---|
| ``ur5`` | Universal Robots UR5, the tool's full pose (:class:`cmlarm.robots.pose_arm.PoseArm`) | ``ur_description/urdf/ur5_robot.urdf`` (example-robot-data) | base to ``tool0`` | none |
| ``panda`` | Franka Panda, the flange's full pose, seven joints (:mod:`cmlarm.robots.pose_seven`) | ``panda_description/urdf/panda.urdf`` (example-robot-data) | base to ``panda_link8`` | none |
| ``ur5-wrist`` | Universal Robots UR5, its wrist centre (position only) | ``ur_description/urdf/ur5_robot.urdf`` (example-robot-data) | base to ``wrist_3_link`` | wrist 2, wrist 3 at 0 |
| ``panda-4`` | Franka Panda, joints 1, 2, 4, 6 (position only) | ``panda_description/urdf/panda.urdf`` (example-robot-data) | base to ``panda_link8`` | joints 3, 5, 7 at 0 |
| ``a1-fr``, ``a1-fl``, ``a1-rr``, ``a1-rl`` | Unitree A1, one leg's foot over a trot's hip and knee ranges | ``a1/a1.urdf`` (pybullet's pybullet_data) | trunk to ``<leg>_toe`` | none |

``pip install 'cmlarm[robots]'`` brings the parser and both wheels. Each model's settings (states per joint,
base states, tolerance, encoder) are the ones its evidence (``cmlarm experiment robots``) was measured with;
keywords given to :func:`robot` override them.
"""

from __future__ import annotations

import dataclasses
import os
import sys
from typing import Dict, Optional, Tuple


@dataclasses.dataclass(frozen=True)
class RobotModel:
    """A named model: where its URDF is, its tip, its locks and the settings its arm is built with."""

    name: str
    title: str
    wheel: str  #: the PyPI distribution that ships the file
    file: str  #: the file's path inside the wheel's data folder
    tip: str
    lock: Tuple[Tuple[str, float], ...]
    settings: Tuple[Tuple[str, object], ...]
    #: A pose model's tool link (its arm a PoseArm: `tip` is then the wrist centre, `lock` its wrist); None: a point's
    pose_tip: Optional[str] = None
    #: A pose model's solver: "ur" (cmlarm.robots.pose_solver) or "seven" (cmlarm.robots.pose_seven)
    family: str = "ur"

    def path(self) -> str:
        """The URDF's path on this machine; ValueError with the install command when the wheel is missing."""
        root = _data_folder(self.wheel)
        if root is None:
            extra = "sim" if self.wheel == "pybullet" else "robots"  # the A1's file: the lighter extra brings it
            raise ValueError(f"robot '{self.name}': its URDF ships in the wheel {self.wheel}, which is not installed: "
                             f"pip install 'cmlarm[{extra}]'")
        path = os.path.join(root, self.file)
        if not os.path.isfile(path):
            raise ValueError(f"robot '{self.name}': {path} is missing from the installed {self.wheel}")
        return path


def _data_folder(wheel: str) -> Optional[str]:
    """The folder the URDFs of a wheel are under: pybullet_data's data path; example-robot-data's
    ``share/example-robot-data/robots`` under a cmeel.prefix of sys.path."""
    if wheel == "pybullet":
        try:
            import pybullet_data
        except ImportError:
            return None
        return pybullet_data.getDataPath()
    for entry in sys.path:
        folder = os.path.join(entry or ".", "cmeel.prefix", "share", "example-robot-data", "robots")
        if os.path.isdir(folder):
            return folder
    return None


#: The arms' settings, measured by ``cmlarm experiment robots`` (docs/results/robots.md). The wrist centre's
#: 5 mm and the foot's 2 mm are the goals we set them; the pair ascent (``polish``) costs more at 64+ states
#: than it gains; coarse to fine (ReachConfig.coarse: factorize to 3 cm, then the local search to 5 mm) took
#: the UR5's median reach from some 69 ms to 7-10 ms on the tuning targets at the same share within (tuning runs, not kept), and
#: d = 512 with 96 states on the long links to 4.4 ms (100 % within 5 mm on the tuning targets).
_ARM = (("states", [96, 96, 64]), ("base_states", 1024), ("tolerance", 0.005), ("coarse", 0.03), ("polish", False),
        ("d", 512))
#: A pose model's settings (docs/guide/pose.md): the wrist centre's arm with its plane's last link fixed by the
#: orientation, so the two links before it hold 96 states each; factorized coarse to fine (three levels of 17
#: finer states) to 1 mm and 0.5 degrees.
_POSE = (("states", [96, 96, 64]), ("base_states", 1024), ("tolerance", 0.001), ("polish", False), ("d", 512))
#: A leg's hip and knee ranges (URDF radians) that hold a trot's feet, the box x in [-0.08, 0.08] m, height
#: in [-0.34, -0.20] m in the leg's plane below the hip (hip 0.29-1.38, knee -2.09..-1.02 rad, by the
#: closed-form leg IK), with a margin; over them, 128 hip and 256 knee states on lines, and a bandwidth of
#: 0.05 m (the units rule's 0.133 leaves 256 states indistinguishable) put every foot of the tuning box within
#: 2 mm, at d = 512 in 3.5 ms (median; 96 / 192 states missed 1 of 200).
LEG_RANGES = {"upper": (0.25, 1.45), "lower": (-2.15, -0.95)}
_LEG = (("states", [128, 256]), ("base_states", 256), ("tolerance", 0.002), ("coarse", 0.006), ("bandwidth", 0.05),
        ("polish", False), ("d", 512))

MODELS: Dict[str, RobotModel] = {m.name: m for m in [
    RobotModel("ur5", "Universal Robots UR5 (the tool's pose, six joints)", "example-robot-data",
               "ur_description/urdf/ur5_robot.urdf", "wrist_3_link", (), _POSE, pose_tip="tool0"),
    RobotModel("ur5-wrist", "Universal Robots UR5 (wrist centre, position only)", "example-robot-data",
               "ur_description/urdf/ur5_robot.urdf", "wrist_3_link", (("wrist_2_joint", 0.0), ("wrist_3_joint", 0.0)), _ARM),
    # the Panda's base spans 5.8 rad: its states on a line (768: every turn of 400 random ones arrived, by the
    # shortest way; at 1,024, 5 of 400 did not arrive)
    RobotModel("panda", "Franka Panda (the flange's pose, seven joints)", "example-robot-data",
               "panda_description/urdf/panda.urdf", "panda_link8", (), (("d", 512),), pose_tip="panda_link8",
               family="seven"),
    RobotModel("panda-4", "Franka Panda (joints 1, 2, 4, 6, position only)", "example-robot-data", "panda_description/urdf/panda.urdf",
               "panda_link8", (("panda_joint3", 0.0), ("panda_joint5", 0.0), ("panda_joint7", 0.0)),
               _ARM + (("base_states", 768),)),
] + [RobotModel(f"a1-{leg.lower()}", f"Unitree A1, {leg} leg (foot), a trot's ranges", "pybullet", "a1/a1.urdf",
                f"{leg}_toe", (), _LEG + (("ranges", {f"{leg}_{j}_joint": r for j, r in LEG_RANGES.items()}),))
     for leg in ("FR", "FL", "RR", "RL")]}


def model(name: str) -> RobotModel:
    """The named model, or ValueError listing the names."""
    try:
        return MODELS[name]
    except KeyError:
        raise ValueError(f"robot: unknown model {name!r}; models: {', '.join(MODELS)}") from None


def robot(name: str, **settings):
    """The named model's arm (:class:`cmlarm.Arm3D` from :func:`cmlarm.from_urdf`), its settings overridden by
    the keywords given (``states``, ``base_states``, ``tolerance``, ``d``, ``seed``, ``method``, ...). A
    tolerance given without ``coarse`` keeps the model's ratio of the two (``coarse=0``: no coarse step)."""
    from .urdf_arm import _real, from_urdf

    m = model(name)
    if m.pose_tip is not None:
        from .pose_arm import pose_arm

        if "lock" in settings or "tip" in settings:
            raise ValueError(f"robot: '{name}' has its own tool and wrist; for others use cmlarm.robots.pose_arm.pose_arm")
        kw = dict(m.settings)
        kw.update({k: v for k, v in settings.items() if v is not None})
        if m.family == "seven":
            from .pose_arm import seven_arm

            return seven_arm(m.path(), m.pose_tip, name=m.name, **kw)
        return pose_arm(m.path(), m.pose_tip, wrist_centre=m.tip, name=m.name, **kw)
    if "lock" in settings or "tip" in settings:
        raise ValueError(f"robot: '{name}' has its own tip and locks; for others use cmlarm.from_urdf(path, tip, lock=...)")
    settings = {k: v for k, v in settings.items() if v is not None}  # None: the model's own
    kw = dict(m.settings)
    if settings.get("tolerance") is not None and "coarse" not in settings and kw.get("coarse"):
        kw["coarse"] = kw["coarse"] / kw["tolerance"] * _real("tolerance", settings["tolerance"])
    if settings.get("spacing") is not None and "states" not in settings:
        kw.pop("states", None)  # a spacing asked for instead of the model's counts
    kw.update(settings)
    arm = from_urdf(m.path(), m.tip, lock=dict(m.lock), **kw)
    arm.preset = m.name
    return arm
