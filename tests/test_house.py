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


# ----------------------------------------------------------- private internals
FOREIGN = {"viser", "websockets", "uvicorn", "starlette", "asyncio", "mujoco"}
COMPAT = {"app/web/compat/__init__.py", "app/web/compat/paths.py",
          "app/web/compat/viser_queue.py", "app/web/compat/direct.py",
          "app/web/compat/sockets.py", "app/web/compat/intro.py", "app/sim/compat.py"}
# documented or outside issue 14's libraries: (file, attribute) -> why it may stay
ALLOWED = {("app/web/worker.py", "_exit"): "os._exit: documented stdlib API",
           ("app/web/kernelcache.py", "_cache"): "numba's on-disk cache index (not a web "
           "library: numba's, read-only, to report uncompiled kernels)",
           ("app/web/kernelcache.py", "_cache_file"): "numba's, as above",
           ("app/web/kernelcache.py", "_load_index"): "numba's, as above"}


def _private(name: str) -> bool:
    return name.startswith("_") and not name.startswith("__") and not name.startswith("_armlab")


def _own_private_names() -> set[str]:
    """Private names armlab defines itself: ``self._x = ...`` attributes and ``_x``
    functions, classes and module variables anywhere in app/."""
    own: set[str] = set()
    for path in (ROOT / "app").rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Attribute) and isinstance(node.ctx, ast.Store) \
                    and isinstance(node.value, ast.Name) and node.value.id in ("self", "cls"):
                own.add(node.attr)
            elif isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
                own.add(node.name)
            elif isinstance(node, ast.Name) and isinstance(node.ctx, ast.Store):
                own.add(node.id)
    return {n for n in own if _private(n)}


def _private_uses(tree: ast.AST, own: set[str]) -> list[tuple[int, str]]:
    """(line, what) for every reach into a private internal of viser, websockets, uvicorn,
    Starlette, asyncio or MuJoCo's library under ``tree``: a private module or name
    imported from one, a private attribute armlab does not define itself (read on
    anything but self / cls), a private name in getattr/hasattr, ctypes on a library."""
    found = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found += [(node.lineno, a.name) for a in node.names
                      if a.name.split(".")[0] in FOREIGN
                      and any(_private(p) for p in a.name.split("."))]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0 \
                and node.module.split(".")[0] in FOREIGN:
            if any(_private(p) for p in node.module.split(".")):
                found.append((node.lineno, node.module))
            found += [(node.lineno, f"{node.module}.{a.name}") for a in node.names
                      if _private(a.name)]
        elif isinstance(node, ast.Attribute) and _private(node.attr) and node.attr not in own:
            if not (isinstance(node.value, ast.Name) and node.value.id in ("self", "cls")):
                found.append((node.lineno, f".{node.attr}"))
        elif isinstance(node, ast.Call) and isinstance(node.func, ast.Name) \
                and node.func.id in ("getattr", "hasattr", "setattr") and len(node.args) > 1 \
                and isinstance(node.args[1], ast.Constant) and isinstance(node.args[1].value, str) \
                and _private(node.args[1].value) and node.args[1].value not in own:
            found.append((node.lineno, f"{node.func.id}(..., {node.args[1].value!r})"))
        elif isinstance(node, ast.Attribute) and node.attr == "in_dll":
            found.append((node.lineno, "ctypes in_dll"))
    return found


def test_private_internals_of_the_libraries_are_used_only_in_the_compat_modules():
    """Every reach into viser's, websockets', uvicorn's, Starlette's, asyncio's or
    MuJoCo's insides is in app/web/compat/ or app/sim/compat.py (issue 14)."""
    own = _own_private_names()
    bad = []
    for path in sorted((ROOT / "app").rglob("*.py")):
        rel = path.relative_to(ROOT).as_posix()
        if rel in COMPAT:
            continue
        bad += [f"{rel}:{line} {what}" for line, what in
                _private_uses(ast.parse(path.read_text()), own)
                if (rel, what.lstrip(".")) not in ALLOWED]
    assert not bad, "private internals outside the compat modules:\n" + "\n".join(bad)


def test_every_private_reach_of_the_compat_modules_is_listed_for_the_public_mode():
    """compat="public" calls none of `app.web.compat.PRIVATE`; every top-level function
    or class of the compat modules that reaches into a private internal is on it."""
    from app.web.compat import PRIVATE

    own = _own_private_names()
    missing = []
    for rel in sorted(COMPAT):
        module = rel.removesuffix(".py").removesuffix("/__init__").replace("/", ".")
        tree = ast.parse((ROOT / rel).read_text())
        for node in tree.body:
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)) \
                    and _private_uses(node, own) and f"{module}:{node.name}" not in PRIVATE:
                missing.append(f"{module}:{node.name}")
        assert not _private_uses(ast.Module(body=[n for n in tree.body if not isinstance(
            n, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef))], type_ignores=[]),
            own), f"{rel} reaches into a private internal at module level"
    assert not missing, "not in app.web.compat.PRIVATE: " + ", ".join(missing)


def test_ruff_is_clean():
    """ruff (a test dependency) passes on the whole tree."""
    out = subprocess.run([sys.executable, "-m", "ruff", "check", "."], cwd=ROOT,
                         capture_output=True, text=True)
    assert out.returncode == 0, out.stdout + out.stderr
