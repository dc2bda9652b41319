"""Archive exchange jobs: an export (captures and everything under them → one zip) and an
import (a zip, or an ELAN ``.eaf`` for one capture → records). Both are worker jobs with
the claim/lease discipline of runs (``archive.models.Job``, ``archive.jobs``).

``Provenance`` keeps, for every record an import created, who owned (or made) it on the
installation it came from: imported records are owned by the importing user.
"""

from __future__ import annotations

import uuid

from django.db import models

from archive.models import Capture, Job


class Export(Job):
    """A zip of ``captures`` (ids, as asked for) with every record under them."""

    captures = models.JSONField(default=list)
    archive = models.FileField(upload_to="exports/", blank=True)
    size_bytes = models.BigIntegerField(null=True, blank=True)
    summary = models.JSONField(default=dict)  # counts of records and files written
    timings = models.JSONField(default=dict)

    class Meta(Job.Meta):
        pass


class Import(Job):
    """An uploaded archive (``kind`` archive) or ELAN file (``kind`` eaf, for ``capture``)
    read by a worker; ``upload`` is removed once the job has finished either way."""

    class Kind(models.TextChoices):
        ARCHIVE = "archive"
        EAF = "eaf"

    kind = models.CharField(max_length=8, choices=Kind.choices)
    upload = models.FileField(upload_to="imports/", blank=True)
    original_name = models.CharField(max_length=255)
    size_bytes = models.BigIntegerField(default=0)
    capture = models.ForeignKey(
        Capture, null=True, blank=True, on_delete=models.SET_NULL, related_name="+"
    )
    captures = models.JSONField(default=list)  # the capture ids the archive held
    summary = models.JSONField(default=dict)  # {"added": {...}, "existing": {...}, "message"}
    timings = models.JSONField(default=dict)

    class Meta(Job.Meta):
        pass


class Provenance(models.Model):
    """Where an imported record came from: its kind (``capture``, ``run``, ``symbol``,
    ...), its id (the same here and there), the user names it had there (``owner``,
    ``created_by``, ...), and the archive's exporter and time."""

    id = models.UUIDField(primary_key=True, default=uuid.uuid4, editable=False)
    import_job = models.ForeignKey(
        Import, null=True, blank=True, on_delete=models.SET_NULL, related_name="provenance"
    )
    kind = models.CharField(max_length=16)
    record_id = models.UUIDField(db_index=True)
    users = models.JSONField(default=dict)  # field -> user name on the exporting installation
    exported_by = models.CharField(max_length=150, blank=True)
    exported_at = models.CharField(max_length=40, blank=True)
    exporter = models.CharField(max_length=64, blank=True)  # "buyofu-archive 0.1.0"
    imported_at = models.DateTimeField(auto_now_add=True)

    class Meta:
        ordering = ["imported_at"]
        constraints = [
            models.UniqueConstraint(fields=["kind", "record_id"], name="provenance_once_per_record")
        ]
