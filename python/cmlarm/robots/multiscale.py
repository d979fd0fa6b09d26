"""A point reached by a chain of links in a plane, factorized into the links' absolute angles coarse to fine
(:class:`MultiscaleFactorizer`): first over the links' own codebooks (the CMLs' states, the arm's FPE), then over
``levels`` codebooks of finer states about the decoded ones, each encoded by a fresh FPE at a bandwidth that
narrows with its window (FPE encodes any angle); then, if asked, polished by forward kinematics alone. The full
pose's solvers factorize their planar parts with it (docs/guide/pose.md)."""

from __future__ import annotations

import math
import time
from typing import List, Optional, Sequence

import numpy as np

from .. import _core

#: The refinement's trials at most (each a move of the angles by +-step, all moves at once).
POLISH_MOVES = 200


class MultiscaleFactorizer:
    """The factorization of a plane point into the absolute angles of links of `lengths` (their vectors sum to the
    point). `books` the coarse codebooks (one per link, its states' encoded link vectors by `encoder`), `node_angles`
    their states' angles, `steps` the angle between neighbouring states, `config` the factorizer's settings (the
    method, the projection; thresholds and budgets are set per level here), `seed` the fine levels' FPE bases'.

    A fine level's window is +-``span`` of the level before's steps, in 2 ``window`` steps; its FPE (dimension
    ``fine_d``) has a bandwidth of ``zoom`` times the longer link's reach over the window, and it accepts at the
    similarity of ``accept`` times its chord (the miss its states leave); a decoding at a window's edge moves the
    window there, up to ``recentre`` times."""

    def __init__(self, lengths: Sequence[float], steps: Sequence[float], books, encoder, node_angles,
                 config: _core.FactorizeConfig, seed: int, levels: int = 3, window: int = 8):
        self.lengths, self.steps = np.array(lengths, float), np.array(steps, float)
        self.books, self.encoder, self.node_angles = books, encoder, [np.asarray(a, float) for a in node_angles]
        self.seed, self.levels, self.window = int(seed), int(levels), int(window)
        self.recentre, self.span, self.zoom, self.accept, self.fine_d = 3, 1.5, 2.0, 0.25, 256
        #: the coarse and the fine factorizations' initializations per round (the fine start at their window's
        #: middle, the level before's decoding), and their iterations at most
        self.parallel, self.fine_parallel, self.iterations = 16, 4, 20
        self._base = config
        self._coarse: Optional[_core.FactorizeConfig] = None
        self._levels: dict = {}

    @classmethod
    def rings(cls, lengths: Sequence[float], states: Sequence[int], d: int, seed: int, bandwidth: float,
              config: _core.FactorizeConfig, **kw) -> "MultiscaleFactorizer":
        """Links on rings of `states` states each (angles 2 pi k / m), their codebooks by an FPE of dimension d,
        `seed` and `bandwidth`."""
        enc = _core.Encoder(int(d), 2, int(seed), float(bandwidth))
        angles = [2 * math.pi * np.arange(m) / m for m in states]
        books = _core.Codebooks([enc.encode(l * np.stack([np.cos(a), np.sin(a)], 1)) for l, a in zip(lengths, angles)])
        return cls(lengths, [2 * math.pi / m for m in states], books, enc, angles, config, seed, **kw)

    def _config(self, encoder, chord: float, coarse: bool) -> _core.FactorizeConfig:
        """A level's settings: the base's, the threshold the similarity at the level's chord down to that at twice
        it, one round of initializations per threshold (two rounds in all)."""
        cfg = _core.FactorizeConfig(**{k: v for k, v in self._base.to_dict().items() if k != "deadline"})
        top = float(encoder.kernel(np.array([chord, 0.0])))
        cfg.threshold_floor = 1e-3
        cfg.threshold = top
        cfg.threshold_floor = max(1e-3, min(top, float(encoder.kernel(np.array([2.0 * chord, 0.0])))))
        cfg.threshold_step = max(1e-9, (top - cfg.threshold_floor) / 2.0)
        cfg.parallel = cfg.max_inits = self.parallel if coarse else self.fine_parallel
        cfg.budget = 2 * cfg.parallel
        cfg.max_iterations = self.iterations
        return cfg

    def _level(self, level: int, bandwidth: float, chord: float):
        """A fine level's encoder and settings (kept: they depend on the links and the level only)."""
        got = self._levels.get(level)
        if got is None:
            enc = _core.Encoder(self.fine_d, 2, self.seed, bandwidth)
            got = self._levels[level] = (enc, self._config(enc, chord, False))
        return got

    def miss(self, point, angles) -> float:
        """How far the links at `angles` end from `point` (their forward kinematics)."""
        return math.hypot(float(self.lengths @ np.cos(angles)) - float(point[0]),
                          float(self.lengths @ np.sin(angles)) - float(point[1]))

    def factorize(self, point, current: Sequence[int], deadline: float = math.inf, warm=None,
                  fine: Optional[int] = None):
        """(angles, their decodings per level (coarse first), the similarities, the iterations, deadline reached)
        for `point`; `current` the links' states the coarse level starts from; `warm` (a tick's: the angles as
        they stand) replaces the coarse level when the links end within its chord of the point; `fine` levels
        instead of the factorizer's own (0: the coarse level alone, a quick look)."""
        k_f, lengths, steps = len(self.lengths), self.lengths, self.steps
        point = np.asarray(point, float)[None, :]
        chord = float(np.sum(lengths * steps)) / 2.0
        if self._coarse is None:
            self._coarse = self._config(self.encoder, chord, True)
        if warm is not None and self.miss(point[0], warm) <= chord:
            angles = np.asarray(warm, float)
            levels, sims, its = [angles.tolist()], [None], 0  # no coarse factorization: no similarity (JSON null)
        else:
            res = _core.factorize(self.books, self.encoder.encode(point)[0], self._coarse, list(current[:k_f]))
            angles = np.array([self.node_angles[k][i] for k, i in enumerate(res.indices)])
            levels, sims, its = [angles.tolist()], [float(res.similarity)], int(res.iterations)
        w = self.window
        offsets = np.arange(-w, w + 1) / w
        for level in range(self.levels if fine is None else int(fine)):
            span = steps * self.span
            enc, cfg = self._level(level, float(np.max(lengths * span)) * self.zoom,
                                   float(np.sum(lengths * span)) / (2.0 * w) * self.accept)
            p = enc.encode(point)[0]
            for _ in range(self.recentre + 1):
                if time.perf_counter() > deadline:
                    return angles, levels, sims, its, True
                cands = [angles[k] + span[k] * offsets for k in range(k_f)]
                cb = _core.Codebooks([enc.encode(lengths[k] * np.stack([np.cos(a), np.sin(a)], 1))
                                      for k, a in enumerate(cands)])
                res = _core.factorize(cb, p, cfg, [w] * k_f)
                angles = np.array([cands[k][i] for k, i in enumerate(res.indices)])
                its += int(res.iterations)
                if all(0 < i < 2 * w for i in res.indices):
                    break
            levels.append(angles.tolist())
            sims.append(float(res.similarity))
            steps = span / w
        return angles, levels, sims, its, False

    def polish(self, point, angles) -> np.ndarray:
        """The refinement by forward kinematics alone: a pattern search over the links' angles (moves of +-step in
        one angle, or in two at once, the same way or opposite ways: a near-straight elbow's valley runs along
        those; all tried at once, the one that lowers the miss most taken, the step grown by half after a move and
        halved when none helps), from the last level's step, for at most POLISH_MOVES trials, until the miss is
        below 1e-9 of the reach or the step below 1e-13 rad."""
        lengths, target, n = self.lengths, np.asarray(point, float), len(self.lengths)
        step = float(np.max(self.steps)) * (self.span / self.window) ** self.levels
        eye = np.eye(n)
        moves: List[np.ndarray] = [eye[k] for k in range(n)] + [eye[k] + sign * eye[l] for k in range(n)
                                                                 for l in range(k + 1, n) for sign in (1.0, -1.0)]
        moves = np.array([m for v in moves for m in (v, -v)])

        def misses(a):  # forward kinematics of the links (rows of angles): the sum of their vectors
            return np.hypot(np.cos(a) @ lengths - target[0], np.sin(a) @ lengths - target[1])

        a = np.array(angles, float)
        best, floor = float(misses(a[None, :])[0]), 1e-9 * float(lengths.sum())
        for _ in range(POLISH_MOVES):
            if step < 1e-13 or best <= floor:
                break
            trial = a + step * moves
            e = misses(trial)
            k = int(np.argmin(e))
            if e[k] < best:
                a, best = trial[k], float(e[k])
                step *= 1.5
            else:
                step /= 2
        return a
