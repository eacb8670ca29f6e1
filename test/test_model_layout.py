"""model/ reads top-down: no import circle among its modules (function-local imports count),
and nothing outside the model (no sim, nodes, task, rclpy) is imported by it."""

from __future__ import annotations

import ast
from pathlib import Path

MODEL = Path(__file__).resolve().parents[1] / "octogripper_ros" / "model"
PREFIX = "octogripper_ros.model"


def _imports(path: Path) -> set[str]:
    """Every module path this file imports, anywhere in it (top level or inside a function)."""
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module:
            base = node.module
            found.add(base)
            if base == PREFIX:  # from octogripper_ros.model import wrap
                found |= {f"{base}.{a.name}" for a in node.names}
    return found


def _graph() -> dict[str, set[str]]:
    names = {p.stem for p in MODEL.glob("*.py")}
    graph = {}
    for p in MODEL.glob("*.py"):
        deps = {m.removeprefix(PREFIX + ".") for m in _imports(p) if m.startswith(PREFIX + ".")}
        graph[p.stem] = {d.split(".")[0] for d in deps} & names - {p.stem}
    return graph


def _cycle(graph: dict[str, set[str]]) -> list[str] | None:
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(n: str) -> list[str] | None:
        state[n] = 1
        stack.append(n)
        for m in sorted(graph[n]):
            if state.get(m) == 1:
                return [*stack[stack.index(m) :], m]
            if m not in state and (found := visit(m)):
                return found
        stack.pop()
        state[n] = 2
        return None

    for n in sorted(graph):
        if n not in state and (found := visit(n)):
            return found
    return None


def test_no_import_circle_inside_the_model() -> None:
    graph = _graph()
    assert {"rod", "tables", "wrap", "geometry"} <= set(graph)
    assert "tables" in graph["rod"]  # the rod carries the level-3 law ...
    assert "rod" not in graph["tables"] and "wrap" not in graph["tables"]  # ... not back
    assert _cycle(graph) is None, f"import circle: {' -> '.join(_cycle(graph) or [])}"


def test_the_cycle_finder_finds_a_planted_circle() -> None:
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b"}, "b": set()}) is None


def test_the_model_imports_nothing_outside_it() -> None:
    for p in MODEL.glob("*.py"):
        for m in _imports(p):
            top = m.split(".")[0]
            assert top != "rclpy", p.name
            if top == "octogripper_ros":
                assert m == PREFIX or m.startswith(PREFIX + "."), f"{p.name} imports {m}"
