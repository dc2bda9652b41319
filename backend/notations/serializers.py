"""What the notation API answers and accepts (the services check the content)."""

from __future__ import annotations

from typing import Any

from drf_spectacular.utils import extend_schema_field
from rest_framework import serializers

from notations.models import Notation, NotationItem


class ItemSymbolSerializer(serializers.Serializer):
    id = serializers.UUIDField()
    code = serializers.CharField()
    title_en = serializers.CharField()
    title_ja = serializers.CharField()


class ItemExampleSerializer(serializers.Serializer):
    primitive = serializers.UUIDField()
    capture = serializers.UUIDField()
    start_frame = serializers.IntegerField()
    end_frame = serializers.IntegerField()
    fps = serializers.FloatField()


class NotationItemSerializer(serializers.ModelSerializer):
    symbol = serializers.SerializerMethodField()
    primitive = serializers.UUIDField(source="primitive_id", allow_null=True)
    example = serializers.SerializerMethodField()

    class Meta:
        model = NotationItem
        fields = [
            "id",
            "part",
            "start",
            "length",
            "symbol",
            "primitive",
            "unknown",
            "distance",
            "example",
        ]
        read_only_fields = fields

    @extend_schema_field(ItemSymbolSerializer(allow_null=True))
    def get_symbol(self, obj: NotationItem) -> dict[str, Any] | None:
        s = obj.symbol
        if s is None:
            return None
        return {"id": s.id, "code": s.code, "title_en": s.title_en, "title_ja": s.title_ja}

    @extend_schema_field(ItemExampleSerializer(allow_null=True))
    def get_example(self, obj: NotationItem) -> dict[str, Any] | None:
        from notations.services import item_example

        p = item_example(obj)
        if p is None:
            return None
        return {
            "primitive": p.id,
            "capture": p.capture_id,
            "start_frame": p.start_frame,
            "end_frame": p.end_frame,
            "fps": p.capture.fps,
        }


class NotationSerializer(serializers.ModelSerializer):
    owner = serializers.CharField(source="owner.username", read_only=True)
    n_items = serializers.IntegerField(read_only=True)
    source_capture = serializers.UUIDField(
        source="source_capture_id", read_only=True, allow_null=True
    )

    class Meta:
        model = Notation
        fields = [
            "id",
            "owner",
            "visibility",
            "title",
            "description",
            "fps",
            "n_items",
            "source_capture",
            "created_at",
            "updated_at",
        ]
        read_only_fields = fields


class NotationDetailSerializer(NotationSerializer):
    items = NotationItemSerializer(many=True, read_only=True)
    skeleton = serializers.SerializerMethodField(
        help_text="names, parents, end_sites of the generated motion"
    )
    transcription = serializers.JSONField(read_only=True)

    class Meta(NotationSerializer.Meta):
        fields = [*NotationSerializer.Meta.fields, "transcription", "skeleton", "items"]
        read_only_fields = fields

    @extend_schema_field(serializers.JSONField(allow_null=True))
    def get_skeleton(self, obj: Notation) -> dict[str, Any] | None:
        from notations.services import base_capture

        c = base_capture(obj)
        return None if c is None else c.skeleton


class ItemInputSerializer(serializers.Serializer):
    part = serializers.ChoiceField(choices=["HD", "BD", "RAM", "LAM", "LG"])
    start = serializers.IntegerField(min_value=0, help_text="frames at the notation's fps")
    length = serializers.IntegerField(min_value=1, help_text="frames at the notation's fps")
    symbol = serializers.UUIDField(required=False, allow_null=True)
    primitive = serializers.UUIDField(required=False, allow_null=True)
    unknown = serializers.BooleanField(required=False)


class NotationInputSerializer(serializers.Serializer):
    """The body of a create or update (documentation only: the services check it)."""

    title = serializers.CharField(max_length=255)
    description = serializers.CharField(required=False, allow_blank=True)
    visibility = serializers.ChoiceField(choices=["private", "internal", "public"], required=False)
    fps = serializers.FloatField(required=False, min_value=1, max_value=240)
    items = ItemInputSerializer(many=True, required=False)


class TranscribeInputSerializer(serializers.Serializer):
    capture = serializers.UUIDField()
    run = serializers.UUIDField(required=False, help_text="default: the capture's current run")
    threshold = serializers.FloatField(
        required=False, min_value=0, help_text="distance beyond which a primitive is unknown"
    )
    title = serializers.CharField(required=False, max_length=255)


class PaletteItemSerializer(serializers.Serializer):
    id = serializers.UUIDField()
    code = serializers.CharField()
    part = serializers.CharField()
    title_en = serializers.CharField()
    title_ja = serializers.CharField()
    n_members = serializers.IntegerField()
    example = ItemExampleSerializer(allow_null=True)
    length = serializers.IntegerField(allow_null=True, help_text="the example's length at 30 fps")
    usable = serializers.BooleanField()
    refusal = serializers.CharField(allow_null=True)
