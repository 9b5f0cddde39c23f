"""The one private internal of MuJoCo's library armlab uses: its profiler clock.

The sibling of `app.web.compat` (which holds viser's, websockets', uvicorn's and
asyncio's): app/sim must not import app/web, so MuJoCo's part lives here.

The Python bindings install a clock as ``mjcb_time`` (``mujoco.set_mjcb_time(None)``
keeps it), and MuJoCo's profiler reads it at the start and end of every pipeline
stage, about twenty ``clock_gettime`` calls a step, a sizeable share of a step of
a small arm (hot: every physics step). armlab reads no profiler timer
(``MjData.timer``), so `stop_profiler_clock` sets the pointer in libmujoco to NULL
through ctypes, which MuJoCo reads as "no profiler": the physics is bit for bit the
same (tests/sim/test_plant.py). The public API has no equivalent: the fallback is
MuJoCo's own clock (slower steps, the same physics).

`check` verifies the assumption (libmujoco next to the bindings exports an
``mjcb_time`` pointer); where it fails, or with
``ARMLAB_COMPAT=public`` (or `use_public`, which ``armlab serve --compat public``
calls in its workers), the clock stays, with one log line.
"""

from __future__ import annotations

import ctypes
import glob
import logging
import os
from functools import cache

import mujoco

__all__ = ["check", "stop_profiler_clock", "use_public"]

log = logging.getLogger("armlab.compat")

_public = False
_warned = False


def use_public(public: bool = True) -> None:
    """Use MuJoCo's public API only in this process (no ctypes on libmujoco), or (False)
    the fast path again unless ``ARMLAB_COMPAT=public``."""
    global _public
    _public = public


def _forced() -> bool:
    return _public or os.environ.get("ARMLAB_COMPAT", "auto").strip().lower() == "public"


@cache
def _mjcb_time() -> ctypes.c_void_p | None:
    """libmujoco's global ``mjcb_time`` (a function pointer), or None if not found."""
    libs = glob.glob(os.path.join(os.path.dirname(mujoco.__file__), "libmujoco.so*"))
    try:
        return ctypes.c_void_p.in_dll(ctypes.CDLL(libs[0]), "mjcb_time") if libs else None
    except (OSError, ValueError):
        return None


def check() -> bool:
    """True if the profiler clock can be stopped: not forced public, and libmujoco found
    with its ``mjcb_time``. Logs one warning line when the check fails (once)."""
    global _warned
    if _forced():
        return False
    if _mjcb_time() is None:
        if not _warned:
            _warned = True
            log.warning("armlab compat: MuJoCo's libmujoco or its mjcb_time not found next to "
                        "the bindings: MuJoCo's profiler clock stays (slower steps, same "
                        "physics)")
        return False
    return True


def stop_profiler_clock() -> bool:
    """Clear MuJoCo's timer callback ``mjcb_time``: no clock reads inside ``mj_step``.

    Process-global, idempotent; returns False (and leaves the clock) where `check`
    says no.
    """
    callback = _mjcb_time() if check() else None
    if callback is None:
        return False
    callback.value = None
    return True
