"""Similar primitives at archive scale: one approximate nearest-neighbour index per part
over the shapes' fixed-length vectors (``PrimitiveShape.vector``) and their windows'
(``window_vectors``: the pieces the core's partial distance compares a whole primitive
with), the core's exact ``similar_distance`` (the shape distance and the relative
duration) re-ranking the candidates it returns. A query asks
the index with its own vector and its window vectors, so each of the three terms of the
partial distance (whole to whole, whole to a piece of the other, a piece to the other
whole) has its nearest candidates.

The index is faiss's HNSW graph (``faiss.IndexHNSWFlat``; docs/symbol-records.md says why
faiss). A worker builds it (``build_index``) and adds each newly described run to it
(``update_index``), under a row lock on the part's ``SimilarIndex``, so two workers never
write it at once; it is rebuilt when a fifth of its entries are gone (deleted captures or
runs) or its version is not the shapes'. Shapes described since the last update
(``Shape.created_at`` after the index's ``covered_until``, less a margin for transactions
that committed late) are searched exactly beside it, so a new run is similar-searchable
at once. A web process keeps the part's index in memory and reloads it when the row's
``generation`` changes.

Permissions: the candidates are filtered to the reader's visible captures before the
re-ranking; when too few remain, the search widens (4x candidates, up to every entry),
so a private capture's primitives never appear in another user's list, nor push it short.
"""

from __future__ import annotations

import threading
import time
import uuid
from datetime import timedelta
from typing import Any

import numpy as np
from django.db import transaction
from django.utils import timezone

from archive.errors import Conflict, NotFound
from archive.listing import visible_captures
from archive.models import Primitive
from symbols.models import Shape, SimilarIndex
from symbols.shapes import core, describe_run, load_shapes

# faiss HNSW parameters and candidate counts, chosen on synthetic shapes with windows
# (bench/bench_symbols.py, docs/benchmarks.md): recall of the 10 nearest about 0.99
HNSW_M = 32  # graph degree
EF_CONSTRUCTION = 40
EF_SEARCH = 128
MIN_CANDIDATES = 100  # entries asked of the index per query vector: max(100, 5 k)
RERANK_MIN = 40  # candidates re-ranked by the exact distance: max(40, 3 k)
EXACT_BELOW = 5_000  # a reader who sees at most this many of a part's shapes: exact search
REBUILD_DEAD_SHARE = 0.2
MAX_FRESH = 5_000  # unindexed shapes searched exactly (the worker indexes them at once)
# the worker looks at shapes this much older than the index's newest again (a transaction
# that committed after the index read the table), skipping those it holds
FRESH_MARGIN = timedelta(seconds=120)

_lock = threading.Lock()
_cache: dict[str, tuple[Any, Any, np.ndarray]] = {}


def _faiss() -> Any:
    import faiss

    return faiss


ID_BYTES = 17  # an entry's label: the primitive's 16-byte UUID, then 0 (whole) or 1 (window)


def _vectors(rows: list[tuple[Any, bytes, bytes]]) -> tuple[np.ndarray, np.ndarray]:
    """Index entries of ``(primitive id, vector, windows)`` rows: each shape's vector and
    its window vectors (what the exact partial distance compares), and each entry's label,
    ``(n_entries, 17)`` bytes (not a numpy bytes string: those drop trailing NULs)."""
    labels: list[bytes] = []
    blocks: list[np.ndarray] = []
    for pk, vec, wins in rows:
        v = np.frombuffer(bytes(vec), dtype="<f4")
        w = np.frombuffer(bytes(wins or b""), dtype="<f4").reshape(-1, len(v))
        blocks.append(np.vstack([v[None, :], w]))
        raw = uuid.UUID(str(pk)).bytes
        labels += [raw + b"\x00"] + [raw + b"\x01"] * len(w)
    ids = np.frombuffer(b"".join(labels), dtype=np.uint8).reshape(len(labels), ID_BYTES)
    if not blocks:
        return ids, np.zeros((0, 0), dtype=np.float32)
    return ids, np.ascontiguousarray(np.vstack(blocks), dtype=np.float32)


def _primitive(label: np.ndarray) -> uuid.UUID:
    return uuid.UUID(bytes=label[:16].tobytes())


