"""The import rules of docs/ARCHITECTURE.md, read from the source with ast: every import
statement of every module counts, at module level, inside a function or under
`if TYPE_CHECKING:` alike (a circle or a forbidden import through any of them is still one)."""

from __future__ import annotations

import ast
import functools
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "octogripper_ros"
PKG = "octogripper_ros"

# The layers (docs/ARCHITECTURE.md's picture); a module belongs to the longest prefix listed.
LAYER_OF = {
    PKG: "base",  # the package root's small helpers: safety, quote, futures, yaml_file, ...
    f"{PKG}.link": "link",
    f"{PKG}.model": "model",
    f"{PKG}.description": "model",  # the URDF's numbers, from the model
    f"{PKG}.hardware": "driver",
    f"{PKG}.hardware_types": "driver",
    f"{PKG}.board_links": "driver",
    f"{PKG}.board_faults": "driver",
    f"{PKG}.inflation_path": "driver",
    f"{PKG}.driver_report": "driver",
    f"{PKG}.driver_settings": "driver",
    f"{PKG}.task": "task",
    # The contact detector is a layer of its own under task/ and sim/: the simulated board
    # runs it as the firmware runs its port (PROTOCOL.md section 15).
    f"{PKG}.task.contact": "detector",
    f"{PKG}.task.contact_config": "detector",
    f"{PKG}.task.contact_evidence": "detector",
    f"{PKG}.sim": "sim",
    f"{PKG}.emulated": "emulated",
    f"{PKG}.nodes": "nodes",
    f"{PKG}.nodes.demo": "edge",  # programs that start a board themselves
    f"{PKG}.nodes.sim_board_node": "edge",
}
# What each layer may import: layers, or single modules of a layer not named.
MAY_IMPORT = {
    "base": {"base"},
    "link": {"base", "link"},
    "model": {"base", "model"},
    "driver": {"base", "link", "driver"},
    "detector": {"base", "detector"},
    "task": {"base", "link", "model", "detector", "task", f"{PKG}.driver_report"},
    "sim": {"base", "link", "model", "detector", "sim"},
    "emulated": {"base", "link", "model", "detector", "sim", "emulated"},
    "nodes": {"base", "link", "model", "driver", "detector", "task", "nodes"},
    "edge": {"base", "link", "model", "driver", "detector", "task", "nodes", "sim", "emulated"},
}
# The link's face: outside link/, nothing else of it is imported (engine, client, events, ...).
LINK_FACE = {f"{PKG}.link", f"{PKG}.link.wire", f"{PKG}.link.ports"}
# Packages of the ROS client library, its messages and launch: nodes/ only.
ROS = {"rclpy", "launch", "launch_ros", "rosbag2_py", "rosidl_runtime_py", "tf2_ros"}
ROS_SUFFIXES = ("_msgs", "_srvs", "_interfaces")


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


def layer(module: str) -> str:
    prefixes = [p for p in LAYER_OF if module == p or module.startswith(p + ".")]
    return LAYER_OF[max(prefixes, key=len)]


def is_ros(target: str) -> bool:
    top = target.split(".")[0]
    return top in ROS or top.endswith(ROS_SUFFIXES)


def broken_rules(imports: Iterable[Import]) -> list[str]:
    """Each import the rules forbid, with the rule it breaks (there are no exceptions)."""
    found = []
    for imp in imports:
        here = layer(imp.importer)
        if is_ros(imp.target) and here not in ("nodes", "edge"):
            found.append(f"{imp}: ROS is imported in nodes/ only")
        if imp.target.split(".")[0] == "serial" and here != "link":
            found.append(f"{imp}: only link/ opens serial ports")
        if imp.target != PKG and not imp.target.startswith(PKG + "."):
            continue
        there = layer(imp.target)
        allowed = MAY_IMPORT[here]
        if there not in allowed and imp.target not in allowed:
            found.append(f"{imp}: the {here} layer may not import the {there} layer")
        elif there == "link" != here and imp.target not in LINK_FACE:
            found.append(f"{imp}: outside link/, only {', '.join(sorted(LINK_FACE))}")
    return found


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


def test_every_module_is_in_a_layer() -> None:
    assert {layer(name) for name in modules()} == set(MAY_IMPORT)
    assert all(group <= set(MAY_IMPORT) | set(LAYER_OF) for group in MAY_IMPORT.values())


def test_no_import_breaks_a_layer_rule() -> None:
    found = broken_rules(package_imports())
    assert found == [], "forbidden imports (docs/ARCHITECTURE.md):\n" + "\n".join(found)


@pytest.mark.parametrize(
    "importer, target, rule",
    [
        (f"{PKG}.task.machine", "rclpy.node", "ROS is imported in nodes/ only"),
        (f"{PKG}.link.engine", "std_msgs.msg", "ROS is imported in nodes/ only"),
        (f"{PKG}.parameters", "rcl_interfaces.msg", "ROS is imported in nodes/ only"),
        (f"{PKG}.settings", "rclpy.exceptions", "ROS is imported in nodes/ only"),
        (f"{PKG}.settings", f"{PKG}.nodes.common", "base layer may not import the nodes"),
        (f"{PKG}.model.rod", f"{PKG}.nodes.common", "model layer may not import the nodes"),
        (f"{PKG}.hardware", f"{PKG}.sim.factory", "driver layer may not import the sim"),
        (f"{PKG}.driver_settings", f"{PKG}.emulated", "driver layer may not import the emulated"),
        (f"{PKG}.link.client", f"{PKG}.hardware", "link layer may not import the driver"),
        (f"{PKG}.task.driver_watch", f"{PKG}.link.engine", "outside link/, only"),
        (f"{PKG}.task.core", f"{PKG}.hardware", "task layer may not import the driver"),
        (f"{PKG}.sim.board", f"{PKG}.task.events", "sim layer may not import the task"),
        (f"{PKG}.nodes.driver_node", f"{PKG}.sim.factory", "nodes layer may not import the sim"),
        (f"{PKG}.nodes.driver_params", f"{PKG}.sim.scene", "nodes layer may not import the sim"),
        # the driver declares the boards' parameters from the plug-ins, not from sim/ (issue 21)
        (f"{PKG}.nodes.driver_params", f"{PKG}.sim.factory", "nodes layer may not import the sim"),
        (f"{PKG}.nodes.driver_params", f"{PKG}.sim.grippers", "nodes layer may not import the sim"),
        (f"{PKG}.sim.pty_runner", "serial", "only link/ opens serial ports"),
    ],
)
def test_a_forbidden_import_is_named(importer: str, target: str, rule: str) -> None:
    (found,) = broken_rules([Import(importer, target, 7)])
    assert found.startswith(f"{importer}:7 imports {target}") and rule in found


@pytest.mark.parametrize(
    "importer, target",
    [
        (f"{PKG}.task.driver_watch", f"{PKG}.driver_report"),
        (f"{PKG}.sim.factory", f"{PKG}.link.ports"),
        (f"{PKG}.link.ports", f"{PKG}.parameters"),  # a plug-in's parameter specs
        (f"{PKG}.task.profiles", f"{PKG}.settings"),
        (f"{PKG}.emulated.server", f"{PKG}.sim.scene"),
        (f"{PKG}.nodes.sim_board_node", f"{PKG}.sim.factory"),
        (f"{PKG}.link.client", f"{PKG}.link.engine"),
        (f"{PKG}.resources", "ament_index_python.packages"),  # files only, no ROS graph
    ],
)
def test_an_allowed_import_passes(importer: str, target: str) -> None:
    assert broken_rules([Import(importer, target, 1)]) == []
