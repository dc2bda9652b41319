"""Records of the archive: captures (takes), their files, segmentation runs, primitives.

Every record has a UUID, its id in the API and in exports, so another installation can
import it unchanged. Runs are immutable once finished: other parameters make a new run.
"""

from __future__ import annotations

import re
import uuid

from django.conf import settings
from django.core.validators import RegexValidator
from django.db import models
from django.utils.translation import gettext_lazy


class Visibility(models.TextChoices):
    PRIVATE = "private", "private"
    INTERNAL = "internal", "internal (logged-in users)"
    PUBLIC = "public", "public"


GENRE_CODE = re.compile(r"\d+(\.\d+)*")
genre_code = RegexValidator(
    rf"^{GENRE_CODE.pattern}$", gettext_lazy("a dotted genre code such as 1.6.40")
)


class Tag(models.Model):
    name = models.CharField(max_length=64, unique=True)

    def __str__(self) -> str:
        return self.name


class Capture(models.Model):
    id = models.UUIDField(primary_key=True, default=uuid.uuid4, editable=False)
    owner = models.ForeignKey(
        settings.AUTH_USER_MODEL, on_delete=models.CASCADE, related_name="captures"
    )
    visibility = models.CharField(
        max_length=16, choices=Visibility.choices, default=Visibility.PRIVATE
    )

    # what the file is
    format = models.CharField(max_length=16)
    sha256 = models.CharField(max_length=64, db_index=True)
    original_name = models.CharField(max_length=255)
    size_bytes = models.BigIntegerField()
    fps = models.FloatField()
    n_frames = models.IntegerField()
    duration_s = models.FloatField()
    units = models.CharField(max_length=16)
    n_points = models.IntegerField()
    skeleton = models.JSONField(
        default=dict
    )  # {"names": [...], "parents": [...], "end_sites": [...]}
    ingest = models.JSONField(default=dict)
    part_map = models.JSONField(default=dict)
    n_parts_available = models.IntegerField(default=0)
    # positions for the viewer: little-endian float32, frames x points x 3, metres, Y up
    motion_file = models.FileField(upload_to="motion/%Y/%m/", blank=True)

    # what a curator says about it
    title = models.CharField(max_length=255, blank=True)
    performer_name = models.CharField(
        max_length=255, blank=True, help_text="in the original script"
    )
    performer_romanized = models.CharField(max_length=255, blank=True)
    piece = models.CharField(max_length=255, blank=True)
    genre = models.CharField(max_length=64, blank=True, validators=[genre_code], db_index=True)
    place = models.CharField(max_length=255, blank=True)
    capture_date = models.DateField(null=True, blank=True)
    capture_system = models.CharField(max_length=255, blank=True)
    licence = models.CharField(max_length=255, blank=True)
    citation = models.TextField(blank=True)
    notes = models.TextField(blank=True)
    tags = models.ManyToManyField(Tag, blank=True, related_name="captures")

    created_at = models.DateTimeField(auto_now_add=True)
    updated_at = models.DateTimeField(auto_now=True)

    class Meta:
        ordering = ["-created_at"]
        indexes = [
            # the library's default order; the visibility OR-filter walks it and stops early
            models.Index(fields=["-created_at"], name="capture_newest_first"),
            models.Index(fields=["visibility", "-created_at"]),
            models.Index(fields=["owner", "-created_at"]),
        ]
        constraints = [
            # the same bytes once per owner, also when two uploads of them race
            # (archive.ingest checks first, for the 409's message)
            models.UniqueConstraint(
                fields=["owner", "sha256"], name="capture_bytes_once_per_owner"
            ),
        ]

    def __str__(self) -> str:
        return self.title or self.original_name


# What a curator describes a capture with (set on upload, editable later).
CAPTURE_METADATA = (
    "visibility",
    "title",
    "performer_name",
    "performer_romanized",
    "piece",
    "genre",
    "place",
    "capture_date",
    "capture_system",
    "licence",
    "citation",
    "notes",
)


