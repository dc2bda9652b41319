"""Suggested symbols: clustering one part's primitive shapes, the number chosen by the method.

Methods (:data:`CLUSTER_METHODS`), all on the exact distance matrix
(:func:`buyofu.symbols.similar.distance_matrix`):

- ``"hdbscan"``: scikit-learn's HDBSCAN on the precomputed distances. It picks the number
  of clusters itself and leaves primitives that join none as noise (label -1).
- ``"agglomerative"``: scikit-learn's average-linkage agglomerative clustering, the
  number of clusters picked by the best silhouette (2 .. :data:`MAX_K`).
- ``"threshold"``: average linkage cut at a distance (:data:`THRESHOLD`, in body sizes):
  two groups whose mean distance exceeds it stay apart, so the number of symbols follows
  from how different the movements are; singletons are left unassigned (-1).

``n_symbols`` overrides the choice: average linkage cut into exactly that many clusters
(``params["override"]`` says so). ``docs/symbols.md`` compares the methods on the DFKI
takes and says why :data:`DEFAULT_CLUSTER_METHOD` is the default.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from buyofu.symbols.shape import PrimitiveShape, shape_params
from buyofu.symbols.similar import DEFAULT_METRIC, distance_matrix

VERSION_BASE = "1"
MAX_K = 40
MIN_CLUSTER_SIZE = 3
THRESHOLD = 0.25
Progress = Callable[[float], None] | None


@dataclass
class Suggested:
    """A clustering: ``labels[i]`` the symbol of shape ``i`` (-1: joins no symbol),
    symbols numbered 0 .. n_symbols - 1 by decreasing size; ``exemplars[s]`` the medoid of
    symbol ``s`` (the member with the least total distance to the others)."""

    labels: np.ndarray
    exemplars: list[int]
    n_symbols: int
    method: str
    params: dict[str, Any] = field(default_factory=dict)
    version: str = ""


def _relabel(raw: np.ndarray, d: np.ndarray, min_size: int = 1) -> tuple[np.ndarray, list[int]]:
    raw = np.asarray(raw, dtype=int)
    ids, counts = np.unique(raw[raw >= 0], return_counts=True)
    keep = [(int(c), int(i)) for i, c in zip(ids, counts, strict=True) if c >= min_size]
    # by decreasing size, then by the first member's index (deterministic)
    keep.sort(key=lambda ci: (-ci[0], int(np.flatnonzero(raw == ci[1])[0])))
    labels = np.full(len(raw), -1, dtype=int)
    exemplars = []
    for new, (_, old) in enumerate(keep):
        members = np.flatnonzero(raw == old)
        labels[members] = new
        sub = d[np.ix_(members, members)]
        exemplars.append(int(members[int(np.argmin(sub.sum(axis=1)))]))
    return labels, exemplars


def _average_linkage(d: np.ndarray) -> np.ndarray:
    from scipy.cluster.hierarchy import linkage
    from scipy.spatial.distance import squareform

    return linkage(squareform(d, checks=False), method="average")


def _cut_k(z: np.ndarray, k: int) -> np.ndarray:
    from scipy.cluster.hierarchy import fcluster

    return fcluster(z, t=k, criterion="maxclust") - 1


def cluster_hdbscan(
    d: np.ndarray, min_cluster_size: int = MIN_CLUSTER_SIZE, min_samples: int | None = None
) -> tuple[np.ndarray, dict[str, Any]]:
    from sklearn.cluster import HDBSCAN

    n = len(d)
    if n < max(2, min_cluster_size):
        return np.full(n, -1), {"min_cluster_size": min_cluster_size}
    model = HDBSCAN(
        metric="precomputed",
        min_cluster_size=min_cluster_size,
        min_samples=min_samples,
        copy=True,
    )
    labels = model.fit_predict(d)
    return labels, {"min_cluster_size": min_cluster_size, "min_samples": min_samples}


def cluster_agglomerative(d: np.ndarray, max_k: int = MAX_K) -> tuple[np.ndarray, dict[str, Any]]:
    from sklearn.metrics import silhouette_score

    n = len(d)
    if n < 3:
        return np.zeros(n, dtype=int), {"k": 1, "silhouette": None}
    z = _average_linkage(d)
    best: tuple[float, int, np.ndarray] | None = None
    for k in range(2, min(max_k, n - 1) + 1):
        labels = _cut_k(z, k)
        if len(np.unique(labels)) < 2:
            continue
        s = float(silhouette_score(d, labels, metric="precomputed"))
        if best is None or s > best[0] + 1e-12:
            best = (s, k, labels)
    if best is None:
        return np.zeros(n, dtype=int), {"k": 1, "silhouette": None}
    return best[2], {"k": best[1], "silhouette": round(best[0], 4), "linkage": "average"}


def cluster_threshold(
    d: np.ndarray, threshold: float = THRESHOLD
) -> tuple[np.ndarray, dict[str, Any]]:
    from scipy.cluster.hierarchy import fcluster

    n = len(d)
    if n < 2:
        return np.full(n, -1), {"threshold": threshold}
    z = _average_linkage(d)
    labels = fcluster(z, t=threshold, criterion="distance") - 1
    ids, counts = np.unique(labels, return_counts=True)
    labels = np.where(np.isin(labels, ids[counts < 2]), -1, labels)
    return labels, {"threshold": threshold, "linkage": "average"}


ClusterFn = Callable[..., tuple[np.ndarray, dict[str, Any]]]
CLUSTER_METHODS: dict[str, ClusterFn] = {
    "hdbscan": cluster_hdbscan,
    "agglomerative": cluster_agglomerative,
    "threshold": cluster_threshold,
}
DEFAULT_CLUSTER_METHOD = "hdbscan"
VERSION = f"{VERSION_BASE}:{DEFAULT_METRIC}"


def suggest(
    shapes: Sequence[PrimitiveShape],
    n_symbols: int | None = None,
    method: str | None = None,
    progress: Progress = None,
    *,
    matrix: np.ndarray | None = None,
    **method_params: Any,
) -> Suggested:
    """Cluster one part's shapes into suggested symbols.

    ``method``: a name of :data:`CLUSTER_METHODS` (default :data:`DEFAULT_CLUSTER_METHOD`);
    ``n_symbols``: force that many symbols (average linkage); ``progress``: called with a
    fraction in [0, 1] now and then; ``matrix``: a precomputed :func:`distance_matrix`;
    other keyword arguments go to the method (e.g. ``min_cluster_size``).
    """
    name = method or DEFAULT_CLUSTER_METHOD
    if name not in CLUSTER_METHODS:
        raise ValueError(
            f"unknown clustering method {name!r}; methods are {', '.join(CLUSTER_METHODS)}"
        )
    if n_symbols is not None and n_symbols < 1:
        raise ValueError("n_symbols must be at least 1")
    if len({s.part for s in shapes}) > 1:
        raise ValueError("suggest clusters the shapes of one part at a time")
    n = len(shapes)

    def report(x: float) -> None:
        if progress is not None:
            progress(min(max(x, 0.0), 1.0))

    report(0.0)
    if matrix is None:
        d = distance_matrix(shapes, progress=lambda x: report(0.8 * x))
    else:
        d = np.asarray(matrix, dtype=np.float64)
    report(0.8)
    params: dict[str, Any] = {"metric": DEFAULT_METRIC, **shape_params()}
    if n == 0:
        raw = np.zeros(0, dtype=int)
    elif n_symbols is not None:
        k = min(n_symbols, n)
        raw = _cut_k(_average_linkage(d), k) if n > 1 else np.zeros(n, dtype=int)
        params.update({"override": True, "k": k, "linkage": "average"})
    else:
        raw, used = CLUSTER_METHODS[name](d, **method_params)
        params.update(used)
    labels, exemplars = _relabel(raw, d)
    report(1.0)
    return Suggested(
        labels=labels,
        exemplars=exemplars,
        n_symbols=len(exemplars),
        method=name if n_symbols is None else f"{name}+n_symbols",
        params=params,
        version=VERSION,
    )
