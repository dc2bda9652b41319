"""The exact distance between primitive shapes, all-pairs matrices and nearest lists.

The default distance (:data:`DEFAULT_METRIC` ``"partial"``) starts from the Euclidean
distance between the shapes' series, divided by ``sqrt(n_samples)`` (a root-mean-square
over the samples, in body sizes), over the channels both shapes have (a rotation channel
that one of them lacks is left out), and takes the smaller of that and :data:`PENALTY`
times the same between one shape's whole and a piece of the other (``PrimitiveShape.windows``:
a segmenter or an annotator may cut one movement in two). The shapes are already
normalised for duration (resampled in time, ``shape.PARAMETRISATION``), size and heading.
``"euclidean"`` is the whole-to-whole distance alone; it is what an approximate
nearest-neighbour index of ``PrimitiveShape.vector`` approximates (:func:`rerank`
re-ranks its candidates exactly, with the default distance).

``"dtw"`` (dynamic time warping from ``dtaidistance``, a Sakoe-Chiba band of a quarter
of the samples) is kept for the comparison in ``docs/symbols.md``.

Similar-primitive lists (:func:`nearest`, :func:`rerank`, :func:`similar_distance`) add
the shapes' relative durations (``PrimitiveShape.tempo``) as one more coordinate,
:data:`TEMPO_WEIGHT` body sizes per unit of log duration: a full reach and the end of
another (a piece, or the pause after it) can have nearly the same path, and what tells
them apart is that one takes twice as long as the other, relative to its own take. The
clustering keeps the shape distance alone (``docs/symbols.md`` gives both figures).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from buyofu.symbols.shape import PrimitiveShape

DEFAULT_METRIC = "partial"
METRICS = ("partial", "euclidean", "dtw")
PENALTY = 1.5
TEMPO_WEIGHT = 0.3  # similar lists: body sizes per unit of log relative duration
BLOCK = 256
FLOAT32_FROM = 2048


def _common(a: PrimitiveShape, b: PrimitiveShape) -> tuple[np.ndarray, np.ndarray]:
    if a.series.shape != b.series.shape:
        raise ValueError(
            f"shapes of different layouts ({a.part} {a.series.shape}, {b.part} {b.series.shape})"
        )
    mask = a.channel_mask() & b.channel_mask()
    return a.series[:, mask].astype(np.float64), b.series[:, mask].astype(np.float64)


def _windows(s: PrimitiveShape) -> np.ndarray:
    return s.series[None] if s.windows is None else s.windows


def distance(
    a: PrimitiveShape, b: PrimitiveShape, metric: str = DEFAULT_METRIC, penalty: float = PENALTY
) -> float:
    """The exact distance between two shapes of one part (symmetric, >= 0, 0 for equal).

    Parameters
    ----------
    a, b : PrimitiveShape
        Shapes of one part (the same series layout).
    metric : {"partial", "euclidean", "dtw"}, optional
        ``"euclidean"``: root-mean-square over the samples of the common channels;
        ``"partial"`` (default :data:`DEFAULT_METRIC`): that, or ``penalty`` times the same
        between one's whole and a window of the other, whichever is less; ``"dtw"``.
    penalty : float, optional
        The factor on a window-to-whole distance, ``"partial"`` only (default
        :data:`PENALTY`).

    Returns
    -------
    float
        Body sizes.

    Raises
    ------
    ValueError
        Shapes of different layouts, or an unknown metric.
    """
    x, y = _common(a, b)
    if metric in ("euclidean", "partial"):
        best = float(np.sqrt(((x - y) ** 2).sum() / len(x)))
        if metric == "partial":
            mask = a.channel_mask() & b.channel_mask()
            for w in _windows(b):
                best = min(best, penalty * float(np.sqrt(((x - w[:, mask]) ** 2).sum() / len(x))))
            for w in _windows(a):
                best = min(best, penalty * float(np.sqrt(((w[:, mask] - y) ** 2).sum() / len(x))))
        return best
    if metric == "dtw":
        from dtaidistance import dtw_ndim

        window = max(1, len(x) // 4)
        d = dtw_ndim.distance(x, y, window=window, use_c=True)
        return float(d / np.sqrt(len(x)))
    raise ValueError(f"unknown metric {metric!r}; metrics are {', '.join(METRICS)}")


def tempo_gap(a: PrimitiveShape, b: PrimitiveShape) -> float:
    """``|a.tempo - b.tempo|``, 0 when either is not known.

    Parameters
    ----------
    a, b : PrimitiveShape
        The shapes.

    Returns
    -------
    float
        The difference of the log relative durations (>= 0).
    """
    if a.tempo is None or b.tempo is None:
        return 0.0
    return abs(float(a.tempo) - float(b.tempo))


def similar_distance(
    a: PrimitiveShape, b: PrimitiveShape, tempo_weight: float = TEMPO_WEIGHT
) -> float:
    """The distance of similar-primitive lists: :func:`distance` and the weighted
    difference of the relative durations, in quadrature.

    Parameters
    ----------
    a, b : PrimitiveShape
        Shapes of one part.
    tempo_weight : float, optional
        Body sizes per unit of log relative duration (default :data:`TEMPO_WEIGHT`; 0: the
        shape distance alone).

    Returns
    -------
    float
        Body sizes; the shape term is :func:`distance` with its default metric and
        penalty.
    """
    d = distance(a, b)
    return float(np.hypot(d, tempo_weight * tempo_gap(a, b)))


def similar_distances(
    query: PrimitiveShape,
    candidates: Sequence[PrimitiveShape],
    tempo_weight: float = TEMPO_WEIGHT,
    penalty: float = PENALTY,
) -> np.ndarray:
    """:func:`similar_distance` (the ``"partial"`` shape distance) from ``query`` to each
    candidate, float64 ``(n,)``, computed together: the same numbers as one call per
    candidate, in a fraction of the time (what re-ranking an index's answer costs).

    Parameters
    ----------
    query : PrimitiveShape
        The shape compared.
    candidates : sequence of PrimitiveShape
        Shapes of the query's layout.
    tempo_weight : float, optional
        Body sizes per unit of log relative duration (default :data:`TEMPO_WEIGHT`; 0: the
        shape distance alone).
    penalty : float, optional
        The ``"partial"`` factor on piece distances (default :data:`PENALTY`).

    Returns
    -------
    np.ndarray
        ``(len(candidates),)`` float64, body sizes.

    Raises
    ------
    ValueError
        A candidate of another layout.
    """
    n = len(candidates)
    if n == 0:
        return np.zeros(0)
    for c in candidates:
        if c.series.shape != query.series.shape:
            raise ValueError(
                f"shapes of different layouts ({query.part} {query.series.shape},"
                f" {c.part} {c.series.shape})"
            )
    t = len(query.series)
    x = query.series.astype(np.float64)  # (t, c)
    qwin = _windows(query).astype(np.float64)  # (kq, t, c)
    series = np.stack([c.series for c in candidates]).astype(np.float64)  # (n, t, c)
    k = max(len(_windows(c)) for c in candidates)
    wins = np.stack(
        [
            np.concatenate([w, np.repeat(c.series[None], k - len(w), axis=0)])
            for c in candidates
            for w in [_windows(c)]
        ]
    ).astype(np.float64)  # (n, k, t, c): a candidate's missing windows repeat its whole
    mask = (
        query.channel_mask()[None, :] & np.stack([c.channel_mask() for c in candidates])
    ).astype(np.float64)  # (n, c)
    whole = (((series - x) ** 2).sum(axis=1) * mask).sum(axis=1)
    to_piece = (((wins - x) ** 2).sum(axis=2) * mask[:, None, :]).sum(axis=2).min(axis=1)
    from_piece = (
        (((series[:, None] - qwin[None]) ** 2).sum(axis=2) * mask[:, None, :])
        .sum(axis=2)
        .min(axis=1)
    )
    d = np.minimum(np.sqrt(whole / t), penalty * np.sqrt(np.minimum(to_piece, from_piece) / t))
    if tempo_weight:
        tq = np.nan if query.tempo is None else float(query.tempo)
        tc = np.array([np.nan if c.tempo is None else c.tempo for c in candidates], dtype=float)
        gap = np.abs(tc - tq)
        d = np.hypot(d, tempo_weight * np.where(np.isfinite(gap), gap, 0.0))
    return d


def with_tempo(
    matrix: np.ndarray, shapes: Sequence[PrimitiveShape], tempo_weight: float = TEMPO_WEIGHT
) -> np.ndarray:
    """A square :func:`distance_matrix` of ``shapes`` made into :func:`similar_distance`.

    Parameters
    ----------
    matrix : np.ndarray
        ``(n, n)`` shape distances, body sizes.
    shapes : sequence of PrimitiveShape
        The ``n`` shapes, in the matrix's order (their ``tempo``; unknown adds nothing).
    tempo_weight : float, optional
        Body sizes per unit of log relative duration (default :data:`TEMPO_WEIGHT`; 0: the
        shape distance alone).

    Returns
    -------
    np.ndarray
        ``(n, n)`` float64, a new array.
    """
    d = np.array(matrix, dtype=np.float64)
    if tempo_weight == 0 or len(shapes) == 0:
        return d
    t = np.array([np.nan if s.tempo is None else s.tempo for s in shapes], dtype=np.float64)
    gap = np.abs(t[:, None] - t[None, :])
    gap = np.where(np.isfinite(gap), gap, 0.0)
    return np.hypot(d, tempo_weight * gap)


def _stack(shapes: Sequence[PrimitiveShape]) -> tuple[np.ndarray, np.ndarray]:
    series = np.stack([s.series for s in shapes]).astype(np.float64)
    masks = np.stack([s.channel_mask() for s in shapes])
    return series, masks


def _partial_condensed(
    series: np.ndarray,
    masks: np.ndarray,
    windows: list[np.ndarray],
    penalty: float,
    progress: Callable[[float], None] | None,
) -> np.ndarray:
    """Condensed :func:`distance` ``"partial"``, by blocks of rows: each block's squared
    distances full-to-full, full-to-window and window-to-full as matrix products, less
    the energy of the channels one of a pair lacks (zero in the other's series)."""
    n, t, c = series.shape
    n_win = max(len(w) for w in windows)
    wins = np.stack(
        [
            np.concatenate([w, np.repeat(s[None], n_win - len(w), axis=0)])
            for w, s in zip(windows, series, strict=True)
        ]
    ).astype(np.float64)  # (n, n_win, t, c); missing windows repeat the whole
    keep = masks[:, None, :].astype(np.float64)
    full = series * keep
    wins = wins * keep[:, None]
    lack = 1.0 - masks.astype(np.float64)  # (n, c)
    f_flat = full.reshape(n, -1)
    f_sq = (f_flat**2).sum(axis=1)
    f_en = (full**2).sum(axis=1)  # (n, c)
    w_flat = wins.reshape(n, n_win, -1)
    w_sq = (w_flat**2).sum(axis=2)  # (n, n_win)
    w_en = (wins**2).sum(axis=2)  # (n, n_win, c)
    mixed = not masks.all()
    # Above FLOAT32_FROM shapes the products and sums are float32 (twice as fast, half
    # the memory; distances good to about 1e-3 body sizes near zero, far finer than the
    # clusters); each window is its own contiguous (n, D) matrix, so that every pass runs
    # over contiguous memory.
    dt: Any = np.float32 if n > FLOAT32_FROM else np.float64
    f32 = f_flat.astype(dt)
    fsq32 = f_sq.astype(dt)
    w32 = [np.ascontiguousarray(w_flat[:, k], dtype=dt) for k in range(n_win)]
    wsq32 = [np.ascontiguousarray(w_sq[:, k], dtype=dt) for k in range(n_win)]
    p2 = dt(penalty * penalty)
    out = np.empty(n * (n - 1) // 2)
    pos = 0
    for i0 in range(0, n - 1, BLOCK):
        i1 = min(n, i0 + BLOCK)
        r = slice(i0, i1)
        best = f32[r] @ f32.T
        best *= -2.0
        best += fsq32[r, None]
        best += fsq32[None, :]
        if mixed:
            best -= (f_en[r] @ lack.T + lack[r] @ f_en.T).astype(dt)
        piece: np.ndarray | None = None
        for k in range(n_win):
            # the block's whole shapes against every shape's window k, and back
            for g, row_sq, col_sq, corr in (
                (f32[r] @ w32[k].T, None, wsq32[k], (f_en[r], w_en[:, k])),
                (w32[k][r] @ f32.T, wsq32[k][r], None, (w_en[r, k], f_en)),
            ):
                g *= -2.0
                if row_sq is not None:
                    g += row_sq[:, None]
                else:
                    g += fsq32[r, None]
                if col_sq is not None:
                    g += col_sq[None, :]
                else:
                    g += fsq32[None, :]
                if mixed:
                    g -= (corr[0] @ lack.T + lack[r] @ corr[1].T).astype(dt)
                piece = g if piece is None else np.minimum(piece, g, out=piece)
        if piece is not None:
            piece *= p2
            np.minimum(best, piece, out=best)
        np.maximum(best, 0.0, out=best)
        best /= dt(t)
        np.sqrt(best, out=best)
        for i in range(i0, min(i1, n - 1)):
            out[pos : pos + n - 1 - i] = best[i - i0, i + 1 :]
            pos += n - 1 - i
        if progress is not None:
            progress(i1 / n)
    return out


def condensed_distances(
    shapes: Sequence[PrimitiveShape],
    metric: str = DEFAULT_METRIC,
    progress: Callable[[float], None] | None = None,
    penalty: float = PENALTY,
) -> np.ndarray:
    """The upper triangle of :func:`distance_matrix`, row by row (SciPy's condensed
    form, ``n (n - 1) / 2`` float64): half the memory, what average linkage takes.

    Parameters
    ----------
    shapes : sequence of PrimitiveShape
        Shapes of one part (one series layout).
    metric : {"partial", "euclidean", "dtw"}, optional
        The :func:`distance` metric (default :data:`DEFAULT_METRIC`).
    progress : callable or None, optional
        Called now and then with the fraction of rows done, in [0, 1].
    penalty : float, optional
        The ``"partial"`` metric's factor on piece distances (default :data:`PENALTY`).

    Returns
    -------
    np.ndarray
        ``(n (n - 1) / 2,)`` float64, body sizes (empty for fewer than two shapes). Above
        :data:`FLOAT32_FROM` shapes, ``"partial"`` is computed in float32.

    Raises
    ------
    ValueError
        Shapes of different layouts, or an unknown metric.
    """
    from scipy.spatial.distance import pdist, squareform

    n = len(shapes)
    if n < 2:
        return np.zeros(0)
    if len({s.series.shape for s in shapes}) > 1:
        raise ValueError("shapes of different layouts (parts) cannot be compared")
    series, masks = _stack(shapes)
    t = series.shape[1]
    if metric == "euclidean":
        if (masks == masks[0]).all():
            flat = series[:, :, masks[0]].reshape(n, -1)
            out = pdist(flat, "sqeuclidean")
            out /= t
            return np.sqrt(out, out=out)
        # Channels one of a pair lacks are left out: with those channels zero in the
        # series, |x_i - x_j|^2 over the common channels is the full one less the energy
        # of each in the channels the other lacks.
        series = np.where(masks[:, None, :], series, 0.0)
        flat = series.reshape(n, -1)
        energy = (series**2).sum(axis=1)  # (n, c)
        lack = (~masks).astype(np.float64)
        sq = (flat**2).sum(axis=1)
        out = np.empty(n * (n - 1) // 2)
        pos = 0
        for i in range(n - 1):
            rest = slice(i + 1, n)
            d2 = sq[i] + sq[rest] - 2.0 * flat[rest] @ flat[i]
            d2 -= lack[rest] @ energy[i] + energy[rest] @ lack[i]
            out[pos : pos + n - 1 - i] = np.sqrt(np.maximum(d2, 0.0) / t)
            pos += n - 1 - i
            if progress is not None and i % 512 == 0:
                progress(i / n)
        return out
    if metric == "partial":
        return _partial_condensed(series, masks, [_windows(s) for s in shapes], penalty, progress)
    if metric == "dtw":
        return squareform(distance_matrix(shapes, metric, progress), checks=False)
    raise ValueError(f"unknown metric {metric!r}; metrics are {', '.join(METRICS)}")


def distance_matrix(
    shapes: Sequence[PrimitiveShape],
    metric: str = DEFAULT_METRIC,
    progress: Callable[[float], None] | None = None,
    penalty: float = PENALTY,
) -> np.ndarray:
    """``(n, n)`` float64 of :func:`distance` between every pair (zero diagonal, exactly
    symmetric).

    Parameters
    ----------
    shapes : sequence of PrimitiveShape
        Shapes of one part (one series layout).
    metric : {"partial", "euclidean", "dtw"}, optional
        The :func:`distance` metric (default :data:`DEFAULT_METRIC`).
    progress : callable or None, optional
        Called now and then with the fraction of rows done, in [0, 1].
    penalty : float, optional
        The ``"partial"`` metric's factor on piece distances (default :data:`PENALTY`).

    Returns
    -------
    np.ndarray
        ``(n, n)`` float64, body sizes.

    Raises
    ------
    ValueError
        Two or more shapes of different layouts, or an unknown metric.
    """
    from scipy.spatial.distance import squareform

    n = len(shapes)
    if n == 0:
        return np.zeros((0, 0))
    if n == 1:
        return np.zeros((1, 1))
    if metric in ("euclidean", "partial"):
        return squareform(condensed_distances(shapes, metric, progress, penalty))
    if len({s.series.shape for s in shapes}) > 1:
        raise ValueError("shapes of different layouts (parts) cannot be compared")
    series, masks = _stack(shapes)
    t = series.shape[1]
    if metric == "dtw":
        from dtaidistance import dtw_ndim

        window = max(1, t // 4)
        out = np.zeros((n, n))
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
    tempo_weight: float = TEMPO_WEIGHT,
) -> list[list[int]]:
    """For each shape, the indices of its ``k`` nearest other shapes by
    :func:`similar_distance`, nearest first (exact; ties broken by index). ``allowed``
    (indices or a boolean mask) limits the candidates, e.g. to the primitives a reader
    may see; ``matrix`` reuses a :func:`distance_matrix` (the shape distance; the tempo
    term is added here).

    Parameters
    ----------
    shapes : sequence of PrimitiveShape
        Shapes of one part.
    k : int, optional
        How many neighbours per shape, at most (default 50).
    allowed : sequence of int, boolean mask or None, optional
        The candidates' indices, or an ``(n,)`` mask; None: every shape.
    matrix : np.ndarray or None, optional
        Square ``(n, n)`` shape distances of ``shapes``; None: computed.
    tempo_weight : float, optional
        Body sizes per unit of log relative duration (default :data:`TEMPO_WEIGHT`; 0: the
        shape distance alone).

    Returns
    -------
    list of list of int
        Per shape, up to ``k`` indices into ``shapes``, never itself.

    Raises
    ------
    ValueError
        A boolean ``allowed`` that is not of ``n`` entries (or, computing the matrix,
        shapes of different layouts).
    """
    n = len(shapes)
    if n == 0:
        return []
    d = distance_matrix(shapes) if matrix is None else np.array(matrix, dtype=np.float64)
    d = with_tempo(d, shapes, tempo_weight)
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
    query: PrimitiveShape,
    candidates: Sequence[PrimitiveShape],
    k: int | None = None,
    tempo_weight: float = TEMPO_WEIGHT,
) -> list[tuple[int, float]]:
    """Candidates (e.g. an approximate index's answer) as ``(position, exact
    similar_distance)``, nearest first, the first ``k`` of them.

    Parameters
    ----------
    query : PrimitiveShape
        The shape compared.
    candidates : sequence of PrimitiveShape
        Shapes of the query's layout.
    k : int or None, optional
        How many to keep; None: all.
    tempo_weight : float, optional
        Body sizes per unit of log relative duration (default :data:`TEMPO_WEIGHT`; 0: the
        shape distance alone).

    Returns
    -------
    list of (int, float)
        Position in ``candidates`` and distance in body sizes; ties by position.

    Raises
    ------
    ValueError
        A candidate of another layout.
    """
    dist = similar_distances(query, candidates, tempo_weight)
    scored = [(i, float(v)) for i, v in enumerate(dist)]
    scored.sort(key=lambda t: (t[1], t[0]))
    return scored if k is None else scored[:k]
