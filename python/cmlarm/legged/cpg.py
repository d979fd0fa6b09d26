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
import numbers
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
#: The fastest phase (Hz, f_swing, f_stance, stride_hz): a leg strides at a few hertz; the bound keeps 2 pi f and a
#: stride's rates finite (the walk's physics rate, at most 10 kHz, allows phases up to 1,250 Hz).
MAX_CPG_HZ = 1000.0
#: The longest of the CPG's lengths (d_step, h, g_c, g_p, metres): the A1's leg is 0.4 m long; the bound keeps every
#: foot target a number the leg IK takes (beyond the leg's reach it stretches the leg towards it).
MAX_LENGTH_M = 10.0
#: The largest mu (the amplitude's square): the step's half length is d_step sqrt(mu), at most 10 d_step.
MAX_MU = 100.0
#: The amplitude a network starts at (:class:`Cpg`'s `r0`).
R0 = 0.1


def _shown(value, v: float) -> str:
    """A number as a message shows it: an integer's digits (a huge one's magnitude), a float's repr."""
    if isinstance(value, numbers.Integral):
        return str(int(value)) if abs(v) < 1e18 else f"{v:g}"
    return repr(v)


def number(value, name: str, low: float = 0.0, high: float = math.inf, closed: bool = False, unit: str = "") -> float:
    """`value` as a float, or ValueError naming `name`: a real number (not a bool), finite, > `low` (>= with
    `closed`) and <= `high`. Shared by the CPG, the legs and the walk."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):  # numpy's bool is no Real either
        raise ValueError(f"{name}: is {value!r}; must be a number")
    try:
        v = float(value)
    except OverflowError:  # an integer beyond the largest double
        raise ValueError(f"{name}: is too large for a number") from None
    if not (math.isfinite(v) and (v >= low if closed else v > low) and v <= high):
        bound = f", at most {high:g}{unit}" if high < math.inf else ""
        raise ValueError(f"{name}: is {_shown(value, v)}; must be finite and {'>=' if closed else '>'} {low:g}{bound}")
    return v


def name_in(value, name: str, choices) -> str:
    """`value` when it is one of the strings `choices`, or ValueError naming `name`."""
    if not isinstance(value, str) or value not in choices:
        raise ValueError(f"{name}: is {value!r}; use one of {', '.join(choices)}")
    return value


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

    def __post_init__(self) -> None:
        self.check()

    @property
    def duty_factor(self) -> float:
        return self.f_swing / (self.f_swing + self.f_stance)

    def check(self) -> None:
        """ValueError naming the parameter that is not a number (a bool is not) or is outside its meaning."""
        name_in(self.gait, "gait", GAITS)
        hz, m = (MAX_CPG_HZ, " Hz"), (MAX_LENGTH_M, " m")
        bounds = {"f_swing": hz, "f_stance": hz, "mu": (MAX_MU, ""), "alpha": (math.inf, ""), "d_step": m, "h": m,
                  "coupling": (math.inf, ""), "g_c": m, "g_p": m}
        for name, (high, unit) in bounds.items():  # the rates and lengths > 0; the coupling and the lifts may be 0
            number(getattr(self, name), name, high=high, closed=name in ("coupling", "g_c", "g_p"), unit=unit)


def cpg_step_bound(config: CpgConfig, dt: float, name: str = "dt", r0: float = R0) -> None:
    """ValueError naming `name` when explicit Euler at step dt would not hold the network: the amplitude's
    step must keep alpha max(mu, r0^2) dt <= 0.5 (beyond 1 it oscillates, beyond 2 it diverges), the phases'
    coupling 4 coupling max(sqrt(mu), r0) dt <= 1 (its rate towards the gait is 4 coupling r for four legs), and
    the phase must take at least four steps through a swing or a stance (dt <= 1 / (8 f) for the faster rate)."""
    peak = max(config.mu, r0 * r0)  # the amplitude's largest square: it grows from r0 to sqrt(mu), or falls
    if dt * config.alpha * peak > 0.5:
        what = f"mu {config.mu:g}" if peak == config.mu else f"r0 {r0:g}"
        raise ValueError(f"{name}: a step of {dt:g} s with alpha {config.alpha:g} and {what} makes the CPG's "
                         f"amplitude diverge; need alpha mu dt <= 0.5, a step of at most "
                         f"{0.5 / (config.alpha * peak):g} s")
    if dt * 4 * config.coupling * math.sqrt(peak) > 1:
        raise ValueError(f"{name}: a step of {dt:g} s with coupling {config.coupling:g} makes the CPG's phases "
                         f"oscillate; need 4 coupling sqrt(mu) dt <= 1, a step of at most "
                         f"{1 / (4 * config.coupling * math.sqrt(peak)):g} s")
    fastest = max(config.f_swing, config.f_stance)
    if dt > 1.0 / (8 * fastest):
        raise ValueError(f"{name}: a step of {dt:g} s skips through a {fastest:g} Hz phase in fewer than four steps; "
                         f"need a step of at most {1.0 / (8 * fastest):g} s")


def config_for_duty(duty_factor: float, stride_hz: float, **settings) -> CpgConfig:
    """The configuration of a duty factor in (0, 1) and a stride frequency (Hz, > 0): the swing takes
    (1 - duty) of a stride of 1 / stride_hz seconds, the stance the rest."""
    duty = number(duty_factor, "duty_factor", low=-math.inf)
    if not 0 < duty < 1:
        raise ValueError(f"duty_factor: is {_shown(duty_factor, duty)}; must be in (0, 1)")
    stride = number(stride_hz, "stride_hz", high=MAX_CPG_HZ, unit=" Hz")
    # half a phase turn in each: the swing at f_swing takes (1 - duty) / stride_hz = 1 / (2 f_swing) seconds
    f_swing, f_stance = stride / (2 * (1 - duty)), stride / (2 * duty)
    if max(f_swing, f_stance) > MAX_CPG_HZ:
        raise ValueError(f"duty_factor: {duty:g} at {stride:g} strides a second turns a phase at "
                         f"{max(f_swing, f_stance):g} Hz; at most {MAX_CPG_HZ:g} Hz")
    return CpgConfig(f_swing=f_swing, f_stance=f_stance, **settings)


class Cpg:
    """The four oscillators, started at amplitude `r0` on the gait's phases."""

    def __init__(self, config: CpgConfig = CpgConfig(), r0: float = R0):
        if not isinstance(config, CpgConfig):
            raise ValueError(f"config: is {config!r}; must be a CpgConfig")
        config.check()
        self.r0 = number(r0, "r0", high=math.sqrt(MAX_MU))
        self.config = config
        offsets = np.array(GAITS[config.gait])
        self.phi = offsets[None, :] - offsets[:, None]  # phi_ij = phase_j - phase_i: the coupling is 0 when locked
        self.r = np.full(4, self.r0)
        self.theta = offsets.copy() % (2 * math.pi)
        self.t = 0.0

    def step(self, dt: float) -> None:
        """Advances the network by dt seconds (explicit Euler)."""
        dt = number(dt, "dt", unit=" s")
        cpg_step_bound(self.config, dt, r0=self.r0)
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
