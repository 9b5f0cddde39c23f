"""House rules that keep the project livable, checked on every run."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]



def _imports(path: Path) -> list[tuple[str, int]]:
    tree = ast.parse(path.read_text(), filename=str(path))
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found += [(alias.name, node.lineno) for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            found.append((node.module, node.lineno))
    return found


def test_app_arm_imports_only_numpy_and_scipy():
    stdlib = set(sys.stdlib_module_names)
    bad = []
    for path in sorted((ROOT / "app" / "arm").rglob("*.py")):
        for module, line in _imports(path):
            top = module.split(".")[0]
            if top in stdlib or top in {"numpy", "scipy"} or top == "__future__":
                continue
            if module.startswith("app.arm"):
                continue
            bad.append(f"{path.relative_to(ROOT)}:{line} imports {module}")
    assert not bad, "app/arm must import only numpy/scipy:\n" + "\n".join(bad)


LAYERS = ["arm", "robots", "control", "sim", "lab", "session", "web"]


def _layer(module: str) -> int | None:
    parts = module.split(".")
    if parts[0] != "app" or len(parts) < 2:
        return None
    name = parts[1]
    return LAYERS.index(name) if name in LAYERS else None


def test_imports_flow_one_way():
    """arm <- robots <- control <- sim <- lab <- session <- web (DESIGN.md)."""
    bad = []
    for path in sorted((ROOT / "app").rglob("*.py")):
        rel = path.relative_to(ROOT / "app")
        own = rel.parts[0].removesuffix(".py")
        if own not in LAYERS:
            continue
        mine = LAYERS.index(own)
        for module, line in _imports(path):
            other = _layer(module)
            if other is not None and other > mine:
                bad.append(f"app/{rel}:{line} ({own}) imports {module}")
    assert not bad, ("imports must flow arm <- robots <- control <- sim <- lab <- session <- "
                     "web:\n" + "\n".join(bad))


def test_labs_know_nothing_of_the_web():
    bad = []
    for path in sorted((ROOT / "labs").glob("*.py")):
        for module, line in _imports(path):
            if module.startswith(("app.web", "viser", "fastapi", "uvicorn")):
                bad.append(f"labs/{path.name}:{line} imports {module}")
    assert not bad, "\n".join(bad)


def test_ruff_is_clean():
    """ruff (a test dependency) passes on the whole tree."""
    out = subprocess.run([sys.executable, "-m", "ruff", "check", "."], cwd=ROOT,
                         capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr
