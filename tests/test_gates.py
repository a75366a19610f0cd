"""Gates that keep the code honest: lint, import structure, documented parameters.

The doctests of every module run too (``--doctest-modules`` on ``src/flexlv`` in
pyproject's pytest options), so a docstring example that stops being true fails
the suite.
"""

from __future__ import annotations

import ast
import inspect
import importlib
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "flexlv"
ROOT = SRC.parents[1]


def _modules() -> dict[str, Path]:
    out = {}
    for path in sorted(SRC.rglob("*.py")):
        rel = path.relative_to(SRC.parent).with_suffix("")
        parts = list(rel.parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


def _resolve(module: str, is_pkg: bool, level: int, name: str | None) -> str:
    base = module.split(".") if is_pkg else module.split(".")[:-1]
    if level:
        base = base[: len(base) - (level - 1)]
        return ".".join(base + ([name] if name else []))
    return name or ""


def _imports(modules: dict[str, Path]):
    """(importer, imported module, imported names) for every import statement, at any depth."""
    for mod, path in modules.items():
        is_pkg = path.name == "__init__.py"
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom):
                target = _resolve(mod, is_pkg, node.level, node.module)
                for alias in node.names:
                    sub = f"{target}.{alias.name}"
                    if sub in modules:  # `from . import plots` imports the module flexlv.plots
                        yield mod, sub, []
                    else:
                        yield mod, target, [alias.name]
            elif isinstance(node, ast.Import):
                for alias in node.names:
                    yield mod, alias.name, []


def test_ruff_rule_f_is_clean():
    ruff = shutil.which("ruff") or str(Path(sys.executable).with_name("ruff"))
    if not Path(ruff).exists():
        pytest.fail("ruff is not installed: it is part of the [test] extra")
    r = subprocess.run([ruff, "check", "--select", "F", "--no-cache", str(SRC), str(ROOT / "tests"),
                        str(ROOT / "benchmarks")], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr


def test_no_module_imports_another_modules_private_names():
    modules = _modules()
    bad = []
    for importer, target, names in _imports(modules):
        if not target.startswith("flexlv"):
            continue
        for n in names:
            if n.startswith("_") and not (n.startswith("__") and n.endswith("__")) and target != importer:
                bad.append(f"{importer} imports {target}.{n}")
    assert not bad, "\n".join(bad)


def _runtime_imports(tree):
    """Import nodes at any depth, except inside ``if TYPE_CHECKING:`` blocks (they never run)."""
    def walk(node):
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.If) and "TYPE_CHECKING" in ast.unparse(child.test):
                continue
            if isinstance(child, (ast.Import, ast.ImportFrom)):
                yield child
            yield from walk(child)
    yield from walk(tree)


def test_no_import_cycle_between_modules():
    """No import cycle within flexlv, counting the imports inside functions too (a deferred import only hides
    a cycle); a package's ``__init__`` importing its own submodules is structure, not a cycle."""
    modules = _modules()
    graph: dict[str, set[str]] = {m: set() for m in modules}
    for mod, path in modules.items():
        is_pkg = path.name == "__init__.py"
        for node in _runtime_imports(ast.parse(path.read_text())):
            targets = []
            if isinstance(node, ast.ImportFrom):
                t = _resolve(mod, is_pkg, node.level, node.module)
                targets = [f"{t}.{a.name}" if f"{t}.{a.name}" in modules else t for a in node.names]
            else:
                targets = [a.name for a in node.names]
            for t in targets:
                if t in modules and t != mod and not (is_pkg and t.startswith(mod + ".")):
                    graph[mod].add(t)
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(m):
        state[m] = 1
        stack.append(m)
        for n in sorted(graph[m]):
            if state.get(n) == 1:
                cyc = stack[stack.index(n):] + [n]
                # a submodule reaching its own package's __init__ (which imports it back) is not a cycle of code
                if not any(modules[c].name == "__init__.py" for c in cyc[:-1]):
                    raise AssertionError("import cycle: " + " -> ".join(cyc))
            elif n not in state:
                visit(n)
        stack.pop()
        state[m] = 2

    for m in sorted(graph):
        if m not in state:
            visit(m)


def _documented_parameters(doc: str) -> set[str] | None:
    """Names in the numpydoc Parameters section of a cleaned docstring (None if it has none)."""
    lines = doc.splitlines()

    def is_rule(k):
        return 0 <= k < len(lines) and lines[k].strip() and set(lines[k].strip()) == {"-"}

    for i, line in enumerate(lines):
        if line.strip() == "Parameters" and is_rule(i + 1):
            names = set()
            for k in range(i + 2, len(lines)):
                if is_rule(k + 1):
                    break  # the next section's title
                ln = lines[k]
                if ln.strip() and not ln[0].isspace():
                    for n in ln.split(" :")[0].split(","):
                        names.add(n.strip().lstrip("*"))
            return names
    return None


def _public_callables():
    for mod in sorted(_modules()):
        if mod.endswith("__main__"):
            continue
        m = importlib.import_module(mod)
        for name in getattr(m, "__all__", []):
            obj = getattr(m, name, None)
            if obj is None or getattr(obj, "__module__", None) != mod:
                continue  # documented where it is defined
            if inspect.isfunction(obj):
                yield f"{mod}.{name}", obj
            elif inspect.isclass(obj):
                for meth_name, meth in vars(obj).items():
                    if inspect.isfunction(meth) and not meth_name.startswith("_"):
                        yield f"{mod}.{name}.{meth_name}", meth


def test_every_public_function_documents_its_parameters():
    """numpydoc: every parameter of a public function (and public method) is in its Parameters section,
    as python-control's docstrings_test.py checks."""
    missing = []
    for qual, fn in _public_callables():
        params = [p for p in inspect.signature(fn).parameters.values()
                  if p.name not in ("self", "cls") and p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)]
        if not params:
            continue
        doc = inspect.getdoc(fn) or ""
        documented = _documented_parameters(doc)
        if documented is None:
            missing.append(f"{qual}: no Parameters section ({', '.join(p.name for p in params)})")
            continue
        undocumented = [p.name for p in params if p.name not in documented]
        if undocumented:
            missing.append(f"{qual}: {', '.join(undocumented)} not documented")
    assert not missing, f"{len(missing)} public functions with undocumented parameters:\n" + "\n".join(missing)
