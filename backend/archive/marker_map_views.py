"""API for marker maps: the lab's named maps (CRUD), a capture's raw markers, and a new
map for a marker capture (which starts a run with it). Thin: services in
``archive.marker_maps``."""

from __future__ import annotations

import json
from typing import Any
from urllib.parse import quote

from django.http import HttpResponse
from django.shortcuts import get_object_or_404
from drf_spectacular.types import OpenApiTypes
from drf_spectacular.utils import OpenApiResponse, extend_schema, inline_serializer
from rest_framework import permissions, serializers, status, viewsets
from rest_framework.decorators import action
from rest_framework.exceptions import PermissionDenied
from rest_framework.request import Request
from rest_framework.response import Response
from rest_framework.views import APIView

from archive.errors import InvalidInput
from archive.listing import visible_captures
from archive.marker_maps import (
    apply_marker_map,
    check_name_free,
    named_map,
    raw_markers,
    save_named_map,
    visible_marker_maps,
)
from archive.models import LabMarkerMap, Visibility
from archive.permissions import OwnerOrStaffWrites
from archive.serializers import ErrorSerializer

# The one error shape of the API (archive.errors), as every other view declares it.
ERROR = ErrorSerializer


class LabMarkerMapSerializer(serializers.ModelSerializer):
    owner = serializers.CharField(source="owner.username", read_only=True)
    points = serializers.DictField(
        child=serializers.ListField(child=serializers.CharField()),
        help_text="role (root, chest, head, right_hand, ..., or a free name) -> marker labels",
    )
    min_label_share = serializers.FloatField(required=False)
    visibility = serializers.ChoiceField(choices=Visibility.choices, required=False)

    class Meta:
        model = LabMarkerMap
        fields = [
            "id",
            "owner",
            "visibility",
            "name",
            "description",
            "reference",
            "min_label_share",
            "points",
            "created_at",
            "updated_at",
        ]
        read_only_fields = ["id", "owner", "created_at", "updated_at"]


def _document(data: dict[str, Any], base: LabMarkerMap | None = None) -> dict[str, Any]:
    doc = base.to_json() if base is not None else {}
    for key in ("name", "description", "reference", "min_label_share", "points"):
        if key in data:
            doc[key] = data[key]
    return doc


class LabMarkerMapViewSet(viewsets.ModelViewSet):
    """The lab's named marker maps (the JSON `buyofu segment --markers` reads). Private
    ones answer 404 to everyone but their owner and staff."""

    serializer_class = LabMarkerMapSerializer
    permission_classes = [permissions.IsAuthenticatedOrReadOnly, OwnerOrStaffWrites]
    http_method_names = ["get", "post", "patch", "delete", "head", "options"]
    search_fields = ["name", "description"]
    ordering_fields = ["name", "created_at"]

    def get_queryset(self) -> Any:
        return visible_marker_maps(self.request.user).select_related("owner")

    def perform_create(self, serializer: Any) -> None:
        d = serializer.validated_data
        serializer.instance = save_named_map(
            self.request.user, _document(d), visibility=d.get("visibility", "internal")
        )

    def perform_update(self, serializer: Any) -> None:
        row = serializer.instance
        d = serializer.validated_data
        serializer.instance = save_named_map(
            self.request.user,
            _document(d, row),
            visibility=d.get("visibility", row.visibility),
            instance=row,
        )

    @extend_schema(
        responses={(200, "application/json"): OpenApiTypes.OBJECT, 404: ERROR},
        description="The map as the JSON file `buyofu segment --markers FILE` reads.",
    )
    @action(detail=True, methods=["get"])
    def download(self, request: Request, pk: str | None = None, **kwargs: Any) -> Response:
        row = self.get_object()
        resp = Response(row.to_json())
        resp["Content-Disposition"] = f'attachment; filename="{row.name}.json"'
        return resp


