"""Suggested symbols: clustering one part's primitive shapes, the number chosen by the method.

Methods (:data:`CLUSTER_METHODS`), all on the exact distance matrix
(:func:`buyofu.symbols.similar.distance_matrix`):

- ``"hdbscan"``: scikit-learn's HDBSCAN on the precomputed distances. It picks the number
  of clusters itself and leaves primitives that join none as noise (label -1).
- ``"agglomerative"``: scikit-learn's average-linkage agglomerative clustering, the
  number of clusters picked by the best silhouette (2 .. :data:`MAX_K`).
- ``"threshold"``: average linkage cut at a distance (:data:`THRESHOLD`, in body sizes):
  two groups whose mean distance exceeds it stay apart, so the number of symbols follows
  from how different the movements are. A primitive the cut leaves alone makes no
  symbol of its own; it joins the symbol with the least mean distance to it, the one
  average linkage would merge it into first (:func:`attach_singletons`). Only when no
  symbol is left at all do primitives stay unassigned (-1).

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
from buyofu.symbols.similar import DEFAULT_METRIC, PENALTY, condensed_distances

VERSION_BASE = "4"  # 4: shapes carry their relative duration (tempo)
MAX_K = 40
MIN_CLUSTER_SIZE = 3
THRESHOLD = 0.375
ATTACH = True  # a primitive the cut leaves alone joins the nearest symbol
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


def _n_of(d: np.ndarray) -> int:
    if d.ndim == 2:
        return int(d.shape[0])
    return int(round((1 + np.sqrt(1 + 8 * len(d))) / 2)) if len(d) else 0


def _as_condensed(d: np.ndarray) -> np.ndarray:
    from scipy.spatial.distance import squareform

    return squareform(d, checks=False) if d.ndim == 2 else d


def _as_square(d: np.ndarray) -> np.ndarray:
    from scipy.spatial.distance import squareform

    return squareform(d) if d.ndim == 1 else d


def _block(d: np.ndarray, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
    """``d[rows][:, cols]`` of a square or condensed matrix."""
    if d.ndim == 2:
        return d[np.ix_(rows, cols)]
    n = _n_of(d)
    i = rows[:, None]
    j = cols[None, :]
    lo, hi = np.minimum(i, j), np.maximum(i, j)
    idx = n * lo - lo * (lo + 1) // 2 + (hi - lo - 1)
    out = d[np.where(lo == hi, 0, idx)]
    return np.where(lo == hi, 0.0, out)


def _medoid(d: np.ndarray, members: np.ndarray) -> int:
    totals = np.concatenate(
        [_block(d, members[k : k + 512], members).sum(axis=1) for k in range(0, len(members), 512)]
    )
    return int(members[int(np.argmin(totals))])


def _relabel(raw: np.ndarray, d: np.ndarray) -> tuple[np.ndarray, list[int]]:
    raw = np.asarray(raw, dtype=int)
    ids, first = np.unique(raw, return_index=True)
    counts = np.bincount(raw[raw >= 0]) if (raw >= 0).any() else np.zeros(0, dtype=int)
    keep = [(int(counts[i]), int(f), int(i)) for i, f in zip(ids, first, strict=True) if i >= 0]
    keep.sort(key=lambda c: (-c[0], c[1]))  # by decreasing size, then first member
    labels = np.full(len(raw), -1, dtype=int)
    exemplars = []
    for new, (_, _, old) in enumerate(keep):
        members = np.flatnonzero(raw == old)
        labels[members] = new
        exemplars.append(_medoid(d, members))
    return labels, exemplars


def _average_linkage(d: np.ndarray) -> np.ndarray:
    from scipy.cluster.hierarchy import linkage

    return linkage(_as_condensed(d), method="average")


def _cut_k(z: np.ndarray, k: int) -> np.ndarray:
    from scipy.cluster.hierarchy import fcluster

    return fcluster(z, t=k, criterion="maxclust") - 1


def cluster_hdbscan(
    d: np.ndarray, min_cluster_size: int = MIN_CLUSTER_SIZE, min_samples: int | None = None
) -> tuple[np.ndarray, dict[str, Any]]:
    """HDBSCAN on the precomputed distances (square or condensed).

    Parameters
    ----------
    d : np.ndarray
        Distances between the ``n`` shapes in body sizes, square ``(n, n)`` or SciPy's
        condensed ``(n (n - 1) / 2,)``.
    min_cluster_size : int, optional
        HDBSCAN's smallest cluster (default :data:`MIN_CLUSTER_SIZE`).
    min_samples : int or None, optional
        HDBSCAN's neighbourhood size for core points; None: ``min_cluster_size``.

    Returns
    -------
    labels : np.ndarray
        ``(n,)`` int, the cluster of each shape, -1 for noise (all -1 when ``n`` is below
        ``max(2, min_cluster_size)``).
    params : dict
        ``min_cluster_size`` and ``min_samples``, as given.
    """
    from sklearn.cluster import HDBSCAN

    n = _n_of(d)
    params = {"min_cluster_size": min_cluster_size, "min_samples": min_samples}
    if n < max(2, min_cluster_size):
        return np.full(n, -1), params
    model = HDBSCAN(
        metric="precomputed", min_cluster_size=min_cluster_size, min_samples=min_samples, copy=True
    )
    return model.fit_predict(_as_square(d)), params


def cluster_agglomerative(d: np.ndarray, max_k: int = MAX_K) -> tuple[np.ndarray, dict[str, Any]]:
    """Average linkage, the number of clusters with the best silhouette (2 .. max_k).

    Parameters
    ----------
    d : np.ndarray
        Distances between the ``n`` shapes in body sizes, square ``(n, n)`` or SciPy's
        condensed ``(n (n - 1) / 2,)``.
    max_k : int, optional
        The most clusters tried (default :data:`MAX_K`); never more than ``n - 1``.

    Returns
    -------
    labels : np.ndarray
        ``(n,)`` int, the cluster of each shape, 0 .. k - 1 (all 0 for fewer than three
        shapes, or when no cut makes two clusters).
    params : dict
        ``k`` and ``silhouette`` (rounded to 4 places; None when ``k`` is 1), and
        ``linkage`` when a cut was chosen.
    """
    from sklearn.metrics import silhouette_score

    n = _n_of(d)
    if n < 3:
        return np.zeros(n, dtype=int), {"k": 1, "silhouette": None}
    z = _average_linkage(d)
    square = _as_square(d)
    best: tuple[float, int, np.ndarray] | None = None
    for k in range(2, min(max_k, n - 1) + 1):
        labels = _cut_k(z, k)
        if len(np.unique(labels)) < 2:
            continue
        s = float(silhouette_score(square, labels, metric="precomputed"))
        if best is None or s > best[0] + 1e-12:
            best = (s, k, labels)
    if best is None:
        return np.zeros(n, dtype=int), {"k": 1, "silhouette": None}
    return best[2], {"k": best[1], "silhouette": round(best[0], 4), "linkage": "average"}


def attach_singletons(d: np.ndarray, labels: np.ndarray) -> np.ndarray:
    """``labels`` with each unassigned (-1) shape given the cluster of least mean distance
    to it (average linkage's own criterion: the cluster it would be merged into first),
    all against the clusters as they were; unchanged when there is no cluster.

    Parameters
    ----------
    d : np.ndarray
        Distances between the ``n`` shapes in body sizes, square ``(n, n)`` or SciPy's
        condensed ``(n (n - 1) / 2,)``.
    labels : np.ndarray
        ``(n,)`` int cluster of each shape, -1 for unassigned.

    Returns
    -------
    np.ndarray
        ``(n,)`` int labels, no -1 left unless there is no cluster (a copy when any
        shape was attached).
    """
    labels = np.asarray(labels, dtype=int)
    lone = np.flatnonzero(labels < 0)
    clustered = np.flatnonzero(labels >= 0)
    if not len(lone) or not len(clustered):
        return labels
    ids, member_of = np.unique(labels[clustered], return_inverse=True)
    onehot = np.zeros((len(clustered), len(ids)))
    onehot[np.arange(len(clustered)), member_of] = 1.0
    sizes = onehot.sum(axis=0)
    out = labels.copy()
    for r0 in range(0, len(lone), 512):
        rows = lone[r0 : r0 + 512]
        means = (_block(d, rows, clustered) @ onehot) / sizes
        out[rows] = ids[np.argmin(means, axis=1)]
    return out


def cluster_threshold(
    d: np.ndarray, threshold: float = THRESHOLD, attach: bool = ATTACH
) -> tuple[np.ndarray, dict[str, Any]]:
    """Average linkage cut at ``threshold`` (body sizes). Clusters of one make no symbol:
    with ``attach`` their primitive joins the nearest cluster by mean distance
    (:func:`attach_singletons`), without it it is left out (-1).

    Parameters
    ----------
    d : np.ndarray
        Distances between the ``n`` shapes in body sizes, square ``(n, n)`` or SciPy's
        condensed ``(n (n - 1) / 2,)``.
    threshold : float, optional
        The cut: groups whose mean distance exceeds it stay apart, body sizes
        (default :data:`THRESHOLD`).
    attach : bool, optional
        Whether a lone primitive joins the nearest cluster (default :data:`ATTACH`).

    Returns
    -------
    labels : np.ndarray
        ``(n,)`` int cluster of each shape, -1 for one left out (all -1 for fewer than two
        shapes); ids are not renumbered (:func:`suggest` does that).
    params : dict
        ``threshold``, ``linkage`` and ``attach``.
    """
    from scipy.cluster.hierarchy import fcluster

    n = _n_of(d)
    params = {"threshold": threshold, "linkage": "average", "attach": attach}
    if n < 2:
        return np.full(n, -1), params
    labels = fcluster(_average_linkage(d), t=threshold, criterion="distance") - 1
    counts = np.bincount(labels)
    labels = np.where(counts[labels] < 2, -1, labels)
    if attach:
        labels = attach_singletons(d, labels)
    return labels, params


ClusterFn = Callable[..., tuple[np.ndarray, dict[str, Any]]]
CLUSTER_METHODS: dict[str, ClusterFn] = {
    "hdbscan": cluster_hdbscan,
    "agglomerative": cluster_agglomerative,
    "threshold": cluster_threshold,
}
DEFAULT_CLUSTER_METHOD = "threshold"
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

    Parameters
    ----------
    shapes : sequence of PrimitiveShape
        The shapes to cluster, all of one part.
    n_symbols : int or None, optional
        Force that many symbols (average linkage; at most ``len(shapes)``); None: the
        method chooses.
    method : str or None, optional
        A name of :data:`CLUSTER_METHODS` (default :data:`DEFAULT_CLUSTER_METHOD`).
    progress : callable or None, optional
        Called with a fraction in [0, 1] now and then (0.6 once the distances are known).
    matrix : np.ndarray or None, optional
        Precomputed distances of ``shapes`` in their order, square
        (:func:`~buyofu.symbols.similar.distance_matrix`) or condensed; None: computed by
        :func:`~buyofu.symbols.similar.condensed_distances` with the default metric.
    **method_params : Any
        Other keyword arguments go to the method (e.g. ``min_cluster_size``); unused with
        ``n_symbols``.

    Returns
    -------
    Suggested
        Symbols numbered by decreasing size with their medoids; ``method`` is
        ``"<method>+n_symbols"`` when ``n_symbols`` was given; ``version`` :data:`VERSION`.

    Raises
    ------
    ValueError
        An unknown method, ``n_symbols`` below 1, shapes of more than one part, or a
        ``matrix`` that is not of ``len(shapes)`` shapes.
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
        d = condensed_distances(shapes, progress=lambda x: report(0.6 * x))
    else:
        d = np.asarray(matrix, dtype=np.float64)
        if n >= 2 and (d.ndim not in (1, 2) or _n_of(d) != n or (d.ndim == 2 and d.shape[1] != n)):
            raise ValueError(f"matrix: distances of {n} shapes expected, got shape {d.shape}")
    report(0.6)
    if n < 2:
        d = np.zeros((n, n))  # a condensed array cannot tell one shape from none
    report(0.8)
    params: dict[str, Any] = {"metric": DEFAULT_METRIC, "penalty": PENALTY, **shape_params()}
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
