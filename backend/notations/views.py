"""The notation API (/api/notations/): thin views over notations.services."""

from __future__ import annotations

from typing import Any

from django.db.models import Count
from django.http import HttpResponse
from django.utils.http import content_disposition_header
from drf_spectacular.types import OpenApiTypes
from drf_spectacular.utils import OpenApiParameter, extend_schema
from rest_framework import mixins, permissions, status
from rest_framework.decorators import action
from rest_framework.request import Request
from rest_framework.response import Response

from archive.errors import InvalidInput
from archive.permissions import OwnerOrStaffWrites
from archive.serializers import ErrorSerializer
from archive.views import ApiViewSet
from notations import services
from notations.serializers import (
    NotationDetailSerializer,
    NotationInputSerializer,
    NotationSerializer,
    PaletteItemSerializer,
    TranscribeInputSerializer,
)

ERROR = ErrorSerializer


class NotationViewSet(
    mixins.ListModelMixin, mixins.RetrieveModelMixin, mixins.DestroyModelMixin, ApiViewSet
):
    """Notations (舞踊譜): lanes of placed symbols that generate a motion."""

    permission_classes = [permissions.IsAuthenticatedOrReadOnly, OwnerOrStaffWrites]
    ordering_fields = ["updated_at", "created_at", "title"]
    search_fields = ["title", "description"]

    def get_queryset(self) -> Any:
        qs = (
            services.visible_notations(self.request.user)
            .select_related("owner")
            .order_by("-updated_at", "id")
        )
        if self.action == "list":
            mine = self.request.query_params.get("mine")
            if mine == "true" and self.request.user.is_authenticated:
                qs = qs.filter(owner=self.request.user)
            return qs.annotate(n_items=Count("items"))
        return qs.annotate(n_items=Count("items")).prefetch_related(
            "items__symbol__exemplar__capture", "items__primitive__capture"
        )

    def get_serializer_class(self) -> Any:
        return NotationSerializer if self.action == "list" else NotationDetailSerializer

    def _detail(self, pk: Any, code: int = 200) -> Response:
        n = self.get_queryset().get(pk=pk)
        return Response(NotationDetailSerializer(n).data, status=code)

    @extend_schema(
        parameters=[OpenApiParameter("mine", OpenApiTypes.BOOL, description="only my notations")]
    )
    def list(self, request: Request, *args: Any, **kwargs: Any) -> Response:
        return super().list(request, *args, **kwargs)

    @extend_schema(
        request=NotationInputSerializer, responses={201: NotationDetailSerializer, 400: ERROR}
    )
    def create(self, request: Request, *args: Any, **kwargs: Any) -> Response:
        data = request.data if isinstance(request.data, dict) else {}
        n = services.create_notation(request.user, data)
        return self._detail(n.pk, status.HTTP_201_CREATED)

    @extend_schema(
        request=NotationInputSerializer,
        responses={200: NotationDetailSerializer, 400: ERROR, 403: ERROR, 404: ERROR},
        description="Any of title, description, visibility, fps; `items` replaces every item.",
    )
    def partial_update(self, request: Request, *args: Any, **kwargs: Any) -> Response:
        n = self.get_object()
        data = request.data if isinstance(request.data, dict) else {}
        services.update_notation(n, request.user, data)
        return self._detail(n.pk)

    @extend_schema(
        responses={(200, "application/octet-stream"): OpenApiTypes.BINARY, 400: ERROR, 404: ERROR},
        description=(
            "The generated motion in the capture motion endpoint's format: little-endian float32,"
            " frame-major, `n_frames x n_points x 3`, metres, Y up; headers `X-Buyofu-Frames`,"
            " `X-Buyofu-Points`, `X-Buyofu-Fps`. Joint names and parents: the notation's"
            " `skeleton`. 400 when it cannot be generated (no item, an example without joint"
            " rotations)."
        ),
    )
    @action(detail=True, methods=["get"])
    def motion(self, request: Request, pk: str | None = None, **kwargs: Any) -> HttpResponse:
        g = services.generated(self.get_object())
        resp = HttpResponse(
            services.motion_bytes(g.motion), content_type="application/octet-stream"
        )
        resp["X-Buyofu-Frames"] = str(g.motion.n_frames)
        resp["X-Buyofu-Points"] = str(g.motion.n_points)
        resp["X-Buyofu-Fps"] = repr(float(g.motion.fps))
        resp["Cache-Control"] = "private, no-cache"
        return resp

    @extend_schema(
        responses={(200, "text/plain"): OpenApiTypes.BINARY, 400: ERROR, 404: ERROR},
        description=(
            "The generated motion as a BVH file (centimetres, Y up, channels Zrotation"
            " Xrotation Yrotation), as an attachment named after the title."
        ),
    )
    @action(detail=True, methods=["get"])
    def bvh(self, request: Request, pk: str | None = None, **kwargs: Any) -> HttpResponse:
        n = self.get_object()
        resp = HttpResponse(
            services.bvh_document(n).encode("ascii"), content_type="text/plain; charset=ascii"
        )
        resp["Content-Disposition"] = content_disposition_header(True, services.bvh_filename(n))
        return resp

    @extend_schema(
        parameters=[
            OpenApiParameter("part", OpenApiTypes.STR, enum=["HD", "BD", "RAM", "LAM", "LG"]),
            OpenApiParameter("q", OpenApiTypes.STR, description="in the code or a title"),
        ],
        responses={200: PaletteItemSerializer(many=True)},
        description=(
            "The symbols the requester may place on a lane (every symbol they see, at most"
            " 500), with their example and length at 30 fps; `usable` false with `refusal`"
            " for a symbol whose example has no joint rotations (a marker-only C3D capture)."
        ),
    )
    @action(detail=False, methods=["get"])
    def palette(self, request: Request, *args: Any, **kwargs: Any) -> Response:
        part = request.query_params.get("part") or None
        if part is not None and part not in ("HD", "BD", "RAM", "LAM", "LG"):
            raise InvalidInput("part", "one of HD, BD, RAM, LAM, LG")
        items = services.palette(request.user, part, request.query_params.get("q") or None)
        return Response(PaletteItemSerializer(items, many=True).data)

    @extend_schema(
        request=TranscribeInputSerializer,
        responses={201: NotationDetailSerializer, 400: ERROR, 409: ERROR},
        description=(
            "A draft notation from a capture: each primitive of its run (default: the current run)"
            " placed as its nearest confirmed symbol of the same part, or unknown beyond"
            " `threshold` (docs/scores.md)."
        ),
    )
    @action(detail=False, methods=["post"])
    def transcribe(self, request: Request, *args: Any, **kwargs: Any) -> Response:
        if not request.user.is_authenticated:
            self.permission_denied(request)
        data = request.data if isinstance(request.data, dict) else {}
        n = services.transcribe_capture(request.user, data)
        return self._detail(n.pk, status.HTTP_201_CREATED)
