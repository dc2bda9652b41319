"""Segmentation methods and the one entry point, :func:`segment`.

>>> from buyofu.synthetic import demo_motion
>>> motion, truth = demo_motion(seconds=12, seed=1)
>>> result = segment(motion, parts=["RAM"])
>>> result.parts["RAM"].available
True
"""

from __future__ import annotations

from typing import Any

from buyofu.body import PartMap, auto_part_map, resolve_parts
from buyofu.errors import ParameterError
from buyofu.features import PartUnavailable, prepare_part
from buyofu.motion import Motion
from buyofu.segment.base import Method
from buyofu.segment.result import PartResult, SegmentationResult, check_boundaries, primitives_from
from buyofu.segment.yukawa2004 import Yukawa2004

METHODS: dict[str, Method] = {}


def register(method: Method) -> None:
    METHODS[method.name] = method


register(Yukawa2004())

DEFAULT_METHOD = "yukawa2004"


def get_method(name: str) -> Method:
    try:
        return METHODS[name]
    except KeyError:
        raise ParameterError(
            f"unknown method {name!r}; expected one of {', '.join(sorted(METHODS))}"
        ) from None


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

    A part the capture lacks is returned as unavailable with the reason, unless
    ``strict_parts`` (the parts were asked for explicitly), when it raises
    :class:`~buyofu.errors.ParameterError`.
    """
    m = get_method(method)
    p = m.params_type.from_dict(params)
    wanted = resolve_parts(parts)
    pm = part_map or auto_part_map(motion)
    out: dict[str, PartResult] = {}
    fps = motion.fps
    for part in wanted:
        try:
            feeds = prepare_part(motion, pm, part)
        except PartUnavailable as exc:
            if strict_parts:
                raise ParameterError(
                    f"part {part} is not available in this capture: {exc}"
                ) from None
            out[part] = PartResult(part, False, reason=str(exc))
            continue
        if motion.n_frames < 2:
            out[part] = PartResult(part, False, reason="fewer than 2 frames")
            continue
        res = m.run_part(part, feeds, fps, p)
        check_boundaries(res.boundaries, motion.n_frames)
        values = []
        for b, src in zip(res.boundaries, res.sources, strict=True):
            feed_vals = {}
            for c in res.curves:
                feed_vals[c.point] = {
                    "speed": float(c.speed[b]),
                    "speed_step": float(c.speed_step[b]),
                    "rotation": None if c.rotation is None else float(c.rotation[b]),
                }
            values.append({"time_s": b / fps, "sources": src, "feeds": feed_vals})
        notes = sorted({n for f in feeds for n in f.notes})
        out[part] = PartResult(
            part,
            True,
            boundaries=res.boundaries,
            cases=res.cases,
            values=values,
            primitives=primitives_from(res.boundaries, motion.n_frames),
            thresholds=res.thresholds,
            notes=notes,
            curves=res.curves,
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


__all__ = ["DEFAULT_METHOD", "METHODS", "get_method", "register", "segment"]
