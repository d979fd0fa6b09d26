"""The rooms of the library: every module in a subpackage of its concern, no module of the library importing the lab,
no import cycle among the library's modules, and the lab's commands found through the entry points the package
declares (the library names none of them)."""

import ast
import re
from pathlib import Path

import pytest

import cmlarm
from cmlarm.cli import main as cli_main

PACKAGE = Path(cmlarm.__file__).parent
ROOT = Path(__file__).resolve().parents[1]
#: The library's rooms: the package's own modules beside them are these only.
ROOMS = {"arm", "cli", "io", "legged", "plots", "records", "robots", "scenes", "lab"}
TOP_MODULES = {"__init__", "__main__"}


def _modules(lab: bool):
    for path in sorted(PACKAGE.rglob("*.py")):
        name = ".".join(("cmlarm",) + path.relative_to(PACKAGE).with_suffix("").parts).removesuffix(".__init__")
        if name.startswith("cmlarm.lab") == lab:
            yield name, path


def _imports(name: str, path: Path):
    """The absolute names of the modules (or their parents) that a module's import statements name."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            yield from (a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module or ""
            yield module
            yield from (f"{module}.{a.name}" for a in node.names)


def test_the_package_is_in_rooms():
    top = {p.stem for p in PACKAGE.glob("*.py")}
    assert top == TOP_MODULES, top - TOP_MODULES
    rooms = {p.name for p in PACKAGE.iterdir() if p.is_dir() and (p / "__init__.py").exists()}
    assert rooms == ROOMS


def test_no_module_of_the_library_imports_the_lab():
    found = [(name, imp) for name, path in _modules(lab=False) for imp in _imports(name, path)
             if imp == "cmlarm.lab" or imp.startswith("cmlarm.lab.")]
    assert found == []


def test_the_check_sees_an_import_of_the_lab(tmp_path):
    """The check above reads relative imports as the package does (a test that can fail)."""
    (tmp_path / "m.py").write_text("from ..lab import cli\nfrom ..lab.records import Coverage\n")
    assert "cmlarm.lab.cli" in set(_imports("cmlarm.cli.m", tmp_path / "m.py"))
    assert "cmlarm.lab.records" in set(_imports("cmlarm.cli.m", tmp_path / "m.py"))


def test_no_import_cycle_at_the_top_of_the_librarys_modules():
    """The module-level imports among the library's modules form no cycle (imports inside functions, which run
    after every module is loaded, are left out)."""
    names = dict(_modules(lab=False))
    graph = {}
    for name, path in names.items():
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        deps = set()
        for node in ast.parse(path.read_text()).body:
            if isinstance(node, ast.ImportFrom) and node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                module = ".".join(base + ([node.module] if node.module else []))
                for a in node.names:
                    deps.add(f"{module}.{a.name}" if f"{module}.{a.name}" in names else module)
        # a package's __init__ re-exporting its own modules is not a cycle of theirs
        graph[name] = {d for d in deps if d in names and d != name and not (path.name == "__init__.py" and d.startswith(name + "."))}
    for name in graph:  # a submodule imports its package's __init__ first: that edge is implicit
        graph[name] -= {p for p in graph if name.startswith(p + ".")}
    state = {}

    def visit(n, trail):
        if state.get(n) == "done":
            return
        assert state.get(n) != "open", " -> ".join(trail + [n])
        state[n] = "open"
        for d in sorted(graph[n]):
            visit(d, trail + [n])
        state[n] = "done"

    for n in sorted(graph):
        visit(n, [])


def _declared_commands():
    text = (ROOT / "pyproject.toml").read_text()
    section = text.split('[project.entry-points."cmlarm.commands"]', 1)[1].split("\n[", 1)[0]
    return dict(re.findall(r'^(\w+) = "([\w.:]+)"', section, re.M))


def test_the_lab_commands_are_the_entry_points_the_package_declares():
    from cmlarm.lab.commands import LAB_COMMANDS

    declared = _declared_commands()
    assert declared == {name: f"cmlarm.lab.commands:{name}" for name in LAB_COMMANDS}
    from cmlarm.cli.parser import added_commands

    assert set(added_commands()) == set(declared)  # the installed package's metadata says the same


def test_a_command_is_added_by_an_entry_point(monkeypatch, capsys):
    """The library's parser takes any entry point of the group, by its name, and imports it only when it runs."""
    import cmlarm.cli.parser as main_module

    calls = []

    class Point:
        name = "hello"

        def load(self):
            calls.append("load")
            return self

        help = "say hello"

        def add(self, sub, name, text):
            p = sub.add_parser(name, help=text)
            p.set_defaults(func=lambda args: print("hello") or 0)

    monkeypatch.setattr(main_module, "added_commands", lambda: {"hello": Point()})
    assert cli_main(["hello"]) == 0
    assert capsys.readouterr().out == "hello\n"
    calls.clear()
    main_module.build_parser(full=[], helps=False)
    assert calls == []  # parsing `reach` loads no entry point
    with pytest.raises(SystemExit):
        cli_main(["--help"])
    assert "say hello" in capsys.readouterr().out


#: The longest a test file may be (split one by concern beyond it).
MAX_TEST_LINES = 600


def test_tests_are_laid_out_like_the_code():
    """tests/<room>/ for the library's rooms (core: the compiled core's functions), tests/lab/ for the lab; at the
    top only what spans them (the public face, this layout, the fuzzing of every surface)."""
    tests = Path(__file__).resolve().parent
    folders = {p.name for p in tests.iterdir() if p.is_dir() and any(p.glob("test_*.py"))}
    assert folders <= ROOMS | {"core"}, folders - (ROOMS | {"core"})
    assert {p.name for p in tests.glob("test_*.py")} == {"test_public.py", "test_layout.py", "test_fuzz_surfaces.py"}
    long = {str(p.relative_to(tests)): n for p in tests.rglob("*.py") if (n := len(p.read_text().splitlines())) > MAX_TEST_LINES}
    assert long == {}
