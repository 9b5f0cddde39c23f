"""Shared fixtures of the web tests: a live ``armlab serve`` process and headless Chromium."""

from __future__ import annotations

import os
import shutil
import socket
import subprocess
import sys
import time
from pathlib import Path

import httpx
import pytest

from app.web.client import SessionTokens, cookie_header

REPO = Path(__file__).resolve().parents[2]
CHROMIUM = "/usr/bin/chromium"
SCREENSHOTS = REPO / "artifacts" / "screenshots"


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class LiveServer:
    """``python -m app.cli serve`` on a free loopback port, as a student's browser meets it.

    ``http`` is one client that owns what it opens: the sessions of the pages it opens
    (its cookie jar keeps the browser cookie) and of its ``POST /api/sessions`` (it sends
    their tokens back, `SessionTokens`); ``owner_headers()`` give a websocket the same
    cookie. ``log`` is the server's stdout and stderr."""

    def __init__(self, log: Path, *args: str, env: dict[str, str] | None = None) -> None:
        self.port = free_port()
        self.url = f"http://127.0.0.1:{self.port}"
        self.ws = f"ws://127.0.0.1:{self.port}"
        env = {**os.environ, "PYTHONPATH": str(REPO), **(env or {})}  # env may extend it
        self.log = log
        self._out = open(log, "w")  # noqa: SIM115 (closed in stop)
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "app.cli", "serve", "--port", str(self.port), *args],
            cwd=REPO, env=env, stdout=self._out, stderr=subprocess.STDOUT)
        deadline = time.monotonic() + 120.0
        while True:
            try:
                health = httpx.get(f"{self.url}/api/health", timeout=2.0).json()
                if health.get("ok") and all(w["alive"] for w in health["workers"]):
                    break
            except (httpx.HTTPError, ValueError):
                pass
            if self.proc.poll() is not None or time.monotonic() > deadline:
                self.stop()
                raise RuntimeError(f"armlab serve did not start:\n{log.read_text()[-3000:]}")
            time.sleep(0.3)
        self.http = httpx.Client(base_url=self.url, timeout=60.0, auth=SessionTokens())

    def owner_headers(self) -> dict[str, str]:
        """The browser cookie of ``http``, for a probe's websocket upgrade."""
        return cookie_header(self.http)

    def health(self) -> dict:
        return self.http.get("/api/health").json()

    def stop(self) -> None:
        if getattr(self, "http", None) is not None:
            self.http.close()
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(timeout=10)
        self._out.close()


@pytest.fixture(scope="module")
def live_factory(tmp_path_factory):
    """Start live servers with given ``armlab serve`` options (and environment variables);
    all stopped after the module."""
    started: list[LiveServer] = []

    def start(*args: str, env: dict[str, str] | None = None) -> LiveServer:
        log = tmp_path_factory.mktemp("serve") / "serve.log"
        server = LiveServer(log, *args, env=env)
        started.append(server)
        return server

    yield start
    for server in started:
        server.stop()


def chromium_or_skip() -> str:
    """Debian's chromium; skip without it locally, fail in CI (CI=true must run these)."""
    if os.path.exists(CHROMIUM) or shutil.which("chromium"):
        return CHROMIUM if os.path.exists(CHROMIUM) else shutil.which("chromium")
    if os.environ.get("CI", "").lower() == "true":
        pytest.fail(f"CI=true but no chromium at {CHROMIUM}: the browser tests must run in CI")
    pytest.skip(f"no chromium at {CHROMIUM} (apt-get install chromium); browser tests skipped")
