"""Buyo-fu symbols (舞踊符): named, reusable units of one part's movement.

A symbol exists only once a curator confirmed it (from a suggestion or by hand); a
suggestion's clusters live in ``Suggestion.result`` until then (the curator's edits of them
in ``Suggestion.working``). Every change to a symbol
is an event in ``SymbolEvent`` (who, when, what), kept also after the symbol is merged
away or deleted. A primitive belongs to at most one symbol (``SymbolMember.primitive`` is
one-to-one).
"""

from __future__ import annotations

import uuid

from django.conf import settings
from django.db import models

from archive.models import Job, Primitive, SegmentationRun, Visibility


class Symbol(models.Model):
    id = models.UUIDField(primary_key=True, default=uuid.uuid4, editable=False)
    owner = models.ForeignKey(
        settings.AUTH_USER_MODEL, on_delete=models.CASCADE, related_name="symbols"
    )
    visibility = models.CharField(
        max_length=16, choices=Visibility.choices, default=Visibility.INTERNAL
    )
    part = models.CharField(max_length=4, db_index=True)
    # genre-who-when-what-show-times (docs/symbols.md says how each field is filled)
    code = models.CharField(max_length=255, db_index=True)
    code_edited = models.BooleanField(default=False)  # a curator set the code by hand
    title_ja = models.CharField(max_length=255, blank=True)
    title_en = models.CharField(max_length=255, blank=True)
    description_ja = models.TextField(blank=True)
    description_en = models.TextField(blank=True)
    exemplar = models.ForeignKey(
        Primitive, null=True, blank=True, on_delete=models.SET_NULL, related_name="+"
    )
    suggestion = models.ForeignKey(
        "Suggestion", null=True, blank=True, on_delete=models.SET_NULL, related_name="symbols"
    )
    created_at = models.DateTimeField(auto_now_add=True)
    updated_at = models.DateTimeField(auto_now=True)

    class Meta:
        ordering = ["part", "code"]
        indexes = [models.Index(fields=["part", "code"])]

    def __str__(self) -> str:
        return self.code


class SymbolMember(models.Model):
    """A primitive's membership: at most one symbol per primitive."""

    symbol = models.ForeignKey(Symbol, on_delete=models.CASCADE, related_name="members")
    primitive = models.OneToOneField(
        Primitive, on_delete=models.CASCADE, related_name="symbol_member"
    )
    added_at = models.DateTimeField(auto_now_add=True)
    added_by = models.ForeignKey(
        settings.AUTH_USER_MODEL, null=True, on_delete=models.SET_NULL, related_name="+"
    )


class SymbolEvent(models.Model):
    """One entry of a symbol's history. ``symbol_id`` is kept as a plain UUID as well, so
    the history of a symbol merged away (deleted) can still be listed."""

    class Kind(models.TextChoices):
        CREATED = "created"
        CONFIRMED = "confirmed"
        RENAMED = "renamed"
        EDITED = "edited"
        SPLIT = "split"
        MERGED = "merged"
        MEMBER_ADDED = "member_added"
        MEMBER_REMOVED = "member_removed"
        DELETED = "deleted"

    id = models.UUIDField(primary_key=True, default=uuid.uuid4, editable=False)
    symbol = models.ForeignKey(
        Symbol, null=True, blank=True, on_delete=models.SET_NULL, related_name="events"
    )
    symbol_uuid = models.UUIDField(db_index=True)
    kind = models.CharField(max_length=16, choices=Kind.choices)
    actor = models.ForeignKey(
        settings.AUTH_USER_MODEL, null=True, on_delete=models.SET_NULL, related_name="+"
    )
    at = models.DateTimeField(auto_now_add=True, db_index=True)
    data = models.JSONField(default=dict)  # what changed: old/new values, primitive ids, ...

    class Meta:
        ordering = ["at", "id"]


class Suggestion(Job):
    """A clustering of one part's primitives across captures into suggested symbols,
    run by a worker (claim and lease as for runs, ``archive.jobs``)."""

    part = models.CharField(max_length=4)
    runs = models.ManyToManyField(SegmentationRun, related_name="+")  # one chosen run per capture
    method = models.CharField(max_length=64)  # the clustering method's name
    method_version = models.CharField(max_length=32, blank=True)
    params = models.JSONField(default=dict)  # with every default filled in
    n_symbols = models.IntegerField(null=True, blank=True)  # a curator's override
    # {"n_symbols": k chosen, "clusters": [{"members": [primitive id, ...], "exemplar": id}],
    #  "unassigned": [primitive id, ...], ...}
    result = models.JSONField(null=True, blank=True)
    timings = models.JSONField(default=dict)
    # The curator's working copy of the clusters (split, merged, members moved, named)
    # before they are confirmed, kept here so it survives a reload and reaches the
    # curator's other browsers (``symbols.working``); ``result`` stays the method's.
    # {"clusters": [{"key", "cluster", "members": [id, ...], "exemplar", "symbol",
    #   "code", "title_ja", "title_en"}], "unassigned": [id, ...]}; null: not edited
    working = models.JSONField(null=True, blank=True)
    working_revision = models.IntegerField(default=0)  # one more with every change of it
    working_edited_at = models.DateTimeField(null=True, blank=True)
    working_edited_by = models.ForeignKey(
        settings.AUTH_USER_MODEL, null=True, blank=True, on_delete=models.SET_NULL, related_name="+"
    )

    class Meta(Job.Meta):
        pass


class Shape(models.Model):
    """A primitive's normalised features, ``buyofu.symbols.PrimitiveShape.to_bytes()``,
    computed by a worker (``symbols.shapes``) so suggestions and similar lists never read
    a take again. ``vector`` is ``PrimitiveShape.vector`` (little-endian float32), what the
    similar-primitives index holds; ``version`` is the core's ``VERSION`` it was made
    with (another version: computed again)."""

    primitive = models.OneToOneField(
        Primitive, primary_key=True, on_delete=models.CASCADE, related_name="shape"
    )
    part = models.CharField(max_length=4)
    version = models.CharField(max_length=32)
    data = models.BinaryField()
    vector = models.BinaryField()
    # PrimitiveShape.window_vectors: (n_windows, D) float32, the pieces a partial match
    # compares; indexed beside the vector
    windows = models.BinaryField(default=b"")
    created_at = models.DateTimeField(auto_now_add=True)

    class Meta:
        # the shapes described since an index update: a range, never an UPDATE of the rows
        indexes = [models.Index(fields=["part", "created_at"])]


class SimilarIndex(models.Model):
    """One part's approximate nearest-neighbour index over ``Shape.vector`` and
    ``Shape.windows`` (faiss HNSW, ``symbols.similar``), serialised into ``blob``;
    ``primitive_ids`` are its labels in order (16 bytes per entry; a primitive has one
    entry per vector). Built and updated by a worker; ``generation`` grows with each
    change (with ``updated_at``: a web process knows when its cached copy is stale)."""

    part = models.CharField(max_length=4, primary_key=True)
    version = models.CharField(max_length=32)  # the shapes' version
    generation = models.IntegerField(default=0)
    n_items = models.IntegerField(default=0)  # primitives (timings["entries"]: vectors)
    blob = models.BinaryField()
    primitive_ids = models.BinaryField()
    built_at = models.DateTimeField(null=True, blank=True)
    # the newest Shape.created_at it holds; newer shapes are searched exactly beside it
    covered_until = models.DateTimeField(null=True, blank=True)
    updated_at = models.DateTimeField(auto_now=True)
    timings = models.JSONField(default=dict)
