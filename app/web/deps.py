"""Dependencies shared by the routers, as ``Annotated`` aliases."""

from __future__ import annotations

from typing import Annotated

from fastapi import Depends
from starlette.requests import HTTPConnection

from app.web.pool import WorkerPool
from app.web.settings import Settings, get_settings

__all__ = ["PoolDep", "SettingsDep", "get_pool"]


def get_pool(conn: HTTPConnection) -> WorkerPool:
    """The app's worker pool (started by the lifespan; works for HTTP and websockets)."""
    return conn.app.state.pool


PoolDep = Annotated[WorkerPool, Depends(get_pool)]
SettingsDep = Annotated[Settings, Depends(get_settings)]
