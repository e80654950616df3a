"""Package boundaries, read from the sources' import statements (no module is imported)."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "nailkit"

FORBIDDEN = {
    "sim": ("nailkit.routing_world", "nailkit.perception", "nailkit.planning", "nailkit.routing", "nailkit.commands"),
    "routing_world": ("nailkit.perception", "nailkit.planning", "nailkit.routing", "nailkit.commands"),
    "perception": ("nailkit.sim", "nailkit.routing_world", "mujoco", "nailkit.routing", "nailkit.planning",
                   "nailkit.commands"),
    "planning": ("mujoco", "nailkit.sim", "nailkit.routing_world", "nailkit.commands"),
    "model": ("mujoco", "nailkit.sim", "nailkit.routing_world", "nailkit.perception", "nailkit.routing",
              "nailkit.commands"),
    "geometry": ("mujoco", "nailkit.sim", "nailkit.routing_world", "nailkit.perception", "nailkit.routing",
                 "nailkit.commands"),
    "routing": ("nailkit.commands",),
}
"""Per subpackage: module prefixes none of its modules may import at run time (also lazily, inside functions)."""


def module_name(path: Path, package: Path = PACKAGE) -> str:
    parts = path.relative_to(package.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _is_type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING")


def imported_modules(path: Path, root: Path = PACKAGE) -> set[str]:
    """Every module an ``import`` / ``from ... import`` in ``path`` names at run time, also inside functions
    (relative ones resolved; annotations-only imports under ``if TYPE_CHECKING:`` do not count)."""
    package = module_name(path, root).split(".")
    if path.name != "__init__.py":
        package = package[:-1]
    tree = ast.parse(path.read_text(encoding="utf-8"))
    type_only = {id(node) for block in ast.walk(tree) if isinstance(block, ast.If) and _is_type_checking(block.test)
                 for stmt in block.body for node in ast.walk(stmt)}
    names = set()
    for node in ast.walk(tree):
        if id(node) in type_only:
            continue
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = ".".join(package[: len(package) - node.level + 1]) if node.level else ""
            module = ".".join(p for p in (base, node.module or "") if p)
            names.add(module)
            names.update(f"{module}.{alias.name}" for alias in node.names)
    return names


def _matches(name: str, prefix: str) -> bool:
    return name == prefix or name.startswith(prefix + ".")


def violations(subpackage: str, forbidden, root: Path = PACKAGE) -> list[str]:
    return [f"{module_name(path, root)} imports {name}"
            for path in sorted((root / subpackage).rglob("*.py"))
            for name in sorted(imported_modules(path, root)) if any(_matches(name, p) for p in forbidden)]


def test_the_import_reader_sees_lazy_and_relative_imports(tmp_path):
    root = tmp_path / "nailkit"
    (root / "sim").mkdir(parents=True)
    (root / "sim" / "probe.py").write_text(
        "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    import nailkit.routing\n"
        "def f():\n    from ..perception import pipeline\n    import mujoco.viewer\n"
    )
    assert violations("sim", FORBIDDEN["sim"], root) == ["nailkit.sim.probe imports nailkit.perception",
                                                         "nailkit.sim.probe imports nailkit.perception.pipeline"]
    assert violations("sim", ("mujoco",), root) == ["nailkit.sim.probe imports mujoco.viewer"]


@pytest.mark.parametrize("subpackage", sorted(FORBIDDEN))
def test_subpackage_keeps_its_import_boundary(subpackage):
    assert violations(subpackage, FORBIDDEN[subpackage]) == []


def test_library_modules_never_import_the_command_layer():
    top = [p for p in PACKAGE.glob("*.py") if p.name not in ("cli.py", "__main__.py")]
    assert [
        f"{module_name(p)} imports {n}" for p in top for n in imported_modules(p) if _matches(n, "nailkit.commands")
    ] == []


def test_commands_call_the_library_not_each_other():
    found = []
    for path in sorted((PACKAGE / "commands").glob("*.py")):
        own = module_name(path)
        found += [f"{own} imports {n}" for n in imported_modules(path)
                  if _matches(n, "nailkit.commands") and n not in (own, "nailkit.commands")]
    assert found == []
