from __future__ import annotations

from typing import Any

from django.core.exceptions import ObjectDoesNotExist
from drf_spectacular.utils import extend_schema_field, inline_serializer
from rest_framework import serializers

from archive.current import current_run
from archive.listing import visible_to
from archive.models import (
    CAPTURE_COLUMNS,
    CAPTURE_DERIVED,
    CAPTURE_METADATA,
    Capture,
    Primitive,
    RunKind,
    SegmentationRun,
    Tag,
)
from buyofu.errors import ParameterError
from buyofu.readers.numbers import FPS_MAX, FPS_MIN
from buyofu.segment import get_method


class TagsField(serializers.ListField):
    child = serializers.CharField(max_length=64)

    def to_representation(self, value: Any) -> list[str]:
        return [t.name for t in value.all()]


class CaptureSerializer(serializers.ModelSerializer):
    owner = serializers.CharField(source="owner.username", read_only=True)
    tags = TagsField(required=False)
    latest_run = serializers.SerializerMethodField()
    current_primitives = serializers.SerializerMethodField(
        help_text=(
            "how many primitives the capture's current run has (its newest succeeded"
            " automatic run, as /api/primitives/?current=true lists them); null without one"
            " or when it has none"
        )
    )

    class Meta:
        model = Capture
        fields = ["id", "owner", *CAPTURE_COLUMNS[1:], "tags", "latest_run", "current_primitives"]
        read_only_fields = ["id", "owner", *CAPTURE_DERIVED]

    def get_latest_run(self, obj: Capture) -> dict[str, Any] | None:
        runs = getattr(obj, "prefetched_latest", None)
        run = runs[0] if runs else None
        if run is None:
            return None
        return {"id": str(run.id), "status": run.status, "kind": run.kind, "method": run.method}

    def get_current_primitives(self, obj: Capture) -> int | None:
        run = current_run(obj)
        return (run.primitives.count() or None) if run is not None else None

    def update(self, instance: Capture, validated: dict[str, Any]) -> Capture:
        tags = validated.pop("tags", None)
        instance = super().update(instance, validated)
        if tags is not None:
            instance.tags.set(
                [Tag.objects.get_or_create(name=t.strip())[0] for t in tags if t.strip()]
            )
        return instance


class CaptureDetailSerializer(CaptureSerializer):
    class Meta(CaptureSerializer.Meta):
        fields = [*CaptureSerializer.Meta.fields, "skeleton", "ingest", "part_map"]
        # a new part map is checked against the skeleton and starts a run (views.partial_update)
        read_only_fields = [
            *CaptureSerializer.Meta.read_only_fields,
            "skeleton",
            "ingest",
            "part_map",
        ]


class UploadedCaptureSerializer(CaptureDetailSerializer):
    """The capture in the upload's answer: its ingest report is at its own URL (`report`)."""

    class Meta(CaptureDetailSerializer.Meta):
        fields = [f for f in CaptureDetailSerializer.Meta.fields if f != "ingest"]


MAX_NAME_BYTES = (
    255  # a file name the filesystem keeps (NAME_MAX) and the database's 255 characters
)


def check_file_name(upload: Any) -> Any:
    """A file whose name can be stored: at most 255 bytes in UTF-8."""
    name = getattr(upload, "name", "") or ""
    size = len(name.encode("utf-8", "surrogatepass"))
    if size > MAX_NAME_BYTES:
        raise serializers.ValidationError(
            f"the file name is {size} bytes in UTF-8; at most {MAX_NAME_BYTES} bytes are kept"
        )
    return upload


class CaptureUpdateSerializer(CaptureDetailSerializer):
    """What a PATCH takes: the metadata, and a new part map."""

    part_map = serializers.DictField(
        required=False,
        allow_null=True,
        help_text=(
            "a new part map (`{roles: {role: joint}}`): stored, and it starts a new run;"
            " null goes back to the automatic map (chosen from the joint or marker names)"
        ),
    )

    class Meta(CaptureDetailSerializer.Meta):
        read_only_fields = [*CaptureSerializer.Meta.read_only_fields, "skeleton", "ingest"]


