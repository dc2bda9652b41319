"""Segmentation methods and the one entry point, :func:`segment`.

The registry :data:`METHODS` maps a method's name to the method. The built-in methods
are imported the first time one is used, not when this package is imported: their
modules pull in numpy, PyWavelets and SciPy, which ``buyofu methods`` and
``buyofu --help`` do not need (:func:`method_summaries` lists them without importing).

>>> from buyofu.synthetic import demo_motion
>>> motion, truth = demo_motion(seconds=12, seed=1)
>>> result = segment(motion, parts=["RAM"])
>>> result.parts["RAM"].available
True
"""

from __future__ import annotations

import importlib
from collections.abc import Iterator, Mapping
from typing import TYPE_CHECKING, Any, NamedTuple

from buyofu.errors import ParameterError

if TYPE_CHECKING:
    import numpy as np

    from buyofu.body import PartMap
    from buyofu.features import Feed
    from buyofu.motion import Motion
    from buyofu.segment.base import Method, PartOutput
    from buyofu.segment.result import SegmentationResult


class BuiltinMethod(NamedTuple):
    """Where a built-in method lives, and its one-line summary (shown by ``buyofu methods``).

    The summary is the method class's own ``summary``; a test keeps the two equal.
    """

    name: str
    module: str
    attr: str
    summary: str


BUILTIN_METHODS = (
    BuiltinMethod(
        "yukawa2004",
        "buyofu.segment.yukawa2004",
        "Yukawa2004",
        "the 2004 paper, faithful: Haar step speed (cases 1-3) + macroscopic Qw extrema"
        " (case 4), merged within thr_d",
    ),
    BuiltinMethod(
        "speedvalley2026",
        "buyofu.segment.speedvalley2026",
        "SpeedValley2026",
        "smoothed speed, movements = speed humps standing out of the take's jitter; each"
        " valley gives its minimum (case 5) or, at rest, the rest onset and offset (cases 6, 7)",
    ),
)


class MethodRegistry(Mapping[str, "Method"]):
    """``name → method``, in registration order; built-in methods load on first use."""

    def __init__(self, builtins: tuple[BuiltinMethod, ...] = ()) -> None:
        self._lazy: dict[str, BuiltinMethod] = {b.name: b for b in builtins}
        self._loaded: dict[str, Method] = {}
        self._order: list[str] = [b.name for b in builtins]

    def __getitem__(self, name: str) -> Method:
        if name not in self._loaded:
            entry = self._lazy[name]  # KeyError for an unknown name, as a dict
            cls = getattr(importlib.import_module(entry.module), entry.attr)
            self._loaded[name] = cls()
        return self._loaded[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._order)

    def __len__(self) -> int:
        return len(self._order)

    def __contains__(self, name: object) -> bool:
        return name in self._lazy or name in self._loaded

    def add(self, method: Method) -> None:
        """Register ``method`` under its ``name``, replacing a method of that name.

        A new name goes last in the order; a replaced one keeps its place.

        Parameters
        ----------
        method : Method
            The method object (see :class:`buyofu.segment.base.Method`).
        """
        if method.name not in self:
            self._order.append(method.name)
        self._lazy.pop(method.name, None)
        self._loaded[method.name] = method

    def summaries(self) -> list[tuple[str, str]]:
        """``(name, summary)`` of every method, importing none that is not loaded yet.

        Returns
        -------
        list of (str, str)
            One pair per method, in registration order; a built-in not loaded yet gives
            its :class:`BuiltinMethod` summary.
        """
        out = []
        for name in self._order:
            m = self._loaded.get(name)
            out.append((name, m.summary if m is not None else self._lazy[name].summary))
        return out


METHODS = MethodRegistry(BUILTIN_METHODS)

DEFAULT_METHOD = "yukawa2004"


def register(method: Method) -> None:
    """Add ``method`` to :data:`METHODS` (or replace the one of the same name).

    Parameters
    ----------
    method : Method
        An object with ``name``, ``version``, ``summary``, ``params_type`` and
        ``run_part`` (see :class:`buyofu.segment.base.Method`).
    """
    METHODS.add(method)


def method_summaries() -> list[tuple[str, str]]:
    """``(name, summary)`` of every registered method, in registration order.

    Imports no method module, so listing the methods stays fast.

    Returns
    -------
    list of (str, str)
        The default method first, then the others.

    Examples
    --------
    >>> [name for name, _ in method_summaries()][:2]
    ['yukawa2004', 'speedvalley2026']
    """
    return METHODS.summaries()


