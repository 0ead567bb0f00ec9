"""The code style is part of the suite: ruff over the package, tests and scripts,
and mypy over the package."""

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def test_ruff_is_clean():
    if shutil.which("ruff") is None and subprocess.run(
            [sys.executable, "-m", "ruff", "--version"], capture_output=True).returncode:
        pytest.skip("ruff is not installed (pip install -e '.[test]')")
    out = subprocess.run([sys.executable, "-m", "ruff", "check", "fixturegen", "tests",
                          "benchmarks", "samples"], cwd=ROOT, capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr


def test_mypy_is_clean():
    try:
        from mypy import api
    except ImportError:
        pytest.skip("mypy is not installed (pip install -e '.[test]')")
    out, err, status = api.run(["--config-file", str(ROOT / "pyproject.toml"),
                                str(ROOT / "fixturegen")])
    assert status == 0, out + err


def _module_imports() -> dict[str, set[str]]:
    """Module -> the fixturegen modules it imports at its top level (type-only
    imports under ``if TYPE_CHECKING:`` included; imports inside functions,
    which run on first use, left out)."""
    import ast

    pkg_root = ROOT / "fixturegen"
    mods = {}
    for p in pkg_root.rglob("*.py"):
        name = ".".join(p.relative_to(ROOT).with_suffix("").parts)
        mods[name.removesuffix(".__init__")] = p
    edges: dict[str, set[str]] = {m: set() for m in mods}
    for m, p in mods.items():
        pkg = m if p.name == "__init__.py" else m.rsplit(".", 1)[0]
        tree = ast.parse(p.read_text(encoding="utf-8"))
        nodes = [n for top in tree.body
                 for n in ([top, *top.body] if isinstance(top, ast.If) else [top])]
        for n in nodes:
            if isinstance(n, ast.ImportFrom):
                base = pkg.split(".")[:len(pkg.split(".")) - (n.level - 1)] if n.level else []
                target = ".".join(base + ([n.module] if n.module else [])) if n.level \
                    else (n.module or "")
                for c in [target, *(f"{target}.{a.name}" for a in n.names)]:
                    if c in mods and c != m:
                        edges[m].add(c)
            elif isinstance(n, ast.Import):
                edges[m] |= {a.name for a in n.names if a.name in mods and a.name != m}
    return edges


def test_no_module_imports_one_that_imports_it():
    edges = _module_imports()
    seen: dict[str, int] = {}  # 1: on the path, 2: done

    def visit(m: str, path: list[str]) -> None:
        seen[m] = 1
        for n in sorted(edges[m]):
            assert seen.get(n) != 1, "import circle: " + " -> ".join([*path, m, n])
            if n not in seen:
                visit(n, [*path, m])
        seen[m] = 2

    for m in sorted(edges):
        if m not in seen:
            visit(m, [])


def test_no_module_over_600_lines_and_no_function_over_100():
    import ast

    long = []
    for p in (ROOT / "fixturegen").rglob("*.py"):
        text = p.read_text(encoding="utf-8")
        if len(text.splitlines()) > 600:
            long.append(f"{p.name}: {len(text.splitlines())} lines")
        for n in ast.walk(ast.parse(text)):
            if isinstance(n, ast.FunctionDef | ast.AsyncFunctionDef) and \
                    n.end_lineno - n.lineno + 1 > 100:
                long.append(f"{p.name}:{n.lineno} {n.name}: {n.end_lineno - n.lineno + 1} lines")
    assert not long, long
