"""The import graph of the installed packages: layers point one way, modules form no cycle.

Layers, bottom to top (a package may import only those listed for it):

    mp_ompl   robot-agnostic core, planner, refinement, identification (and the errors)
    robots    robot descriptions (URDF, names, limits)            -> mp_ompl
    control   control laws and primitives (pinocchio)             -> mp_ompl, robots
    sim       the simulated robot (MuJoCo, dm-control)            -> mp_ompl, robots
    loco      planner + controllers + simulator together          -> all of the above

Every ``import`` counts, for the layers and for cycles: also those inside functions and
under ``if TYPE_CHECKING:``. A deferred or type-only import does not fail at import time,
but it still makes two modules depend on each other, so neither reads or changes alone.
"""

from __future__ import annotations

import ast
import importlib.util
from pathlib import Path

import pytest

ALLOWED: dict[str, set[str]] = {
    "mp_ompl": set(),
    "robots": {"mp_ompl"},
    "control": {"mp_ompl", "robots"},
    "sim": {"mp_ompl", "robots"},
    "loco": {"mp_ompl", "robots", "control", "sim"},
}
#: Third-party stacks a layer must not load (the core must stay light; sim knows no OMPL).
FORBIDDEN_THIRD_PARTY: dict[str, set[str]] = {
    "robots": {"ompl", "pinocchio", "mujoco", "dm_control", "casadi"},
    "control": {"ompl", "mujoco", "dm_control"},
    "sim": {"ompl", "pinocchio"},
}


def _package_files(package: str) -> dict[str, Path]:
    """Module name -> file of every module of the installed ``package``."""
    spec = importlib.util.find_spec(package)
    assert spec is not None and spec.submodule_search_locations, f"{package} is not installed"
    root = Path(next(iter(spec.submodule_search_locations)))
    out = {}
    for path in sorted(root.rglob("*.py")):
        parts = path.relative_to(root.parent).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        out[name] = path
    return out


def _is_type_checking(node: ast.If) -> bool:
    test = node.test
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


def _imports(module: str, tree: ast.Module) -> tuple[set[str], set[str]]:
    """(every imported module, module-level runtime imports) of one parsed module."""
    every: set[str] = set()
    top: set[str] = set()
    is_package = False  # relative imports are resolved against the module's package

    def names(node: ast.AST) -> list[str]:
        if isinstance(node, ast.Import):
            return [a.name for a in node.names]
        if isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                pkg = module.split(".")[: -node.level or None] if not is_package else []
                base = ".".join([*pkg, base]) if base else ".".join(pkg)
            # ``from pkg import sub`` may import a submodule: count both
            return [base, *(f"{base}.{a.name}" for a in node.names)]
        return []

    for node in ast.walk(tree):
        every.update(names(node))

    def visit_body(body: list[ast.stmt]) -> None:
        for stmt in body:
            if isinstance(stmt, ast.If) and _is_type_checking(stmt):
                continue
            if isinstance(stmt, (ast.Import, ast.ImportFrom)):
                top.update(names(stmt))
            elif isinstance(stmt, (ast.If, ast.Try, ast.With)):
                for field in ("body", "orelse", "finalbody", "handlers"):
                    for sub in getattr(stmt, field, []):
                        visit_body(sub.body if isinstance(sub, ast.ExceptHandler) else [sub])

    visit_body(tree.body)
    return every, top


@pytest.fixture(scope="module")
def graph() -> dict[str, tuple[set[str], set[str]]]:
    out = {}
    for package in ALLOWED:
        for module, path in _package_files(package).items():
            out[module] = _imports(module, ast.parse(path.read_text(), str(path)))
    return out


def test_every_layer_imports_only_the_layers_below(graph) -> None:
    violations = []
    for module, (every, _) in sorted(graph.items()):
        layer = module.split(".")[0]
        for target in sorted(every):
            top = target.split(".")[0]
            if top in ALLOWED and top != layer and top not in ALLOWED[layer]:
                violations.append(f"{module} imports {target}")
            if top in FORBIDDEN_THIRD_PARTY.get(layer, ()):
                violations.append(f"{module} imports {target} (forbidden in {layer})")
    assert not violations, "\n".join(violations)


def test_the_core_of_mp_ompl_never_imports_ompl(graph) -> None:
    # mp_ompl.ompl and the refinement workers are the only places that touch OMPL.
    offenders = [
        module
        for module, (every, _) in graph.items()
        if module.startswith("mp_ompl")
        and not module.startswith(("mp_ompl.ompl", "mp_ompl.refine", "mp_ompl.cli"))
        and any(t == "ompl" or t.startswith("ompl.") for t in every)
    ]
    assert not offenders


@pytest.mark.parametrize("package", list(ALLOWED))
def test_modules_form_no_import_cycle(graph, package: str) -> None:
    # A cycle across packages imports a layer above its own: the layer test reports it.
    mine = {m: imports for m, imports in graph.items() if m.split(".")[0] == package}
    edges = {
        module: {t for t in every if t in mine and t != module}
        for module, (every, _) in mine.items()
    }
    # Tarjan's strongly connected components; any component of size > 1 is a cycle.
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    cycles: list[list[str]] = []

    def connect(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in edges[v]:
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
            # a package's __init__ importing its own submodules is not a cycle of ours
            real = [m for m in component if not any(o.startswith(m + ".") for o in component)]
            if len(component) > 1 and len(real) > 1:
                cycles.append(sorted(component))

    for v in sorted(edges):
        if v not in index:
            connect(v)
    assert not cycles, cycles


def test_the_checker_sees_a_violation_and_a_cycle() -> None:
    # The checks above must be able to fail: feed them a made-up sim module importing
    # control, and two modules importing each other.
    every, top = _imports(
        "sim.fake", ast.parse("import control.model\nfrom sim import quadruped_sim")
    )
    assert "control.model" in every and "sim.quadruped_sim" in top
    fake = {"a.x": ({"a.y"}, {"a.y"}), "a.y": ({"a.x"}, {"a.x"})}
    with pytest.raises(AssertionError):
        test_modules_form_no_import_cycle(fake, "a")
    # a cycle closed only by a function-level import and one closed by a type-only import
    deferred = "def f():\n    from a.x import g\n"
    type_only = "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from a.x import T\n"
    for closing in (deferred, type_only):
        fake = {
            "a.x": _imports("a.x", ast.parse("import a.y")),
            "a.y": _imports("a.y", ast.parse(closing)),
        }
        assert "a.x" not in fake["a.y"][1]  # not a runtime import at module level
        with pytest.raises(AssertionError):
            test_modules_form_no_import_cycle(fake, "a")
    with pytest.raises(AssertionError):
        test_every_layer_imports_only_the_layers_below({"sim.fake": (every, top)})
