"""Whether armlab's compiled (numba) kernels are in numba's on-disk cache yet.

The first start after an install compiles every kernel (about 19 s on a small
box), later starts load them from the cache in well under a second. A worker asks
`uncompiled_kernels` before its warm-up so the log says why the first start takes
that long. It reads numba's cache index the way numba's own loader does (the
index file of a function and its source stamp: `numba.core.caching`, an internal
of numba 0.5x-0.6x); if that ever fails the answer is None ("cannot tell") and
the warm-up just runs.
"""

from __future__ import annotations

import sys
from typing import Any

__all__ = ["cached_kernels", "uncompiled_kernels"]


def cached_kernels() -> list[tuple[str, Any]]:
    """(module.name, dispatcher) of every loaded armlab kernel compiled with cache=True
    (inline-only helpers have no cache entry of their own and are left out)."""
    from numba.core.dispatcher import Dispatcher

    out = []
    for name, module in list(sys.modules.items()):
        if module is None or not (name.startswith("app.") or name.startswith("labs")):
            continue
        for attr, value in list(vars(module).items()):
            if (isinstance(value, Dispatcher) and value.__module__ == name
                    and type(value._cache).__name__ == "FunctionCache"
                    and value.targetoptions.get("inline") != "always"):
                out.append((f"{name}.{attr}", value))
    return out


def uncompiled_kernels() -> list[str] | None:
    """Names of the loaded kernels with no usable cache entry (compiled on first use),
    or None if numba's cache cannot be read."""
    try:
        return [name for name, d in cached_kernels()
                if not d._cache._cache_file._load_index()]
    except Exception:  # numba's internals moved: cannot tell
        return None