class UpAxisField(serializers.ChoiceField):
    """``Y`` or ``Z``; ``y``, ``+Z`` and the like as the command line takes them."""

    def to_internal_value(self, data: Any) -> Any:
        if isinstance(data, str):
            data = data.strip().lstrip("+").upper()
        return super().to_internal_value(data)


class UploadSerializer(serializers.ModelSerializer):
    """An upload's file(s) and metadata; the metadata fields and their limits (lengths,
    the genre code, visibility) are the model's, so every one is checked before the file
    is read."""

    file = serializers.FileField(
        allow_empty_file=True,
        validators=[check_file_name],
        help_text="the take: .bvh, .amc (with asf), .c3d, or six-DOF sensor .csv",
    )
    asf = serializers.FileField(
        required=False,
        validators=[check_file_name],
        help_text="ASF skeleton for an AMC motion file",
    )
    markers = serializers.FileField(
        required=False, validators=[check_file_name], help_text="marker map JSON for a C3D file"
    )
    marker_map = serializers.UUIDField(
        required=False,
        help_text="or the id of a named marker map of the lab's (/api/marker-maps/) for a C3D file",
    )
    tags = serializers.CharField(
        required=False, allow_blank=True, help_text="comma-separated, each at most 64 characters"
    )

    fps = serializers.FloatField(
        required=False,
        min_value=FPS_MIN,
        max_value=FPS_MAX,
        help_text=(
            "frames per second, overriding the file's rate; AMC files store none (120 fps"
            " is assumed without it, said in the ingest report)"
        ),
    )

    up_axis = UpAxisField(
        required=False,
        choices=["Y", "Z"],
        help_text=(
            "the file's vertical axis, overriding the format's convention or what the file"
            " says (BVH and ASF/AMC: Y; C3D: from POINT:Y_SCREEN, else Z); turned into Y up"
        ),
    )
    units = serializers.ChoiceField(
        required=False,
        choices=["m", "cm", "mm", "in", "ft"],
        help_text=(
            "the unit of the file's lengths, overriding the guess (BVH: from the rest"
            " pose's extent) or what the file says (C3D POINT:UNITS, ASF :units)"
        ),
    )

    class Meta:
        model = Capture
        fields = [
            "file",
            "asf",
            "markers",
            "marker_map",
            *CAPTURE_METADATA,
            "tags",
            "fps",
            "up_axis",
            "units",
        ]

    def validate_tags(self, value: str) -> str:
        limit = Tag._meta.get_field("name").max_length or 64
        for tag in value.split(","):
            if len(tag.strip()) > limit:
                raise serializers.ValidationError(
                    f"a tag is at most {limit} characters; {tag.strip()[:20]!r}… has {len(tag.strip())}"
                )
        return value


def _run_params(obj: SegmentationRun) -> Any:
    """The run's method parameters as the core's type, or None (manual, or a method or
    parameter set this version does not know)."""
    if obj.kind == RunKind.MANUAL:
        return None
    try:
        return get_method(obj.method).params_type.from_dict(obj.params)
    except (KeyError, ValueError, ParameterError):
        return None


class RunSerializer(serializers.ModelSerializer):
    capture = serializers.UUIDField(source="capture_id", read_only=True)
    params_changed = serializers.SerializerMethodField(
        help_text="the parameters whose value differs from the method's default (times in"
        " seconds); {} for a run with the defaults and for a manual run"
    )
    min_primitive_s = serializers.SerializerMethodField(
        help_text="seconds: the shortest primitive the method means to make with these"
        " parameters (yukawa2004: thr_d_s); null for a manual run. The page refuses a"
        " correction that makes a shorter one"
    )

    class Meta:
        model = SegmentationRun
        fields = [
            "id",
            "capture",
            "kind",
            "method",
            "params",
            "parts",
            "algorithm_version",
            "source",
            "label",
            "params_changed",
            "min_primitive_s",
            "status",
            "progress",
            "error",
            "attempts",
            "created_at",
            "started_at",
            "finished_at",
            "timings",
        ]
        read_only_fields = fields

    def get_params_changed(self, obj: SegmentationRun) -> dict[str, Any]:
        p = _run_params(obj)
        return p.changed() if p is not None else {}

    def get_min_primitive_s(self, obj: SegmentationRun) -> float | None:
        p = _run_params(obj)
        return float(p.min_primitive_s()) if p is not None else None