class CaptureMarkersView(APIView):
    """The raw marker cloud of a C3D capture, before any map."""

    permission_classes = [permissions.IsAuthenticatedOrReadOnly]

    @extend_schema(
        responses={(200, "application/octet-stream"): OpenApiTypes.BINARY, 404: ERROR, 409: ERROR},
        description=(
            "Every marker of a C3D capture, before any map: little-endian float32,"
            " frame-major, `n_frames x n_markers x 3`, metres, in the axes of the capture's"
            " points (Y up), NaN where a marker is missing. Headers `X-Buyofu-Frames`,"
            " `X-Buyofu-Markers`, `X-Buyofu-Fps`; the labels, in order, are in"
            " `ingest.extra.labels` (and, URL-encoded JSON, in `X-Buyofu-Labels`)."
        ),
    )
    def get(self, request: Request, pk: str) -> HttpResponse:
        capture = get_object_or_404(visible_captures(request.user), pk=pk)
        pos, labels = raw_markers(capture)
        resp = HttpResponse(pos.tobytes(), content_type="application/octet-stream")
        resp["X-Buyofu-Frames"] = str(pos.shape[0])
        resp["X-Buyofu-Markers"] = str(pos.shape[1])
        resp["X-Buyofu-Fps"] = repr(capture.fps)
        resp["X-Buyofu-Labels"] = quote(json.dumps(labels, ensure_ascii=False))
        resp["Cache-Control"] = "private, max-age=60"
        return resp


NEW_MAP = inline_serializer(
    "CaptureMarkerMap",
    {
        "marker_map": serializers.DictField(
            required=False, help_text="a map document: {name, description, points}"
        ),
        "marker_map_id": serializers.UUIDField(
            required=False, help_text="or the id of a named map of the lab's"
        ),
        "save_as": inline_serializer(
            "SaveAs",
            {
                "name": serializers.CharField(),
                "visibility": serializers.ChoiceField(choices=Visibility.choices, required=False),
            },
            required=False,
            help_text="also keep the map as a named map (given with marker_map)",
        ),
    },
)


class CaptureMarkerMapView(APIView):
    """Map a marker capture's markers anew and start a run with the new points."""

    permission_classes = [permissions.IsAuthenticated]

    @extend_schema(
        request=NEW_MAP,
        responses={
            202: inline_serializer(
                "MarkerMapApplied",
                {
                    "capture": serializers.UUIDField(),
                    "marker_map": serializers.DictField(),
                    "new_run": inline_serializer(
                        "MarkerMapRun",
                        {"id": serializers.UUIDField(), "status": serializers.CharField()},
                    ),
                    "saved_map": LabMarkerMapSerializer(required=False),
                },
            ),
            400: OpenApiResponse(ERROR, description="the map or a label in it does not fit"),
            403: OpenApiResponse(ERROR, description="the capture is not the user's"),
            404: ERROR,
            409: ERROR,
        },
        description=(
            "The capture is read again with the map (kept as its `markers` file), its points,"
            " skeleton, ingest report and part map follow it, and a run starts (paper"
            " defaults, all parts). With `save_as`, the map is also kept as a named map."
        ),
    )
    def post(self, request: Request, pk: str) -> Response:
        capture = get_object_or_404(visible_captures(request.user), pk=pk)
        if not (request.user.is_staff or capture.owner_id == request.user.id):
            # a capture the user may see but not change: 403, as every other write
            raise PermissionDenied(f"capture {pk}: only its owner can change its marker map")
        data = request.data
        document: Any = data.get("marker_map")
        if data.get("marker_map_id"):
            if document is not None:
                raise InvalidInput("marker_map", "give a map or the id of a named map, not both")
            document = named_map(request.user, data["marker_map_id"], "marker_map_id").to_json()
        if not isinstance(document, dict):
            raise InvalidInput(
                "marker_map", "expected a map object {name, points} or marker_map_id"
            )
        saved = None
        save_as = data.get("save_as")
        if save_as is not None:
            if not isinstance(save_as, dict) or not str(save_as.get("name", "")).strip():
                raise InvalidInput("save_as.name", "expected the name for the named map")
            document = {**document, "name": str(save_as["name"]).strip()}
            check_name_free(request.user, document["name"])
        run = apply_marker_map(capture, request.user, document)
        if save_as is not None:
            saved = save_named_map(
                request.user, document, visibility=save_as.get("visibility", "internal")
            )
        body: dict[str, Any] = {
            "capture": str(capture.id),
            "marker_map": capture.ingest.get("extra", {}).get("marker_map", {}),
            "new_run": {"id": str(run.id), "status": run.status},
        }
        if saved is not None:
            body["saved_map"] = LabMarkerMapSerializer(saved).data
        return Response(body, status=status.HTTP_202_ACCEPTED)
