"""The shipped _core.pyi stubs name exactly what the compiled module has, with the same parameters."""

import ast
import inspect
import re
from pathlib import Path

import cmlarm
from cmlarm import _core

STUB = Path(cmlarm.__file__).with_name("_core.pyi")
ALIASES = {"DTypeLike", "Complex", "Real", "ArrayLike", "EdgesLike", "AnyBooks", "Point"}


def _stub_tree():
    return ast.parse(STUB.read_text())


def _params(fn: ast.FunctionDef):
    names = [a.arg for a in fn.args.args]
    return [n for n in names if n != "self"]


def _doc_params(obj, name):
    """Parameter names from pybind11's signature line(s), e.g. 'f(self: X, a: int, b: float = 1) -> int'."""
    doc = inspect.getdoc(obj) or ""
    sigs = []
    for line in doc.splitlines():
        m = re.match(rf"^(?:\d+\. )?{re.escape(name)}\((.*)\)( -> .*)?$", line)
        if m:
            inner = m.group(1)
            depth, cur, parts = 0, "", []
            for ch in inner:
                if ch in "([{":
                    depth += 1
                elif ch in ")]}":
                    depth -= 1
                if ch == "," and depth == 0:
                    parts.append(cur)
                    cur = ""
                else:
                    cur += ch
            if cur.strip():
                parts.append(cur)
            sigs.append([p.split(":")[0].strip() for p in parts if p.split(":")[0].strip() != "self"])
    return sigs


def test_stub_ships_with_package():
    assert STUB.is_file()
    assert STUB.with_name("py.typed").is_file()


def _settings_classes():
    """The classes made from a table of settings (cpp/bindings/*_settings.hpp): they carry it as _settings."""
    return {name: cls for name, cls in vars(_core).items() if isinstance(cls, type) and hasattr(cls, "_settings")}


def _stub_only(node) -> bool:
    """A stub class of a leading underscore is the stubs' own base of module classes that share its members
    (``_MotionResult``: ReachResult's and TrackResult's); the module has no such class."""
    return isinstance(node, ast.ClassDef) and node.name.startswith("_")


def test_stub_names_match_module():
    tree = _stub_tree()
    stub_names = {n.name for n in tree.body if isinstance(n, (ast.FunctionDef, ast.ClassDef)) and not _stub_only(n)}
    stub_names |= {n.target.id for n in tree.body if isinstance(n, ast.AnnAssign)}  # METHODS, ...
    module_names = {n for n in dir(_core) if not n.startswith("_")}
    assert stub_names == module_names


def test_stub_signatures_match_module():
    tree = _stub_tree()
    for node in tree.body:
        if isinstance(node, ast.FunctionDef):
            assert _params(node) in _doc_params(getattr(_core, node.name), node.name), node.name
        elif _stub_only(node):  # checked through the classes that derive from it
            assert not hasattr(_core, node.name), node.name
        elif isinstance(node, ast.ClassDef):
            cls = getattr(_core, node.name)
            members = {n for n in dir(cls) if not n.startswith("_")}
            stub_members = set()
            classes = {c.name: c for c in tree.body if isinstance(c, ast.ClassDef)}
            body = list(node.body)
            for base in node.bases:  # a stub class may inherit its members from another stub class
                if isinstance(base, ast.Name) and base.id in classes:
                    body += classes[base.id].body
            settings = hasattr(cls, "_settings")  # its settings and constructor: test_stub_settings_match_tables
            for item in body:
                if isinstance(item, ast.AnnAssign) and isinstance(item.target, ast.Name):  # enum values or settings
                    stub_members.add(item.target.id)
                    if not settings:
                        assert isinstance(getattr(cls, item.target.id), cls), f"{node.name}.{item.target.id}"
                    continue
                if not isinstance(item, ast.FunctionDef):
                    continue
                if item.name.startswith("__") and item.name not in ("__init__", "__bool__"):
                    continue
                stub_members.add(item.name)
                attr = getattr(cls, item.name)
                if isinstance(attr, property) or (settings and item.name == "__init__"):
                    continue
                assert _params(item) in _doc_params(attr, item.name), f"{node.name}.{item.name}"
            assert members <= stub_members, f"{node.name}: missing {members - stub_members}"


def test_config_defaults_have_one_source():
    """The settings classes take their defaults from the C++ structs: the stubs repeat none of them."""
    tree = _stub_tree()
    for node in tree.body:
        if isinstance(node, ast.ClassDef) and node.name in _settings_classes():
            init = next(n for n in node.body if isinstance(n, ast.FunctionDef) and n.name == "__init__")
            defaults = init.args.defaults + init.args.kw_defaults
            assert defaults and all(isinstance(d, ast.Constant) and d.value is Ellipsis for d in defaults), node.name
    # and the Python defaults are the struct's (a default-constructed ReachConfig carries the others')
    cfg = _core.ReachConfig()
    assert cfg.factorize.to_dict() == _core.FactorizeConfig().to_dict()
    assert cfg.plan.to_dict() == _core.PlanConfig().to_dict()


def test_every_config_struct_has_a_table():
    assert {"FactorizeConfig", "PlanConfig", "ReachConfig", "Segment", "ArmSpec"} <= set(_settings_classes())


def _annotation(node):
    return ast.unparse(node) if node is not None else None


def _stub_settings(node: ast.ClassDef):
    """A settings class of the stub: [(attribute, type)], [(positional parameter, type)], [(keyword, type)]."""
    attributes = [(n.target.id, _annotation(n.annotation)) for n in node.body
                  if isinstance(n, ast.AnnAssign) and isinstance(n.target, ast.Name) and n.target.id != "_settings"]
    init = next(n for n in node.body if isinstance(n, ast.FunctionDef) and n.name == "__init__")
    positional = [(a.arg, _annotation(a.annotation)) for a in init.args.args if a.arg != "self"]
    keywords = [(a.arg, _annotation(a.annotation)) for a in init.args.kwonlyargs]
    return attributes, positional, keywords


def test_stub_settings_match_tables():
    """_core.pyi lists every setting of each settings class, in its table's order: a typed attribute and a
    constructor parameter (keyword-only unless the table lets it be positional) with a `= ...` default. A setting
    missing from the stub, one too many, or a type that disagrees with the table fails here."""
    stub = {n.name: n for n in _stub_tree().body if isinstance(n, ast.ClassDef)}
    for name, cls in _settings_classes().items():
        assert name in stub, f"{name}: not in _core.pyi"
        attributes, positional, keywords = _stub_settings(stub[name])
        table = cls._settings
        assert attributes == [(s[0], s[1]) for s in table], f"{name}: stub attributes differ from the table"
        assert positional == [(s[0], s[2]) for s in table if s[4]], f"{name}: stub positional parameters differ"
        assert keywords == [(s[0], s[2]) for s in table if not s[4]], f"{name}: stub keyword parameters differ"


def test_settings_tables_are_well_formed():
    for name, cls in _settings_classes().items():
        names = [s[0] for s in cls._settings]
        assert len(names) == len(set(names)), name
        assert names == list(cls().to_dict()), f"{name}: to_dict's keys are the table's, in its order"
        flags = [s[4] for s in cls._settings]
        assert flags == sorted(flags, reverse=True), f"{name}: positional settings come first"
        for s in cls._settings:
            assert isinstance(getattr(cls, s[0]), property), f"{name}.{s[0]}"
            assert s[3].strip() and getattr(cls, s[0]).__doc__ == s[3], f"{name}.{s[0]}: no docstring"
