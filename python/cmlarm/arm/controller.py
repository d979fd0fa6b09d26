"""The controller's factory: an arm (a preset, a spec, an ArmSpec) and a factorizer method made a Controller,
the methods and defaults, and a reach's record."""

from __future__ import annotations

from typing import Optional, Sequence

from .. import _core
from ..records import Reach
from .spec import SPEC_DEFAULTS, ArmLike, arm_spec

#: The FactorizeConfig a controller of `arm` with `config` factorizes with (C++: the thresholds from the tolerance).
reach_factorize_config = _core.reach_factorize_config


#: Every method FactorizeConfig takes, in the core's order (the enum's name table in the bindings).
FACTORIZE_METHODS = _core.METHODS


#: The factorizers a controller runs: every method but the exhaustive search, a reference.
METHODS = tuple(m for m in FACTORIZE_METHODS if m != "exhaustive")


#: The C++ defaults of a reach (tolerance, aim, retries, and the factorizer's and planner's settings).
REACH_DEFAULTS = _core.ReachConfig()


#: States of the 3D arm's rotating base, unless told.
BASE_STATES = 64


def make_controller(arm: ArmLike = "paper", method: str = "resonator", seed: int = 0, d: int = SPEC_DEFAULTS.d,
                    tolerance: Optional[float] = None, start: Optional[Sequence[int]] = None,
                    retries: Optional[int] = None, aim: Optional[float] = None, coarse: Optional[float] = None,
                    track=None, min_change: Optional[bool] = None, **factorize) -> _core.Controller:
    """A controller for a preset name, a spec record or an ArmSpec. `seed` seeds both the FPE basis (unless
    an ArmSpec brings its own) and the factorizer's restarts; settings left None keep the C++ defaults
    (`coarse`: ReachConfig.coarse, factorize to it and refine locally to the tolerance; `track`: the tracking
    tick's TrackConfig, or a dict of its settings; `min_change`: ReachConfig.min_change, a reach takes the
    accepted configuration that changes the arm least)."""
    if method not in METHODS:
        raise ValueError(f"method: is '{method}'; use one of {', '.join(METHODS)}")
    reach = {k: v for k, v in (("tolerance", tolerance), ("retries", retries), ("aim", aim), ("coarse", coarse),
                               ("track", track), ("min_change", min_change)) if v is not None}
    config = _core.ReachConfig(factorize=_core.FactorizeConfig(method=method, seed=seed, **factorize), **reach)
    return _core.Controller(_core.Arm(arm_spec(arm, d=d, seed=seed)), config, start=list(start or []))


def reach_record(controller: _core.Controller, result: _core.ReachResult, preset: str = "custom",
                 method: Optional[str] = None, seed: Optional[int] = None) -> dict:
    """One 2D reach as a JSON-able record (``Reach.planar(...).to_dict()``)."""
    return Reach.planar(controller, result, preset, method, seed).to_dict()
