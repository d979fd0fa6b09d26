"""The settings classes made from their tables (cpp/bindings/*_settings.hpp): constructor, properties, records."""

import math

import numpy as np
import pytest

from cmlarm import _core

CLASSES = {name: cls for name, cls in vars(_core).items() if isinstance(cls, type) and hasattr(cls, "_settings")}

#: FactorizeConfig().to_dict() before the tables (records written by the lab embed it: keys, order, values, types;
#: a new setting is appended, so a record only grows).
FACTORIZE_RECORD = {
    "method": "resonator", "order": "sequential", "projection": "pinv", "max_iterations": 50, "check_every": 10,
    "beta": 160.0, "beta_start": 40.0, "anneal_iterations": 10, "hopfield_converged": 0.99, "max_inits": 50,
    "threshold": 0.99, "threshold_step": 0.01, "threshold_floor": 0.5, "acceptance": "magnitude",
    "randomize_probability": 0.5, "seed": 0, "trace": False, "parallel": 16, "budget": 9223372036854775807,
    "deadline": None, "exhaustive_limit": 20000000.0, "readout_every_iteration": True, "polish": True,
    "polish_candidates": 2, "decode_unbound": True, "ridge": 0.03,
}
PLAN_RECORD = {"max_steps": 1000, "cleanup_threshold": 0.3, "keep_states": False, "avoid_revisits": True}


def _same_record(a, b):
    """Equal with the same key order and the same types (1 == 1.0 == True would hide a change)."""
    if isinstance(a, dict):
        return isinstance(b, dict) and list(a) == list(b) and all(_same_record(a[k], b[k]) for k in a)
    if isinstance(a, list):
        return isinstance(b, list) and len(a) == len(b) and all(_same_record(x, y) for x, y in zip(a, b))
    return type(a) is type(b) and a == b


def _settings(cls, type_name):
    return [s[0] for s in cls._settings if s[1] == type_name]


def _examples():
    """Instances with settings away from their defaults, one or more per class."""
    seg = _core.Segment(length=0.5, states=7, ring=False, start=-1.0, span=math.pi)
    return [
        _core.FactorizeConfig(),
        _core.FactorizeConfig(method="hopfield", order="synchronous", projection="adjoint", acceptance="real",
                              deadline=2.5, seed=2 ** 64 - 1, budget=7, trace=True, ridge=0.0),
        _core.PlanConfig(max_steps=5, keep_states=True),
        _core.ReachConfig(tolerance=0.2, retries=0, plan=_core.PlanConfig(max_steps=5),
                          factorize=_core.FactorizeConfig(seed=3, deadline=1.0)),
        seg,
        _core.ArmSpec([seg, _core.Segment()], d=64, seed=9, bandwidth=0.5, constrained=True, name="two"),
    ]


def _starts_as(record, before):
    """record holds `before` first, unchanged (same keys, order, values, types); new settings may follow."""
    if not isinstance(record, dict):
        return _same_record(record, before)
    head = list(record)[:len(before)]
    return head == list(before) and all(_starts_as(record[k], before[k]) for k in before)


def test_records_are_as_before():
    assert _starts_as(_core.FactorizeConfig().to_dict(), FACTORIZE_RECORD)
    assert _starts_as(_core.PlanConfig().to_dict(), PLAN_RECORD)
    reach = {"factorize": FACTORIZE_RECORD, "plan": PLAN_RECORD, "tolerance": 0.1, "aim": 0.75, "retries": 2}
    assert _starts_as(_core.ReachConfig().to_dict(), reach)
    seeded = _core.FactorizeConfig(deadline=2.5, seed=2 ** 64 - 1).to_dict()
    assert _starts_as(seeded, {**FACTORIZE_RECORD, "deadline": 2.5, "seed": 2 ** 64 - 1})


