"""Results of a segmentation run: the one shape the CLI, the service and the viewer use.

A boundary ``b`` is a 0-based frame index at the capture's own frame rate meaning
"a new primitive starts at frame b"; boundaries are sorted, unique, in
``1 .. n_frames - 1``. ``cases[i]`` lists the paper's cases behind boundary ``i``:
1 deceleration → constant speed, 2 constant → acceleration, 3 deceleration →
acceleration, 4 a macroscopic extremum of the rotation feature; 5 and up are reserved
for other methods (see ``buyofu methods``); :data:`CASE_NAMES` gives each a short name
for text output. Primitives are ``[start, end)`` ranges that tile ``[0, n_frames)``.
``filled_boundaries`` (a subset of ``boundaries``, same frames) are those that fall in a
short gap of missing samples that was bridged; ``pieces`` are the ``[start, end)``
stretches where the part was defined and segmented.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

CASE_NAMES: dict[int, str] = {
    1: "decel-to-constant",
    2: "constant-to-accel",
    3: "decel-to-accel",
    4: "rotation-extremum",
    5: "speed-minimum",
    6: "rest-onset",
    7: "rest-offset",
}


def case_name(case: int) -> str:
    """The short name of a boundary case, for text output.

    Parameters
    ----------
    case : int
        A case number as in a result's ``cases`` lists.

    Returns
    -------
    str
        Its name from :data:`CASE_NAMES`, or ``"case N"`` for a number without one.

    Examples
    --------
    >>> case_name(3), case_name(42)
    ('decel-to-accel', 'case 42')
    """
    return CASE_NAMES.get(case, f"case {case}")


def primitives_from(boundaries: list[int], n_frames: int) -> list[list[int]]:
    """The ``[start, end)`` primitives that boundaries cut a take into.

    Parameters
    ----------
    boundaries : list of int
        Sorted frames in ``1 .. n_frames - 1``.
    n_frames : int
        Length of the take.

    Returns
    -------
    list of [int, int]
        Ranges tiling ``[0, n_frames)``.

    Examples
    --------
    >>> primitives_from([3, 7], 10)
    [[0, 3], [3, 7], [7, 10]]
    """
    edges = [0, *boundaries, n_frames]
    return [[edges[i], edges[i + 1]] for i in range(len(edges) - 1)]


def check_boundaries(boundaries: list[int], n_frames: int) -> None:
    """Assert the output convention: strictly increasing, in ``1 .. n_frames - 1``.

    Parameters
    ----------
    boundaries : list of int
        A part's boundaries, frames at the capture's rate.
    n_frames : int
        Length of the take.

    Raises
    ------
    AssertionError
        If a method broke the convention (a bug, not bad input).
    """
    for a, b in zip(boundaries, boundaries[1:], strict=False):
        if not a < b:
            raise AssertionError(f"boundaries not strictly increasing: {a}, {b}")
    if boundaries and not (1 <= boundaries[0] and boundaries[-1] <= n_frames - 1):
        raise AssertionError("boundary outside 1 .. n_frames - 1")


@dataclass
class FeedCurves:
    """Curves of one representative point, for plotting. Arrays are ``(n_frames,)``."""

    role: str
    point: str
    speed: np.ndarray
    speed_step: np.ndarray
    rotation: np.ndarray | None
    extra: dict[str, np.ndarray] = field(default_factory=dict)

    def to_dict(self, decimals: int = 5) -> dict[str, Any]:
        """The curves as JSON-ready lists.

        Parameters
        ----------
        decimals : int
            Digits each value is rounded to.

        Returns
        -------
        dict
            ``role``, ``point``, ``speed``, ``speed_step``, ``rotation`` (None without a
            rotation feature) and one key per ``extra`` curve; each curve a list of
            floats with None where it is NaN.
        """

        def arr(a: np.ndarray | None) -> list[float | None] | None:
            if a is None:
                return None
            # null where the curve is undefined (a long gap): JSON has no NaN
            return [round(float(v), decimals) if v == v else None for v in a]

        out: dict[str, Any] = {
            "role": self.role,
            "point": self.point,
            "speed": arr(self.speed),
            "speed_step": arr(self.speed_step),
            "rotation": arr(self.rotation),
        }
        for k, v in self.extra.items():
            out[k] = arr(v)
        return out


@dataclass
class PartResult:
    part: str
    available: bool
    reason: str = ""
    boundaries: list[int] = field(default_factory=list)
    cases: list[list[int]] = field(default_factory=list)
    values: list[dict[str, Any]] = field(default_factory=list)
    primitives: list[list[int]] = field(default_factory=list)
    thresholds: dict[str, float] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)
    curves: list[FeedCurves] = field(default_factory=list)
    curves_fps: float = 0.0  # the analysis rate the curves are sampled at
    # boundaries (a subset of ``boundaries``) whose analysis sample lies in a bridged gap
    filled_boundaries: list[int] = field(default_factory=list)
    # [start, end) frames where the part is defined and was segmented (one piece per
    # stretch between gaps longer than max_gap_s); the whole take when there is none
    pieces: list[list[int]] = field(default_factory=list)

    def to_dict(self, curves: bool = False) -> dict[str, Any]:
        """The part's entry in :meth:`SegmentationResult.to_dict`.

        Parameters
        ----------
        curves : bool
            Also include ``curves_fps`` and ``curves`` (:meth:`FeedCurves.to_dict`).

        Returns
        -------
        dict
            ``{"available": False, "reason": ...}`` for an unavailable part; otherwise
            ``available``, ``boundaries``, ``filled_boundaries``, ``pieces``, ``cases``,
            ``values``, ``primitives``, ``thresholds``, ``points`` and ``notes``.
        """
        if not self.available:
            return {"available": False, "reason": self.reason}
        out: dict[str, Any] = {
            "available": True,
            "boundaries": list(self.boundaries),
            "filled_boundaries": list(self.filled_boundaries),
            "pieces": [list(p) for p in self.pieces],
            "cases": [list(c) for c in self.cases],
            "values": self.values,
            "primitives": self.primitives,
            "thresholds": self.thresholds,
            "points": [c.point for c in self.curves],
            "notes": self.notes,
        }
        if curves:
            out["curves_fps"] = self.curves_fps
            out["curves"] = [c.to_dict() for c in self.curves]
        return out


@dataclass
class SegmentationResult:
    method: str
    version: str
    fps: float
    n_frames: int
    params: dict[str, Any]
    parts: dict[str, PartResult]
    part_map: dict[str, Any]
    ingest: dict[str, Any] = field(default_factory=dict)

    def to_dict(self, curves: bool = False) -> dict[str, Any]:
        """The JSON document ``buyofu segment --json`` prints and the service stores.

        Parameters
        ----------
        curves : bool
            Include each part's feature curves (sampled at ``curves_fps``).

        Returns
        -------
        dict
            ``method``, ``version``, ``fps``, ``n_frames``, ``duration_s``, ``parts``
            (per part: ``available``, and ``boundaries``, ``filled_boundaries``,
            ``pieces``, ``cases``, ``values``, ``primitives``, ``thresholds``, ``points``,
            ``notes`` (with ``curves``: ``curves_fps``, ``curves``), or the ``reason``),
            ``params``, ``part_map``, ``ingest``.
        """
        return {
            "method": self.method,
            "version": self.version,
            "fps": self.fps,
            "n_frames": self.n_frames,
            "duration_s": self.n_frames / self.fps,
            "parts": {k: v.to_dict(curves=curves) for k, v in self.parts.items()},
            "params": self.params,
            "part_map": self.part_map,
            "ingest": self.ingest,
        }

    def union_boundaries(self) -> list[int]:
        """Every available part's boundaries together (the CMU whole-body scoring).

        Returns
        -------
        list of int
            Sorted, unique frames at ``fps``.
        """
        out: set[int] = set()
        for r in self.parts.values():
            if r.available:
                out.update(r.boundaries)
        return sorted(out)
