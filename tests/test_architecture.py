"""The package's shape, over fswgen as installed: no import circle, no import from a lower layer to a higher
one, no source file over 1,000 lines, every exception either an InputError or one that is not about input.

The modules are found from the installed package (importlib's specs, so an editable install and a wheel
are read alike), each parsed with ast: every import counts, also one inside a function, relative ones resolved.
"""

from __future__ import annotations

import ast
import importlib
import importlib.util
import inspect
import pkgutil
from functools import cache
from pathlib import Path

from checkout import REPO_ROOT

#: The layers, low to high: a module may import its own layer and those below it, never one above.
#: A name stands for the module and everything below it, except "fswgen", the package's __init__ alone; the
#: most specific name decides (module_contract is layer 0 although it lies inside fswgen.reference).
LAYERS: tuple[tuple[str, ...], ...] = (
    ("fswgen.reference.module_contract",),  # 0: the contract between the templates and every reader
    ("fswgen.reference",),  # 1: reference model, plant, interpreter: never the generator
    ("fswgen.files", "fswgen.project", "fswgen.eio", "fswgen.rapid_format"),  # 2: base
    ("fswgen.job",),  # 3
    ("fswgen.codegen",),  # 4
    ("fswgen.analysis",),  # 5
    ("fswgen.verification",),  # 6
    ("fswgen.kinds",),  # 7: one module per kind of generated module, over every layer below
    ("fswgen.cli", "fswgen.init_project", "fswgen.__main__", "fswgen"),  # 8: the command line
)

MAX_LINES = 1000

#: the error classes of the package that are not about bad input (so not InputError, not exit 2), and why
#: (exceptions that carry control flow, such as a GOTO or the program's end, are no errors)
NOT_INPUT_ERRORS = {
    "RenderError": "the templates wrote something that is not RAPID: a bug of fswgen",
    "RapidFormatError": "a value the formatter cannot write; the job checks turn it into a JobError first",
    "DuplicateNameError": "a RapidFormatError",
    "RapidError": "the interpreter's base; its load-time errors are InputErrors, its run-time stop exit 1",
    "RapidRuntimeError": "the program stopped on an error: a check that failed (exit 1)",
    "RapidRunError": "a RAPID error on its way to an ERROR handler, inside the interpreter",
    "FatalError": "the interpreter's non-recoverable stop, reported as a RapidRuntimeError",
    "SampleError": "the reference model's run-time error of the sampling TRAP, caught where its handler would be",
}


def _layer_of(module: str) -> int | None:
    """The layer of a module: of the most specific name above it ("fswgen" names only the package's
    __init__, so that a new top-level module must be given its layer here)."""
    best, layer = -1, None
    for i, names in enumerate(LAYERS):
        for name in names:
            below = module.startswith(name + ".") and name != "fswgen"
            if (module == name or below) and len(name) > best:
                best, layer = len(name), i
    return layer


@cache
def package_modules() -> dict[str, Path]:
    """{module name: source file} of every module of the installed fswgen, packages as their __init__."""
    found: dict[str, Path] = {}

    def visit(name: str) -> None:
        if name in found:
            return
        spec = importlib.util.find_spec(name)
        if spec is None or spec.origin is None or not spec.origin.endswith(".py"):
            return
        found[name] = Path(spec.origin)
        for sub in pkgutil.iter_modules(spec.submodule_search_locations or []):
            visit(f"{name}.{sub.name}")
        for target, _ in imports_of(name, found[name]):  # a subpackage mapped from another folder
            if target.startswith("fswgen."):
                for i in range(2, target.count(".") + 2):
                    visit(".".join(target.split(".")[:i]))

    visit("fswgen")
    return found