def get_method(name: str) -> Method:
    """The registered method called ``name``.

    Parameters
    ----------
    name : str
        A method name, as ``buyofu methods`` lists them.

    Returns
    -------
    Method
        The method (its module is imported now if it was not yet).

    Raises
    ------
    ParameterError
        If no method of that name is registered; the message lists the names.

    Examples
    --------
    >>> get_method("yukawa2004").name
    'yukawa2004'
    """
    try:
        return METHODS[name]
    except KeyError:
        raise ParameterError(
            f"unknown method {name!r}; expected one of {', '.join(sorted(METHODS))}"
        ) from None


def points_needed(part_map: PartMap, parts: list[str] | tuple[str, ...] | None = None) -> set[str]:
    """The points :func:`segment` reads for ``parts`` (default all five) with
    ``part_map``: each part's representative points and the waist. A reader given them
    (``read_motion(points=...)``) may skip the rest; the results are the same.

    Parameters
    ----------
    part_map : PartMap
        The map :func:`segment` will be given.
    parts : sequence of str, optional
        Part codes, as for :func:`segment`.

    Returns
    -------
    set of str
        Point names.

    Examples
    --------
    >>> from buyofu.body import PartMap
    >>> sorted(points_needed(PartMap({"root": "hips", "right_hand": "rh"}, {}), ["RAM"]))
    ['hips', 'rh']
    """
    from buyofu.body import PART_ROLES, WAIST_ROLE, resolve_parts

    roles = [WAIST_ROLE] + [r for part in resolve_parts(parts) for r in PART_ROLES[part]]
    return {part_map.roles[r] for r in roles if r in part_map.roles}


