"""List the modules of cloudbake/ and cli/ that have no test file under their own name.

A module's tests are findable by its dotted path: cloudbake/writers.py → tests/test_writers.py,
cloudbake/shading/light/exact.py → tests/test_shading_light_exact.py (or test_shading_light_exact_*
for a module tested from several files), cli/view.py → tests/test_cli_view.py. Package
__init__ files with no function of their own are left out. Exit status 1 when any is listed.

    python tools/tests_by_name.py
"""

from __future__ import annotations

import ast
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def test_stem(path: Path) -> str:
    """test_<dotted path under cloudbake/ or cli/, dots as underscores>."""
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[0] == "cloudbake":
        parts = parts[1:]
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return "test_" + "_".join(parts)


def has_functions(path: Path) -> bool:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    return any(isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef) for node in ast.walk(tree))


def modules() -> list[Path]:
    found = []
    for package in ("cloudbake", "cli"):
        for path in sorted((ROOT / package).rglob("*.py")):
            if "node_modules" in path.parts:
                continue
            if path.name == "__init__.py" and not has_functions(path):
                continue
            found.append(path)
    return found


def untested(tests: Path = ROOT / "tests") -> list[Path]:
    names = {p.stem for p in tests.glob("test_*.py")}
    return [path for path in modules()
            if not any(n == (s := test_stem(path)) or n.startswith(s + "_") for n in names)]


def main() -> int:
    missing = untested()
    for path in missing:
        print(f"{path.relative_to(ROOT)}  (no tests/{test_stem(path)}.py)")
    print(f"{len(missing)} of {len(modules())} modules have no test file under their own name",
          file=sys.stderr)
    return 1 if missing else 0


if __name__ == "__main__":
    sys.exit(main())
