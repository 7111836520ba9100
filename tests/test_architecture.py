"""The package's layers: imports point one way, close no circle, and sit at module level.

Each module of ``slosh_fmu`` belongs to a layer (:data:`LAYERS`, lowest first). A module may
import from its own subpackage and from lower layers only; two subpackages of the same
layer (``sph`` and ``theory``) do not import each other (the single modules of a layer
may, as long as no circle closes). The import graph has no cycle.
Imports stand at the top of a module (none inside a function), except the lazy public
names of the package's ``__init__`` (so that ``import slosh_fmu.sph`` loads no FMI code),
and the package imports itself by relative imports only (the copy bundled inside an FMU
has another name).
"""

from __future__ import annotations

import ast
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "slosh_fmu"

#: Layers, lowest first: the first dotted prefix that matches a module names its layer.
LAYERS = (
    ("errors", "component", "timeseries", "plots", "numba_cache", "fmi.compute_thread"),
    ("mechanics",),
    ("sph", "theory"),
    ("scene",),
    ("liquid",),
    ("simulation",),
    ("fmi",),
    ("cosim",),
    ("studies",),
    ("api", "report", "cli", "__main__"),
)
#: Functions allowed to import: the package's lazy public names.
LAZY_IMPORTS = {("", "__getattr__")}


def _modules() -> dict[str, Path]:
    """Dotted name relative to the package ('' for its __init__) -> file."""
    out = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(PACKAGE).with_suffix("")
        parts = list(rel.parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


def _layer(module: str) -> tuple[int, str]:
    """(rank, group) of a module: the group is the matched prefix."""
    best = None
    for rank, prefixes in enumerate(LAYERS):
        for prefix in prefixes:
            if module == prefix or module.startswith(prefix + "."):
                if best is None or len(prefix) > len(best[1]):
                    best = (rank, prefix)
    if best is None:
        raise AssertionError(f"module {module!r} belongs to no layer of LAYERS")
    return best


def _package_of(module: str, path: Path) -> str:
    return module if path.name == "__init__.py" else module.rpartition(".")[0]


def _resolve(module: str, path: Path, node: ast.ImportFrom) -> list[str]:
    """The package modules an ImportFrom node imports (a name that is a module counts as
    that module, else the module it is taken from)."""
    base = _package_of(module, path).split(".") if _package_of(module, path) else []
    if node.level > 1:
        base = base[: len(base) - (node.level - 1)]
    target = ".".join(base + ([node.module] if node.module else []))
    mods = _modules()
    out = []
    for alias in node.names:
        sub = f"{target}.{alias.name}" if target else alias.name
        out.append(sub if sub in mods else target)
    return out


def _imports(module: str, path: Path):
    """(imported package module, line, inside a function name or None) for each import."""
    tree = ast.parse(path.read_text())
    found = []

    def visit(node, func):
        for child in ast.iter_child_nodes(node):
            f = child.name if isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef)) else func
            if isinstance(child, ast.ImportFrom):
                if child.level == 0 and child.module and child.module.split(".")[0] == "slosh_fmu":
                    found.append(("<absolute>", child.lineno, func))
                elif child.level > 0:
                    found.extend((t, child.lineno, func) for t in _resolve(module, path, child))
            elif isinstance(child, ast.Import):
                for alias in child.names:
                    if alias.name.split(".")[0] == "slosh_fmu":
                        found.append(("<absolute>", child.lineno, func))
                if func is not None:
                    found.append((None, child.lineno, func))
            if isinstance(child, ast.ImportFrom) and func is not None and child.level == 0:
                found.append((None, child.lineno, func))
            visit(child, f)

    visit(tree, None)
    return found


def _graph():
    graph = {}
    for module, path in _modules().items():
        graph[module] = {t for t, _, f in _imports(module, path) if t and not t.startswith("<")
                         and f is None and t != module}
    return graph


