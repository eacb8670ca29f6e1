"""What each launch file names, read from its source (launch itself is not on PyPI): the nodes
it starts with their package, executable and parameters, and the installed files it uses."""

from __future__ import annotations

import ast
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
LAUNCH_FILES = sorted((ROOT / "launch").glob("*.launch.py"))
# The launch files and the wiring they share (the recorder they start is built there).
LAUNCH_SOURCES = [*LAUNCH_FILES, ROOT / "octogripper_ros" / "nodes" / "lifecycle_launch.py"]


@dataclass
class Started:
    """One Node/LifecycleNode a launch file builds."""

    launch_file: str
    kind: str
    package: str
    executable: str
    parameter_names: set[str] = field(default_factory=set)
    parameter_files: list[tuple[str, ...]] = field(default_factory=list)


def _keyword(call: ast.Call, name: str) -> ast.expr | None:
    return next((kw.value for kw in call.keywords if kw.arg == name), None)


def _text(node: ast.expr | None) -> str:
    """A literal string (what every name in a launch file must be)."""
    shown = ast.unparse(node) if node is not None else "nothing"
    assert isinstance(node, ast.Constant) and isinstance(node.value, str), shown
    return node.value


def share_files(tree: ast.AST) -> list[tuple[str, ...]]:
    """Every share_file("folder", "name") a launch file asks for."""
    return [
        tuple(_text(a) for a in node.args)
        for node in ast.walk(tree)
        if isinstance(node, ast.Call) and getattr(node.func, "id", "") == "share_file"
    ]


def _parameters(item: Started, params: ast.expr | None) -> None:
    for element in params.elts if isinstance(params, ast.List) else []:
        if isinstance(element, ast.Dict):
            item.parameter_names |= {_text(key) for key in element.keys}
        item.parameter_files += share_files(element)


def _assigned_lists(tree: ast.AST) -> dict[str, ast.expr]:
    """name -> value of each `name = [...]` (parameters handed to managed_driver by name)."""
    return {
        target.id: node.value
        for node in ast.walk(tree)
        if isinstance(node, ast.Assign) and isinstance(node.value, ast.List)
        for target in node.targets
        if isinstance(target, ast.Name)
    }


def started(path: Path) -> list[Started]:
    found = []
    tree = ast.parse(path.read_text(encoding="utf-8"))
    lists = _assigned_lists(tree)
    for node in ast.walk(tree):
        if isinstance(node, ast.Call) and getattr(node.func, "id", "") == "managed_driver":
            # lifecycle_launch.managed_driver(namespace, parameters, ...): driver_node
            item = Started(path.name, "managed_driver", "octogripper_ros", "driver_node")
            given = node.args[1] if len(node.args) > 1 else _keyword(node, "parameters")
            _parameters(item, lists.get(getattr(given, "id", ""), given))
            found.append(item)
            continue
        kind = getattr(node.func, "id", "") if isinstance(node, ast.Call) else ""
        if kind not in {"Node", "LifecycleNode"}:
            continue
        assert isinstance(node, ast.Call)
        package_node = _keyword(node, "package")
        package = "octogripper_ros" if getattr(package_node, "id", "") == "PACKAGE" else ""
        package = package or _text(package_node)
        executable = _text(_keyword(node, "executable"))
        item = Started(path.name, kind, package, executable)
        params = _keyword(node, "parameters")
        if isinstance(params, ast.List) and any(isinstance(e, ast.Starred) for e in params.elts):
            params = ast.List([e for e in params.elts if not isinstance(e, ast.Starred)])
        _parameters(item, params)
        found.append(item)
    return found


def declared_arguments(path: Path) -> dict[str, str]:
    """name -> description of every DeclareLaunchArgument (descriptions may be f-strings)."""
    args = {}
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Call) and getattr(node.func, "id", "") == "DeclareLaunchArgument":
            description = _keyword(node, "description")
            args[_text(node.args[0])] = ast.unparse(description) if description else ""
    return args


def used_arguments(path: Path) -> set[str]:
    """Every argument a launch file reads: LaunchConfiguration("x") and arg("x")."""
    return {
        _text(node.args[0])
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8")))
        if isinstance(node, ast.Call)
        and getattr(node.func, "id", "") in {"LaunchConfiguration", "arg"}
        and node.args
        and not isinstance(node.args[0], ast.Name)  # arg = lambda name: LaunchConfiguration(name)
    }
