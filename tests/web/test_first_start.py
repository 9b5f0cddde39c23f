"""The first start after an install says in the log that it compiles (issue 14: ~19 s of
silence before the first page), and a later start, with numba's cache filled, does not.

Two fresh interpreters run a worker's warm-up against an empty numba cache directory of
their own (``NUMBA_CACHE_DIR``): the first compiles every kernel into it, the second
loads them from it.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

WARM = "from app.web.worker import warm_up\nwarm_up()\n"
ROOT = Path(__file__).resolve().parents[2]


def warm_up_log(cache: Path) -> str:
    env = {**os.environ, "NUMBA_CACHE_DIR": str(cache), "PYTHONPATH": str(ROOT)}
    done = subprocess.run([sys.executable, "-c", WARM], capture_output=True, text=True,
                          timeout=900, check=True, env=env, cwd=ROOT)
    return done.stdout + done.stderr


def test_the_first_start_logs_that_it_compiles_and_a_cached_start_does_not(tmp_path):
    first = warm_up_log(tmp_path)
    assert "compiling the numba kernels once" in first, first
    assert "numba kernels compiled in" in first, first
    assert any(tmp_path.rglob("*.nbi")), "the kernels were not cached where numba was told"
    again = warm_up_log(tmp_path)
    assert "compiling" not in again and "compiled in" not in again, again