def segment(
    motion: Motion,
    *,
    method: str = DEFAULT_METHOD,
    params: dict[str, Any] | None = None,
    parts: list[str] | tuple[str, ...] | None = None,
    part_map: PartMap | None = None,
    strict_parts: bool = False,
) -> SegmentationResult:
    """Segment each requested part of ``motion``.

    Each part's feeds are computed at the method's analysis rate, the method finds the
    boundaries there, and they are mapped back to the file's frames.

    Parameters
    ----------
    motion : Motion
        The capture, as a reader returns it.
    method : str
        A registered method name (``buyofu methods``); default ``yukawa2004``.
    params : dict, optional
        The method's parameters by name (times in seconds); missing ones take the
        method's defaults.
    parts : sequence of str, optional
        Part codes (``HD``, ``BD``, ``RAM``, ``LAM``, ``LG``); default all five.
    part_map : PartMap, optional
        Which points make each part; default :func:`buyofu.body.auto_part_map`.
    strict_parts : bool
        Raise for a requested part the capture lacks, instead of returning it as
        unavailable with the reason.

    Returns
    -------
    SegmentationResult
        Per part: boundaries (0-based frames at ``motion.fps``, sorted, unique, in
        ``1 .. n_frames - 1``), their cases, primitives, thresholds and curves.

    Raises
    ------
    ParameterError
        For an unknown method, an unknown or invalid parameter, an unknown part code,
        or (with ``strict_parts``) a part the capture lacks.
    """
    import numpy as np

    from buyofu.body import auto_part_map, resolve_parts
    from buyofu.features import PartUnavailable, defined_runs, prepare_part
    from buyofu.segment.result import (
        PartResult,
        SegmentationResult,
        check_boundaries,
        primitives_from,
    )

    m = get_method(method)
    p = m.params_type.from_dict(params)
    wanted = resolve_parts(parts)
    pm = part_map or auto_part_map(motion)
    out: dict[str, PartResult] = {}
    fps = motion.fps
    # Methods run at their analysis rate (the paper's 30 fps by default) and give
    # boundaries in analysis frames, mapped back to the file's frames. Each input point
    # is bridged at the file's rate, low-passed below the analysis Nyquist frequency
    # when that is lower, and resampled; the features are computed at the analysis
    # rate (features.prepare_part, resample_rows).
    afps = float(getattr(p, "analysis_fps", 0.0)) or fps
    filled: dict[tuple[str, int], Any] = {}  # the waist is filled once for all parts
    frame_for = getattr(m, "body_frame_for", None)  # a method may choose the frame per part
    for part in wanted:
        frame, frame_note = (
            frame_for(motion, pm, part, p)
            if frame_for is not None
            else (getattr(p, "body_frame", "waist_origin"), None)
        )
        try:
            feeds = prepare_part(
                motion,
                pm,
                part,
                frame,
                max_gap_s=p.max_gap_s,
                cache=filled,
                analysis_fps=afps,
            )
        except PartUnavailable as exc:
            reason = _with_map_reason(str(exc), motion, part, pm)
            if strict_parts:
                raise ParameterError(
                    f"part {part} is not available in this capture: {reason}"
                ) from None
            out[part] = PartResult(part, False, reason=reason)
            continue
        if motion.n_frames < 2:
            out[part] = PartResult(part, False, reason="fewer than 2 frames")
            continue
        native_ok = np.logical_and.reduce(
            [f.defined_mask() if f.source_defined is None else f.source_defined for f in feeds]
        )
        runs = defined_runs(native_ok)
        # a take defined throughout is run whole, however short (_run_pieces)
        pieces = (
            [[0, motion.n_frames]]
            if runs == [(0, motion.n_frames)]
            else [[a, b] for a, b in runs if b - a >= max(2, MIN_PIECE_S * fps)]
        )
        res, piece_notes = _run_pieces(m, part, feeds, afps, p)
        boundaries, cases, sources, at = _to_native(res, fps, afps, motion.n_frames)
        check_boundaries(boundaries, motion.n_frames)
        bridged = np.logical_or.reduce([f.bridged_mask() for f in feeds])
        filled_b = [b for b, k in zip(boundaries, at, strict=True) if bridged[k]]
        values = _boundary_values(res, boundaries, sources, at, fps)
        short = (
            {
                f"the take is {motion.n_frames / fps:.2f} s long, under {MIN_PIECE_S} s:"
                " too short for the method to find more than a few boundaries, if any"
            }
            if motion.n_frames < MIN_PIECE_S * fps
            else set()
        )
        notes = sorted(
            {n for f in feeds for n in f.notes}
            | set(piece_notes)
            | ({frame_note} if frame_note else set())
            | short
        )
        out[part] = PartResult(
            part,
            True,
            boundaries=boundaries,
            cases=cases,
            values=values,
            primitives=primitives_from(boundaries, motion.n_frames),
            curves_fps=afps,
            thresholds=res.thresholds,
            notes=notes,
            curves=res.curves,
            filled_boundaries=filled_b,
            pieces=pieces,
        )
    return SegmentationResult(
        method=m.name,
        version=m.version,
        fps=fps,
        n_frames=motion.n_frames,
        params=p.to_dict(),
        parts=out,
        part_map=pm.to_dict(),
        ingest=motion.report.to_dict() if motion.report else {},
    )


def _boundary_values(
    res: PartOutput,
    boundaries: list[int],
    sources: list[dict[str, list[int]]],
    at: list[int],
    fps: float,
) -> list[dict[str, Any]]:
    """Each boundary's time and the curves' values there (analysis frames ``at``).

    The curves are indexed once per feed, not once per boundary: a long take has
    thousands of boundaries.
    """
    import numpy as np

    idx = np.asarray(at, dtype=np.intp)
    per_feed = [
        (
            c.point,
            c.speed[idx].tolist(),
            c.speed_step[idx].tolist(),
            None if c.rotation is None else c.rotation[idx].tolist(),
        )
        for c in res.curves
    ]
    values: list[dict[str, Any]] = []
    for i, (b, src) in enumerate(zip(boundaries, sources, strict=True)):
        feeds = {
            point: {
                "speed": speed[i],
                "speed_step": step[i],
                "rotation": None if rotation is None else rotation[i],
            }
            for point, speed, step, rotation in per_feed
        }
        values.append({"time_s": b / fps, "sources": src, "feeds": feeds})
    return values


MIN_PIECE_S = 0.5  # a stretch between long gaps shorter than this is not segmented


