"""The layout stays as documented: no module reaches into another's private names."""

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).parents[1] / "src"
PACKAGE = "stitchmesh"
MODULES = sorted((SRC / PACKAGE).rglob("*.py"))

ALLOWED: set[str] = set()  # private names others may use: none


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(SRC).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _package_of(path: Path) -> str:
    name = _module_name(path)
    return name if path.name == "__init__.py" else name.rpartition(".")[0]


def _resolve(path: Path, node: ast.ImportFrom) -> str:
    """The absolute module an ``from ... import`` names."""
    if node.level == 0:
        return node.module or ""
    base = _package_of(path).split(".")
    base = base[: len(base) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def _private(name: str) -> bool:
    return name.startswith("_") and not (name.startswith("__") and name.endswith("__"))


def private_imports(path: Path, source: str | None = None) -> list[str]:
    """Every private name of another stitchmesh module that `path` imports or uses.

    A private name is one with a leading underscore (not a dunder). A module may
    use its own private names, and a package's private modules (``shapes._grid``)
    may be imported by the modules of that package only.
    """
    tree = ast.parse(source if source is not None else path.read_text(encoding="utf-8"))
    own = _module_name(path)
    package = _package_of(path)
    found = []
    aliases = {}  # local name -> stitchmesh module it stands for
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            target = _resolve(path, node)
            if not target.startswith(PACKAGE):
                continue
            hidden = [p for p in target.split(".") if _private(p)]
            if hidden and not (target.rpartition(".")[0] == package or target == own):
                found.append(f"{own}:{node.lineno} imports the private module {target}")
            for alias in node.names:
                if _private(alias.name) and target != own:
                    found.append(f"{own}:{node.lineno} imports {target}.{alias.name}")
                aliases[alias.asname or alias.name] = f"{target}.{alias.name}"
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.startswith(PACKAGE):
                    aliases[alias.asname or alias.name.split(".")[0]] = alias.name
    for node in ast.walk(tree):
        if (isinstance(node, ast.Attribute) and _private(node.attr)
                and isinstance(node.value, ast.Name) and node.value.id in aliases):
            target = aliases[node.value.id]
            if target != own and f"{target}.{node.attr}" not in ALLOWED:
                found.append(f"{own}:{node.lineno} uses {target}.{node.attr}")
    return found


@pytest.mark.parametrize("path", MODULES, ids=_module_name)
def test_no_module_imports_another_modules_private_names(path):
    assert private_imports(path) == []


def test_the_check_finds_private_imports():
    stitch = SRC / PACKAGE / "conformity.py"
    assert private_imports(stitch, "from .stitch import _ball_pairs, default_eps\n") == [
        "stitchmesh.conformity:1 imports stitchmesh.stitch._ball_pairs"]
    assert private_imports(stitch, "from . import quality\nquality._CHUNK\n") == [
        "stitchmesh.conformity:2 uses stitchmesh.quality._CHUNK"]
    assert private_imports(stitch, "from .shapes._grid import block_mesh\n") == [
        "stitchmesh.conformity:1 imports the private module stitchmesh.shapes._grid"]
    planar = SRC / PACKAGE / "shapes" / "planar.py"
    assert private_imports(planar, "from ._grid import block_mesh\n") == []  # its own package
    assert private_imports(stitch, "from .mesh import Mesh\nMesh.__name__\n") == []
    assert private_imports(stitch, "from .mesh import Mesh\nMesh.from_trusted\n") == []
    assert private_imports(stitch, "from .mesh import Mesh\nMesh._set_fields\n") == [
        "stitchmesh.conformity:2 uses stitchmesh.mesh.Mesh._set_fields"]


# -- import circles and module sizes ---------------------------------------------------------
def imports_of(path: Path) -> set[str]:
    """The stitchmesh modules `path` imports anywhere (at the top or inside functions)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    names = {_module_name(p) for p in MODULES}
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            target = _resolve(path, node)
            submodules = {f"{target}.{alias.name}" for alias in node.names} & names
            found |= submodules  # ``from . import geometry`` imports a module
            if target in names and len(submodules) < len(node.names):
                found.add(target)
        elif isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names if alias.name in names)
    found.discard(_module_name(path))
    return found


def import_circles() -> list[list[str]]:
    """The strongly connected groups of more than one module in the import graph."""
    graph = {_module_name(p): imports_of(p) for p in MODULES}
    # a package imports its __init__ when one of its modules is imported: not an edge here
    index, low, stack, on_stack, groups = {}, {}, [], set(), []

    def visit(node):
        index[node] = low[node] = len(index)
        stack.append(node)
        on_stack.add(node)
        for other in sorted(graph.get(node, ())):
            if other not in index:
                visit(other)
                low[node] = min(low[node], low[other])
            elif other in on_stack:
                low[node] = min(low[node], index[other])
        if low[node] == index[node]:
            group = []
            while True:
                other = stack.pop()
                on_stack.discard(other)
                group.append(other)
                if other == node:
                    break
            if len(group) > 1:
                groups.append(sorted(group))

    for node in sorted(graph):
        if node not in index:
            visit(node)
    return sorted(groups)


# Circles still to break (each helper's split removes its own); the list only shrinks.
KNOWN_CIRCLES: list[list[str]] = []


def test_no_import_circles_even_through_imports_inside_functions():
    circles = import_circles()
    assert [c for c in circles if c not in KNOWN_CIRCLES] == []
    assert [c for c in KNOWN_CIRCLES if c not in circles] == [], \
        "a circle was broken: remove it from KNOWN_CIRCLES"


MAX_LINES = 700
# Modules still over the limit, until their splits land; the list only shrinks.
OVER_LIMIT: set[str] = set()
STILL_TO_SPLIT: set[str] = set()


def test_no_module_exceeds_700_lines():
    sizes = {_module_name(p): len(p.read_text(encoding="utf-8").splitlines()) for p in MODULES}
    over = {name for name, size in sizes.items() if size > MAX_LINES}
    assert over - OVER_LIMIT - STILL_TO_SPLIT == set()
    assert STILL_TO_SPLIT <= over, "a module was split: remove it from STILL_TO_SPLIT"


# -- the layers of docs/architecture.md --------------------------------------------------------
ARCHITECTURE = Path(__file__).parents[1] / "docs" / "architecture.md"


def documented_layers() -> dict[str, int]:
    """``{top-level module or package: its layer's row}`` from docs/architecture.md's table."""
    rows = {}
    table = [line for line in ARCHITECTURE.read_text(encoding="utf-8").splitlines()
             if line.startswith("| ") and not line.startswith("| layer")]
    for rank, line in enumerate(table):
        modules = line.split("|")[2]
        for name in modules.split("`")[1::2]:
            rows[name.removesuffix(".py").removesuffix("/")] = rank
    return rows


def test_every_module_imports_only_from_its_layer_and_those_above():
    layers = documented_layers()
    tops = {_module_name(p).split(".")[1] for p in MODULES if _module_name(p) != PACKAGE}
    assert tops - set(layers) == set(), "modules missing from docs/architecture.md's table"
    assert set(layers) - tops == set(), "docs/architecture.md names modules that do not exist"
    upward = []
    for path in MODULES:
        name = _module_name(path)
        if name == PACKAGE:
            continue
        source = name.split(".")[1]
        for target in imports_of(path):
            top = target.split(".")[1] if "." in target else None
            if top in layers and layers[top] > layers[source]:
                upward.append(f"{name} imports {target}")
    assert upward == []