class RunLabelSerializer(serializers.Serializer):
    """What PATCH /api/runs/{id}/ takes: the run's name, the one thing of a run that changes."""

    label = serializers.CharField(
        max_length=120,
        allow_blank=True,
        trim_whitespace=True,
        help_text='a curator\'s name for the run, up to 120 characters; "" removes it',
    )


class RunDetailSerializer(RunSerializer):
    result = serializers.SerializerMethodField()

    class Meta(RunSerializer.Meta):
        fields = [*RunSerializer.Meta.fields, "part_map", "result"]
        read_only_fields = fields

    def get_result(self, obj: SegmentationRun) -> dict[str, Any] | None:
        return obj.result


class NewRunSerializer(serializers.Serializer):
    kind = serializers.ChoiceField(choices=["auto", "manual"], default="auto")
    method = serializers.CharField(required=False, default="yukawa2004")
    params = serializers.DictField(
        required=False, default=dict, help_text="method parameters; times in seconds"
    )
    parts = serializers.JSONField(
        required=False,
        help_text="auto: a list of part codes; manual: {PART: {'boundaries': [...]}}",
    )
    part_map = serializers.DictField(
        required=False, help_text="auto: a part map overriding the capture's"
    )
    source = serializers.CharField(required=False, default="hand", max_length=255)
    truth = serializers.DictField(
        required=False,
        help_text="manual: a truth file (shared/data/README.md format) instead of parts",
    )
    truth_part = serializers.CharField(
        required=False,
        default="RAM",
        help_text="manual: the part a truth file's boundaries belong to",
    )


SYMBOL_REF = inline_serializer(
    "SymbolRef",
    {"id": serializers.UUIDField(), "code": serializers.CharField()},
    allow_null=True,
)


class PrimitiveSerializer(serializers.ModelSerializer):
    """A primitive, with its capture's title and the symbol it belongs to (null if none,
    or one the reader may not see). Querysets select ``capture`` and
    ``symbol_member__symbol`` (the symbols app's reverse relation; archive imports
    nothing of it)."""

    run = serializers.UUIDField(source="run_id", read_only=True)
    capture = serializers.UUIDField(source="capture_id", read_only=True)
    capture_title = serializers.SerializerMethodField()
    symbol = serializers.SerializerMethodField()

    def get_capture_title(self, obj: Primitive) -> str:
        c = obj.capture
        return c.title or c.original_name

    @extend_schema_field(SYMBOL_REF)
    def get_symbol(self, obj: Primitive) -> dict[str, Any] | None:
        try:
            symbol = obj.symbol_member.symbol  # type: ignore[attr-defined]
        except ObjectDoesNotExist:
            return None
        request = self.context.get("request")
        user = getattr(request, "user", None) if request is not None else self.context.get("user")
        if not visible_to(user, symbol.owner_id, symbol.visibility):
            return None
        return {"id": str(symbol.id), "code": symbol.code}

    class Meta:
        model = Primitive
        fields = [
            "id",
            "run",
            "capture",
            "part",
            "index",
            "start_frame",
            "end_frame",
            "start_s",
            "end_s",
            "duration_s",
            "capture_title",
            "symbol",
        ]
        read_only_fields = fields


class ErrorSerializer(serializers.Serializer):
    """The one shape of every error the API answers (archive.errors)."""

    detail = serializers.CharField(help_text="what was wrong, in a sentence")
    field = serializers.CharField(
        allow_null=True,
        help_text="the input at fault as a dotted path (`genre`, `parts.RAM.boundaries`), or null",
    )
    errors = serializers.DictField(
        child=serializers.ListField(child=serializers.CharField()),
        required=False,
        help_text="400 only: every input at fault (dotted path) → its messages",
    )
    existing = serializers.UUIDField(
        required=False, help_text="409 on upload: the capture with the same bytes"
    )
