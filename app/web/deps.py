"""Dependencies shared by the routers, as ``Annotated`` aliases."""

from __future__ import annotations

from typing import Annotated

from fastapi import Depends
from starlette.requests import HTTPConnection

from app.web.gate import Gate
from app.web.pool import WorkerPool
from app.web.settings import Settings, get_settings

__all__ = ["GateDep", "PoolDep", "SettingsDep", "client_address", "get_gate", "get_pool"]


def get_pool(conn: HTTPConnection) -> WorkerPool:
    """The app's worker pool (started by the lifespan; works for HTTP and websockets)."""
    return conn.app.state.pool


def get_gate(conn: HTTPConnection) -> Gate:
    """The app's admission rules and session owners (`app.web.gate`)."""
    return conn.app.state.gate


def client_address(conn: HTTPConnection) -> str:
    """The client's address: the peer's, or the one a reverse proxy on this host names
    (uvicorn trusts ``X-Forwarded-For`` from 127.0.0.1 only)."""
    return conn.client.host if conn.client is not None else "unknown"


PoolDep = Annotated[WorkerPool, Depends(get_pool)]
GateDep = Annotated[Gate, Depends(get_gate)]
SettingsDep = Annotated[Settings, Depends(get_settings)]
