"""Probabilistic roadmap (PRM) on the torus of the 2R arm (seed 001 §4.2.2).

Seed 001 §4.2.2, step by step, and where each step is here:

1. sample Q at random, discard the samples in QO (`sample_free`: N
   collision-free samples, uniform on [-pi, pi)^2, from a seeded generator);
2. with a distance d(.) (`metric`: torus or flat) connect each sample to its
   k nearest neighbours of distance at most eps along straight lines that
   stay in Q_free (`local.edges_free`, checked at the resolution res);
   the roadmap may fall apart into components (`Roadmap.components`);
3. enhancement: try to connect the components, introducing more samples
   (`enhance`);
4. query: connect q_s and q_f to their closest samples and search the graph
   (`query`: Dijkstra with the edge lengths d), optionally smoothing the path
   (`local.smooth_path`).

Spong, Hutchinson & Vidyasagar, Robot Modeling and Control (2006) §5.5 is the
seeds' source for the same four steps. Angles in rad.

Wrap-around (claim 2 of the path-planning lab): with no obstacle the torus
roadmap goes from (170, 0) deg to (-170, 0) deg through +-180 deg, 20 deg long;
the flat one must cross the square, 340 deg:

>>> from app.arm.planning.arm2r import Arm2R
>>> from app.arm.planning.scene import PlanningScene
>>> scene = PlanningScene(Arm2R(0.5, 0.4))
>>> qs, qf = np.radians([170.0, 0.0]), np.radians([-170.0, 0.0])
>>> [round(float(np.degrees(plan_prm(scene, qs, qf, n=100, metric=m).length)), 6)
...  for m in ("torus", "flat")]
[20.0, 340.0]
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components, dijkstra

from app.arm.planning.local import _check_res, edges_free, smooth_path
from app.arm.planning.metric import check_metric, difference, distance, path_length, wrap
from app.arm.planning.scene import PlanningScene

__all__ = ["Roadmap", "PRMPlan", "sample_free", "build_roadmap", "enhance", "query", "plan_prm"]

MAX_NODES = 20_000
DEG = np.pi / 180.0


@dataclass(frozen=True, eq=False)
class Roadmap:
    """A PRM roadmap.

    nodes:   (N, 2) collision-free configurations [rad], wrapped to [-pi, pi).
    edges:   (E, 2) int node pairs (i < j) whose straight line is collision-free.
    lengths: (E,) d(nodes[i], nodes[j]) [rad].
    metric, k, eps [rad], res [rad]: how it was built; attempts: samples drawn
    (collision-free or not) while sampling.
    """

    nodes: np.ndarray
    edges: np.ndarray
    lengths: np.ndarray
    metric: str
    k: int
    eps: float
    res: float
    attempts: int

    def components(self) -> np.ndarray:
        """(N,) component label of every node (connected components of the graph)."""
        return connected_components(_graph(len(self.nodes), self.edges, self.lengths),
                                    directed=False)[1]

    @property
    def n_components(self) -> int:
        return int(np.unique(self.components()).size) if len(self.nodes) else 0

    def degrees(self) -> np.ndarray:
        """(N,) the number of edges at every node."""
        return np.bincount(self.edges.reshape(-1), minlength=len(self.nodes))

    def edge_ends(self) -> np.ndarray:
        """(E, 2, 2) each edge as (start, start + Delta) [rad] for drawing: on the torus the
        end may lie outside [-pi, pi) (the line leaves the square and re-enters opposite)."""
        a, b = self.nodes[self.edges[:, 0]], self.nodes[self.edges[:, 1]]
        return np.stack([a, a + difference(a, b, self.metric)], axis=1)


@dataclass(frozen=True, eq=False)
class PRMPlan:
    """The answer of a PRM query.

    roadmap: the roadmap searched (without q_s and q_f).
    path:    (m, 2) q_s, roadmap nodes, q_f [rad] (empty (0, 2) when no path exists).
    length:  the path's length in the roadmap's metric [rad] (inf without a path).
    success: a path was found. message: one sentence for the student.
    """

    roadmap: Roadmap
    path: np.ndarray
    length: float
    success: bool
    message: str


def _graph(n: int, edges: np.ndarray, lengths: np.ndarray):
    # A zero length would read as "no edge" in a sparse graph; coincident nodes are measure 0.
    w = np.maximum(lengths, 1e-300)
    return coo_matrix((w, (edges[:, 0], edges[:, 1])), shape=(n, n)).tocsr()


def _check_int(name: str, v: int, lo: int, hi: int) -> int:
    if not isinstance(v, int | np.integer) or isinstance(v, bool) or not lo <= v <= hi:
        raise ValueError(f"{name} must be an int in {lo}..{hi}, got {v!r}")
    return int(v)


def _check_eps(eps: float) -> float:
    if not (np.isfinite(eps) and eps > 0.0):
        raise ValueError(f"eps (connection radius) must be > 0 rad, got {eps!r}")
    return float(eps)


def sample_free(scene: PlanningScene, n: int, rng: np.random.Generator,
                max_attempts: int | None = None) -> tuple[np.ndarray, int]:
    """(n', 2) collision-free samples, uniform on [-pi, pi)^2, and the samples drawn.

    Step 1 of seed 001 §4.2.2: sample Q at random, disregard the samples in QO.

    Draws in batches until n are free or ``max_attempts`` (default 50 n) have
    been drawn, so a nearly blocked C-space costs bounded time (then n' < n).
    """
    n = _check_int("n", n, 0, MAX_NODES)
    limit = 50 * n if max_attempts is None else _check_int("max_attempts", max_attempts, 0,
                                                               10**9)
    found, attempts = [], 0
    have = 0
    while have < n and attempts < limit:
        size = min(max(2 * (n - have), 64), limit - attempts)
        q = rng.uniform(-np.pi, np.pi, size=(size, 2))
        attempts += size
        free = q[~scene.in_collision(q)]
        found.append(free)
        have += len(free)
    out = np.concatenate(found)[:n] if found else np.zeros((0, 2))
    return out, attempts


def _neighbour_pairs(nodes: np.ndarray, rows: np.ndarray, k: int, eps: float | None,
                     metric: str) -> np.ndarray:
    """(P, 2) sorted unique pairs (i, j): j among the k nearest of i in ``rows`` (within eps)."""
    if len(rows) == 0 or len(nodes) < 2:
        return np.zeros((0, 2), dtype=int)
    D = distance(nodes[rows][:, None, :], nodes[None, :, :], metric)   # (R, N)
    D[np.arange(len(rows)), rows] = np.inf
    kk = min(k, len(nodes) - 1)
    near = np.argpartition(D, kk - 1, axis=1)[:, :kk]
    d = np.take_along_axis(D, near, axis=1)
    ok = np.isfinite(d) if eps is None else d <= eps
    i = np.broadcast_to(rows[:, None], near.shape)[ok]
    j = near[ok]
    pairs = np.stack([np.minimum(i, j), np.maximum(i, j)], axis=1)
    return np.unique(pairs, axis=0)


def _connect(scene: PlanningScene, nodes: np.ndarray, pairs: np.ndarray, res: float,
             metric: str) -> tuple[np.ndarray, np.ndarray]:
    ok = edges_free(scene, nodes[pairs[:, 0]], nodes[pairs[:, 1]], res, metric)
    edges = pairs[ok]
    return edges, distance(nodes[edges[:, 0]], nodes[edges[:, 1]], metric)


def build_roadmap(scene: PlanningScene, *, n: int = 300, k: int = 8,
                  eps: float = 45.0 * DEG, res: float = 1.0 * DEG, metric: str = "torus",
                  seed: int = 1, n_enhance: int = 0) -> Roadmap:
    """Steps 1-3 of seed 001 §4.2.2: sample, connect, optionally enhance.

    n: collision-free samples (0..20000); k: neighbours tried per sample
    (>= 1); eps: the largest edge [rad]; res: collision-check resolution [rad];
    metric: "torus" or "flat"; seed: of the random generator (same seed, same
    roadmap); n_enhance: extra samples for `enhance` (0: none).
    Defaults are the path-planning lab's (N = 300, k = 8, eps = 45 deg,
    res = 1 deg, seed 1, torus).
    """
    k = _check_int("k", k, 1, MAX_NODES)
    eps, res, metric = _check_eps(eps), _check_res(res), check_metric(metric)
    n_enhance = _check_int("n_enhance", n_enhance, 0, MAX_NODES)
    rng = np.random.default_rng(_check_int("seed", seed, 0, 2**63 - 1))
    nodes, attempts = sample_free(scene, n, rng)
    pairs = _neighbour_pairs(nodes, np.arange(len(nodes)), k, eps, metric)
    edges, lengths = _connect(scene, nodes, pairs, res, metric)
    roadmap = Roadmap(nodes, edges.reshape(-1, 2), lengths, metric, k, eps, res, attempts)
    return enhance(scene, roadmap, n_enhance, rng) if n_enhance else roadmap


def enhance(scene: PlanningScene, roadmap: Roadmap, n_extra: int,
            rng: np.random.Generator) -> Roadmap:
    """Step 3 of seed 001 §4.2.2: more samples where the roadmap is poorly connected.

    n_extra candidates are drawn around roadmap nodes, a node chosen with a
    weight 1 / (1 + its degree) (few edges: a difficult region, e.g. the
    mouth of a narrow passage; Kavraki et al. 1996's expansion step), displaced
    by a normal offset of standard deviation eps / 2 per joint. Free candidates
    are connected like the other samples (k nearest within eps); a candidate
    is kept only if it joins a component of the old roadmap, so the number of
    components never grows and components can merge.
    """
    n_extra = _check_int("n_extra", n_extra, 0, MAX_NODES)
    N = len(roadmap.nodes)
    if n_extra == 0 or N == 0:
        return roadmap
    w = 1.0 / (1.0 + roadmap.degrees())
    parent = rng.choice(N, size=n_extra, p=w / w.sum())
    cand = wrap(roadmap.nodes[parent] + rng.normal(0.0, roadmap.eps / 2.0, size=(n_extra, 2)))
    cand = cand[~scene.in_collision(cand)]
    nodes = np.concatenate([roadmap.nodes, cand])
    pairs = _neighbour_pairs(nodes, np.arange(N, len(nodes)), roadmap.k, roadmap.eps,
                             roadmap.metric)
    new_edges, new_lengths = _connect(scene, nodes, pairs, roadmap.res, roadmap.metric)
    edges = np.concatenate([roadmap.edges, new_edges])
    lengths = np.concatenate([roadmap.lengths, new_lengths])
    # keep a candidate only if its component holds a node of the old roadmap
    labels = connected_components(_graph(len(nodes), edges, lengths), directed=False)[1]
    keep = np.isin(labels, labels[:N])
    index = np.cumsum(keep) - 1                       # new index of every kept node
    both = keep[edges].all(axis=1)
    return Roadmap(nodes[keep], index[edges[both]], lengths[both], roadmap.metric, roadmap.k,
                   roadmap.eps, roadmap.res, roadmap.attempts)


def query(scene: PlanningScene, roadmap: Roadmap, q_s: np.ndarray, q_f: np.ndarray, *,
          k: int | None = None, smooth: bool = False) -> PRMPlan:
    """Step 4 of seed 001 §4.2.2: connect q_s and q_f to the roadmap, search it.

    q_s and q_f (2,) [rad] must be collision-free (else `CollisionError`
    naming them). Each is joined by straight lines (checked at the roadmap's
    res) to those of its k closest samples (default the roadmap's k; no eps
    bound: the query only needs one good connection) that it reaches, and to
    the other one directly if that line is free; Dijkstra then finds the
    shortest path in the metric. ``smooth`` shortcuts the path (`smooth_path`).
    """
    q_s = wrap(scene.require_free(q_s, "start q_s"))
    q_f = wrap(scene.require_free(q_f, "goal q_f"))
    k = roadmap.k if k is None else _check_int("k", k, 1, MAX_NODES)
    N = len(roadmap.nodes)
    nodes = np.concatenate([roadmap.nodes, [q_s, q_f]])
    s, f = N, N + 1
    pairs = _neighbour_pairs(nodes, np.array([s, f]), k, None, roadmap.metric)
    pairs = np.unique(np.concatenate([pairs, [[s, f]]]), axis=0)
    new_edges, new_lengths = _connect(scene, nodes, pairs, roadmap.res, roadmap.metric)
    edges = np.concatenate([roadmap.edges, new_edges])
    lengths = np.concatenate([roadmap.lengths, new_lengths])
    dist, pred = dijkstra(_graph(N + 2, edges, lengths), directed=False, indices=s,
                          return_predecessors=True)
    if not np.isfinite(dist[f]):
        linked = {v for e in new_edges for v in e}
        if s not in linked:
            why = "the start q_s reaches none of its nearest samples"
        elif f not in linked:
            why = "the goal q_f reaches none of its nearest samples"
        else:
            why = "q_s and q_f join different components of the roadmap"
        return PRMPlan(roadmap, np.zeros((0, 2)), float("inf"), False,
                       f"no path: {why} ({roadmap.n_components} components; try more samples, "
                       "a larger eps or enhancement)")
    chain = [f]
    while chain[-1] != s:
        chain.append(int(pred[chain[-1]]))
    path = nodes[chain[::-1]]
    if smooth:
        path = smooth_path(scene, path, roadmap.res, roadmap.metric)
    length = path_length(path, roadmap.metric)
    return PRMPlan(roadmap, path, length, True,
                   f"path of {len(path)} points, {np.degrees(length):.4g} deg long "
                   f"({roadmap.metric} metric)")


def plan_prm(scene: PlanningScene, q_s: np.ndarray, q_f: np.ndarray, *, n: int = 300,
             k: int = 8, eps: float = 45.0 * DEG, res: float = 1.0 * DEG,
             metric: str = "torus", seed: int = 1, n_enhance: int = 0,
             smooth: bool = False) -> PRMPlan:
    """`build_roadmap` then `query`: the whole PRM of seed 001 §4.2.2 (see both).

    The start and goal are checked first, so a configuration in collision is
    refused (`CollisionError`) before any sampling.
    """
    scene.require_free(q_s, "start q_s")
    scene.require_free(q_f, "goal q_f")
    roadmap = build_roadmap(scene, n=n, k=k, eps=eps, res=res, metric=metric, seed=seed,
                            n_enhance=n_enhance)
    return query(scene, roadmap, q_s, q_f, smooth=smooth)