def _new_index(dim: int) -> Any:
    faiss = _faiss()
    index = faiss.IndexHNSWFlat(dim, HNSW_M)
    index.hnsw.efConstruction = EF_CONSTRUCTION
    index.hnsw.efSearch = EF_SEARCH
    return index


def _save(row: SimilarIndex, index: Any, ids: np.ndarray, timings: dict[str, float]) -> None:
    faiss = _faiss()
    row.blob = faiss.serialize_index(index).tobytes()
    row.primitive_ids = ids.tobytes()
    row.n_items = int((ids[:, 16] == 0).sum())  # primitives: one whole vector each
    row.timings = {**timings, "entries": len(ids)}  # vectors: several per primitive
    row.generation += 1
    row.save()


def _fresh(part: str, covered_until: Any, margin: timedelta = timedelta(0)) -> Any:
    """The shapes of the current version newer than what the index covers (less
    ``margin``: the worker looks further back, for transactions that committed late; a
    query does not, the describe task of such a run adds it right after its commit)."""
    qs = Shape.objects.filter(part=part, version=core().VERSION)
    if covered_until is not None:
        qs = qs.filter(created_at__gt=covered_until - margin)
    return qs


def _locked_row(part: str) -> SimilarIndex:
    version = core().VERSION
    SimilarIndex.objects.get_or_create(part=part, defaults={"version": version})
    return SimilarIndex.objects.select_for_update().get(part=part)


@transaction.atomic
def build_index(part: str) -> SimilarIndex:
    """(Re)build the part's index from every shape of the current version."""
    row = _locked_row(part)
    t0 = time.perf_counter()
    version = core().VERSION
    found = list(
        Shape.objects.filter(part=part, version=version)
        .order_by("primitive_id")
        .values_list("primitive_id", "vector", "windows", "created_at")
    )
    rows = [r[:3] for r in found]
    ids, vecs = _vectors(rows)
    t_load = time.perf_counter()
    index = _new_index(vecs.shape[1] if len(rows) else 1)
    if len(rows):
        index.add(vecs)
    t_build = time.perf_counter()
    row.version = version
    row.built_at = timezone.now()
    row.covered_until = max((r[3] for r in found), default=None)
    _save(row, index, ids, {"load_s": t_load - t0, "build_s": t_build - t_load})
    return row


def update_index(part: str) -> SimilarIndex:
    """Add the shapes described since the last update; rebuild when the index is of
    another version, empty, or a fifth of its entries are gone."""
    version = core().VERSION
    with transaction.atomic():
        row = _locked_row(part)
        old = np.frombuffer(bytes(row.primitive_ids), dtype=np.uint8).reshape(-1, ID_BYTES)
        held = {bytes(label[:16]) for label in old[old[:, 16] == 0]}
        fresh = [
            r
            for r in _fresh(part, row.covered_until, FRESH_MARGIN).values_list(
                "primitive_id", "vector", "windows", "created_at"
            )
            if uuid.UUID(str(r[0])).bytes not in held
        ]
        live = Shape.objects.filter(part=part, version=version).count() - len(fresh)
        stale = (
            row.version != version
            or row.n_items == 0
            or live < (1 - REBUILD_DEAD_SHARE) * row.n_items
            or len(fresh) > row.n_items
        )
        if not stale:
            if not fresh:
                return row
            t0 = time.perf_counter()
            faiss = _faiss()
            index = faiss.deserialize_index(np.frombuffer(bytes(row.blob), dtype=np.uint8))
            ids, vecs = _vectors([r[:3] for r in fresh])
            index.add(vecs)
            newest = max(r[3] for r in fresh)
            row.covered_until = max(row.covered_until or newest, newest)
            _save(row, index, np.concatenate([old, ids]), {"add_s": time.perf_counter() - t0})
            return row
    return build_index(part)


def _index_info(part: str) -> dict[str, Any] | None:
    return (
        SimilarIndex.objects.filter(part=part, version=core().VERSION)
        .values("generation", "updated_at", "n_items", "covered_until")
        .first()
    )


