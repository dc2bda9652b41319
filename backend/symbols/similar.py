"""Similar primitives at archive scale: one approximate nearest-neighbour index per part
over the shapes' fixed-length vectors (``PrimitiveShape.vector``) and their windows'
(``window_vectors``: the pieces the core's partial distance compares a whole primitive
with), the core's exact ``distance`` re-ranking the candidates it returns. A query asks
the index with its own vector and its window vectors, so each of the three terms of the
partial distance (whole to whole, whole to a piece of the other, a piece to the other
whole) has its nearest candidates.

The index is faiss's HNSW graph (``faiss.IndexHNSWFlat``; docs/symbol-records.md says why
faiss). A worker builds it (``build_index``) and adds each newly described run to it
(``update_index``), under a row lock on the part's ``SimilarIndex``, so two workers never
write it at once; it is rebuilt when a fifth of its entries are gone (deleted captures or
runs) or its version is not the shapes'. Shapes described since the last update
(``Shape.indexed`` false) are searched exactly beside it, so a new run is similar-searchable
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
from typing import Any

import numpy as np
from django.db import transaction
from django.utils import timezone

from archive.listing import visible_captures
from archive.models import Primitive
from symbols.models import Shape, SimilarIndex
from symbols.shapes import core, describe_run, load_shapes

# faiss HNSW parameters, chosen on 100,000 synthetic shapes (bench/bench_symbols.py,
# docs/benchmarks.md): recall of the 10 nearest >= 0.99 even without any cluster structure
HNSW_M = 16  # graph degree
EF_CONSTRUCTION = 40
EF_SEARCH = 128
MIN_CANDIDATES = 100  # re-ranked exactly: max(MIN_CANDIDATES, 5 k)
REBUILD_DEAD_SHARE = 0.2
MAX_FRESH = 5_000  # unindexed shapes searched exactly (the worker indexes them at once)

_lock = threading.Lock()
_cache: dict[str, tuple[Any, Any, np.ndarray]] = {}


def _faiss() -> Any:
    import faiss

    return faiss


def _vectors(rows: list[tuple[Any, bytes, bytes]]) -> tuple[np.ndarray, np.ndarray]:
    """Index entries of ``(primitive id, vector, windows)`` rows: each shape's vector and
    its window vectors (what the exact partial distance compares), and the label of each
    entry, ``(n_entries, 16)`` bytes (not dtype "S16": numpy strips trailing NULs)."""
    labels: list[bytes] = []
    blocks: list[np.ndarray] = []
    for pk, vec, wins in rows:
        v = np.frombuffer(bytes(vec), dtype="<f4")
        w = np.frombuffer(bytes(wins or b""), dtype="<f4").reshape(-1, len(v))
        block = np.vstack([v[None, :], w])
        blocks.append(block)
        labels += [uuid.UUID(str(pk)).bytes] * len(block)
    ids = np.frombuffer(b"".join(labels), dtype=np.uint8).reshape(len(labels), 16)
    if not blocks:
        return ids, np.zeros((0, 0), dtype=np.float32)
    return ids, np.ascontiguousarray(np.vstack(blocks), dtype=np.float32)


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
    row.n_items = len(np.unique(ids.view("V16").reshape(-1))) if len(ids) else 0  # primitives
    row.timings = {**timings, "entries": len(ids)}  # vectors: several per primitive
    row.generation += 1
    row.save()


def _mark_indexed(part: str, pks: list[Any]) -> None:
    for i in range(0, len(pks), 5000):
        Shape.objects.filter(part=part, primitive_id__in=pks[i : i + 5000]).update(indexed=True)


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
    rows = list(
        Shape.objects.filter(part=part, version=version)
        .order_by("primitive_id")
        .values_list("primitive_id", "vector", "windows")
    )
    ids, vecs = _vectors(rows)
    t_load = time.perf_counter()
    index = _new_index(vecs.shape[1] if len(rows) else 1)
    if len(rows):
        index.add(vecs)
    t_build = time.perf_counter()
    row.version = version
    row.built_at = timezone.now()
    _save(row, index, ids, {"load_s": t_load - t0, "build_s": t_build - t_load})
    _mark_indexed(part, [r[0] for r in rows])
    return row


def update_index(part: str) -> SimilarIndex:
    """Add the shapes described since the last update; rebuild when the index is of
    another version, empty, or a fifth of its entries are gone."""
    version = core().VERSION
    with transaction.atomic():
        row = _locked_row(part)
        live = Shape.objects.filter(part=part, version=version, indexed=True).count()
        fresh = list(
            Shape.objects.filter(part=part, version=version, indexed=False).values_list(
                "primitive_id", "vector", "windows"
            )
        )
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
            old = np.frombuffer(bytes(row.primitive_ids), dtype=np.uint8).reshape(-1, 16)
            ids, vecs = _vectors(fresh)
            index.add(vecs)
            _save(row, index, np.concatenate([old, ids]), {"add_s": time.perf_counter() - t0})
            _mark_indexed(part, [r[0] for r in fresh])
            return row
    return build_index(part)


def _loaded(part: str) -> tuple[Any, np.ndarray] | None:
    """The part's index, from this process's cache while its generation is current."""
    meta = SimilarIndex.objects.filter(part=part, version=core().VERSION).values(
        "generation", "updated_at", "n_items"
    )
    info = meta.first()
    if info is None or not info["n_items"]:
        return None
    with _lock:
        hit = _cache.get(part)
        if hit and hit[0] == (info["generation"], info["updated_at"]):
            return hit[1], hit[2]
        blob, raw_ids, gen, at = SimilarIndex.objects.values_list(
            "blob", "primitive_ids", "generation", "updated_at"
        ).get(part=part)
        faiss = _faiss()
        faiss.omp_set_num_threads(1)  # a web request: one core, no thread pool spin-up
        index = faiss.deserialize_index(np.frombuffer(bytes(blob), dtype=np.uint8))
        index.hnsw.efSearch = EF_SEARCH
        ids = np.frombuffer(bytes(raw_ids), dtype=np.uint8).reshape(-1, 16)
        _cache[part] = ((gen, at), index, ids)
        return index, ids


def _shape_of(primitive: Primitive) -> Any:
    shapes = load_shapes([primitive.pk])
    if primitive.pk not in shapes:  # a manual run, or an older version: describe its run
        describe_run(primitive.run)  # (reading the take is the cost; the rest comes free)
        shapes = load_shapes([primitive.pk])
    return shapes[primitive.pk]


def candidates(part: str, queries: np.ndarray, n: int) -> tuple[list[uuid.UUID], int]:
    """Up to ``n`` nearest entries of the index for each query vector (the shape's vector
    and its window vectors), plus the nearest of the shapes not indexed yet (searched
    exactly); and how many entries there are in all (asking for more finds no more)."""
    out: list[uuid.UUID] = []
    total = 0
    loaded = _loaded(part)
    q = np.ascontiguousarray(queries, dtype=np.float32)
    if loaded is not None:
        index, ids = loaded
        total += len(ids)
        _, found = index.search(q, min(n, len(ids)))
        for rank in range(found.shape[1]):  # interleaved: the nearest of every query first
            out += [uuid.UUID(bytes=ids[i].tobytes()) for i in found[:, rank] if i >= 0]
    fresh = list(
        Shape.objects.filter(part=part, version=core().VERSION, indexed=False)
        .order_by()
        .values_list("primitive_id", "vector", "windows")[:MAX_FRESH]
    )
    if fresh:
        labels, vecs = _vectors(fresh)
        total += len(labels)
        d = np.min([((vecs - one) ** 2).sum(axis=1) for one in q], axis=0)
        for i in np.argsort(d, kind="stable")[:n]:
            out.append(uuid.UUID(bytes=labels[i].tobytes()))
    return out, total


def similar(user: Any, primitive: Primitive, k: int = 20) -> list[tuple[Primitive, float]]:
    """The ``k`` primitives of the same part most similar to ``primitive`` that ``user``
    may see, nearest first, with their exact distances."""
    s = core()
    query = _shape_of(primitive)
    vectors = np.vstack([query.vector[None, :], query.window_vectors])
    seen = visible_captures(user)
    n = max(MIN_CANDIDATES, 5 * k)
    while True:
        found, total = candidates(primitive.part, vectors, n)
        ids = [i for i in dict.fromkeys(found) if i != primitive.pk]
        # the visible ones with their shapes, in one query
        rows = list(
            Shape.objects.filter(
                primitive_id__in=ids,
                part=primitive.part,
                version=s.VERSION,
                primitive__capture__in=seen,
            )
            .order_by()
            .values_list("primitive_id", "data")
        )
        if len(rows) >= min(n // 2, total - 1) or n >= total:  # enough visible ones
            break
        n *= 4
    scored = sorted(
        (float(s.distance(query, s.PrimitiveShape.from_bytes(bytes(data)))), str(pk))
        for pk, data in rows
    )[:k]
    prims = {
        str(p.pk): p
        for p in Primitive.objects.filter(pk__in=[pk for _, pk in scored])
        .select_related("capture", "symbol_member__symbol")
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
        | set(
            Shape.objects.filter(primitive__run=run, indexed=False).values_list("part", flat=True)
        )
    )
    for part in parts:
        update_index(part)
    return {part: sum(1 for p in todo if p.part == part) for part in parts}
