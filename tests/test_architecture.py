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
PACKAGES = {MODULES[p] for p in MODULES if p.name == "__init__.py"}


def _imports(path: Path) -> list[tuple[str, list[str]]]:
    out = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            out.append((node.module, [a.name for a in node.names]))
        elif isinstance(node, ast.Import):
            out.extend((a.name, []) for a in node.names)
    return out


@pytest.mark.parametrize("path", sorted(MODULES), ids=lambda p: MODULES[p])
def test_modules_are_under_400_lines(path):
    assert len(path.read_text(encoding="utf-8").splitlines()) <= 400


def test_no_module_imports_another_modules_private_names():
    bad = [(MODULES[p], mod, n) for p in MODULES for mod, names in _imports(p)
           for n in names if n.startswith("_") and not n.startswith("__") and mod.startswith("biped_pin")]
    assert bad == []


def test_nothing_below_the_viewer_and_the_cli_imports_them():
    for p, name in MODULES.items():
        if name.startswith(("biped_pin.viewer", "biped_pin.cli")) or name in ("biped_pin.__main__", "biped_pin.console"):
            continue
        used = [mod for mod, _ in _imports(p)]
        assert not [m for m in used if m.startswith(("biped_pin.viewer", "biped_pin.cli"))], name


def _parents(name: str) -> set[str]:
    parts = name.split(".")
    return {".".join(parts[:i]) for i in range(1, len(parts))}


def _dependencies(path: Path, name: str) -> set[str]:
    """The package's modules that module ``name`` imports, wherever the import
    statement is (module level, in a function, under ``if TYPE_CHECKING``): the module
    named, or the submodule a ``from`` import names, and the packages above it whose
    ``__init__`` the import runs. The packages above ``name`` itself are not counted:
    they are loaded before ``name`` is, so a package ``__init__`` importing its own
    submodules is not a circle. A package's lazily loaded exports (the ``_EXPORTS``
    table of PEP 562's ``__getattr__``) are imports of that package.
    """
    tree = ast.parse(path.read_text(encoding="utf-8"))
    package = name if name in PACKAGES else name.rpartition(".")[0]
    named: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            named.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                up = ".".join(package.split(".")[: len(package.split(".")) - node.level + 1])
                base = f"{up}.{base}" if base else up
            named.update(f"{base}.{a.name}" if f"{base}.{a.name}" in MODULES.values() else base for a in node.names)
        elif isinstance(node, ast.AnnAssign | ast.Assign) and isinstance(node.value, ast.Dict):
            targets = node.targets if isinstance(node, ast.Assign) else [node.target]
            if any(isinstance(n, ast.Name) and n.id == "_EXPORTS" for n in targets):
                named.update(v.value for v in node.value.values if isinstance(v, ast.Constant))
    deps = set()
    for module in named & set(MODULES.values()):
        deps.add(module)  # what the statement names, even a package above this module
        deps.update(_parents(module) - _parents(name))  # what Python loads on the way there
    deps.discard(name)
    return deps


def _import_circles() -> list[list[str]]:
    graph = {name: _dependencies(p, name) for p, name in MODULES.items()}
    circles, state = [], {}

    def visit(n: str, stack: list[str]) -> None:
        state[n] = 1
        for m in sorted(graph[n]):
            if state.get(m) == 1:
                circles.append([*stack[stack.index(m):], n, m])  # m is on the path to n
            elif state.get(m) is None:
                visit(m, [*stack, n])
        state[n] = 2

    for n in sorted(graph):
        if n not in state:
            visit(n, [])
    return circles


def test_no_import_circle_at_any_level():
    # Function-level imports count: a circle only postponed to run time is still one.
    circles = _import_circles()
    assert not circles, "import circles:\n" + "\n".join(" -> ".join(c) for c in circles)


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