@pytest.mark.parametrize("name", sorted(CLASSES))
def test_unknown_keyword_is_a_type_error_naming_it(name):
    cls = CLASSES[name]
    with pytest.raises(TypeError, match=f"^{name}: unknown setting 'no_such_setting'"):
        cls(no_such_setting=1)
    typo = cls._settings[0][0] + "x"
    with pytest.raises(TypeError, match=f"unknown setting '{typo}' \\(did you mean '{cls._settings[0][0]}'\\?\\)"):
        cls(**{typo: 1})


@pytest.mark.parametrize("name", sorted(CLASSES))
def test_settings_are_keywords_unless_the_table_says(name):
    cls = CLASSES[name]
    positional = [s[0] for s in cls._settings if s[4]]
    with pytest.raises(TypeError, match=f"^{name}: "):
        cls(*([None] * (len(positional) + 1)))


def test_arm_spec_takes_its_segments_by_position_or_keyword():
    segs = [_core.Segment(states=5)]
    assert _same_record(_core.ArmSpec(segs).to_dict(), _core.ArmSpec(segments=segs).to_dict())
    with pytest.raises(TypeError, match="^ArmSpec: setting 'segments' given twice"):
        _core.ArmSpec(segs, segments=segs)


@pytest.mark.parametrize("example", _examples(), ids=lambda c: type(c).__name__)
def test_record_round_trip(example):
    cls = type(example)
    record = example.to_dict()
    assert _same_record(cls(**record).to_dict(), record)
    assert _same_record(eval(repr(example), vars(_core)).to_dict(), record)  # __repr__ reads back too


def test_deadline_none_is_infinity():
    cfg = _core.FactorizeConfig(deadline=None)
    assert cfg.deadline == math.inf and cfg.to_dict()["deadline"] is None
    assert _core.FactorizeConfig(deadline=math.inf).to_dict()["deadline"] is None
    assert _core.FactorizeConfig(**_core.FactorizeConfig().to_dict()).deadline == math.inf
    cfg.deadline = 3.0
    assert cfg.to_dict()["deadline"] == 3.0
    cfg.deadline = None
    assert cfg.deadline == math.inf


@pytest.mark.parametrize("name", sorted(CLASSES))
def test_integer_settings_take_integers_only(name):
    cls = CLASSES[name]
    for setting in _settings(cls, "int"):
        good = getattr(cls(), setting)
        assert getattr(cls(**{setting: np.int64(good)}), setting) == good
        for bad in (1.5, 2.0, "3", True, 2 ** 70):
            with pytest.raises(ValueError, match=f"^{setting}: "):
                cls(**{setting: bad})


@pytest.mark.parametrize("call, name", [
    (lambda: _core.FactorizeConfig(max_iterations=-1), "max_iterations"),
    (lambda: _core.FactorizeConfig(seed=-1), "seed"),
    (lambda: _core.PlanConfig(max_steps=-1), "max_steps"),
    (lambda: _core.ReachConfig(retries=-1), "retries"),
    (lambda: _core.Segment(states=0), "states"),
    (lambda: _core.ArmSpec([], d=0), "d"),
    (lambda: _core.ArmSpec([], seed=-2), "seed"),
])
def test_negative_counts_name_themselves(call, name):
    with pytest.raises(ValueError, match=f"^{name}: "):
        call()


@pytest.mark.parametrize("name", sorted(CLASSES))
def test_other_settings_refuse_the_wrong_type_naming_it(name):
    cls = CLASSES[name]
    for setting, type_name, *_ in cls._settings:
        if type_name != "int":
            with pytest.raises((TypeError, ValueError), match=f"^{setting}"):
                cls(**{setting: object()})


def test_numpy_scalars_are_accepted():
    cfg = _core.FactorizeConfig(beta=np.float32(80.0), trace=np.bool_(True), method=np.str_("hopfield"))
    assert (cfg.beta, cfg.trace, cfg.method) == (80.0, True, "hopfield")


@pytest.mark.parametrize("attr, setting, names", [
    ("METHODS", "method", ("resonator", "hopfield", "exhaustive")),
    ("ORDERS", "order", ("sequential", "synchronous")),
    ("PROJECTIONS", "projection", ("adjoint", "pinv")),
    ("ACCEPTANCES", "acceptance", ("real", "magnitude")),
])
def test_enum_names_come_from_one_table(attr, setting, names):
    assert getattr(_core, attr) == names
    for n in names:
        cfg = _core.FactorizeConfig(**{setting: n})
        assert getattr(cfg, setting) == n and cfg.to_dict()[setting] == n
    allowed = ", ".join(f"'{n}'" for n in names[:-1]) + f" or '{names[-1]}'"
    with pytest.raises(ValueError) as err:
        _core.FactorizeConfig(**{setting: "nonsense"})
    assert str(err.value) == f"{setting}: is 'nonsense'; use {allowed}"


def test_acceptance_arguments_use_the_same_names():
    arm = _core.Arm(_core.preset("paper", d=64))
    for n in _core.ACCEPTANCES:
        assert 0 < arm.similarity_at(0.1, n) <= 1
    with pytest.raises(ValueError, match="^acceptance: is 'x'; use 'real' or 'magnitude'$"):
        arm.similarity_at(0.1, "x")


def test_properties_set_and_check():
    cfg = _core.FactorizeConfig()
    cfg.method, cfg.max_inits, cfg.beta = "hopfield", 7, 80.0
    assert _starts_as(cfg.to_dict(), {**FACTORIZE_RECORD, "method": "hopfield", "max_inits": 7, "beta": 80.0})
    with pytest.raises(ValueError, match="^threshold: "):
        cfg.threshold = 0
    assert cfg.threshold == 0.99  # a set that fails the check changes nothing
    with pytest.raises(ValueError, match="^threshold_floor: "):
        cfg.threshold = 0.4  # below the floor: the check sees the whole struct
    assert cfg.threshold == 0.99
    with pytest.raises(ValueError, match="^method: "):
        cfg.method = "annealing"
    with pytest.raises(ValueError, match="^max_inits: "):
        cfg.max_inits = 2.5


def test_nested_settings_are_members_and_take_dicts():
    reach = _core.ReachConfig()
    reach.factorize.seed = 5  # the property is the member itself, as before
    assert reach.to_dict()["factorize"]["seed"] == 5
    with pytest.raises(ValueError, match="^threshold: "):
        reach.factorize.threshold = 2.0
    reach.plan = {"max_steps": 3}
    assert reach.plan.max_steps == 3 and reach.plan.avoid_revisits is True
    assert _core.ReachConfig(factorize={"method": "hopfield"}).factorize.method == "hopfield"
    with pytest.raises(TypeError, match="^FactorizeConfig: unknown setting 'metod'"):
        _core.ReachConfig(factorize={"metod": "hopfield"})
    with pytest.raises(TypeError, match="^factorize: must be a FactorizeConfig"):
        _core.ReachConfig(factorize=None)
    spec = _core.ArmSpec([{"states": 5}, _core.Segment(states=7)])
    assert [s.states for s in spec.segments] == [5, 7]
    with pytest.raises(ValueError, match=r"^states: "):
        _core.ArmSpec([{"states": 0}])
    with pytest.raises(TypeError, match=r"^segments\[1\]: "):
        _core.ArmSpec([_core.Segment(), 3])


def test_settings_held_by_an_arm_or_controller_are_copies():
    """They were built from their settings once: changing a copy must not half-change them."""
    arm = _core.Arm(_core.preset("paper", d=64))
    arm.spec.d = 128
    assert arm.spec.d == 64
    ctl = _core.Controller(arm)
    ctl.config.tolerance = 0.5
    assert ctl.config.tolerance == 0.1


@pytest.mark.parametrize("name", sorted(CLASSES))
def test_every_setting_is_documented(name):
    cls = CLASSES[name]
    for setting, _, _, doc, _ in cls._settings:
        assert doc.strip(), f"{name}.{setting}"
        assert getattr(cls, setting).__doc__ == doc
        assert setting in cls.__init__.__doc__
