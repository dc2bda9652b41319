"""The one in-memory motion type every reader produces.

Conventions (asserted in ``Motion.__post_init__``):

- ``positions``: ``(n_frames, n_points, 3)`` float32, metres, **Y up** (readers rotate
  Z-up data and say so in the ingest report), right-handed.
- ``orientations``: ``(n_frames, n_points, 4)`` float32 unit quaternions in scalar-last
  order ``(x, y, z, w)`` (scipy's), the point's global orientation in the same Y-up
  world, or NaN where a point has none (``has_orientation[p]`` is False) or a sample is
  missing. The rest frame of an orientation is whatever the format defines; features
  never depend on it (they use orientations relative to the waist and to a reference
  frame of the take).
- Missing position samples are NaN.
- ``parents[p]`` is the index of the point drawn connected to ``p`` (-1 for none).
- ``is_end_site[p]``: BVH End Sites, kept for drawing but never used as features.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np


@dataclass
class IngestReport:
    """What a reader found and assumed; shown to users, so it is data, not log lines."""

    format: str
    file: str
    fps: float
    n_frames: int
    n_points: int
    source_units: str
    scale_to_metres: float
    up_axis: str  # the file's up axis as detected or assumed: "Y" or "Z"
    up_axis_source: str  # "format", "parameter", "assumed", "override"
    rotation_orders: dict[str, str] = field(default_factory=dict)
    mixed_rotation_orders: bool = False
    channel_layout: dict[str, list[str]] = field(default_factory=dict)
    point_sources: dict[str, list[str]] = field(default_factory=dict)
    part_map: dict[str, Any] = field(default_factory=dict)
    missing_share: dict[str, float] = field(default_factory=dict)
    assumptions: list[str] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    extra: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """The report as data, for JSON.

        Returns
        -------
        dict of str to Any
            Every field by name (``dataclasses.asdict``: the dicts and lists are copies).
        """
        return asdict(self)


@dataclass
class Motion:
    """A capture: points over frames, in the conventions of the module docstring.

    Parameters
    ----------
    positions : array_like, shape (n_frames, n_points, 3)
        Metres, Y up; NaN where a sample is missing. Stored as float32.
    fps : float
        Frames per second, > 0.
    names : sequence of str
        One name per point (joint or marker).
    parents : sequence of int
        The point each one is drawn connected to, -1 for none.
    orientations : array_like, shape (n_frames, n_points, 4), optional
        Global orientations as unit quaternions ``(x, y, z, w)``, NaN where none.
    is_end_site : array_like of bool, shape (n_points,), optional
        BVH End Sites (drawn, never used as features); default none.
    metadata : dict
        Free-form, from the reader.
    report : IngestReport, optional
        What the reader found and assumed.

    Raises
    ------
    ValueError
        For arrays of the wrong shape, or a frame rate that is not a positive number.

    Examples
    --------
    >>> m = Motion(np.zeros((240, 2, 3)), 120.0, ("root", "head"), (-1, 0))
    >>> m.n_frames, m.n_points, m.duration, m.positions.dtype
    (240, 2, 2.0, dtype('float32'))
    """

    positions: np.ndarray
    fps: float
    names: tuple[str, ...]
    parents: tuple[int, ...]
    orientations: np.ndarray | None = None
    is_end_site: np.ndarray | None = None
    metadata: dict[str, Any] = field(default_factory=dict)
    report: IngestReport | None = None

    def __post_init__(self) -> None:
        pos = np.asarray(self.positions, dtype=np.float32)
        if pos.ndim != 3 or pos.shape[2] != 3:
            raise ValueError(f"positions must be (n_frames, n_points, 3), got {pos.shape}")
        self.positions = pos
        n_points = pos.shape[1]
        if len(self.names) != n_points or len(self.parents) != n_points:
            raise ValueError("names and parents need one entry per point")
        if self.orientations is not None:
            ori = np.asarray(self.orientations, dtype=np.float32)
            if ori.shape != (pos.shape[0], n_points, 4):
                raise ValueError(f"orientations must be {(pos.shape[0], n_points, 4)}")
            self.orientations = ori
        if self.is_end_site is None:
            self.is_end_site = np.zeros(n_points, dtype=bool)
        if not (self.fps > 0 and np.isfinite(self.fps)):
            raise ValueError(f"fps must be a positive number, got {self.fps}")
        self.names = tuple(self.names)
        self.parents = tuple(int(p) for p in self.parents)

    @property
    def n_frames(self) -> int:
        """Number of frames.

        Returns
        -------
        int
            ``positions.shape[0]``, frames at ``fps``.
        """
        return int(self.positions.shape[0])

    @property
    def n_points(self) -> int:
        """Number of points (joints, End Sites or markers).

        Returns
        -------
        int
            ``positions.shape[1]``.
        """
        return int(self.positions.shape[1])

    @property
    def duration(self) -> float:
        """Seconds from the first to one frame past the last.

        Returns
        -------
        float
            ``n_frames / fps``, seconds.
        """
        return self.n_frames / self.fps

    @property
    def has_orientation(self) -> np.ndarray:
        """``(n_points,)`` bool: the point carries orientations at least somewhere.

        Returns
        -------
        numpy.ndarray, shape (n_points,)
            True where some frame has a finite ``w``; all False without ``orientations``.
        """
        if self.orientations is None:
            return np.zeros(self.n_points, dtype=bool)
        return np.any(np.isfinite(self.orientations[..., 3]), axis=0)

    def frames(self, start: int | None = None, stop: int | None = None, step: int = 1) -> Motion:
        """The frames ``start:stop:step`` as a Motion (views, no copy); every ``step``-th
        frame is the capture resampled to ``fps / step``.

        Parameters
        ----------
        start, stop : int, optional
            As in a slice.
        step : int
            Keep every ``step``-th frame (no filtering).

        Returns
        -------
        Motion
            Sharing the arrays, names, report and metadata; ``fps / step``.

        Examples
        --------
        >>> m = Motion(np.zeros((10, 1, 3)), 120.0, ("root",), (-1,))
        >>> sub = m.frames(2, None, 4)
        >>> (sub.n_frames, sub.fps)
        (2, 30.0)
        """
        sl = slice(start, stop, step)
        return Motion(
            positions=self.positions[sl],
            orientations=None if self.orientations is None else self.orientations[sl],
            fps=self.fps / step,
            names=self.names,
            parents=self.parents,
            is_end_site=self.is_end_site,
            metadata=self.metadata,
            report=self.report,
        )

    def index(self, name: str) -> int:
        """The index of the point called ``name``.

        Parameters
        ----------
        name : str
            A point name, exactly as in ``names``.

        Returns
        -------
        int
            Its index along the point axis of ``positions`` and ``orientations``.

        Raises
        ------
        KeyError
            If the motion has no such point.
        """
        try:
            return self.names.index(name)
        except ValueError:
            raise KeyError(name) from None

    def point(self, name: str) -> np.ndarray:
        """``(n_frames, 3)`` positions of one point, metres (a view).

        Parameters
        ----------
        name : str
            A point name.

        Returns
        -------
        numpy.ndarray, shape (n_frames, 3)

        Raises
        ------
        KeyError
            If the motion has no such point.
        """
        return self.positions[:, self.index(name), :]