def _run_pieces(
    m: Method, part: str, feeds: list[Feed], afps: float, params: Any
) -> tuple[PartOutput, list[str]]:
    """The method on each stretch where every feed of the part is defined (between gaps
    longer than ``max_gap_s``), as if each were a take of its own; the outputs joined
    in analysis frames (curves NaN between the pieces). Thresholds are the longest
    piece's. Returns the output and notes."""
    import numpy as np

    from buyofu.features import Feed, defined_runs, speed_of
    from buyofu.segment.base import PartOutput
    from buyofu.segment.result import FeedCurves

    n = feeds[0].positions.shape[0]
    ok = np.logical_and.reduce([f.defined_mask() for f in feeds])
    runs = defined_runs(ok)
    if runs == [(0, n)]:
        return m.run_part(part, feeds, afps, params), []
    notes = []
    kept = [(a, b) for a, b in runs if b - a >= max(2, MIN_PIECE_S * afps)]
    if len(kept) < len(runs):
        notes.append(
            f"{len(runs) - len(kept)} stretch(es) between long gaps shorter than"
            f" {MIN_PIECE_S} s not segmented"
        )
    if kept:
        notes.append(
            f"segmented in {len(kept)} piece(s) between gaps longer than max_gap_s;"
            " thresholds shown are the longest piece's"
        )
    outputs = []
    for a, b in kept:
        sub = [
            Feed(
                f.role,
                f.point,
                f.positions[a:b],
                speed_of(f.positions[a:b], afps),
                None if f.rotation is None else f.rotation[a:b],
                f.missing_share,
                f.notes,
                bridged=f.bridged_mask()[a:b],
            )
            for f in feeds
        ]
        outputs.append((a, b, m.run_part(part, sub, afps, params)))

    def joined(values: list[tuple[int, int, np.ndarray | None]]) -> np.ndarray | None:
        if any(v is None for _, _, v in values):
            return None
        full = np.full(n, np.nan)
        for a, b, v in values:
            full[a:b] = v
        return full

    curves: list[FeedCurves] = []
    for i, f in enumerate(feeds):
        pc = [(a, b, r.curves[i]) for a, b, r in outputs]
        nan = np.full(n, np.nan)
        speed = joined([(a, b, c.speed) for a, b, c in pc]) if pc else f.speed
        step = joined([(a, b, c.speed_step) for a, b, c in pc]) if pc else nan
        rotation = joined([(a, b, c.rotation) for a, b, c in pc]) if pc else f.rotation
        extra: dict[str, np.ndarray] = {}
        for key in pc[0][2].extra if pc else ():
            joined_extra = joined([(a, b, c.extra.get(key)) for a, b, c in pc])
            if joined_extra is not None:
                extra[key] = joined_extra
        curves.append(
            FeedCurves(
                f.role,
                f.point,
                f.speed if speed is None else speed,
                nan if step is None else step,
                rotation,
                extra,
            )
        )
    boundaries: list[int] = []
    cases: list[list[int]] = []
    sources: list[dict[str, list[int]]] = []
    for a, _, r in outputs:
        boundaries += [a + b for b in r.boundaries]
        cases += r.cases
        sources += r.sources
    longest = max(outputs, key=lambda o: o[1] - o[0])[2].thresholds if outputs else {}
    return PartOutput(boundaries, cases, sources, longest, curves), notes


def _with_map_reason(reason: str, motion: Motion, part: str, pm: PartMap) -> str:
    """Add the marker map's word on why it gives ``part`` no point (C3D captures).

    Only when the part map is the automatic one: an explicit part map is the user's own.
    """
    why = (motion.metadata.get("unavailable_parts") or {}).get(part)
    if not why or pm.source != "auto":
        return reason
    return f"{reason}: {why}"


def _to_native(
    res: PartOutput, fps: float, afps: float, n_frames: int
) -> tuple[list[int], list[list[int]], list[dict[str, list[int]]], list[int]]:
    """Analysis-rate boundaries → the file's frames, keeping the convention."""
    out_b: list[int] = []
    out_c: list[list[int]] = []
    out_s: list[dict[str, list[int]]] = []
    out_at: list[int] = []
    for b, c, s in zip(res.boundaries, res.cases, res.sources, strict=True):
        f = min(max(int(round(b * fps / afps)), 1), n_frames - 1)
        if out_b and f <= out_b[-1]:
            out_c[-1] = sorted(set(out_c[-1]) | set(c))
            for k, v in s.items():
                out_s[-1][k] = sorted(set(out_s[-1].get(k, [])) | set(v))
            continue
        out_b.append(f)
        out_c.append(list(c))
        out_s.append(dict(s))
        out_at.append(b)
    return out_b, out_c, out_s, out_at


__all__ = [
    "DEFAULT_METHOD",
    "METHODS",
    "get_method",
    "method_summaries",
    "points_needed",
    "register",
    "segment",
]
