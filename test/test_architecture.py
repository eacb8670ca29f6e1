"""The package's imports, read from the source with ast: every
import statement of every module counts, at module level, inside a function or under
`if TYPE_CHECKING:` alike (a circle or a forbidden import through any of them is still one)."""

from __future__ import annotations

import ast
import functools
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "octogripper_ros"


@dataclass(frozen=True)
class Import:
    importer: str  # the importing module, e.g. 'octogripper_ros.link.engine'
    target: str  # the module it names: 'octogripper_ros.link.wire', 'rclpy.node'
    line: int

    def __str__(self) -> str:
        return f"{self.importer}:{self.line} imports {self.target}"


def modules(package: Path = PACKAGE) -> dict[str, Path]:
    """Dotted module name -> its file, for every .py under the package (a package is its
    __init__.py)."""
    found = {}
    for path in sorted(package.rglob("*.py")):
        parts = list(path.relative_to(package.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        found[".".join(parts)] = path
    return found


def imports_of(name: str, path: Path, known: dict[str, Path]) -> list[Import]:
    """Every import in the module's source. `from pkg import x` names pkg.x when that is a
    module of the package (`from . import wire`), else pkg itself; relative imports are made
    absolute."""
    is_package = path.name == "__init__.py"
    here = name.split(".") if is_package else name.split(".")[:-1]
    found: list[Import] = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            found += [Import(name, alias.name, node.lineno) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = here[: len(here) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            for alias in node.names:
                sub = f"{target}.{alias.name}"
                found.append(Import(name, sub if sub in known else target, node.lineno))
    return list(dict.fromkeys(found))  # `from x import a, b`: one import of x


def all_imports(package: Path = PACKAGE) -> list[Import]:
    known = modules(package)
    return [imp for name, path in known.items() for imp in imports_of(name, path, known)]


@functools.cache
def package_imports() -> tuple[Import, ...]:
    return tuple(all_imports())


def circles(imports: Iterable[Import], names: set[str]) -> list[list[Import]]:
    """The import circles among `names`: for each strongly connected group of two or more
    modules, the imports that bind it."""
    graph: dict[str, set[str]] = {name: set() for name in names}
    for imp in imports:
        if imp.importer in names and imp.target in names and imp.target != imp.importer:
            graph[imp.importer].add(imp.target)
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    groups: list[set[str]] = []

    def visit(v: str) -> None:  # Tarjan's algorithm
        index[v] = low[v] = len(index)
        stack.append(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            group = set()
            while (w := stack.pop()) != v:
                group.add(w)
            if group:
                groups.append(group | {v})

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return [
        sorted(
            (i for i in imports if i.importer in g and i.target in g and i.importer != i.target),
            key=str,
        )
        for g in groups
    ]


# ---- the reader itself: it must see what it claims to see ------------------------------
def _package(tmp_path: Path, files: dict[str, str]) -> Path:
    root = tmp_path / "pkg"
    for rel, text in files.items():
        (root / rel).parent.mkdir(parents=True, exist_ok=True)
        (root / rel).write_text(text)
    return root


def test_the_reader_sees_local_type_checking_and_relative_imports(tmp_path: Path) -> None:
    root = _package(
        tmp_path,
        {
            "__init__.py": "",
            "a.py": (
                "from typing import TYPE_CHECKING\n"
                "if TYPE_CHECKING:\n    from .b import B\n"
                "def f():\n    import pkg.c\n    from . import d\n"
            ),
            "b.py": "",
            "c.py": "",
            "d.py": "",
            "sub/__init__.py": "from ..b import thing\nfrom . import e\n",
            "sub/e.py": "from .. import a\n",
        },
    )
    found = {(i.importer, i.target) for i in all_imports(root)}
    assert {("pkg.a", "pkg.b"), ("pkg.a", "pkg.c"), ("pkg.a", "pkg.d")} <= found
    assert {("pkg.sub", "pkg.b"), ("pkg.sub", "pkg.sub.e"), ("pkg.sub.e", "pkg.a")} <= found


def test_a_circle_through_a_function_local_import_is_found(tmp_path: Path) -> None:
    root = _package(
        tmp_path,
        {
            "__init__.py": "",
            "rod.py": "from pkg.tables import t\n",
            "tables.py": "from pkg.wrap import w\n",
            "wrap.py": "def w():\n    from pkg.rod import r\n",
            "alone.py": "from pkg import rod\n",
        },
    )
    (circle,) = circles(all_imports(root), set(modules(root)))
    assert [str(i) for i in circle] == [
        "pkg.rod:1 imports pkg.tables",
        "pkg.tables:1 imports pkg.wrap",
        "pkg.wrap:2 imports pkg.rod",
    ]


# ---- the package -----------------------------------------------------------------------
def test_the_package_has_no_import_circle() -> None:
    found = circles(package_imports(), set(modules()))
    assert found == [], "import circles:\n" + "\n\n".join(
        "\n".join(map(str, circle)) for circle in found
    )


@pytest.mark.parametrize("name", ["octogripper_ros.link.engine", "octogripper_ros.nodes.demo"])
def test_the_package_reader_sees_the_package(name: str) -> None:
    # A reader that found no modules or no imports would pass every rule.
    assert name in modules()
    mine = [i for i in package_imports() if i.importer == name]
    assert any(i.target.startswith("octogripper_ros.") for i in mine)
