"""How much CPU this process may use: its CPU affinity, capped by its cgroup's CPU quota.

A container started with ``docker run --cpus 1.5`` still sees every core of the host in
``os.sched_getaffinity``; what limits it is the CFS quota of its cgroup: ``cpu.max``
("150000 100000": 150 ms of CPU per 100 ms period) on cgroup v2, ``cpu.cfs_quota_us`` and
``cpu.cfs_period_us`` on cgroup v1 ("-1": no quota). A quota also limits every cgroup
below it, so the smallest one on the way from this process's cgroup to the root counts.
The file locations are module attributes (`CGROUP_ROOT`, `SELF_CGROUP`) and arguments,
so tests can feed fake files.
"""

from __future__ import annotations

import os
from pathlib import Path, PurePosixPath

__all__ = ["CGROUP_ROOT", "SELF_CGROUP", "affinity_cpus", "available_cpus", "cfs_cpus",
           "cpu_max_cpus", "quota_cpus"]

CGROUP_ROOT = Path("/sys/fs/cgroup")
SELF_CGROUP = Path("/proc/self/cgroup")
V1_CPU_DIRS = ("cpu", "cpu,cpuacct", "cpuacct,cpu")  # how distributions mount the v1 cpu controller


def cpu_max_cpus(text: str) -> float | None:
    """CPUs a cgroup v2 ``cpu.max`` line allows ("<quota> <period>" in us), None for no quota.

    >>> cpu_max_cpus("150000 100000"), cpu_max_cpus("max 100000"), cpu_max_cpus("max")
    (1.5, None, None)
    """
    fields = text.split()
    if not fields or fields[0] == "max":
        return None
    period = fields[1] if len(fields) > 1 else "100000"  # the kernel's default period
    return cfs_cpus(fields[0], period)


def cfs_cpus(quota: str, period: str) -> float | None:
    """CPUs a CFS quota and period (us) allow; None for no quota ("-1") or a value not understood.

    >>> cfs_cpus("50000", "100000"), cfs_cpus("-1", "100000")
    (0.5, None)
    """
    try:
        q, p = int(quota), int(period)
    except ValueError:
        return None
    return q / p if q > 0 and p > 0 else None


def _read(path: Path) -> str | None:
    try:
        return path.read_text()
    except OSError:  # absent (no such controller here), or not readable
        return None


def _own_paths(self_cgroup: Path) -> tuple[str, str]:
    """This process's cgroup path on v2 and in v1's cpu hierarchy ("/" if not listed)."""
    v2 = v1 = "/"
    for line in (_read(self_cgroup) or "").splitlines():
        parts = line.split(":", 2)
        if len(parts) != 3:
            continue
        ident, controllers, path = parts
        if ident == "0" and not controllers:
            v2 = path
        elif "cpu" in controllers.split(","):
            v1 = path
    return v2, v1


def _up(base: Path, path: str) -> list[Path]:
    """``base/path`` and each of its ancestors up to ``base``, deepest first."""
    parts = [p for p in PurePosixPath(path).parts if p != "/"]
    return [base.joinpath(*parts[:k]) for k in range(len(parts), -1, -1)]


def quota_cpus(root: Path | None = None, self_cgroup: Path | None = None) -> float | None:
    """The CPUs the tightest CPU quota over this process allows (cgroup v2 or v1), or None.

    root: where the cgroup file system is mounted (`CGROUP_ROOT`); self_cgroup: this
    process's cgroup list (`SELF_CGROUP`). Inside a container the mount is the container's
    own cgroup; on a host the process's cgroup path (and its ancestors) is looked up below it.
    """
    root = CGROUP_ROOT if root is None else root
    v2, v1 = _own_paths(SELF_CGROUP if self_cgroup is None else self_cgroup)
    found: list[float | None] = []
    for d in _up(root, v2):
        text = _read(d / "cpu.max")
        if text is not None:
            found.append(cpu_max_cpus(text))
    for name in V1_CPU_DIRS:
        for d in _up(root / name, v1):
            quota, period = _read(d / "cpu.cfs_quota_us"), _read(d / "cpu.cfs_period_us")
            if quota is not None and period is not None:
                found.append(cfs_cpus(quota, period))
    limits = [x for x in found if x is not None]
    return min(limits) if limits else None


def affinity_cpus() -> int:
    """The cores this process may run on (at least 1)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not Linux
        return max(1, os.cpu_count() or 1)


def available_cpus(root: Path | None = None, self_cgroup: Path | None = None) -> float:
    """CPUs this process may use: its affinity, capped by its cgroup quota (may be fractional,
    e.g. 0.5 under ``docker run --cpus 0.5``)."""
    quota = quota_cpus(root, self_cgroup)
    cores = float(affinity_cpus())
    return cores if quota is None else min(cores, quota)
