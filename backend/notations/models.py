"""Notations (舞踊譜, "scores" in the issue; never called so in code, where *score* is the
accuracy score of a run): one lane per body part, symbols or single primitives placed on
the lanes with a start and a length in frames of the notation's rate.

A notation is a record with an owner and a visibility, as a capture is. Its items are
replaced as a whole on every save (the editor sends the lanes it shows), so an item has
no history of its own; the notation's ``updated_at`` says when it last changed.
"""

from __future__ import annotations

import uuid

from django.conf import settings
from django.db import models

from archive.models import Capture, Primitive, SegmentationRun, Visibility
from symbols.models import Symbol


class Notation(models.Model):
    id = models.UUIDField(primary_key=True, default=uuid.uuid4, editable=False)
    owner = models.ForeignKey(
        settings.AUTH_USER_MODEL, on_delete=models.CASCADE, related_name="notations"
    )
    visibility = models.CharField(
        max_length=16, choices=Visibility.choices, default=Visibility.PRIVATE
    )
    title = models.CharField(max_length=255)
    description = models.TextField(blank=True)
    # every item's start and length are frames of this rate (the authors' editor: 30)
    fps = models.FloatField(default=30.0)
    # a draft transcribed from a capture's run (null: composed by hand)
    transcribed_from = models.ForeignKey(
        SegmentationRun, null=True, blank=True, on_delete=models.SET_NULL, related_name="+"
    )
    source_capture = models.ForeignKey(
        Capture, null=True, blank=True, on_delete=models.SET_NULL, related_name="+"
    )
    transcription = models.JSONField(default=dict, blank=True)  # threshold, method, counts
    created_at = models.DateTimeField(auto_now_add=True)
    updated_at = models.DateTimeField(auto_now=True)

    class Meta:
        ordering = ["-updated_at"]
        indexes = [
            models.Index(fields=["owner", "-updated_at"]),
            models.Index(fields=["visibility", "-updated_at"]),
        ]

    def __str__(self) -> str:
        return self.title


class NotationItem(models.Model):
    """One placed thing on a lane: a symbol, a single primitive, or (in a transcribed
    draft) an *unknown* span whose nearest symbol was beyond the distance threshold."""

    id = models.UUIDField(primary_key=True, default=uuid.uuid4, editable=False)
    notation = models.ForeignKey(Notation, on_delete=models.CASCADE, related_name="items")
    part = models.CharField(max_length=4)
    start = models.IntegerField()  # frames at notation.fps
    length = models.IntegerField()  # frames at notation.fps, >= 1
    symbol = models.ForeignKey(
        Symbol, null=True, blank=True, on_delete=models.SET_NULL, related_name="+"
    )
    primitive = models.ForeignKey(
        Primitive, null=True, blank=True, on_delete=models.SET_NULL, related_name="+"
    )
    unknown = models.BooleanField(default=False)
    distance = models.FloatField(null=True, blank=True)  # transcription: to the nearest symbol

    class Meta:
        ordering = ["part", "start"]
        indexes = [models.Index(fields=["notation", "part", "start"])]
