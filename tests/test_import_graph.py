"""The library's imports run one way (STYLE.md): no circle among cloudbake's modules, and the
CLI reaches the library only through cloudbake.api (the front door).

The graph is read from the source (every import statement, those inside functions included),
so an import that runs late still counts: a circle is a circle whenever it closes.
"""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
PACKAGES = {"cloudbake": ROOT / "cloudbake", "cloudbake.cli": ROOT / "cli"}


def _modules() -> dict[str, Path]:
    """Every module of the library and the CLI, by its dotted name."""
    found = {}
    for package, folder in PACKAGES.items():
        for path in folder.rglob("*.py"):
            if "node_modules" in path.parts or (package == "cloudbake" and
                                                path.is_relative_to(folder / "cli")):
                continue
            parts = list(path.relative_to(folder).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts.pop()
            found[".".join([package, *parts])] = path
    return found


def _imports(name: str, path: Path, known: set[str]) -> set[str]:
    """The modules of `known` that the module `name` at `path` imports."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    targets = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            targets.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                up = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join(up + ([base] if base else []))
            for alias in node.names:  # `from pkg import module` imports the module itself
                full = f"{base}.{alias.name}"
                targets.add(full if full in known else base)
    return {t for t in targets if t in known and t != name}


def import_graph() -> dict[str, set[str]]:
    modules = _modules()
    return {name: _imports(name, path, set(modules)) for name, path in modules.items()}


def circles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan's algorithm)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        on_stack.add(node)
        for succ in sorted(graph[node]):
            if succ not in index:
                visit(succ)
                low[node] = min(low[node], low[succ])
            elif succ in on_stack:
                low[node] = min(low[node], index[succ])
        if low[node] == index[node]:
            component = []
            while True:
                top = stack.pop()
                on_stack.discard(top)
                component.append(top)
                if top == node:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for node in sorted(graph):
        if node not in index:
            visit(node)
    return found


def test_the_oracle_finds_a_circle_and_a_clean_chain():
    assert circles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert circles({"a": {"b"}, "b": {"c"}, "c": set()}) == []


def test_the_graph_sees_late_imports():
    graph = import_graph()
    assert "cloudbake.bench.run" in graph["cloudbake.api"]  # imported inside api.bench()
    assert "cloudbake.cli.command" in graph["cloudbake.cli.main"]


def test_no_import_circles():
    assert circles(import_graph()) == []


def test_the_cli_calls_only_the_front_door():
    """cli/ imports cloudbake.api and the few plain names it parses with (errors, the config's
    defaults and ranges, the schemas, the interrupt handling), never the machinery."""
    allowed = {"cloudbake", "cloudbake.api", "cloudbake.errors", "cloudbake.config",
               "cloudbake.compare", "cloudbake.interrupt", "cloudbake.schemas",
               "cloudbake.shading.model", "cloudbake.views.layouts", "cloudbake.usd.write"}
    graph = import_graph()
    reached = {name: {t for t in targets if not t.startswith("cloudbake.cli")} - allowed
               for name, targets in graph.items() if name.startswith("cloudbake.cli")}
    assert {name: sorted(t) for name, t in reached.items() if t} == {}
