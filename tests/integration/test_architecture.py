"""The package's import graph: no circles, dependencies pointing one way, and the libraries
that only one module may touch (an AST walk over every import, function-level ones included)."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

from testpaths import ROOT
PACKAGE = ROOT / "harness"

#: layers, lowest first: a module may import its own layer and the layers below it only
LAYERS = (
    ("harness._version", "harness.errors", "harness.settings", "harness.resources", "harness.config"),
    ("harness.interfaces", "harness.registry"),
    ("harness.vision", "harness.estimation", "harness.control", "harness.plants"),
    ("harness.scenario",),
    ("harness.runfolder",),
    ("harness.flight",),
    ("harness.sweep",),
    ("harness.envs",),
    ("harness", "harness.cli"),
    ("research",),
)
#: third-party libraries only these modules import
OWNED = {"jsbsim": {"harness.plants.jsbsim"}, "yaml": {"harness.scenario.loader"},
         "gymnasium": {"harness.envs", "harness.envs.landing"}}


def _module_name(path: Path) -> str:
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _modules() -> dict[str, Path]:
    return {_module_name(p): p for p in PACKAGE.rglob("*.py")}


def _imports(path: Path, modules) -> tuple[set[str], set[str]]:
    """(harness modules, top-level third-party names) that ``path`` imports anywhere."""
    ours, theirs = set(), set()
    me = _module_name(path)
    package = me if path.name == "__init__.py" else me.rpartition(".")[0]
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join(anchor + ([base] if base else []))
            names = [f"{base}.{a.name}" if f"{base}.{a.name}" in modules else base for a in node.names]
        else:
            continue
        for name in names:
            if name == "harness" or name.startswith("harness."):
                while name not in modules and "." in name:
                    name = name.rpartition(".")[0]
                if name != me:
                    ours.add(name)
            else:
                theirs.add(name.split(".")[0])
    return ours, theirs


@pytest.fixture(scope="module")
def graph():
    modules = _modules()
    return {m: _imports(p, modules) for m, p in modules.items()}


def _layer(module: str) -> int:
    best, depth = None, -1
    for i, layer in enumerate(LAYERS):
        for prefix in layer:
            if (module == prefix or module.startswith(prefix + ".")) and len(prefix) > depth:
                best, depth = i, len(prefix)
    if best is None:
        raise AssertionError(f"{module} is in no layer of LAYERS")
    return best


def test_there_are_no_import_circles(graph):
    edges = {m: deps for m, (deps, _) in graph.items()}
    index, low, stack, on, circles = {}, {}, [], set(), []

    def visit(v, counter=[0]):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in edges[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                circles.append(sorted(comp))

    for v in sorted(edges):
        if v not in index:
            visit(v)
    assert circles == []


def test_imports_point_down_the_layers(graph):
    climbing = sorted(f"{m} -> {d}" for m, (deps, _) in graph.items() for d in deps if _layer(d) > _layer(m))
    assert climbing == []


@pytest.mark.parametrize("library", sorted(OWNED))
def test_only_its_owner_imports_a_library(graph, library):
    importers = {m for m, (_, theirs) in graph.items() if library in theirs}
    assert importers <= OWNED[library], importers - OWNED[library]


def test_the_harness_never_imports_the_research_code(graph):
    """research/ (benchmarks, tables, the report) sits above the harness and outside the wheel."""
    importers = {m for m, (_, theirs) in graph.items() if "research" in theirs}
    assert importers == set()
    assert (ROOT / "research" / "__init__.py").is_file() and not (PACKAGE / "reports").exists()


def test_the_walk_sees_function_level_and_relative_imports(tmp_path):
    """The checks above are only as good as the walk: it must see an import inside a function."""
    modules = {"harness.a": None, "harness.b": None, "harness.c": None}
    src = tmp_path / "harness" / "a.py"
    src.parent.mkdir()
    src.write_text("def f():\n    from harness.b import x\n    import yaml\nfrom . import c\n")
    global ROOT
    saved, ROOT = ROOT, tmp_path
    try:
        ours, theirs = _imports(src, modules)
    finally:
        ROOT = saved
    assert ours == {"harness.b", "harness.c"} and theirs == {"yaml"}


@pytest.mark.parametrize("module", ["flight/loop.py", "flight/runner.py", "estimation/schedule.py"])
def test_the_loop_and_the_builder_ask_components_through_the_contract(module):
    """No hasattr/getattr on a component outside harness.interfaces.member (the one place that
    knows a role's optional members and what stands in for them)."""
    tree = ast.parse((PACKAGE / module).read_text())
    probes = [ast.unparse(n) for n in ast.walk(tree)
              if isinstance(n, ast.Call) and isinstance(n.func, ast.Name) and n.func.id in ("hasattr", "getattr")
              and not (n.func.id == "getattr" and ast.unparse(n.args[0]) in ("parts", "detection"))]
    assert probes == []


def test_member_knows_only_the_declared_optional_members():
    from harness.interfaces import OPTIONAL_MEMBERS, member

    class Bare:
        pass

    for role, members in OPTIONAL_MEMBERS.items():
        for name, default in members.items():
            assert member(role, Bare(), name) == default
    with pytest.raises(KeyError, match="no optional member of a controller"):
        member("controller", Bare(), "lgo")
