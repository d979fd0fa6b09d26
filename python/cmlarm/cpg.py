"""A central pattern generator for four legs: the polar Hopf network (Righetti and Ijspeert, ICRA 2008, in the
form Bellegarda and Ijspeert use for CPG-RL, IEEE RA-L 2022), and the foot targets it prescribes.

Each leg i has an oscillator of amplitude r_i and phase theta_i:

    dr_i/dt     = alpha (mu - r_i^2) r_i
    dtheta_i/dt = omega_i + sum_j r_j w_ij sin(theta_j - theta_i - phi_ij)
    omega_i     = omega_swing while sin(theta_i) > 0 (swing), else omega_stance

with phi_ij = phase_j - phase_i from the gait's phase offsets (so that the coupling vanishes on the gait). The foot target of leg i, in its hip's frame
(x forward, z up, metres), is x = -d_step r_i cos(theta_i) and z = -h + g_c sin(theta_i) in swing, -h + g_p
sin(theta_i) in stance (the foot presses g_p into the ground). The duty factor (the share of a cycle in
stance) is f_swing / (f_swing + f_stance). Integration is explicit Euler at the step the caller gives.
"""

from __future__ import annotations

import dataclasses
import math
from typing import Dict, Tuple

import numpy as np

#: The legs, in the URDF's order.
LEGS = ("FR", "FL", "RR", "RL")
#: Phase offsets (FR, FL, RR, RL) of the gaits.
GAITS: Dict[str, Tuple[float, float, float, float]] = {
    "trot": (0.0, math.pi, math.pi, 0.0),
    "pace": (0.0, math.pi, 0.0, math.pi),
    "bound": (0.0, 0.0, math.pi, math.pi),
    "walk": (0.0, math.pi, 1.5 * math.pi, 0.5 * math.pi),
}


@dataclasses.dataclass(frozen=True)
class CpgConfig:
    """The network's parameters (defaults: a trot that walks the A1 at about 0.5 m/s)."""

    gait: str = "trot"
    f_swing: float = 5.0  #: Hz, the phase's speed in swing
    f_stance: float = 2.5  #: Hz, in stance (duty factor f_swing / (f_swing + f_stance) = 0.67)
    mu: float = 1.0  #: the amplitude's square it converges to
    alpha: float = 50.0  #: how fast it converges
    coupling: float = 1.0  #: w_ij for every pair
    d_step: float = 0.05  #: m, half the step length at r = 1
    h: float = 0.27  #: m, the hip's height above the foot in stance
    g_c: float = 0.06  #: m, the swing foot's clearance
    g_p: float = 0.01  #: m, the stance foot's penetration

    @property
    def duty_factor(self) -> float:
        return self.f_swing / (self.f_swing + self.f_stance)

    def check(self) -> None:
        """ValueError naming the parameter that is outside its meaning."""
        if self.gait not in GAITS:
            raise ValueError(f"gait: is {self.gait!r}; use one of {', '.join(GAITS)}")
        for name in ("f_swing", "f_stance", "mu", "alpha", "d_step", "h"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"{name}: is {v!r}; must be finite and > 0")
        for name in ("coupling", "g_c", "g_p"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise ValueError(f"{name}: is {v!r}; must be finite and >= 0")
        if not 0 < self.duty_factor < 1:  # pragma: no cover - positive rates give a duty factor in (0, 1)
            raise ValueError(f"duty factor: is {self.duty_factor}; must be in (0, 1)")


def cpg_step_bound(config: CpgConfig, dt: float, name: str = "dt") -> None:
    """ValueError naming `name` when explicit Euler at step dt would not hold the network: the amplitude's
    step must keep alpha mu dt <= 0.5 (beyond 1 it oscillates, beyond 2 it diverges), and the phase must take at
    least four steps through a swing or a stance (dt <= 1 / (8 f) for the faster of the two rates)."""
    if dt * config.alpha * config.mu > 0.5:
        raise ValueError(f"{name}: a step of {dt:g} s with alpha {config.alpha:g} and mu {config.mu:g} makes the CPG's "
                         f"amplitude diverge; need alpha mu dt <= 0.5, a step of at most {0.5 / (config.alpha * config.mu):g} s")
    fastest = max(config.f_swing, config.f_stance)
    if dt > 1.0 / (8 * fastest):
        raise ValueError(f"{name}: a step of {dt:g} s skips through a {fastest:g} Hz phase in fewer than four steps; "
                         f"need a step of at most {1.0 / (8 * fastest):g} s")


def config_for_duty(duty_factor: float, stride_hz: float, **settings) -> CpgConfig:
    """The configuration of a duty factor in (0, 1) and a stride frequency (Hz, > 0): the swing takes
    (1 - duty) of a stride of 1 / stride_hz seconds, the stance the rest."""
    if not (isinstance(duty_factor, (int, float)) and math.isfinite(duty_factor) and 0 < duty_factor < 1):
        raise ValueError(f"duty_factor: is {duty_factor!r}; must be in (0, 1)")
    if not (isinstance(stride_hz, (int, float)) and math.isfinite(stride_hz) and stride_hz > 0):
        raise ValueError(f"stride_hz: is {stride_hz!r}; must be finite and > 0 Hz")
    period = 1.0 / stride_hz
    # half a phase turn in each: the swing at f_swing takes 1 / (2 f_swing) seconds
    cfg = CpgConfig(f_swing=1.0 / (2 * (1 - duty_factor) * period), f_stance=1.0 / (2 * duty_factor * period), **settings)
    cfg.check()
    return cfg


class Cpg:
    """The four oscillators, started at amplitude `r0` on the gait's phases."""

    def __init__(self, config: CpgConfig = CpgConfig(), r0: float = 0.1):
        config.check()
        if not (math.isfinite(r0) and r0 > 0):
            raise ValueError(f"r0: is {r0!r}; must be finite and > 0")
        self.config = config
        offsets = np.array(GAITS[config.gait])
        self.phi = offsets[None, :] - offsets[:, None]  # phi_ij = phase_j - phase_i: the coupling is 0 when locked
        self.r = np.full(4, float(r0))
        self.theta = offsets.copy() % (2 * math.pi)
        self.t = 0.0

    def step(self, dt: float) -> None:
        """Advances the network by dt seconds (explicit Euler)."""
        if not (math.isfinite(dt) and dt > 0):
            raise ValueError(f"dt: is {dt!r}; must be finite and > 0 seconds")
        cpg_step_bound(self.config, dt)
        c = self.config
        omega = np.where(np.sin(self.theta) > 0, 2 * math.pi * c.f_swing, 2 * math.pi * c.f_stance)
        diff = self.theta[None, :] - self.theta[:, None] - self.phi  # theta_j - theta_i - phi_ij
        coupling = c.coupling * (self.r[None, :] * np.sin(diff)).sum(axis=1)  # j = i adds sin(0) = 0
        dr = c.alpha * (c.mu - self.r ** 2) * self.r
        self.r = self.r + dt * dr
        self.theta = (self.theta + dt * (omega + coupling)) % (2 * math.pi)
        self.t += dt

    @property
    def swing(self) -> np.ndarray:
        """(4,) True where a leg is in swing."""
        return np.sin(self.theta) > 0

    def foot_targets(self) -> np.ndarray:
        """(4, 3): each foot's target in its hip's frame (x forward, y 0: the leg's own plane offset is the
        arm's, z up), metres."""
        c = self.config
        s = np.sin(self.theta)
        z = -c.h + np.where(s > 0, c.g_c, c.g_p) * s
        x = -c.d_step * self.r * np.cos(self.theta)
        return np.stack([x, np.zeros(4), z], axis=1)
