"""Each primitive's normalised shape (``buyofu.symbols.describe``), stored once.

When: a worker task (``workers.tasks.describe_run``), sent by name from
``archive.execution`` when a run succeeds, describes the run's primitives and adds them to
their parts' similar-primitives indexes. Runs that never pass through a worker (manual
runs, truth files) and shapes of an older ``VERSION`` are described lazily, by the
suggestion worker before it clusters (``ensure_shapes``), and by the similar endpoint for
the one primitive asked about.
"""

from __future__ import annotations

import logging
from collections import defaultdict
from collections.abc import Callable, Iterable
from typing import Any

import numpy as np
from django.db import transaction

from archive.models import Primitive, SegmentationRun
from archive.storage import motion_of
from buyofu.body import PartMap, auto_part_map
from symbols.models import Shape

log = logging.getLogger(__name__)


def core() -> Any:
    """The core's symbol package (imported when first needed: the web process loads it
    only for the endpoints that use it)."""
    import buyofu.symbols as s

    return s


def part_map_of(run: SegmentationRun, motion: Any) -> PartMap:
    pm = run.part_map or run.capture.part_map or {}
    if pm.get("source") == "explicit":
        return PartMap.from_dict(pm, motion)
    return auto_part_map(motion)


def describe_run(run: SegmentationRun, primitives: Iterable[Primitive] | None = None) -> int:
    """Compute and store the shapes of ``primitives`` (default: every primitive of the
    run without a current one); returns how many were stored."""
    s = core()
    todo = list(
        primitives
        if primitives is not None
        else run.primitives.exclude(shape__version=s.VERSION).order_by("part", "index")
    )
    if not todo:
        return 0
    motion = motion_of(run.capture)
    pm = part_map_of(run, motion)
    by_part: dict[str, list[Primitive]] = defaultdict(list)
    for p in todo:
        by_part[p.part].append(p)
    rows = []
    for part, prims in by_part.items():
        spans = [(p.start_frame, p.end_frame) for p in prims]
        # the take's tempo from all of the run's primitives of the part, not only these
        every = list(
            run.primitives.filter(part=part)
            .order_by("index")
            .values_list("start_frame", "end_frame")
        )
        shapes = s.describe(motion, part, spans, part_map=pm, tempo_spans=every or None)
        for p, shape in zip(prims, shapes, strict=True):
            rows.append(
                Shape(
                    primitive=p,
                    part=part,
                    version=s.VERSION,
                    data=shape.to_bytes(),
                    vector=np.asarray(shape.vector, dtype="<f4").tobytes(),
                    windows=np.asarray(shape.window_vectors, dtype="<f4").tobytes(),
                )
            )
    with transaction.atomic():
        # A curator may split, merge or delete primitives while their shapes are computed:
        # store only the shapes of primitives that still exist with the span described
        # (locked, so they cannot go before this commits); the others were changed, and
        # are described when next needed (ensure_shapes, or a similar-primitives query).
        described = {p.pk: (p.part, p.start_frame, p.end_frame) for p in todo}
        now = {
            pk: (part, start, end)
            for pk, part, start, end in Primitive.objects.select_for_update()
            .filter(pk__in=list(described))
            .values_list("pk", "part", "start_frame", "end_frame")
        }
        rows = [r for r in rows if now.get(r.primitive_id) == described[r.primitive_id]]
        Shape.objects.filter(primitive__in=[r.primitive_id for r in rows]).delete()
        Shape.objects.bulk_create(rows, batch_size=1000)
    return len(rows)


def ensure_shapes(
    runs: Iterable[SegmentationRun], part: str, step: Callable[[int, int], None] | None = None
) -> None:
    """Describe what is missing (or of another version) among ``part``'s primitives of
    ``runs``; ``step(done, total)`` after each run."""
    s = core()
    runs = list(runs)
    for k, run in enumerate(runs):
        missing = run.primitives.filter(part=part).exclude(shape__version=s.VERSION)
        if missing.exists():
            describe_run(run, list(missing.order_by("index")))
        if step:
            step(k + 1, len(runs))


def load_shapes(primitive_ids: Iterable[Any]) -> dict[Any, Any]:
    """``{primitive id: PrimitiveShape}`` for the stored shapes of the current version."""
    s = core()
    out = {}
    for pk, data in Shape.objects.filter(
        primitive_id__in=list(primitive_ids), version=s.VERSION
    ).values_list("primitive_id", "data"):
        out[pk] = s.PrimitiveShape.from_bytes(bytes(data))
    return out