# What the reader found (not a curator's to change): read-only in the API.
CAPTURE_DERIVED = (
    "format",
    "original_name",
    "sha256",
    "size_bytes",
    "fps",
    "n_frames",
    "duration_s",
    "units",
    "n_points",
    "n_parts_available",
    "created_at",
    "updated_at",
)

# The columns a capture shows in lists (the API's list items and CaptureSerializer).
CAPTURE_COLUMNS = ("id", *CAPTURE_METADATA, *CAPTURE_DERIVED)


class CaptureFile(models.Model):
    """An original file kept byte for byte: the take, its ASF skeleton or marker map."""

    class Role(models.TextChoices):
        MAIN = "main"
        ASF = "asf"
        MARKERS = "markers"

    id = models.UUIDField(primary_key=True, default=uuid.uuid4, editable=False)
    capture = models.ForeignKey(Capture, on_delete=models.CASCADE, related_name="files")
    role = models.CharField(max_length=16, choices=Role.choices)
    file = models.FileField(upload_to="captures/%Y/%m/")
    original_name = models.CharField(max_length=255)
    sha256 = models.CharField(max_length=64)
    size_bytes = models.BigIntegerField()

    class Meta:
        unique_together = [("capture", "role")]


class RunStatus(models.TextChoices):
    QUEUED = "queued"
    RUNNING = "running"
    SUCCEEDED = "succeeded"
    FAILED = "failed"
    CANCELED = "canceled"


# The state machine of a run. Only these transitions happen; services enforce them with
# conditional UPDATEs, so two workers can never both move a run.
RUN_TRANSITIONS: dict[str, set[str]] = {
    RunStatus.QUEUED: {RunStatus.RUNNING, RunStatus.CANCELED, RunStatus.FAILED},
    RunStatus.RUNNING: {
        RunStatus.SUCCEEDED,
        RunStatus.FAILED,
        RunStatus.CANCELED,
        RunStatus.RUNNING,
    },
    RunStatus.SUCCEEDED: set(),
    RunStatus.FAILED: set(),
    RunStatus.CANCELED: set(),
}
FINISHED = {RunStatus.SUCCEEDED, RunStatus.FAILED, RunStatus.CANCELED}


class Job(models.Model):
    """What every worker job shares with a run's claim discipline (``archive.jobs``):
    status in ``RunStatus``, progress, a lease held by one worker, a cancel flag, attempts
    and when its task was last handed to the broker. Concrete jobs: a symbol suggestion
    (``symbols``), an archive export or import (``exchange``)."""

    id = models.UUIDField(primary_key=True, default=uuid.uuid4, editable=False)
    owner = models.ForeignKey(settings.AUTH_USER_MODEL, on_delete=models.CASCADE, related_name="+")
    status = models.CharField(
        max_length=16, choices=RunStatus.choices, default=RunStatus.QUEUED, db_index=True
    )
    progress = models.FloatField(default=0.0)
    error = models.TextField(blank=True)
    attempts = models.IntegerField(default=0)
    worker = models.CharField(max_length=255, blank=True)
    lease_until = models.DateTimeField(null=True, blank=True)
    cancel_requested = models.BooleanField(default=False)
    sent_at = models.DateTimeField(null=True, blank=True)
    created_at = models.DateTimeField(auto_now_add=True)
    started_at = models.DateTimeField(null=True, blank=True)
    finished_at = models.DateTimeField(null=True, blank=True)

    class Meta:
        abstract = True
        ordering = ["-created_at"]


class RunKind(models.TextChoices):
    AUTO = "auto"
    MANUAL = "manual"


