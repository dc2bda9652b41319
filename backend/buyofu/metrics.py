"""The paper's metrics (C_n, E_n, N_d / N_c) plus one-to-one precision, recall and F1.

Exactly as ``shared/data/README.md`` defines them:

- Scoring is in 30 fps frames: boundaries map by ``b * 30 / fps``, not rounded.
- The tolerance ``n`` (30 fps frames) is the matching window, independent of thr_d.
- The first and last frames are implicit boundaries: detections within ``n`` frames of
  either end are dropped before scoring.
- ``C_n``: share of manual boundaries with a detection within ``n``. ``E_n``: mean
  absolute distance from each manual boundary to the nearest detection. Precision,
  recall and F1 use a one-to-one matching within ``n`` (maximum cardinality; on a line
  the greedy sweep over sorted lists is optimal).
- Chance floor: evenly spaced boundaries, as many as the detector gave, scored alike.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from buyofu.errors import MotionFormatError

SCORING_FPS = 30.0


@dataclass
class Truth:
    """Manual boundaries of one take, as a ``<name>.truth.json`` file holds them.

    Attributes
    ----------
    fps : float
        Frame rate the boundaries are counted at (the take's own, usually).
    n_frames : int
        Length of the take in those frames.
    boundaries : list of int
        0-based frames where a new primitive starts, strictly increasing, in
        ``1 .. n_frames - 1`` (a 1-based file is shifted on reading).
    labels : list of str
        One label per segment (``len(boundaries) + 1``), or empty.
    source : str
        Where the labels come from (free text).
    extra : dict
        Every other field of the file (e.g. ``files``, ``boundary_windows``).
    """

    fps: float
    n_frames: int
    boundaries: list[int]
    labels: list[str] = field(default_factory=list)
    source: str = ""
    extra: dict[str, Any] = field(default_factory=dict)


def load_truth(path: str | Path) -> Truth:
    """Read a ``<name>.truth.json`` file, checking every field the format defines.

    Parameters
    ----------
    path : str or Path
        The truth file (``docs/formats.md`` and ``shared/data/README.md``).

    Returns
    -------
    Truth
        Boundaries 0-based whatever ``frame_index_base`` the file declares.

    Raises
    ------
    MotionFormatError
        If the file cannot be read, is not JSON, or a field is missing or invalid; the
        error names the field.
    """
    name = Path(path).name
    try:
        data = json.loads(Path(path).read_text(encoding="utf-8"))
    except OSError as exc:
        raise MotionFormatError(name, "", f"cannot read truth file ({exc.strerror})") from None
    except json.JSONDecodeError as exc:
        raise MotionFormatError(
            name, f"line {exc.lineno} column {exc.colno}", f"invalid JSON: {exc.msg}"
        ) from None
    except UnicodeDecodeError:
        raise MotionFormatError(name, "", "not a UTF-8 text file") from None
    return truth_from_dict(data, name)


def truth_from_dict(data: Any, name: str = "truth") -> Truth:
    """A :class:`Truth` from a parsed truth document.

    Parameters
    ----------
    data : dict
        ``fps``, ``n_frames`` and ``boundaries`` required; ``frame_index_base`` (0 or 1),
        ``labels`` and ``source`` optional; other keys are kept in ``extra``.
    name : str
        The file name to put in error messages.

    Returns
    -------
    Truth

    Raises
    ------
    MotionFormatError
        Naming the field that is missing or invalid.

    Examples
    --------
    >>> t = truth_from_dict({"fps": 30, "n_frames": 90, "boundaries": [31, 61],
    ...                      "frame_index_base": 1})
    >>> t.boundaries, t.fps
    ([30, 60], 30.0)
    """
    if not isinstance(data, dict):
        raise MotionFormatError(name, "", "a truth file is a JSON object")
    for key in ("fps", "n_frames", "boundaries"):
        if key not in data:
            raise MotionFormatError(name, key, "missing field")
    fps, n_frames, bounds = data["fps"], data["n_frames"], data["boundaries"]
    if isinstance(fps, bool) or not isinstance(fps, (int, float)) or not fps > 0:
        raise MotionFormatError(name, "fps", f"expected a positive number, got {fps!r}")
    if isinstance(n_frames, bool) or not isinstance(n_frames, int) or n_frames < 2:
        raise MotionFormatError(name, "n_frames", f"expected an integer >= 2, got {n_frames!r}")
    if not isinstance(bounds, list) or not all(
        isinstance(b, int) and not isinstance(b, bool) for b in bounds
    ):
        raise MotionFormatError(name, "boundaries", "expected a list of integer frame indices")
    base = data.get("frame_index_base", 0)
    if base not in (0, 1):
        raise MotionFormatError(name, "frame_index_base", f"expected 0 or 1, got {base!r}")
    bounds = [b - base for b in bounds]
    if any(b2 <= b1 for b1, b2 in zip(bounds, bounds[1:], strict=False)):
        raise MotionFormatError(name, "boundaries", "must be strictly increasing")
    if bounds and not (0 < bounds[0] and bounds[-1] < n_frames):
        raise MotionFormatError(name, "boundaries", f"must lie in 1 .. {n_frames - 1}")
    labels = data.get("labels", [])
    if labels and len(labels) != len(bounds) + 1:
        raise MotionFormatError(
            name,
            "labels",
            f"expected {len(bounds) + 1} labels (one per segment), got {len(labels)}",
        )
    extra = {
        k: v
        for k, v in data.items()
        if k not in ("fps", "n_frames", "boundaries", "labels", "source")
    }
    return Truth(
        float(fps), n_frames, bounds, [str(x) for x in labels], str(data.get("source", "")), extra
    )


@dataclass
class Score:
    """The scores of one take (or pooled takes) at one tolerance.

    Attributes
    ----------
    tolerance : float
        The matching window, 30 fps frames.
    n_c, n_d : int
        Manual and detected boundaries (detections near either end dropped).
    c_n : float
        Percent of manual boundaries with a detection within the tolerance.
    e_n : float
        Mean distance from each manual boundary to the nearest detection, 30 fps frames
        (NaN without detections).
    precision, recall, f1 : float
        From the one-to-one matching within the tolerance.
    matched : int
        Matched pairs.
    mean_offset : float
        Mean signed offset, detected minus manual, of the matched pairs (30 fps frames).
    ratio : float
        ``n_d / n_c`` (NaN without manual boundaries).
    """

    tolerance: float
    n_c: int
    n_d: int
    c_n: float  # percent
    e_n: float  # 30 fps frames
    precision: float
    recall: float
    f1: float
    matched: int
    mean_offset: float  # mean signed offset detected - manual of matched pairs, 30 fps frames
    ratio: float  # N_d / N_c

    def to_dict(self) -> dict[str, float]:
        """The scores as data, for a JSON report.

        Returns
        -------
        dict of str to float
            Every attribute by name (``n_c``, ``n_d`` and ``matched`` stay int; NaN stays NaN).
        """
        return asdict(self)


def to_scoring_frames(boundaries: list[int] | np.ndarray, fps: float) -> np.ndarray:
    """Frames at ``fps`` as (unrounded) frames at the 30 fps scoring rate.

    Parameters
    ----------
    boundaries : array_like of int
        Frame indices at ``fps``.
    fps : float
        Their frame rate.

    Returns
    -------
    numpy.ndarray
        float64, ``b * 30 / fps``.

    Examples
    --------
    >>> to_scoring_frames([120, 130], 120.0).tolist()
    [30.0, 32.5]
    """
    return np.asarray(boundaries, dtype=np.float64) * SCORING_FPS / fps


def match_one_to_one(manual: np.ndarray, detected: np.ndarray, tol: float) -> list[tuple[int, int]]:
    """Maximum one-to-one matching of sorted 1-D points within ``tol``, and among the
    maximum ones the one with the smallest total distance.

    The count is what the greedy sweep finds (on a line it is maximum); the pairs are
    not its pairs: the sweep takes the first detection inside a manual boundary's window,
    so a detection 9 frames early was paired before an exact one, and the mean offset
    leaned early (a -10 frame offset where a detection sat on the boundary). The pairs
    are chosen by dynamic programming over the two sorted lists, which may be taken not
    to cross, one independent stretch at a time (a gap wider than ``tol`` between
    neighbouring points splits them).

    Parameters
    ----------
    manual, detected : numpy.ndarray
        Sorted positions (any unit, the same for both).
    tol : float
        Largest distance of a matched pair.

    Returns
    -------
    list of (int, int)
        Index pairs ``(i, j)``: ``manual[i]`` matched with ``detected[j]``, increasing.

    Examples
    --------
    >>> match_one_to_one(np.array([10.0, 20.0]), np.array([11.0, 12.0, 40.0]), 3.0)
    [(0, 0)]
    >>> match_one_to_one(np.array([100.0]), np.array([90.0, 100.0]), 15.0)
    [(0, 1)]
    >>> match_one_to_one(np.array([10.0, 20.0]), np.array([15.0, 25.0]), 5.0)
    [(0, 0), (1, 1)]
    """
    manual = np.asarray(manual, dtype=np.float64)
    detected = np.asarray(detected, dtype=np.float64)
    pairs: list[tuple[int, int]] = []
    if not len(manual) or not len(detected):
        return pairs
    # independent stretches: sorted together, a gap wider than tol ends one
    both = np.concatenate([manual, detected])
    is_manual = np.concatenate([np.ones(len(manual), bool), np.zeros(len(detected), bool)])
    order = np.argsort(both, kind="stable")
    cuts = np.flatnonzero(np.diff(both[order]) > tol) + 1
    for chunk in np.split(order, cuts):
        mi = np.sort(chunk[is_manual[chunk]])
        dj = np.sort(chunk[~is_manual[chunk]]) - len(manual)
        if len(mi) and len(dj):
            pairs += [
                (int(mi[a]), int(dj[b])) for a, b in _best_pairs(manual[mi], detected[dj], tol)
            ]
    return pairs


def _best_pairs(m: np.ndarray, d: np.ndarray, tol: float) -> list[tuple[int, int]]:
    """:func:`match_one_to_one` of one stretch: ``g[i, j]``, the best value matching
    ``m[:i]`` with ``d[:j]`` (a pair is worth ``big`` less its distance, so the count
    comes first), one row of numpy per manual point; then the pairs, backwards."""
    n, k = len(m), len(d)
    big = (min(n, k) + 1) * (tol + 1.0)
    dist = np.abs(m[:, None] - d[None, :])
    gain = np.where(dist <= tol, big - dist, -np.inf)
    g = np.zeros((n + 1, k + 1))
    for i in range(1, n + 1):
        row = g[i - 1].copy()
        np.maximum(row[1:], g[i - 1, :-1] + gain[i - 1], out=row[1:])
        g[i] = np.maximum.accumulate(row)
    pairs = []
    i, j = n, k
    while i > 0 and j > 0:
        if g[i, j] == g[i, j - 1]:
            j -= 1
        elif g[i, j] == g[i - 1, j]:
            i -= 1
        else:
            pairs.append((i - 1, j - 1))
            i -= 1
            j -= 1
    return pairs[::-1]


def score(
    detected: list[int] | np.ndarray,
    manual: list[int] | np.ndarray,
    *,
    fps: float,
    n_frames: int,
    tolerance: float = 10.0,
    truth_fps: float | None = None,
    manual_at_ends: bool = True,
) -> Score:
    """Score detected against manual boundaries (the module docstring gives the rules).

    Parameters
    ----------
    detected : array_like of int
        Detected boundaries, frames at ``fps``.
    manual : array_like of int
        Manual boundaries, frames at ``truth_fps`` (default ``fps``).
    fps : float
        Frame rate of ``detected`` and of ``n_frames``.
    n_frames : int
        Length of the take at ``fps``.
    tolerance : float
        Matching window in 30 fps frames.
    truth_fps : float, optional
        Frame rate of ``manual`` when it differs.
    manual_at_ends : bool, optional
        True (the shared data's convention): only detections within ``tolerance`` of
        either end are dropped. False: manual boundaries there are dropped too, so two
        runs with the same boundaries score P = R = F1 = 1 with no offset (comparing two
        runs of one capture, where either may be the reference).

    Returns
    -------
    Score

    Examples
    --------
    >>> s = score([30, 62, 200], [30, 60], fps=30.0, n_frames=300, tolerance=5.0)
    >>> s.matched, s.c_n, round(s.e_n, 2), round(s.precision, 3)
    (2, 100.0, 1.0, 0.667)
    """
    det = np.sort(to_scoring_frames(detected, fps))
    man = np.sort(to_scoring_frames(manual, truth_fps or fps))
    last = (n_frames - 1) * SCORING_FPS / fps
    det = det[(det >= tolerance) & (det <= last - tolerance)]
    if not manual_at_ends:
        man = man[(man >= tolerance) & (man <= last - tolerance)]
    n_c, n_d = len(man), len(det)
    if n_c and n_d:
        nearest = np.abs(man[:, None] - det[None, :]).min(axis=1)
        c_n = float(np.mean(nearest <= tolerance) * 100)
        e_n = float(nearest.mean())
    else:
        c_n = 0.0 if n_c else 100.0
        e_n = float("nan")
    pairs = match_one_to_one(man, det, tolerance)
    matched = len(pairs)
    offset = float(np.mean([det[j] - man[i] for i, j in pairs])) if pairs else float("nan")
    return _score(tolerance, n_c, n_d, c_n, e_n, matched, offset)


def evenly_spaced(count: int, n_frames: int) -> list[int]:
    """``count`` boundaries spread evenly over a take: the chance floor.

    Parameters
    ----------
    count : int
        How many (a detector's count).
    n_frames : int
        Length of the take.

    Returns
    -------
    list of int
        Sorted, unique frames in ``1 .. n_frames - 1``.

    Examples
    --------
    >>> evenly_spaced(3, 100)
    [25, 50, 75]
    """
    return sorted(
        {int(round(k * n_frames / (count + 1))) for k in range(1, count + 1)} - {0, n_frames}
    )


def pooled(scores: list[Score]) -> Score:
    """Pool several files' scores: counts added, C_n and E_n over all manual boundaries.

    Parameters
    ----------
    scores : list of Score
        Scores at one tolerance (the first one's is used).

    Returns
    -------
    Score
        Precision, recall and F1 from the pooled counts.

    Raises
    ------
    ValueError
        If ``scores`` is empty.
    """
    if not scores:
        raise ValueError("nothing to pool")
    tol = scores[0].tolerance
    n_c = sum(s.n_c for s in scores)
    n_d = sum(s.n_d for s in scores)
    matched = sum(s.matched for s in scores)
    c_n = sum(s.c_n * s.n_c for s in scores) / n_c if n_c else 100.0
    e_vals = [(s.e_n, s.n_c) for s in scores if s.n_c and s.e_n == s.e_n]
    e_n = sum(e * n for e, n in e_vals) / sum(n for _, n in e_vals) if e_vals else float("nan")
    offs = [(s.mean_offset, s.matched) for s in scores if s.matched]
    offset = sum(o * m for o, m in offs) / matched if matched else float("nan")
    return _score(tol, n_c, n_d, c_n, e_n, matched, offset)


def _score(
    tol: float, n_c: int, n_d: int, c_n: float, e_n: float, matched: int, offset: float
) -> Score:
    """Precision, recall and F1 from the counts (no detection and no truth: perfect)."""
    precision = matched / n_d if n_d else (1.0 if not n_c else 0.0)
    recall = matched / n_c if n_c else 1.0
    f1 = 2 * precision * recall / (precision + recall) if precision + recall else 0.0
    ratio = n_d / n_c if n_c else float("nan")
    return Score(tol, n_c, n_d, c_n, e_n, precision, recall, f1, matched, offset, ratio)
