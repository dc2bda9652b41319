"""The exact distance between primitive shapes, all-pairs matrices and nearest lists.

The default distance (:data:`DEFAULT_METRIC` ``"euclidean"``) is the Euclidean distance
between the shapes' series, divided by ``sqrt(n_samples)`` (a root-mean-square over the
samples, in body sizes), over the channels both shapes have (a rotation channel that one
of them lacks is left out). Because the shapes are already normalised for duration
(resampled along their arc length), for size and heading, a plain Euclidean distance is
what the benchmarks found best, and it is what an approximate nearest-neighbour index of
``PrimitiveShape.vector`` approximates (:func:`rerank` re-ranks its candidates exactly).

``"dtw"`` (dynamic time warping from ``dtaidistance``, a Sakoe-Chiba band of a quarter
of the samples) is kept for the comparison in ``docs/symbols.md``.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from buyofu.symbols.shape import PrimitiveShape

DEFAULT_METRIC = "euclidean"
METRICS = ("euclidean", "dtw")


def _common(a: PrimitiveShape, b: PrimitiveShape) -> tuple[np.ndarray, np.ndarray]:
    if a.series.shape != b.series.shape:
        raise ValueError(
            f"shapes of different layouts ({a.part} {a.series.shape}, {b.part} {b.series.shape})"
        )
    mask = a.channel_mask() & b.channel_mask()
    return a.series[:, mask].astype(np.float64), b.series[:, mask].astype(np.float64)


def distance(a: PrimitiveShape, b: PrimitiveShape, metric: str = DEFAULT_METRIC) -> float:
    """The exact distance between two shapes of one part (symmetric, >= 0, 0 for equal)."""
    x, y = _common(a, b)
    if metric == "euclidean":
        return float(np.sqrt(((x - y) ** 2).sum() / len(x)))
    if metric == "dtw":
        from dtaidistance import dtw_ndim

        window = max(1, len(x) // 4)
        d = dtw_ndim.distance(x, y, window=window, use_c=True)
        return float(d / np.sqrt(len(x)))
    raise ValueError(f"unknown metric {metric!r}; metrics are {', '.join(METRICS)}")


def _stack(shapes: Sequence[PrimitiveShape]) -> tuple[np.ndarray, np.ndarray]:
    series = np.stack([s.series for s in shapes]).astype(np.float64)
    masks = np.stack([s.channel_mask() for s in shapes])
    return series, masks


def distance_matrix(
    shapes: Sequence[PrimitiveShape],
    metric: str = DEFAULT_METRIC,
    progress: Callable[[float], None] | None = None,
) -> np.ndarray:
    """``(n, n)`` float64 of :func:`distance` between every pair (zero diagonal)."""
    n = len(shapes)
    if n == 0:
        return np.zeros((0, 0))
    if len({s.series.shape for s in shapes}) > 1:
        raise ValueError("shapes of different layouts (parts) cannot be compared")
    series, masks = _stack(shapes)
    t = series.shape[1]
    if metric == "euclidean":
        if masks.all():
            flat = series.reshape(n, -1)
            sq = (flat**2).sum(axis=1)
            d2 = sq[:, None] + sq[None, :] - 2.0 * flat @ flat.T
            out = np.sqrt(np.maximum(d2, 0.0) / t)
        else:
            out = np.zeros((n, n))
            for i in range(n):
                both = masks[i][None, :] & masks  # (n, c)
                diff = (series[i][None] - series) ** 2  # (n, t, c)
                out[i] = np.sqrt((diff * both[:, None, :]).sum(axis=(1, 2)) / t)
                if progress is not None and i % 256 == 0:
                    progress(i / n)
        np.fill_diagonal(out, 0.0)
        return (out + out.T) / 2.0
    if metric == "dtw":
        from dtaidistance import dtw_ndim

        window = max(1, t // 4)
        out = np.zeros((n, n))
        groups: dict[bytes, list[int]] = {}
        for i in range(n):
            groups.setdefault(masks[i].tobytes(), []).append(i)
        for i in range(n):
            for j in range(i + 1, n):
                m = masks[i] & masks[j]
                out[i, j] = out[j, i] = dtw_ndim.distance(
                    np.ascontiguousarray(series[i][:, m]),
                    np.ascontiguousarray(series[j][:, m]),
                    window=window,
                    use_c=True,
                )
            if progress is not None and i % 64 == 0:
                progress(i / n)
        return out / np.sqrt(t)
    raise ValueError(f"unknown metric {metric!r}; metrics are {', '.join(METRICS)}")


def _allowed_mask(
    n: int, allowed: Sequence[int] | Sequence[bool] | np.ndarray | None
) -> np.ndarray:
    if allowed is None:
        return np.ones(n, dtype=bool)
    arr = np.asarray(allowed)
    if arr.dtype == bool:
        if arr.shape != (n,):
            raise ValueError(f"allowed: a mask of {n} booleans expected")
        return arr.copy()
    mask = np.zeros(n, dtype=bool)
    if arr.size:
        mask[arr.astype(int)] = True
    return mask


def nearest(
    shapes: Sequence[PrimitiveShape],
    k: int = 50,
    allowed: Sequence[int] | Sequence[bool] | np.ndarray | None = None,
    matrix: np.ndarray | None = None,
) -> list[list[int]]:
    """For each shape, the indices of its ``k`` nearest other shapes, nearest first
    (exact; ties broken by index). ``allowed`` (indices or a boolean mask) limits the
    candidates, e.g. to the primitives a reader may see; ``matrix`` reuses a
    :func:`distance_matrix`."""
    n = len(shapes)
    if n == 0:
        return []
    d = distance_matrix(shapes) if matrix is None else np.array(matrix, dtype=np.float64)
    mask = _allowed_mask(n, allowed)
    d = np.where(mask[None, :], d, np.inf)
    np.fill_diagonal(d, np.inf)
    order = np.argsort(d, axis=1, kind="stable")
    kk = min(max(k, 0), int(mask.sum()))
    out = []
    for i in range(n):
        row = [int(j) for j in order[i, : kk + 1] if j != i and np.isfinite(d[i, j])]
        out.append(row[:kk])
    return out


def rerank(
    query: PrimitiveShape, candidates: Sequence[PrimitiveShape], k: int | None = None
) -> list[tuple[int, float]]:
    """Candidates (e.g. an approximate index's answer) as ``(position, exact distance)``,
    nearest first, the first ``k`` of them."""
    scored = [(i, distance(query, c)) for i, c in enumerate(candidates)]
    scored.sort(key=lambda t: (t[1], t[0]))
    return scored if k is None else scored[:k]
