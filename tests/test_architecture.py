"""The layout's rules, checked on the source: module sizes, no import circle, no
reaching into another module's private names, the viewer on top."""

import ast
import subprocess
import sys
from pathlib import Path

import pytest

PKG = Path(__file__).resolve().parents[1] / "biped_pin"
MODULES = {p: ".".join(p.relative_to(PKG.parent).with_suffix("").parts).removesuffix(".__init__")
           for p in PKG.rglob("*.py")}


def _imports(path: Path, top_level_only: bool) -> list[tuple[str, list[str]]]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    nodes = tree.body if top_level_only else list(ast.walk(tree))
    out = []
    for node in nodes:
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            out.append((node.module, [a.name for a in node.names]))
        elif isinstance(node, ast.Import):
            out.extend((a.name, []) for a in node.names)
    return out


@pytest.mark.parametrize("path", sorted(MODULES), ids=lambda p: MODULES[p])
def test_modules_are_under_400_lines(path):
    assert len(path.read_text(encoding="utf-8").splitlines()) <= 400


def test_no_module_imports_another_modules_private_names():
    bad = [(MODULES[p], mod, n) for p in MODULES for mod, names in _imports(p, False)
           for n in names if n.startswith("_") and not n.startswith("__") and mod.startswith("biped_pin")]
    assert bad == []


def test_nothing_below_the_viewer_and_the_cli_imports_them():
    for p, name in MODULES.items():
        if name.startswith(("biped_pin.viewer", "biped_pin.cli")) or name in ("biped_pin.__main__", "biped_pin.console"):
            continue
        used = [mod for mod, _ in _imports(p, False)]
        assert not [m for m in used if m.startswith(("biped_pin.viewer", "biped_pin.cli"))], name


def test_no_import_circle_at_module_level():
    graph = {name: {mod for mod, _ in _imports(p, True) if mod.startswith("biped_pin.") and mod in MODULES.values()}
             for p, name in MODULES.items()}
    # A package's __init__ re-exporting its own modules is not a circle of concepts.
    for name, deps in graph.items():
        deps.discard(name)
    state: dict[str, int] = {}

    def visit(n: str, stack: list[str]) -> None:
        state[n] = 1
        for m in graph.get(n, ()):
            if m.startswith(n + "."):
                continue  # a package importing its own submodule
            if state.get(m) == 1:
                raise AssertionError(f"import circle: {' -> '.join([*stack, n, m])}")
            if state.get(m) is None:
                visit(m, [*stack, n])
        state[n] = 2

    for n in graph:
        if n not in state:
            visit(n, [])


def test_planners_never_import_pinocchio_or_the_rest_of_biped_pin():
    # planners is pure numerics: it may use the package's exception tree and
    # field checks, nothing that loads Pinocchio, the robot or the viewer.
    code = ("import sys, biped_pin.planners, biped_pin.plots.chapter3; "
            "allowed = ('biped_pin.planners', 'biped_pin.plots'); "
            "bad = [m for m in sys.modules if m.startswith('pinocchio') or (m.startswith('biped_pin.') "
            "and not m.startswith(allowed) and m not in ('biped_pin.errors', 'biped_pin.checks', 'biped_pin.io'))]; "
            "print(bad); raise SystemExit(1 if bad else 0)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr
