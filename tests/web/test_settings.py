"""Workers and the session limit follow the CPU quota of the process's cgroup (a container's
``--cpus``), not the host's core count: fake cgroup v2 and v1 files under tmp_path."""

from __future__ import annotations

import os

import pytest

from app.web import cpus
from app.web.settings import Settings

HOST_CORES = 4  # the affinity the tests pretend to have


@pytest.fixture
def cgroup(tmp_path, monkeypatch):
    """An empty cgroup mount and /proc/self/cgroup under tmp_path, on a 4-core affinity."""
    root = tmp_path / "sys-fs-cgroup"
    root.mkdir()
    self_cgroup = tmp_path / "proc-self-cgroup"
    monkeypatch.setattr(cpus, "CGROUP_ROOT", root)
    monkeypatch.setattr(cpus, "SELF_CGROUP", self_cgroup)
    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: set(range(HOST_CORES)),
                        raising=False)
    return root, self_cgroup


def write(path, text):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)


def v1_quota(root, quota_us, period_us, controller="cpu", path=""):
    d = root / controller / path
    write(d / "cpu.cfs_quota_us", f"{quota_us}\n")
    write(d / "cpu.cfs_period_us", f"{period_us}\n")


@pytest.mark.parametrize(("cpu_max", "workers", "sessions"), [
    ("200000 100000\n", 2, 64),   # docker run --cpus 2
    ("100000 100000\n", 1, 32),   # --cpus 1
    ("50000 100000\n", 1, 16),    # --cpus 0.5: one worker, half a CPU's sessions
    ("150000 100000\n", 2, 48),   # --cpus 1.5: two workers share 1.5 CPUs
    ("800000 100000\n", HOST_CORES, 32 * HOST_CORES),  # a quota above the cores: the cores
    ("max 100000\n", HOST_CORES, 32 * HOST_CORES),     # no quota
])
def test_cgroup_v2_cpu_max_sets_workers_and_sessions(cgroup, cpu_max, workers, sessions):
    root, self_cgroup = cgroup
    write(self_cgroup, "0::/\n")
    write(root / "cpu.max", cpu_max)
    s = Settings()
    assert (s.n_workers, s.session_limit) == (workers, sessions)


@pytest.mark.parametrize(("quota", "period", "workers", "sessions"), [
    (100000, 100000, 1, 32),
    (150000, 100000, 2, 48),
    (25000, 50000, 1, 16),   # another period, the same 0.5 CPUs
    (-1, 100000, HOST_CORES, 32 * HOST_CORES),  # no quota
])
def test_cgroup_v1_cfs_quota_sets_workers_and_sessions(cgroup, quota, period, workers,
                                                       sessions):
    root, self_cgroup = cgroup
    cid = "/docker/0123abcd"  # v1 in a container: the mount is the container's own cgroup
    write(self_cgroup, f"2:cpuacct:{cid}\n1:cpu:{cid}\n0::{cid}\n")
    v1_quota(root, quota, period)
    s = Settings()
    assert (s.n_workers, s.session_limit) == (workers, sessions)


def test_no_cgroup_files_means_the_cores_of_the_affinity(cgroup):
    assert cpus.quota_cpus() is None
    s = Settings()
    assert (s.cpus(), s.n_workers, s.session_limit) == (HOST_CORES, HOST_CORES, 32 * HOST_CORES)


def test_v2_quota_of_an_ancestor_cgroup_limits_the_process(cgroup):
    # On a host: the process sits in a service's cgroup; a slice above it has the quota.
    root, self_cgroup = cgroup
    write(self_cgroup, "0::/system.slice/armlab.service\n")
    write(root / "system.slice" / "cpu.max", "300000 100000\n")
    write(root / "system.slice" / "armlab.service" / "cpu.max", "max 100000\n")
    assert cpus.quota_cpus() == 3.0
    assert Settings().n_workers == 3


def test_v1_combined_cpu_cpuacct_mount_and_host_path(cgroup):
    root, self_cgroup = cgroup
    write(self_cgroup, "4:cpu,cpuacct:/user.slice\n")
    v1_quota(root, -1, 100000, controller="cpu,cpuacct")                 # the root: no quota
    v1_quota(root, 120000, 100000, controller="cpu,cpuacct", path="user.slice")
    assert cpus.quota_cpus() == pytest.approx(1.2)
    assert (Settings().n_workers, Settings().session_limit) == (2, 38)


def test_unreadable_or_garbled_quota_is_ignored(cgroup):
    root, self_cgroup = cgroup
    write(self_cgroup, "not a cgroup line\n")
    write(root / "cpu.max", "lots 100000\n")
    write(root / "cpu" / "cpu.cfs_quota_us", "150000\n")  # the period is missing
    assert cpus.quota_cpus() is None
    assert Settings().n_workers == HOST_CORES


def test_explicit_workers_and_max_sessions_win_over_the_quota(cgroup):
    root, self_cgroup = cgroup
    write(root / "cpu.max", "50000 100000\n")
    s = Settings(workers=3, max_sessions=100)
    assert (s.n_workers, s.session_limit) == (3, 100)
