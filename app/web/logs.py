"""The server's log: one line per event worth an operator's eye, to stderr.

Loggers under ``armlab`` (``armlab.pool``: worker crashes and restarts;
``armlab.gate`` and ``armlab.http``: refused clients; ``armlab.session``: a
diverged session; ``armlab.worker``: released sessions, dropped websocket
frames at debug level) go to stderr, one line each, with the process's role and
pid. ``ARMLAB_LOG_LEVEL`` (default INFO; DEBUG shows dropped websocket frames)
sets the level.
"""

from __future__ import annotations

import logging
import os
import sys

__all__ = ["configure_logging"]


def configure_logging(role: str) -> None:
    """Send the ``armlab`` loggers to stderr as ``<time> armlab <role>[<pid>] LEVEL: msg``
    (idempotent; other libraries' loggers are left as they are)."""
    root = logging.getLogger("armlab")
    if getattr(root, "_armlab_configured", False):
        return
    handler = logging.StreamHandler(sys.stderr)
    handler.setFormatter(logging.Formatter(
        f"%(asctime)s armlab {role}[%(process)d] %(levelname)s: %(message)s"))
    root.addHandler(handler)
    level = os.environ.get("ARMLAB_LOG_LEVEL", "INFO").strip().upper()
    root.setLevel(level if level in logging.getLevelNamesMapping() else logging.INFO)
    root.propagate = False
    root._armlab_configured = True