def test_pyproject_ships_every_subpackage():
    """pyproject.toml lists the packages by hand (it maps ``models/`` into the wheel): the
    list must be the tree's subpackages plus that mapped one."""
    config = tomllib.loads((PACKAGE.parent / "pyproject.toml").read_text())["tool"]["setuptools"]
    on_disk = {".".join(p.parent.relative_to(PACKAGE.parent).parts)
               for p in PACKAGE.rglob("__init__.py")}
    mapped = set(config["package-dir"])
    assert set(config["packages"]) == on_disk | mapped
    assert all((PACKAGE.parent / d).is_dir() for d in config["package-dir"].values())


def test_every_module_belongs_to_a_layer():
    for module in _modules():
        if module:
            _layer(module)


def test_imports_point_down_the_layers():
    wrong = []
    for module, deps in _graph().items():
        if not module:
            continue
        rank, group = _layer(module)
        for dep in deps:
            if not dep:
                continue
            d_rank, d_group = _layer(dep)
            siblings = (d_rank == rank and d_group != group
                        and (PACKAGE / group).is_dir() and (PACKAGE / d_group).is_dir())
            if d_rank > rank or siblings:
                wrong.append(f"{module} (layer {rank}, {group}) imports {dep} "
                             f"(layer {d_rank}, {d_group})")
    assert not wrong, "\n".join(wrong)


def test_the_import_graph_has_no_cycle():
    graph = _graph()
    state, stack, cycles = {}, [], []

    def dfs(m):
        state[m] = 1
        stack.append(m)
        for d in sorted(graph.get(m, ())):
            if state.get(d) == 1:
                cycles.append(" -> ".join(stack[stack.index(d):] + [d]))
            elif d in graph and not state.get(d):
                dfs(d)
        stack.pop()
        state[m] = 2

    for m in sorted(graph):
        if not state.get(m):
            dfs(m)
    assert not cycles, "\n".join(cycles)


def test_no_import_inside_a_function_and_no_absolute_self_import():
    bad = []
    for module, path in _modules().items():
        for target, line, func in _imports(module, path):
            rel = f"{path.relative_to(PACKAGE.parent)}:{line}"
            if target == "<absolute>":
                bad.append(f"{rel}: absolute import of slosh_fmu (use a relative import)")
            elif func is not None and (module, func) not in LAZY_IMPORTS:
                bad.append(f"{rel}: import inside {func}()")
    assert not bad, "\n".join(bad)


def test_this_test_sees_an_upward_import(tmp_path):
    # the checker itself: a module of the sph layer importing the fmi layer is reported
    fake = tmp_path / "pair.py"
    fake.write_text("from ..fmi.variables import UNITS\n")
    targets = _resolve("sph.pair", PACKAGE / "sph" / "pair.py",
                       ast.parse(fake.read_text()).body[0])
    assert targets == ["fmi.variables"]
    assert _layer(targets[0])[0] > _layer("sph.pair")[0]


@pytest.mark.parametrize("subpackage, forbidden", [
    ("slosh_fmu.sph", ("fmpy", "pythonfmu", "slosh_fmu.fmi", "slosh_fmu.cosim", "dask")),
    ("slosh_fmu.simulation", ("fmpy", "pythonfmu", "slosh_fmu.fmi", "slosh_fmu.cosim")),
    ("slosh_fmu.liquid", ("fmpy", "pythonfmu", "slosh_fmu.fmi", "slosh_fmu.cosim")),
])
def test_the_physics_core_loads_no_fmi_code(subpackage, forbidden):
    code = (f"import sys, {subpackage}\n"
            f"bad = sorted(m for m in sys.modules if m.split('.')[0] in {forbidden!r} "
            f"or any(m == f or m.startswith(f + '.') for f in {forbidden!r}))\n"
            "print(','.join(bad))")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.strip() == "", f"import {subpackage} loaded {done.stdout.strip()}"
