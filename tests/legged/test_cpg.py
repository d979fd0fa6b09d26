"""The Hopf CPG (cmlarm.legged.cpg): amplitudes converge, the gait's phase offsets hold under the coupling, the duty
factor of the simulated phases is the configured one, foot targets stay in their box; bad parameters named."""

import math

import numpy as np
import pytest

from cmlarm.legged.cpg import GAITS, Cpg, CpgConfig, config_for_duty


def run(cfg, seconds=3.0, dt=0.002, perturb=None):
    cpg = Cpg(cfg)
    if perturb is not None:
        cpg.theta = (cpg.theta + perturb) % (2 * math.pi)
    history = []
    for _ in range(int(round(seconds / dt))):
        cpg.step(dt)
        history.append((cpg.r.copy(), cpg.theta.copy(), cpg.swing.copy(), cpg.foot_targets()))
    return cpg, history


def wrapped(a):
    return (a + math.pi) % (2 * math.pi) - math.pi


def liftoff_phases(hist):
    """Per leg j = 1..3, the front-right leg's phase at each of j's lift-offs (its phase wrapping past 2 pi),
    over the last half of the run."""
    out = {j: [] for j in range(1, 4)}
    half = len(hist) // 2
    for (_, before, _, _), (_, after, _, _) in zip(hist[half:-1], hist[half + 1:]):
        for j in range(1, 4):
            if before[j] > math.pi and after[j] < math.pi:
                out[j].append(after[0])
    return out


@pytest.mark.parametrize("gait", list(GAITS))
def test_phases_lock_to_the_gait_even_from_a_perturbed_start(gait):
    """Locked, each leg lifts off at the same phase of the front-right leg stride after stride; a perturbed
    start converges to the same pattern; legs of equal offset lift off together. (Swing and stance run at
    different speeds, so the phase differences vary within a stride and a lift-off does not fall exactly at
    the gait's offset.)"""
    cfg = CpgConfig(gait=gait)
    # at dt = 0.5 ms a step moves a phase by at most 0.016 rad: the crossings are found to that
    cpg, plain = run(cfg, seconds=4.0, dt=0.0005)
    _, moved = run(cfg, seconds=4.0, dt=0.0005, perturb=np.array([0.0, 0.6, -0.5, 0.3]))
    assert cpg.r == pytest.approx(np.full(4, math.sqrt(cfg.mu)), abs=1e-6)
    offsets = np.array(GAITS[gait])
    ref, got = liftoff_phases(plain), liftoff_phases(moved)
    for j in range(1, 4):
        assert len(ref[j]) >= 5 and len(got[j]) >= 5
        assert np.ptp(np.unwrap(ref[j])) < 0.04  # the same phase every stride (to two steps)
        assert abs(wrapped(got[j][-1] - ref[j][-1])) < 0.05, (gait, j)  # the perturbation died out
        if offsets[j] == offsets[0]:
            assert abs(wrapped(ref[j][-1])) < 0.05  # in phase with FR: lifts off as FR does


@pytest.mark.parametrize("gait", list(GAITS))
def test_at_equal_rates_the_phase_differences_converge_to_the_gaits_offsets(gait):
    """With swing and stance at one rate the locked phases differ exactly by the gait's offsets (the coupling's
    sign: a flipped one would drive them to the negated offsets, which differ for the walk)."""
    cfg = CpgConfig(gait=gait, f_swing=3.0, f_stance=3.0)
    cpg, _ = run(cfg, seconds=6.0, perturb=np.array([0.0, 0.5, -0.4, 0.7]))
    offsets = np.array(GAITS[gait])
    for j in range(1, 4):
        assert abs(wrapped((cpg.theta[j] - cpg.theta[0]) - (offsets[j] - offsets[0]))) < 1e-3, (gait, j)


def test_duty_factor_of_the_simulated_phases():
    cfg = CpgConfig()  # 5 Hz swing, 2.5 Hz stance: 2/3 in stance
    _, hist = run(cfg, seconds=4.0)
    stance = np.mean([~h[2] for h in hist[500:]])  # after the amplitudes settle
    assert stance == pytest.approx(cfg.duty_factor, abs=0.03)
    cfg2 = config_for_duty(0.75, 2.0)
    assert cfg2.duty_factor == pytest.approx(0.75)
    _, hist = run(cfg2, seconds=4.0)
    assert np.mean([~h[2] for h in hist[500:]]) == pytest.approx(0.75, abs=0.03)


def test_foot_targets_stay_in_their_box():
    cfg = CpgConfig()
    _, hist = run(cfg)
    feet = np.array([h[3] for h in hist[500:]])
    assert feet[..., 0].min() >= -cfg.d_step - 1e-9 and feet[..., 0].max() <= cfg.d_step + 1e-9
    assert feet[..., 2].min() >= -cfg.h - cfg.g_p - 1e-9 and feet[..., 2].max() <= -cfg.h + cfg.g_c + 1e-9
    assert feet[..., 2].max() > -cfg.h + 0.9 * cfg.g_c  # the swing foot does lift
    assert np.all(feet[..., 1] == 0)


@pytest.mark.parametrize("kwargs, message", [
    (dict(gait="gallop"), "gait: is 'gallop'; use one of trot, pace, bound, walk"),
    (dict(f_swing=0.0), "f_swing: is 0.0; must be finite and > 0"),
    (dict(f_stance=-1.0), "f_stance: is -1.0"),
    (dict(h=float("nan")), "h: is nan"),
    (dict(g_c=-0.01), "g_c: is -0.01; must be finite and >= 0"),
])
def test_bad_parameters_are_named(kwargs, message):
    with pytest.raises(ValueError, match=message):
        Cpg(CpgConfig(**kwargs))


def test_bad_duty_factor_stride_and_step():
    for duty in (0.0, 1.0, 1.5, -0.2):
        with pytest.raises(ValueError, match="duty_factor: is"):
            config_for_duty(duty, 2.0)
    with pytest.raises(ValueError, match="stride_hz: is 0"):
        config_for_duty(0.6, 0)
    with pytest.raises(ValueError, match="dt: a step of 0.02 s with alpha 50"):
        Cpg(CpgConfig()).step(0.02)  # alpha mu dt = 1: the amplitude would oscillate
    with pytest.raises(ValueError, match="fewer than four steps"):
        Cpg(CpgConfig(alpha=1.0)).step(0.05)
    with pytest.raises(ValueError, match="dt: is 0"):
        Cpg().step(0)
