"""The exchange API (thin views): exports and imports as worker jobs, the manifest's
JSON Schema. A job answers only its requester (anyone else: 404, as a missing one)."""

from __future__ import annotations

from typing import Any

from django.http import FileResponse, JsonResponse
from drf_spectacular.types import OpenApiTypes
from drf_spectacular.utils import OpenApiResponse, extend_schema
from rest_framework import mixins, permissions, status
from rest_framework.decorators import action
from rest_framework.parsers import MultiPartParser
from rest_framework.request import Request
from rest_framework.response import Response
from rest_framework.views import APIView

from archive import jobs
from archive.errors import Conflict
from archive.parsers import JSONParser
from archive.serializers import ErrorSerializer
from archive.views import ApiViewSet
from exchange.export import start_export
from exchange.importer import start_import
from exchange.manifest import schema
from exchange.models import Export, Import
from exchange.serializers import (
    ExportRequestSerializer,
    ExportSerializer,
    ImportSerializer,
    ImportUploadSerializer,
    JobStartedSerializer,
)


class _OwnJobs(mixins.ListModelMixin, mixins.RetrieveModelMixin, ApiViewSet):
    permission_classes = [permissions.IsAuthenticated]
    model: Any = None

    def get_queryset(self) -> Any:
        if getattr(self, "swagger_fake_view", False):  # the schema generator has no user
            return self.model.objects.none()
        return self.model.objects.filter(owner=self.request.user).order_by("-created_at", "-id")

    @extend_schema(
        request=None,
        responses={200: None, 409: OpenApiResponse(ErrorSerializer, description="finished")},
    )
    @action(detail=True, methods=["post"])
    def cancel(self, request: Request, pk: str | None = None, **kwargs: Any) -> Response:
        """Cancel a queued or running job (a running one stops at its next step)."""
        job = jobs.cancel(self.get_object())
        return Response(self.get_serializer(job).data)


class ExportViewSet(_OwnJobs):
    """Archive exports: a zip of captures and every record under them (docs/archives.md)."""

    model = Export
    serializer_class = ExportSerializer
    parser_classes = [JSONParser]

    @extend_schema(
        request=ExportRequestSerializer,
        responses={
            202: JobStartedSerializer,
            400: OpenApiResponse(
                ErrorSerializer,
                description="not a list of capture ids, or one you cannot read (`captures[i]`)",
            ),
        },
    )
    def create(self, request: Request, *args: Any, **kwargs: Any) -> Response:
        """Export captures you can read: 202, then poll the export until `download` is set."""
        data = request.data if isinstance(request.data, dict) else {}
        export = start_export(request.user, data.get("captures"))
        return Response({"id": str(export.id), "status": export.status}, status=202)

    @extend_schema(
        responses={
            (200, "application/zip"): OpenApiTypes.BINARY,
            409: OpenApiResponse(ErrorSerializer, description="the export has not succeeded"),
        }
    )
    @action(detail=True, methods=["get"])
    def download(self, request: Request, pk: str | None = None, **kwargs: Any) -> FileResponse:
        """The archive (zip) of a succeeded export."""
        export = self.get_object()
        if export.status != "succeeded" or not export.archive:
            raise Conflict(
                f"export {export.id} is {export.status}; the zip is there once it has succeeded"
            )
        return FileResponse(
            export.archive.open("rb"),
            as_attachment=True,
            filename=f"buyofu-archive-{export.id}.zip",
            content_type="application/zip",
        )


class ImportViewSet(_OwnJobs):
    """Archive imports: a zip made by an export, or an ELAN file for one capture."""

    model = Import
    serializer_class = ImportSerializer
    parser_classes = [MultiPartParser]

    @extend_schema(
        request={"multipart/form-data": ImportUploadSerializer},
        responses={
            202: JobStartedSerializer,
            400: OpenApiResponse(
                ErrorSerializer,
                description="refused before reading it: no file, not a zip, an .eaf without"
                " capture (or a capture with a zip), a capture you cannot read",
            ),
            413: OpenApiResponse(ErrorSerializer, description="over BUYOFU_MAX_UPLOAD_BYTES"),
            507: OpenApiResponse(ErrorSerializer, description="the storage is full"),
        },
    )
    def create(self, request: Request, *args: Any, **kwargs: Any) -> Response:
        """Import an archive: 202, then poll; a refusal fails the import with a message
        naming the member and the reason."""
        job = start_import(request.user, request.FILES.get("file"), request.data.get("capture"))
        return Response({"id": str(job.id), "status": job.status}, status=status.HTTP_202_ACCEPTED)


class ArchiveSchemaView(APIView):
    """The JSON Schema every archive's manifest.json is validated against."""

    permission_classes = [permissions.AllowAny]

    @extend_schema(responses={(200, "application/schema+json"): OpenApiTypes.OBJECT})
    def get(self, request: Request) -> JsonResponse:
        return JsonResponse(
            schema(),
            content_type="application/schema+json",
            json_dumps_params={"ensure_ascii": False},
        )