def _loaded(part: str) -> tuple[Any, np.ndarray, Any] | None:
    """The part's index, from this process's cache while its generation is current."""
    info = _index_info(part)
    if info is None or not info["n_items"]:
        return None
    with _lock:
        hit = _cache.get(part)
        if hit and hit[0] == (info["generation"], info["updated_at"]):
            return hit[1], hit[2], info["covered_until"]
        blob, raw_ids, gen, at = SimilarIndex.objects.values_list(
            "blob", "primitive_ids", "generation", "updated_at"
        ).get(part=part)
        faiss = _faiss()
        faiss.omp_set_num_threads(1)  # a web request: one core, no thread pool spin-up
        index = faiss.deserialize_index(np.frombuffer(bytes(blob), dtype=np.uint8))
        index.hnsw.efSearch = EF_SEARCH
        ids = np.frombuffer(bytes(raw_ids), dtype=np.uint8).reshape(-1, ID_BYTES)
        _cache[part] = ((gen, at), index, ids)
        return index, ids, info["covered_until"]


def _shape_of(primitive: Primitive) -> Any:
    shapes = load_shapes([primitive.pk])
    if primitive.pk not in shapes:  # a manual run, or an older version: describe its run
        describe_run(primitive.run)  # (reading the take is the cost; the rest comes free)
        shapes = load_shapes([primitive.pk])
    if primitive.pk not in shapes:
        # changed by a curator while it was described (describe_run stores no stale
        # shape): describe it as it is now
        fresh = Primitive.objects.filter(pk=primitive.pk).select_related("run").first()
        if fresh is None:
            raise NotFound(f"primitive {primitive.pk} was deleted")
        describe_run(fresh.run, [fresh])
        shapes = load_shapes([primitive.pk])
    if primitive.pk not in shapes:
        raise Conflict(f"primitive {primitive.pk} is being edited; ask again")
    return shapes[primitive.pk]


def _penalty() -> float:
    """The core's factor on a whole-to-piece match (1 if the core has none)."""
    from buyofu.symbols import similar as core_similar

    return float(getattr(core_similar, "PENALTY", 1.0))


def candidates(
    part: str, queries: np.ndarray, n: int, n_samples: int
) -> tuple[dict[uuid.UUID, float], int]:
    """The nearest entries of the index for each query vector (the shape's vector, then
    its window vectors), ``n`` per query, plus those of the shapes not indexed yet
    (searched exactly): ``{primitive id: approximate distance}``, where a match of a
    window (the query's or the entry's) counts ``PENALTY`` times, as in the core's
    partial distance (the same value when both shapes have the same channels); and how
    many entries there are in all (asking for more finds no more)."""
    penalty = _penalty()
    hit_labels: list[np.ndarray] = []
    hit_dists: list[np.ndarray] = []
    total = 0
    q = np.ascontiguousarray(queries, dtype=np.float32)

    def take(labels: np.ndarray, found: np.ndarray, d2: np.ndarray) -> None:
        ok = found >= 0
        rows = labels[found[ok]]  # (hits, 17)
        window = (np.arange(len(q))[:, None] > 0).repeat(found.shape[1], axis=1)[ok]
        factor = np.where(window | (rows[:, 16] > 0), penalty, 1.0)
        hit_labels.append(rows[:, :16])
        hit_dists.append(factor * np.sqrt(np.maximum(d2[ok], 0.0) / n_samples))

    loaded = _loaded(part)
    if loaded is not None:
        index, ids, _ = loaded
        total += len(ids)
        d2, found = index.search(q, min(n, len(ids)))
        take(ids, found, d2)
    fresh = list(
        _fresh(part, loaded[2] if loaded is not None else None)
        .order_by("-created_at")
        .values_list("primitive_id", "vector", "windows")[:MAX_FRESH]
    )
    if fresh:
        labels, vecs = _vectors(fresh)
        total += len(labels)
        d2 = np.array([((vecs - one) ** 2).sum(axis=1) for one in q])
        found = np.argsort(d2, axis=1, kind="stable")[:, :n]
        take(labels, found, np.take_along_axis(d2, found, axis=1))
    if not hit_labels:
        return {}, total
    keys = np.ascontiguousarray(np.concatenate(hit_labels)).view("V16").reshape(-1)
    dists = np.concatenate(hit_dists)
    order = np.lexsort((dists, keys))  # by primitive, nearest first
    first = np.ones(len(order), dtype=bool)
    first[1:] = keys[order][1:] != keys[order][:-1]
    best = {uuid.UUID(bytes=keys[i].tobytes()): float(dists[i]) for i in order[first]}
    return best, total


