"""``armlab bench web``: how many students this machine holds in real time.

Starts ``armlab serve`` on a free loopback port and ramps up simulated
students: each opens ``/labs/reference-model/`` (articulated-6r, 1 kHz
controller and plant, real time; ``--lab`` another lab's page, with its defaults)
and keeps a websocket reader on its page,
speaking viser's protocol (`app.web.probe`), like a browser tab receiving
the 3D stream. At each load it prints, over a measuring window:

- the real-time factor of the sessions (simulated / wall seconds, from the
  API), the lowest and the median;
- the pose frames per second each tab received (30 Hz is the stream rate; plot
  and panel messages are not counted);
- the CPU the front (pages, API, handoff) and the workers used, and the bench's own CPU
  (the simulated tabs run on the same cores, so the figures are cautious);
  the workers' CPU by part, the physics CPU per 1 ms step under this load (the
  box's effective speed: on a 2-vCPU box two busy threads share a core), their
  stream rate, and per tab the direct frames
  written and the frames skipped because the tab was backed up;
- the steal time of the window (the hypervisor running someone else on this
  machine's virtual CPUs; on a shared host a window with steal can miss real
  time for reasons outside armlab) and the machine's kernel share (system, irq
  and softirq time: sockets, the loopback network, scheduling), and the worst
  worker's stalls: the share of the window its real-time loop spent in pass
  intervals beyond 0.1 s (a session steps at most 50 ms per pass and repays the
  rest later, while its worker has the CPU for it);
- paused %: the share of the window the machine itself did not run, as a process
  of its own that sleeps 1 ms at a time sees it (oversleeps beyond 20 ms: Linux
  wakes a sleeper first even on a loaded box, so these are the host's pauses;
  no frame can be sent while the machine is paused).

"Holds N in real time" means every session's real-time factor >= 0.95 and
the median tab receives >= 90 % of the 30 Hz stream. Then, at
``--latency-at`` sessions, the slider-to-scene latency: a simulated tab
moves a joint slider of a ``dh-kinematics`` page (an instant pose change)
and times the first websocket frame carrying the new pose; and the memory
of an idle session (opened by the API, no tab, held) and of an active one
(playing, with its tab), both counted past each worker's one-time warm-up.

    armlab bench web [--steps 20,30,40,50,60,70] [--window 8] [--latency-at 40]
                     [--trials 40] [--workers N] [--lab reference-model]

Before and after the ramp it times the box itself: one session's physics step
alone, and how often an idle thread's 1 ms sleep oversleeps by 20 ms (a virtual
machine whose host takes its CPUs away cannot keep anything in real time).

A figure for sizing a server, not a test: nothing here passes or fails.
"""

from __future__ import annotations

import argparse
import asyncio
import os
import resource
import socket
import statistics
import subprocess
import sys
import time

import httpx
import zstandard

__all__ = ["main"]

