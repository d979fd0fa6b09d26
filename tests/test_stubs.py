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


def test_stub_names_match_module():
    tree = _stub_tree()
    stub_names = {n.name for n in tree.body if isinstance(n, (ast.FunctionDef, ast.ClassDef))}
    module_names = {n for n in dir(_core) if not n.startswith("_")}
    assert stub_names == module_names


def test_stub_signatures_match_module():
    tree = _stub_tree()
    for node in tree.body:
        if isinstance(node, ast.FunctionDef):
            assert _params(node) in _doc_params(getattr(_core, node.name), node.name), node.name
        elif isinstance(node, ast.ClassDef):
            cls = getattr(_core, node.name)
            members = {n for n in dir(cls) if not n.startswith("_")}
            stub_members = set()
            classes = {c.name: c for c in tree.body if isinstance(c, ast.ClassDef)}
            body = list(node.body)
            for base in node.bases:  # a stub class may inherit its members from another stub class
                if isinstance(base, ast.Name) and base.id in classes:
                    body += classes[base.id].body
            for item in body:
                if isinstance(item, ast.AnnAssign) and isinstance(item.target, ast.Name):  # enum values
                    stub_members.add(item.target.id)
                    assert isinstance(getattr(cls, item.target.id), cls), f"{node.name}.{item.target.id}"
                    continue
                if not isinstance(item, ast.FunctionDef):
                    continue
                if item.name.startswith("__") and item.name not in ("__init__", "__bool__"):
                    continue
                stub_members.add(item.name)
                attr = getattr(cls, item.name)
                if isinstance(attr, property):
                    continue
                assert _params(item) in _doc_params(attr, item.name), f"{node.name}.{item.name}"
            assert members <= stub_members, f"{node.name}: missing {members - stub_members}"


def test_config_defaults_have_one_source():
    """The settings classes take their defaults from the C++ structs: the stubs repeat none of them."""
    tree = _stub_tree()
    for node in tree.body:
        if isinstance(node, ast.ClassDef) and node.name in ("FactorizeConfig", "PlanConfig", "ReachConfig"):
            init = next(n for n in node.body if isinstance(n, ast.FunctionDef) and n.name == "__init__")
            defaults = init.args.defaults
            assert defaults and all(isinstance(d, ast.Constant) and d.value is Ellipsis for d in defaults), node.name
    # and the Python defaults are the struct's (a default-constructed ReachConfig carries the others')
    cfg = _core.ReachConfig()
    assert cfg.factorize.to_dict() == _core.FactorizeConfig().to_dict()
    assert cfg.plan.to_dict() == _core.PlanConfig().to_dict()
