"""The interpreter's modules form no import circle and stay readable in size.

Every import counts, at the top of a module or inside a function: a circle broken only by an
import inside a function is still a circle to whoever reads the code.
"""
from __future__ import annotations

import ast
import pathlib

import fswgen.reference.rapid as rapid

PACKAGE = "fswgen.reference.rapid"
FILES = sorted(pathlib.Path(rapid.__file__).parent.glob("*.py"))


def _module(path: pathlib.Path) -> str:
    return PACKAGE if path.stem == "__init__" else f"{PACKAGE}.{path.stem}"


def _imports(path: pathlib.Path) -> set:
    """The modules of the package that ``path`` imports, anywhere in it."""
    here = _module(path)
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = PACKAGE if node.level == 1 else None
                target = base if not node.module else f"{base}.{node.module}"
            else:
                target = node.module
            # ``from . import lib_pose`` imports the module lib_pose; ``from . import load_program``
            # (a name, not a module) imports the package itself
            names = {f"{target}.{a.name}" for a in node.names} & MODULES
            out |= names or ({target} & MODULES)
        elif isinstance(node, ast.Import):
            out |= {a.name for a in node.names if a.name in MODULES}
    out.discard(here)
    return out


MODULES = {_module(p) for p in FILES}


def test_no_import_circle_in_the_interpreter():
    graph = {_module(p): _imports(p) for p in FILES}
    # the package's __init__ imports its submodules; a submodule that imports the package (as
    # _bench does, to run from the command line) depends on all of them
    state: dict = {}
    path: list = []

    def visit(m):
        state[m] = "open"
        path.append(m)
        for n in sorted(graph[m]):
            if state.get(n) == "open":
                raise AssertionError("import circle: " + " -> ".join(path[path.index(n):] + [n]))
            if n not in state:
                visit(n)
        path.pop()
        state[m] = "done"

    for m in sorted(graph):
        if m not in state:
            visit(m)


def test_the_circle_check_sees_imports_inside_functions(tmp_path):
    # the check reads imports inside functions too: a module importing controller inside a
    # function counts as importing it
    src = tmp_path / "probe.py"
    src.write_text("def f():\n    from .controller import VirtualController\n    return VirtualController\n")
    assert f"{PACKAGE}.controller" in _imports(src)


def test_no_interpreter_module_imports_the_generator():
    for p in FILES:
        tree = ast.parse(p.read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and not node.level and node.module:
                assert not (node.module.startswith("fswgen") and not node.module.startswith("fswgen.reference")), \
                    f"{p.name} imports {node.module}"


def test_no_interpreter_module_is_over_a_thousand_lines():
    long = {p.name: n for p in FILES if (n := len(p.read_text().splitlines())) > 1000}
    assert not long, long