def similar(user: Any, primitive: Primitive, k: int = 20) -> list[tuple[Primitive, float]]:
    """The ``k`` primitives of the same part most similar to ``primitive`` that ``user``
    may see, nearest first, with their exact distances: the index's candidates, the
    visible ones among them (the nearest checked first), the nearest
    ``max(RERANK_MIN, 3 k)`` of those by the approximate distance re-ranked by the exact
    one."""
    s = core()
    query = _shape_of(primitive)
    vectors = np.vstack([query.vector[None, :], query.window_vectors])
    seen = visible_captures(user)
    n = max(MIN_CANDIDATES, 5 * k)
    need = max(RERANK_MIN, 3 * k)

    def visible_of(ids: list[uuid.UUID]) -> set[uuid.UUID]:
        return set(
            Primitive.objects.filter(pk__in=ids, part=primitive.part, capture__in=seen)
            .order_by()
            .values_list("pk", flat=True)
        )

    while True:
        approx, total = candidates(primitive.part, vectors, n, len(query.series))
        approx.pop(primitive.pk, None)
        order = sorted(approx, key=approx.__getitem__)
        # the nearest candidates first: when `need` of them are visible, the `need`
        # nearest visible candidates are all among them
        head = order[: 2 * need]
        shown = visible_of(head)
        if len(shown) >= need:
            break
        if len(head) < len(order):
            shown |= visible_of(order[len(head) :])
        if len(shown) >= min(n // 2, total - 1) or n >= total:  # enough visible ones
            break
        visible = Shape.objects.filter(
            part=primitive.part, version=s.VERSION, primitive__capture__in=seen
        ).exclude(primitive_id=primitive.pk)
        if visible.count() <= EXACT_BELOW:  # the reader sees few of the part: all of them
            rows = list(visible.order_by().values_list("primitive_id", "data"))
            return _ranked(s, query, rows, len(rows), k)
        n *= 4
    best = sorted(shown, key=approx.__getitem__)[:need]
    rows = list(
        Shape.objects.filter(primitive_id__in=best, version=s.VERSION)
        .order_by()
        .values_list("primitive_id", "data")
    )
    return _ranked(s, query, rows, len(rows), k)


def _ranked(
    s: Any, query: Any, rows: list[tuple[Any, bytes]], rerank: int, k: int
) -> list[tuple[Primitive, float]]:
    """The first ``rerank`` of ``rows`` by the exact distance, the ``k`` nearest."""
    rows = rows[:rerank]
    shapes = [s.PrimitiveShape.from_bytes(bytes(data)) for _, data in rows]
    dist = s.similar_distances(query, shapes) if shapes else []
    scored = sorted((float(d), str(pk)) for d, (pk, _) in zip(dist, rows, strict=True))[:k]
    prims = {
        str(p.pk): p
        for p in Primitive.objects.filter(pk__in=[pk for _, pk in scored])
        .select_related("capture", "symbol_member__symbol")
        .defer("capture__skeleton", "capture__ingest", "capture__part_map")
        .order_by()
    }
    return [(prims[pk], d) for d, pk in scored if pk in prims]


def index_run(run_id: str) -> dict[str, int]:
    """The worker's job when a run succeeded: describe its primitives and add them to
    their parts' indexes. Returns ``{part: primitives described}``; a run that is gone
    or not succeeded is skipped (a redelivery after a deletion, say)."""
    from archive.models import RunStatus, SegmentationRun

    run = (
        SegmentationRun.objects.filter(pk=run_id, status=RunStatus.SUCCEEDED)
        .select_related("capture")
        .first()
    )
    if run is None:
        return {}
    version = core().VERSION
    todo = list(run.primitives.exclude(shape__version=version).order_by("part", "index"))
    describe_run(run, todo)
    parts = sorted(
        {p.part for p in todo}
        | set(Shape.objects.filter(primitive__run=run).values_list("part", flat=True).distinct())
    )
    for part in parts:
        update_index(part)
    return {part: sum(1 for p in todo if p.part == part) for part in parts}