def imports_of(module: str, path: Path) -> list[tuple[str, int]]:
    """[(imported name, line)] of every import statement in the file, relative ones resolved. ``from X import
    Y`` gives X.Y when that is a module (X's __init__ is then only the way to it) and X otherwise."""
    tree = ast.parse(path.read_text(), str(path))
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out += [(a.name, node.lineno) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module
            for a in node.names:
                sub = f"{target}.{a.name}"
                out.append((sub if _is_module(sub) else target, node.lineno))
    return out


def _is_module(name: str) -> bool:
    try:
        return importlib.util.find_spec(name) is not None
    except (ModuleNotFoundError, ValueError):  # a name inside a module, not a module
        return False


@cache
def import_graph() -> dict[str, dict[str, int]]:
    """{module: {imported fswgen module: first line}}, only edges between modules of the package."""
    modules = package_modules()
    graph: dict[str, dict[str, int]] = {}
    for name, path in modules.items():
        edges: dict[str, int] = {}
        for target, line in imports_of(name, path):
            if target in modules and target != name:
                edges.setdefault(target, line)
        graph[name] = edges
    return graph


def _where(module: str, line: int) -> str:
    path = package_modules()[module]
    shown = path.relative_to(REPO_ROOT) if path.is_relative_to(REPO_ROOT) else path
    return f"{shown}:{line}"


def test_the_package_is_found_whole():
    modules = package_modules()
    for name in ("fswgen.cli", "fswgen.job.schema", "fswgen.reference.module_contract",
                 "fswgen.reference.rapid.compiler", "fswgen.reference.input_error", "fswgen.verification.verify"):
        assert name in modules, name
    assert [m for m in modules if _layer_of(m) is None] == []


def _cycles(graph: dict[str, dict[str, int]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan): the modules of each circle."""
    index, low, stack, on_stack, components = {}, {}, [], set(), []

    def connect(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                connect(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                components.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            connect(v)
    return components


def _one_cycle(graph: dict[str, dict[str, int]], component: set[str]) -> list[str]:
    """A shortest cycle from the component's first module back to it, inside the component."""
    start = min(component)
    paths = {start: [start]}
    frontier = [start]
    while frontier:
        nxt = []
        for v in frontier:
            for w in sorted(graph[v]):
                if w == start:
                    return paths[v] + [start]
                if w in component and w not in paths:
                    paths[w] = paths[v] + [w]
                    nxt.append(w)
        frontier = nxt
    raise AssertionError(component)


def test_no_import_circle():
    graph = import_graph()
    problems = []
    for component in _cycles(graph):
        cycle = _one_cycle(graph, set(component))
        steps = [f"{a} ({_where(a, graph[a][b])})" for a, b in zip(cycle, cycle[1:])]
        problems.append(f"{len(component)} modules import each other: {', '.join(component)}; one loop: "
                        + " -> ".join(steps + [cycle[-1]]))
    assert not problems, "import circles (a loop names each module and the line of its import of the next):\n  " + (
        "\n  ".join(problems))


def test_no_import_from_a_lower_layer_to_a_higher_one():
    graph = import_graph()
    problems = []
    for module, edges in sorted(graph.items()):
        for target, line in sorted(edges.items()):
            if target == "fswgen":
                # the package's __init__ (the version): Python runs it before any submodule anyway, so naming it
                # adds no dependency; were it to import a submodule, test_no_import_circle would show the loop
                continue
            if _layer_of(target) > _layer_of(module):
                problems.append(f"{_where(module, line)}: {module} (layer {_layer_of(module)}) imports {target}"
                                f" (layer {_layer_of(target)})")
    assert not problems, "imports up the layers:\n  " + "\n  ".join(problems)


def test_the_contract_imports_nothing_of_fswgen():
    assert import_graph()["fswgen.reference.module_contract"] == {}


def test_no_source_file_over_1000_lines():
    files = [p for p in package_modules().values()]
    files += [p for folder in ("tests", "benchmarks") for p in sorted((REPO_ROOT / folder).rglob("*.py"))]
    too_long = []
    for path in sorted(set(files)):
        n = len(path.read_text().splitlines())
        if n > MAX_LINES:
            shown = path.relative_to(REPO_ROOT) if path.is_relative_to(REPO_ROOT) else path
            too_long.append(f"{shown}: {n} lines")
    assert not too_long, f"source files over {MAX_LINES} lines:\n  " + "\n  ".join(too_long)


def test_every_exception_is_an_input_error_or_named_as_not_one():
    """A bad-input error must derive from InputError (the command line exits 2 on it, with its one line);
    any other exception class of the package is listed above with the reason it is not about input."""
    from fswgen.reference.input_error import InputError

    unlisted = []
    for name in package_modules():
        if name.endswith("__main__"):
            continue  # running it is the command
        for cls_name, cls in vars(importlib.import_module(name)).items():
            error = inspect.isclass(cls) and (issubclass(cls, ValueError) or cls_name.endswith("Error"))
            if (error and cls.__module__ == name and not issubclass(cls, InputError)
                    and cls_name not in NOT_INPUT_ERRORS):
                unlisted.append(f"{name}.{cls_name}")
    assert not unlisted, f"exceptions neither InputError nor in NOT_INPUT_ERRORS: {unlisted}"