class SegmentationRun(models.Model):
    id = models.UUIDField(primary_key=True, default=uuid.uuid4, editable=False)
    capture = models.ForeignKey(Capture, on_delete=models.CASCADE, related_name="runs")
    kind = models.CharField(max_length=8, choices=RunKind.choices, default=RunKind.AUTO)
    method = models.CharField(max_length=64)
    params = models.JSONField(default=dict)
    part_map = models.JSONField(default=dict)
    parts = models.JSONField(default=list)  # the parts asked for
    algorithm_version = models.CharField(max_length=32)
    source = models.CharField(max_length=255, blank=True)  # manual: "hand", "truth file ..."
    # a curator's name for the run ("thr_d 20, for the fast passages"); blank: none
    label = models.CharField(max_length=120, blank=True, default="")
    created_by = models.ForeignKey(settings.AUTH_USER_MODEL, null=True, on_delete=models.SET_NULL)

    status = models.CharField(
        max_length=16, choices=RunStatus.choices, default=RunStatus.QUEUED, db_index=True
    )
    progress = models.FloatField(default=0.0)
    error = models.TextField(blank=True)
    attempts = models.IntegerField(default=0)
    worker = models.CharField(max_length=255, blank=True)
    lease_until = models.DateTimeField(null=True, blank=True)
    cancel_requested = models.BooleanField(default=False)
    # when the run's task was last handed to the broker (null: never, e.g. the broker was
    # down at upload); the sweep sends runs that were never sent, or whose message is lost
    sent_at = models.DateTimeField(null=True, blank=True)

    created_at = models.DateTimeField(auto_now_add=True)
    started_at = models.DateTimeField(null=True, blank=True)
    finished_at = models.DateTimeField(null=True, blank=True)
    timings = models.JSONField(default=dict)

    result = models.JSONField(null=True, blank=True)  # the core's shape, without curves
    curves = models.JSONField(null=True, blank=True)  # {part: {"curves_fps": .., "curves": [...]}}

    class Meta:
        ordering = ["-created_at"]
        indexes = [models.Index(fields=["capture", "-created_at"])]


class Primitive(models.Model):
    id = models.UUIDField(primary_key=True, default=uuid.uuid4, editable=False)
    run = models.ForeignKey(SegmentationRun, on_delete=models.CASCADE, related_name="primitives")
    capture = models.ForeignKey(Capture, on_delete=models.CASCADE, related_name="primitives")
    part = models.CharField(max_length=4, db_index=True)
    index = models.IntegerField()
    start_frame = models.IntegerField()
    end_frame = models.IntegerField()  # exclusive
    start_s = models.FloatField(db_index=True)
    end_s = models.FloatField(db_index=True)
    duration_s = models.FloatField(db_index=True)

    class Meta:
        ordering = ["run", "part", "index"]
        unique_together = [("run", "part", "index")]


class LabMarkerMap(models.Model):
    """A lab's named marker map: which markers make up each body point (a role).

    ``points`` (and ``min_label_share``, ``reference``) are in the JSON form
    ``buyofu segment --markers`` reads (``buyofu.readers.marker_maps``); ``to_json`` gives
    that document. Owner and visibility work as for captures.
    """

    id = models.UUIDField(primary_key=True, default=uuid.uuid4, editable=False)
    owner = models.ForeignKey(
        settings.AUTH_USER_MODEL, on_delete=models.CASCADE, related_name="marker_maps"
    )
    visibility = models.CharField(
        max_length=16, choices=Visibility.choices, default=Visibility.INTERNAL
    )
    name = models.CharField(max_length=128)
    description = models.TextField(blank=True)
    reference = models.TextField(blank=True)
    min_label_share = models.FloatField(default=1.0)
    points = models.JSONField(default=dict)  # role or point name -> [marker labels]
    created_at = models.DateTimeField(auto_now_add=True)
    updated_at = models.DateTimeField(auto_now=True)

    class Meta:
        ordering = ["name"]
        constraints = [
            models.UniqueConstraint(fields=["owner", "name"], name="marker_map_name_per_owner")
        ]

    def __str__(self) -> str:
        return self.name

    def to_json(self) -> dict[str, object]:
        out: dict[str, object] = {
            "name": self.name,
            "description": self.description,
            "points": self.points,
        }
        if self.min_label_share != 1.0:
            out["min_label_share"] = self.min_label_share
        if self.reference:
            out["reference"] = self.reference
        return out
