from __future__ import annotations

from typing import Any

from rest_framework import serializers

from exchange.models import Export, Import

STATUS_HELP = "as a run's: queued, running, succeeded, failed, canceled"


class ExportRequestSerializer(serializers.Serializer):
    captures = serializers.ListField(
        child=serializers.UUIDField(), help_text="the ids of the captures to export"
    )


class JobStartedSerializer(serializers.Serializer):
    id = serializers.UUIDField()
    status = serializers.CharField(help_text=STATUS_HELP)


class ExportSerializer(serializers.ModelSerializer):
    download = serializers.SerializerMethodField(
        help_text="the path of the zip once status is succeeded (token authentication works)"
    )

    class Meta:
        model = Export
        fields = [
            "id",
            "status",
            "progress",
            "error",
            "download",
            "captures",
            "size_bytes",
            "summary",
            "timings",
            "created_at",
            "started_at",
            "finished_at",
        ]
        read_only_fields = fields

    def get_download(self, obj: Export) -> str | None:
        if obj.status == "succeeded" and obj.archive:
            return f"/api/exports/{obj.id}/download/"
        return None


class ImportUploadSerializer(serializers.Serializer):
    file = serializers.FileField(help_text="the archive (.zip), or an ELAN file (.eaf)")
    capture = serializers.UUIDField(
        required=False, help_text="for an .eaf: the capture it imports as a manual run of"
    )


class ImportSerializer(serializers.ModelSerializer):
    capture = serializers.UUIDField(source="capture_id", read_only=True, allow_null=True)
    captures: Any = serializers.ListField(child=serializers.UUIDField(), read_only=True)

    class Meta:
        model = Import
        fields = [
            "id",
            "status",
            "progress",
            "error",
            "captures",
            "kind",
            "original_name",
            "size_bytes",
            "capture",
            "summary",
            "timings",
            "created_at",
            "started_at",
            "finished_at",
        ]
        read_only_fields = fields