LAB = "reference-model"
STREAM_HZ = 30.0
_POSE = b"batched_wxyzs"
_STORED = (0xFD2FB528).to_bytes(4, "little") + b"\xa0"  # a stored zstd frame (compat.direct)
_ZSTD = zstandard.ZstdDecompressor()


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _cpu_s(pid: int) -> float:
    """User + system CPU seconds of a process (Linux /proc)."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            fields = f.read().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
    except (OSError, IndexError, ValueError):
        return 0.0


def _rss_mb(pid: int) -> float:
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return 0.0


def box_speed() -> float:
    """This machine's speed now: us of wall time per 1 ms physics step of one headless
    reference-model session (articulated-6r), best of 3 short runs. A quiet 2-core
    development box gives about 9; a busy or throttled one more (the figures of a
    run are only comparable at a similar speed)."""
    from app.session import Session

    s = Session.open(LAB, robot="articulated-6r")
    try:
        s.run(0.2)
        best = float("inf")
        for _ in range(3):
            t0 = time.perf_counter()
            s.run(0.5)
            best = min(best, (time.perf_counter() - t0) / 500 * 1e6)
        return best
    finally:
        s.close()


def box_pauses(seconds: float = 3.0) -> tuple[int, float, float]:
    """(pauses over 20 ms, the longest [ms], their total [s]) of a thread that sleeps 1 ms
    at a time: a virtual machine whose CPUs its host takes away for tens of milliseconds
    cannot keep anything in real time, whatever runs on it. A sleeping thread is woken
    first by Linux's scheduler even on a loaded box, so a 20 ms oversleep means the
    machine itself did not run (`_pause_probe` runs this beside a measuring window)."""
    gaps = []
    last = time.perf_counter()
    end = last + seconds
    while last < end:
        time.sleep(0.001)
        now = time.perf_counter()
        gaps.append(now - last)
        last = now
    long = [g for g in gaps if g > 0.02]
    return len(long), 1e3 * max(gaps), sum(long)


def _pause_probe(seconds: float) -> subprocess.Popen:
    """`box_pauses` over ``seconds`` in a process of its own (out of the bench's GIL); its
    one output line is ``count longest_ms total_s``."""
    code = ("import sys; from app.bench.web import box_pauses; "
            f"print(*box_pauses({seconds!r}))")
    return subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)


def _cpu_ticks() -> tuple[int, int, int]:
    """(steal, kernel, total) jiffies of all CPUs from /proc/stat; zeros where there is none.

    Steal is time the hypervisor gave this machine's virtual CPUs to someone else: on
    a shared host it, not armlab, is often why a window misses real time. Kernel is
    system + irq + softirq time (sockets, the loopback network, scheduling)."""
    try:
        with open("/proc/stat") as f:
            v = [int(x) for x in f.readline().split()[1:]]
    except (OSError, ValueError):
        return 0, 0, 0
    v += [0] * (8 - len(v))
    return v[7], v[2] + v[5] + v[6], sum(v[:8])


def _own_cpu_s() -> float:
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def _is_pose_frame(raw: bytes) -> bool:
    """True if a viser frame carries batched poses (plot and panel messages do not).

    Looks only at the frame's msgpack part (the arrays follow it raw): a direct
    frame stores it uncompressed, anything else is zstd-decompressed first; a
    byte search then finds the property name. A few microseconds, so the
    simulated tabs load the cores as little as a tab can.
    """
    size = int.from_bytes(raw[0:8], "little")
    csize = int.from_bytes(raw[8:16], "little")
    part = raw[16:16 + csize]
    if _POSE in part:  # stored (a direct frame): the name is there as it is
        return True
    if not part.startswith(_STORED[:4]):  # no zstd frame at all
        return False
    # A compressed frame may start like a stored one (a frame of 64 KiB or more has the
    # same header byte), so only the search above tells them apart.
    try:
        part = _ZSTD.decompress(part, max_output_size=size)
    except zstandard.ZstdError:
        return False
    return _POSE in part


class _FrameCounter(asyncio.Protocol):
    """Reads a websocket's server frames straight off its transport and counts pose frames.

    What a browser tab costs the server is its websocket; what it costs the
    bench should be as little as possible (a real tab runs on the student's
    machine). After the handshake (done by the websockets library) this
    protocol takes over the transport: it walks the frame headers (RFC 6455
    §5.2; server frames are unmasked), classifies each binary message by its
    msgpack part (`_is_pose_frame`), answers pings with masked pongs and a
    close with a close, without building message objects.
    """

    def __init__(self, transport: asyncio.Transport) -> None:
        self.transport = transport
        self.buf = bytearray()
        self.frames = 0
        self.closed = False

    def data_received(self, data: bytes) -> None:
        buf = self.buf
        buf += data
        start = 0
        n = len(buf)
        while n - start >= 2:
            b0, b1 = buf[start], buf[start + 1]
            size, head = b1 & 0x7F, 2
            if size == 126:
                if n - start < 4:
                    break
                size, head = int.from_bytes(buf[start + 2:start + 4], "big"), 4
            elif size == 127:
                if n - start < 10:
                    break
                size, head = int.from_bytes(buf[start + 2:start + 10], "big"), 10
            end = start + head + size
            if end > n:
                break
            opcode = b0 & 0x0F
            if opcode == 2 and size >= 16:  # a viser frame: sizes, then the msgpack part
                p0 = start + head
                csize = int.from_bytes(buf[p0 + 8:p0 + 16], "little")
                if _is_pose_frame(bytes(buf[p0:p0 + 16 + min(csize, size - 16)])):
                    self.frames += 1
            elif opcode in (9, 8):  # ping -> pong, close -> close (masked with a zero key)
                payload = bytes(buf[start + head:end])[:125]
                self.transport.write(bytes([0x80 | (opcode + 1 if opcode == 9 else 8),
                                            0x80 | len(payload)]) + b"\0\0\0\0" + payload)
                if opcode == 8:
                    self.closed = True
            start = end
        del buf[:start]

    def connection_lost(self, exc: Exception | None) -> None:
        self.closed = True


class Tab:
    """One simulated student: a session page and a websocket reader counting pose frames."""

    def __init__(self, base: str, lab: str) -> None:
        self.base, self.lab = base, lab
        self.sid = ""
        self.counter: _FrameCounter | None = None

    @property
    def frames(self) -> int:
        return self.counter.frames if self.counter is not None else 0

    async def open(self, http: httpx.AsyncClient) -> Tab:
        from app.web.client import cookie_header
        from app.web.probe import ViserProbe

        r = await http.get(f"/labs/{self.lab}/", follow_redirects=False)
        if r.status_code != 303:
            raise RuntimeError(f"/labs/{self.lab}/ answered {r.status_code}: {r.text[:200]}")
        path = r.headers["location"]
        self.sid = path.rstrip("/").rsplit("/", 1)[-1]
        probe = await ViserProbe().open("ws" + self.base[4:] + path.rstrip("/"),
                                        keepalive=False, headers=cookie_header(http))
        transport = probe.ws.transport
        self.counter = _FrameCounter(transport)
        transport.set_protocol(self.counter)  # the library's reader is bypassed from here
        return self

    async def close(self, http: httpx.AsyncClient) -> None:
        """Close the tab and end its session (a closed tab's session plays on until it
        is reaped, and would load the box for whatever is measured next)."""
        if self.counter is not None and not self.counter.closed:
            self.counter.transport.close()
        if self.sid:
            await http.delete(f"/api/sessions/{self.sid}")


async def _sim_times(http: httpx.AsyncClient, tabs: list[Tab]) -> dict[str, tuple[float, float]]:
    """Per session: (simulated time [s], the wall time it was read at [s]).

    The read time is the midpoint of the session's own request: a poll of many
    sessions takes a while on a loaded box, and one read time for all of them would
    give the first-read sessions too little simulated time for the interval."""
    async def one(tab: Tab) -> tuple[str, tuple[float, float]]:
        t0 = time.perf_counter()
        r = await http.get(f"/api/sessions/{tab.sid}")
        return tab.sid, (float(r.json()["state"]["t"]), 0.5 * (t0 + time.perf_counter()))

    return dict(await asyncio.gather(*(one(t) for t in tabs)))


async def _stats(http: httpx.AsyncClient) -> tuple[list[dict], float]:
    t0 = time.perf_counter()
    st = (await http.get("/api/stats")).json()
    return st, 0.5 * (t0 + time.perf_counter())


async def _measure(http: httpx.AsyncClient, tabs: list[Tab], pids: dict[str, list[int]],
                   window: float) -> dict[str, float]:
    """One window at the current load. Each figure over its own interval: frames and
    CPU over the window itself, a session's real-time factor between its two reads,
    the workers' CPU split between the two stats reads."""
    steal0 = _cpu_ticks()
    st0, ts0 = await _stats(http)
    s0 = await _sim_times(http, tabs)
    c0 = {k: sum(_cpu_s(p) for p in v) for k, v in pids.items()}
    f0 = {t.sid: t.frames for t in tabs}
    own0, w0 = _own_cpu_s(), time.perf_counter()
    probe = _pause_probe(window)
    await asyncio.sleep(window)
    f1 = {t.sid: t.frames for t in tabs}
    c1 = {k: sum(_cpu_s(p) for p in v) for k, v in pids.items()}
    own1, wall = _own_cpu_s(), time.perf_counter() - w0
    s1 = await _sim_times(http, tabs)
    st1, ts1 = await _stats(http)
    steal1 = _cpu_ticks()
    wall_sim = ts1 - ts0
    split = {"advance": 0.0, "frame": 0.0, "refresh": 0.0, "viser": 0.0, "frame_hz": 0.0,
             "direct": 0.0, "skipped": 0.0, "stalled": 0.0}
    for a, b in zip(st0, st1, strict=True):
        if "loop_cpu" not in a or "loop_cpu" not in b or a["pid"] != b["pid"]:
            continue
        for k in ("advance", "frame", "refresh"):
            split[k] += (b["loop_cpu"][k] - a["loop_cpu"][k]) / wall_sim
        other_b = sum(v for k, v in b["threads"].items() if k != "realtime")
        other_a = sum(v for k, v in a["threads"].items() if k != "realtime")
        split["viser"] += (other_b - other_a) / wall_sim
        split["frame_hz"] += (b["frame_ticks"] - a["frame_ticks"]) / wall_sim / len(st1)
        split["stalled"] = max(split["stalled"], (b["stalled_s"] - a["stalled_s"]) / wall_sim)
        for k, key in (("direct", "direct_frames"), ("skipped", "skipped_frames")):
            split[k] += (b.get(key, 0) - a.get(key, 0)) / wall_sim / max(1, len(tabs))
    ticks = steal1[2] - steal0[2]
    split["steal"] = (steal1[0] - steal0[0]) / ticks if ticks > 0 else 0.0
    split["kernel"] = (steal1[1] - steal0[1]) / ticks if ticks > 0 else 0.0
    out, _ = await asyncio.to_thread(probe.communicate)
    split["host_paused"] = float(out.split()[2]) / window  # "count longest_ms total_s"
    rtf = [(s1[t.sid][0] - s0[t.sid][0]) / (s1[t.sid][1] - s0[t.sid][1]) for t in tabs]
    fps = [(f1[t.sid] - f0[t.sid]) / wall for t in tabs]
    return {"n": len(tabs), "rtf_min": min(rtf), "rtf_med": statistics.median(rtf),
            "fps_min": min(fps), "fps_med": statistics.median(fps),
            "front_cpu": (c1["front"] - c0["front"]) / wall,
            "workers_cpu": (c1["workers"] - c0["workers"]) / wall,
            "bench_cpu": (own1 - own0) / wall, **split}


def _us_per_step(m: dict[str, float]) -> float:
    """Worker CPU of physics and control per simulated 1 ms step in the window [us]:
    the box's speed under this load (alone it is the box-speed figure, ~9 us)."""
    steps = m["n"] * m["rtf_med"] * 1000.0
    return 1e6 * m["advance"] / steps if steps > 0 else float("nan")


async def _latency(base: str, http: httpx.AsyncClient, trials: int) -> list[float]:
    """Slider move -> first frame with the moved pose, on a dh-kinematics page [ms]."""
    from app.web.client import cookie_header
    from app.web.probe import ViserProbe

    r = await http.get("/labs/dh-kinematics/", follow_redirects=False)
    path = r.headers["location"]
    probe = await ViserProbe().open("ws" + base[4:] + path.rstrip("/"),
                                    headers=cookie_header(http))
    spec = (await http.get("/api/labs/dh-kinematics")).json()
    q1 = next(p for p in spec["params"] if p["name"] == "q1")
    label = f"{q1['label']} [{q1['unit']}]" if q1["unit"] else q1["label"]
    await probe.wait_for(label)
    await probe.drain(1.0)
    out = []
    for k in range(trials):
        await probe.drain(0.15)  # let the previous move settle
        before = probe.pose_updates
        t0 = time.perf_counter()
        await probe.move(label, float(10.0 + 5.0 * (k % 2)))
        deadline = t0 + 10.0
        try:
            while probe.pose_updates == before and time.perf_counter() < deadline:
                await probe.recv(timeout=max(0.01, deadline - time.perf_counter()))
        except TimeoutError:
            pass
        if probe.pose_updates == before:
            out.append(float("inf"))  # counted as a miss: no new pose within 10 s
            continue
        out.append(1e3 * (probe.last_pose_at - t0))
    await probe.close()
    return out


async def _memory(http: httpx.AsyncClient, worker_pids: list[int], n: int,
                  lab: str) -> float:
    """RSS growth per idle session (API-opened, held, no tab) [MB], then closes them.

    The first sessions of a worker pay its one-time costs (imports, the shared
    catalogue robot, viser's first client), so ``n`` sessions are opened first
    and only the growth from ``n`` more is counted.
    """
    sids: list[str] = []

    async def open_some() -> float:
        for _ in range(n):
            r = await http.post("/api/sessions", json={"lab": lab})
            sids.append(r.json()["id"])
        await asyncio.sleep(1.0)
        return sum(_rss_mb(p) for p in worker_pids)

    warm = await open_some()
    more = await open_some()
    for sid in sids:
        await http.delete(f"/api/sessions/{sid}")
    return (more - warm) / n


async def _bench(base: str, front_pid: int, steps: list[int], window: float, latency_at: int,
                 trials: int, lab: str = LAB) -> None:
    from app.web.client import SessionTokens

    # one client for every simulated student: one browser cookie, its sessions' tokens
    async with httpx.AsyncClient(base_url=base, timeout=60.0, auth=SessionTokens()) as http:
        health = (await http.get("/api/health")).json()
        worker_pids = [w["pid"] for w in health["workers"]]
        pids = {"front": [front_pid], "workers": worker_pids}
        spec = (await http.get(f"/api/labs/{lab}")).json()
        robot = next((p["default"] for p in spec["params"] if p["name"] == "robot"), None)
        print(f"server: {len(worker_pids)} workers on {os.cpu_count()} cores; lab {lab} "
              f"({f'robot = {robot}' if robot else 'defaults'}, h = 1 ms), stream 30 Hz")
        idle_mb = await _memory(http, worker_pids, 2 * len(worker_pids), lab)
        rss_at: dict[int, float] = {}
        tabs: list[Tab] = []
        print(f"\n{'sessions':>8} {'rtf min':>8} {'rtf med':>8} {'fps min':>8} {'fps med':>8} "
              f"{'front %':>8} {'workers %':>9} {'bench %':>8} {'steal %':>8} {'paused %':>8}  "
              "real time  "
              "worker CPU % by "
              "part: physics / pose frames / plots+numbers / viser+RPC threads, physics CPU per "
              "step, the machine's kernel share, the worst worker's stalls, stream Hz")
        held: list[int] = []
        missed: list[tuple[int, float]] = []  # (sessions, the host's paused share)
        latency: list[float] = []
        active_mb = float("nan")
        for n in sorted(set(steps) | ({latency_at} if latency_at > 0 else set())):
            while len(tabs) < n:
                tabs.append(await Tab(base, lab).open(http))
            await asyncio.sleep(3.0)  # warm up: tabs built, sessions running
            m = await _measure(http, tabs, pids, window)
            ok = m["rtf_min"] >= 0.95 and m["fps_med"] >= 0.9 * STREAM_HZ
            if ok:
                held.append(n)
            else:
                missed.append((n, m["host_paused"]))
            print(f"{n:8d} {m['rtf_min']:8.3f} {m['rtf_med']:8.3f} {m['fps_min']:8.1f} "
                  f"{m['fps_med']:8.1f} {100 * m['front_cpu']:8.0f} "
                  f"{100 * m['workers_cpu']:9.0f} {100 * m['bench_cpu']:8.0f} "
                  f"{100 * m['steal']:8.1f} {100 * m['host_paused']:8.1f}  "
                  f"{'yes' if ok else 'NO ':<9}  {100 * m['advance']:.0f} / {100 * m['frame']:.0f}"
                  f" / {100 * m['refresh']:.0f} / {100 * m['viser']:.0f}, "
                  f"{_us_per_step(m):.1f} us/step, kernel {100 * m['kernel']:.0f} %, "
                  f"stalled {100 * m['stalled']:.1f} %, "
                  f"{m['frame_hz']:.1f} Hz; per tab {m['direct']:.1f} direct, "
                  f"{m['skipped']:.1f} skipped frames/s", flush=True)
            rss_at[n] = sum(_rss_mb(p) for p in worker_pids)
            if n == latency_at:
                latency = await _latency(base, http, trials)
        streams = (await http.get("/api/health")).json().get("streams", {})
        for t in tabs:
            await t.close(http)
        if len(rss_at) >= 2:  # growth between the first two steps: past every warm-up
            (n0, r0), (n1, r1) = sorted(rss_at.items())[:2]
            active_mb = (r1 - r0) / (n1 - n0)
    below = [n for n in held if all(k > n for k, _ in missed)]
    print(f"\nholds in real time: {max(below, default=0)} sessions (every step up to there: "
          "every rtf >= 0.95, median tab >= 27 fps)" + (
              "; held also at " + ", ".join(str(n) for n in held if n not in below)
              if len(below) < len(held) else "") + (
              "; missed at " + ", ".join(f"{n} (host paused {100 * p:.1f} % of the window)"
                                         for n, p in missed) if missed else ""))
    if latency:
        import numpy as np

        lat = np.asarray(latency)
        misses = int(np.sum(~np.isfinite(lat)))
        lat = lat[np.isfinite(lat)] if misses < len(lat) else np.asarray([np.inf])
        print(f"slider-to-scene latency at {latency_at} sessions ({len(latency)} moves): "
              f"median {np.median(lat):.1f} ms, p95 {np.percentile(lat, 95):.1f} ms, "
              f"max {np.max(lat):.1f} ms" + (f"; {misses} moves showed no new pose within 10 s"
                                               if misses else ""))
    print(f"tabs' websockets: {streams.get('handed', 0)} handed to their worker, "
          f"{streams.get('relayed', 0)} relayed by the front")
    active = (f"{active_mb:.1f} MB (worker RSS growth past the warm-up)"
              if active_mb == active_mb else "not measured (it takes two --steps)")
    print(f"memory per idle session: {idle_mb:.1f} MB; per active session (playing, tab + "
          f"stream): {active}")


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="armlab bench web", description=__doc__.split("\n\n")[0])
    p.add_argument("--steps", default="20,30,40,50,60,70",
                   help="session counts to measure (ramped up in order)")
    p.add_argument("--window", type=float, default=8.0, help="seconds measured per step")
    p.add_argument("--latency-at", type=int, default=40,
                   help="sessions while timing sliders (0: no latency measurement)")
    p.add_argument("--trials", type=int, default=40, help="slider moves timed")
    p.add_argument("--workers", type=int, default=0, help="worker processes (default: cores)")
    p.add_argument("--lab", default=LAB, help="the lab every simulated student opens")
    p.add_argument("--compat", choices=("auto", "public"), default="auto",
                   help="the server's private fast paths (auto) or viser's public API only "
                        "(public: `app.web.compat`)")
    a = p.parse_args(argv or [])
    steps = [int(s) for s in a.steps.split(",") if s.strip()]
    if not steps or min(steps) < 1 or a.latency_at < 0 or a.window <= 0:
        p.error("--steps must be session counts >= 1, --latency-at >= 0, --window > 0")
    import labs

    if a.lab not in labs.ids():
        p.error(f"--lab: no lab {a.lab!r}; the labs are {', '.join(labs.ids())}")
    port = _free_port()
    # every simulated student comes from one address with one cookie: the limits per
    # client (app.web.gate) are lifted for them
    cmd = [sys.executable, "-m", "app.cli", "serve", "--port", str(port), "--max-sessions",
           "1000", "--idle-minutes", "60", "--browser-sessions", "1000", "--open-burst",
           "10000", "--api-sessions-per-address", "1000", "--compat", a.compat] + (
               ["--workers", str(a.workers)] if a.workers else [])
    server = subprocess.Popen(cmd, stdout=subprocess.DEVNULL)
    base = f"http://127.0.0.1:{port}"
    try:
        deadline = time.monotonic() + 90.0
        while True:
            try:
                if httpx.get(f"{base}/api/health", timeout=2.0).json().get("ok"):
                    break
            except (httpx.HTTPError, ValueError):
                pass
            if time.monotonic() > deadline or server.poll() is not None:
                print("armlab bench web: the server did not start", file=sys.stderr)
                return 1
            time.sleep(0.3)
        before, paused = box_speed(), box_pauses()
        asyncio.run(_bench(base, server.pid, steps, a.window, a.latency_at, a.trials, a.lab))
        after, paused_after = box_speed(), box_pauses()
        print(f"box speed: {before:.1f} us per physics step before the run, "
              f"{after:.1f} after (a quiet 2-core box: about 9); an idle 1 ms sleep "
              f"overslept 20 ms {paused[0]} / {paused_after[0]} times in 3 s, longest "
              f"{paused[1]:.0f} / {paused_after[1]:.0f} ms (before / after; a quiet box: 0)")
    finally:
        server.terminate()
        try:
            server.wait(timeout=15)
        except subprocess.TimeoutExpired:
            server.kill()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
