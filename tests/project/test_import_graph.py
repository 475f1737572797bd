"""The import graph of src/grasprepro: no cycle, and every import points down the order the layout page (docs/reference/layout.md) states.

The order is the layout page's "Import order" line: the rooms from the lowest, each a package of
src/grasprepro or ``base`` (the modules at its top). A module may import its own room and the rooms before it; an
import of a later room is an error naming both modules. Every import counts, those inside functions too.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PACKAGE = ROOT / "src" / "grasprepro"
#: The room of the modules at the top of the package (and of the package itself).
BASE = "base"


def module_name(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def modules() -> dict[str, Path]:
    return {module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def imports(name: str, path: Path, known: set[str]) -> set[str]:
    """The modules of the package that module `name` imports (``from a import b`` is module a.b where it is one)."""
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parts = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join(parts + ([base] if base else []))
            targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in known else base for a in node.names]
        else:
            continue
        for target in targets:
            while target not in known and "." in target:
                target = target.rsplit(".", 1)[0]
            if target in known and target != name:
                found.add(target)
    return found


def graph() -> dict[str, set[str]]:
    found = modules()
    return {name: imports(name, path, set(found)) for name, path in found.items()}


def room(name: str) -> str:
    """The room of a module: its package under grasprepro, or BASE for the top-level modules; __main__ is the CLI's."""
    parts = name.split(".")
    if len(parts) == 1 or (len(parts) == 2 and (PACKAGE / f"{parts[1]}.py").is_file()):
        return "cli" if parts[-1] == "__main__" else BASE
    return parts[1]


def documented_order() -> list[str]:
    """The rooms of the layout page's "Import order" line, lowest first."""
    text = (ROOT / "docs" / "reference" / "layout.md").read_text()
    layout = text[text.index("## The library"):]
    line = next(line for line in layout.splitlines() if line.startswith("Import order"))
    return [word.strip(" `.") for word in line.split(":", 1)[1].split("→")]


def cycles(edges: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan)."""
    index, low, stack, on, found, counter = {}, {}, [], set(), [], [0]

    def visit(v: str) -> None:
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in sorted(edges.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(edges):
        if v not in index:
            visit(v)
    return found


def test_the_documented_order_names_every_room_once():
    order = documented_order()
    rooms = {room(name) for name in modules()}
    assert len(order) == len(set(order)) and set(order) == rooms, (order, sorted(rooms))


def test_no_module_imports_itself_back():
    assert cycles(graph()) == []


def test_every_import_points_down_the_documented_order():
    rank = {name: i for i, name in enumerate(documented_order())}
    upward = [f"{a} ({room(a)}) imports {b} ({room(b)})" for a, targets in sorted(graph().items()) for b in sorted(targets)
              if rank[room(b)] > rank[room(a)]]
    assert upward == [], "\n".join(upward)


def test_the_graph_sees_imports_inside_functions_and_cycles():
    """The checks can fail: a function-level import is an edge, and a loop of edges is a cycle."""
    found = set(modules())
    code = PACKAGE / "cli" / "__init__.py"
    assert "grasprepro.machine.jobclock" in imports("grasprepro.cli", code, found)  # imported inside main()
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert re.fullmatch(r"\w+", room("grasprepro.plan.plan")) and room("grasprepro.layout") == BASE
