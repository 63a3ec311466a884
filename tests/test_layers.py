"""The layers, read from the source: every import of ocp/, models/, problems/ and cli/ (those
inside functions too), checked against the rules and for cycles.

models/ and ocp/ import nothing of the other project packages, problems/ imports models/ and
ocp/, cli/ imports only problems/ and the version, and the top package fluid_ocp (fluid_ocp/, its
one __init__.py: fluid_ocp.load, fluid_ocp.solve, ...) only problems/; no layer imports the top.
The folders are packages of one namespace through pyproject.toml's package-dir (ocp/ is
fluid_ocp.ocp, ...), which path-based tools do not see; this test reads the mapping from there.
"""
import ast
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
#: the layer of the top package, fluid_ocp itself
TOP = "top"
#: package -> the other project packages it may import
ALLOWED = {"models": set(), "ocp": set(), "problems": {"models", "ocp"}, "cli": {"problems"},
           TOP: {"problems"}}
#: single modules a layer may import beyond ALLOWED: the CLI's version string
EXCEPTIONS = {"cli": {"fluid_ocp.ocp._version"}}


def package_dirs(root: Path = ROOT) -> dict[str, Path]:
    """fluid_ocp.X -> its folder, from pyproject.toml's [tool.setuptools] package-dir."""
    with open(root / "pyproject.toml", "rb") as fh:
        mapping = tomllib.load(fh)["tool"]["setuptools"]["package-dir"]
    return {name: root / folder for name, folder in mapping.items()}


def modules(dirs: dict[str, Path]) -> dict[str, Path]:
    """Every module of the mapped packages (subpackages included): dotted name -> file."""
    found = {}
    for package, folder in dirs.items():
        for path in folder.rglob("*.py"):
            parts = list(path.relative_to(folder).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts.pop()
            found[".".join([package, *parts])] = path
    return found


def imports(name: str, path: Path, known: set[str]) -> list[tuple[str, int]]:
    """(imported project module, line) for every import statement anywhere in the file.

    ``from pkg import sub`` counts as an import of the module pkg.sub when there is one, else of
    pkg; relative imports are resolved against the module's own package.
    """
    package = name.split(".") if path.name == "__init__.py" else name.split(".")[:-1]
    found = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
        if isinstance(node, ast.Import):
            found += [(alias.name, node.lineno) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = package[:len(package) - node.level + 1] if node.level else []
            module = ".".join(base + ([node.module] if node.module else []))
            for alias in node.names:
                whole = f"{module}.{alias.name}"
                found.append((whole if whole in known else module, node.lineno))
    return [(m, line) for m, line in found if m.startswith("fluid_ocp.")]


def graph(root: Path = ROOT) -> tuple[dict[str, Path], dict[str, list[tuple[str, int]]]]:
    mods = modules(package_dirs(root))
    return mods, {name: imports(name, path, set(mods)) for name, path in mods.items()}


def layer(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else TOP


def upward(mods, edges) -> list[str]:
    """Imports that break :data:`ALLOWED`, as "file:line: module imports target"."""
    bad = set()
    for name, targets in edges.items():
        own = layer(name)
        for target, line in targets:
            other = layer(target)
            if other != own and other not in ALLOWED[own] and target not in EXCEPTIONS.get(own, ()):
                bad.add(f"{mods[name]}:{line}: {name} imports {target}")
    return sorted(bad)


def cycles(edges) -> list[list[str]]:
    """The import cycles between modules: each strongly connected component of more than one
    module (or a module importing itself), found by Tarjan's algorithm without recursion."""
    succ = {n: sorted({t for t, _ in ts if t in edges}) for n, ts in edges.items()}
    index, low, on_stack, stack, out = {}, {}, set(), [], []
    for start in sorted(succ):
        if start in index:
            continue
        work = [(start, iter(succ[start]))]
        index[start] = low[start] = len(index)
        stack.append(start)
        on_stack.add(start)
        while work:
            node, children = work[-1]
            child = next(children, None)
            if child is None:
                work.pop()
                if work:
                    low[work[-1][0]] = min(low[work[-1][0]], low[node])
                if low[node] == index[node]:
                    component = []
                    while True:
                        member = stack.pop()
                        on_stack.discard(member)
                        component.append(member)
                        if member == node:
                            break
                    if len(component) > 1 or node in succ[node]:
                        out.append(sorted(component))
            elif child not in index:
                index[child] = low[child] = len(index)
                stack.append(child)
                on_stack.add(child)
                work.append((child, iter(succ[child])))
            elif child in on_stack:
                low[node] = min(low[node], index[child])
    return out


MODS, EDGES = graph()


def test_the_mapping_covers_the_four_layers_and_the_top():
    assert {layer(m) for m in MODS} == set(ALLOWED)
    assert len(MODS) > 60           # every module was found, subpackages included
    assert [m for m in MODS if layer(m) == TOP] == ["fluid_ocp"]      # one __init__.py


def test_the_top_package_only_re_exports_problems_names():
    """Every name fluid_ocp gives comes from fluid_ocp.problems, imported on first use (an
    import at its top would load the model and CasADi for ``import fluid_ocp.ocp``)."""
    import fluid_ocp

    targets = {t for t, _ in EDGES["fluid_ocp"]}
    assert targets and all(layer(t) == "problems" for t in targets), targets
    tree = ast.parse(MODS["fluid_ocp"].read_text(encoding="utf-8"))
    assert not [n for n in tree.body if isinstance(n, (ast.Import, ast.ImportFrom))
                and getattr(n, "module", None) != "__future__"]
    for name in fluid_ocp.__all__:
        assert getattr(fluid_ocp, name) is not None, name


@pytest.mark.parametrize("package", sorted(ALLOWED))
def test_no_module_imports_a_layer_it_may_not(package):
    bad = upward(MODS, {n: t for n, t in EDGES.items() if layer(n) == package})
    assert bad == [], "\n".join(bad)


def test_no_import_cycle_between_modules():
    assert cycles(EDGES) == []


def test_the_check_sees_function_level_relative_imports_and_their_cycles(tmp_path):
    """The kind of import that hid the cycles: relative, inside a function, one layer up."""
    (tmp_path / "pyproject.toml").write_text(
        '[tool.setuptools]\npackage-dir = {"fluid_ocp.models" = "m", "fluid_ocp.cli" = "c"}\n')
    for folder, files in {"m": {"__init__.py": "", "a.py": "def f():\n    from .b import g\n",
                                "b.py": "from . import a\nimport fluid_ocp.cli.x\n"},
                          "c": {"__init__.py": "", "x.py": "def h():\n    from fluid_ocp import models\n"}}.items():
        (tmp_path / folder).mkdir()
        for name, text in files.items():
            (tmp_path / folder / name).write_text(text)
    mods, edges = graph(tmp_path)
    assert cycles(edges) == [["fluid_ocp.models.a", "fluid_ocp.models.b"]]
    assert sorted(b.split(": ", 1)[1] for b in upward(mods, edges)) == [
        "fluid_ocp.cli.x imports fluid_ocp.models", "fluid_ocp.models.b imports fluid_ocp.cli.x"]
