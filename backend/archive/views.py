"""Thin views: parse the request, call services, serialize."""

from __future__ import annotations

from typing import Any
from uuid import UUID

from django.conf import settings
from django.db import transaction
from django.db.models import Prefetch
from django.http import FileResponse, HttpResponse, JsonResponse
from django.shortcuts import get_object_or_404
from drf_spectacular.types import OpenApiTypes
from drf_spectacular.utils import (
    OpenApiParameter,
    OpenApiResponse,
    extend_schema,
    inline_serializer,
)
from rest_framework import mixins, permissions, serializers, status, viewsets
from rest_framework.decorators import action
from rest_framework.parsers import MultiPartParser
from rest_framework.request import Request
from rest_framework.response import Response

from archive.errors import Conflict, InvalidInput, NotFound, ServiceError
from archive.exports import (
    BOUNDARY_COLUMNS,
    PRIMITIVE_COLUMNS,
    boundary_rows,
    export_document,
    file_name,
    primitive_rows,
    to_csv,
)
from archive.filters import CaptureFilter, PrimitiveFilter
from archive.ingest import create_capture, delete_capture, ingest_summary
from archive.listing import LIST_COLUMNS, list_items, visible_captures
from archive.marker_maps import check_upload_choice, upload_map_file
from archive.models import Capture, CaptureFile, Primitive, RunKind, SegmentationRun
from archive.parsers import UNSTORABLE, FormParser, JSONParser
from archive.permissions import OwnerOrStaffWrites
from archive.poses import MAX_POSES, pose_strip
from archive.runs import (
    cancel_run,
    change_part_map,
    create_manual_run,
    manual_parts_from_truth,
    set_run_label,
    start_run,
)
from archive.scoring import score_run
from archive.serializers import (
    CaptureDetailSerializer,
    CaptureSerializer,
    CaptureUpdateSerializer,
    ErrorSerializer,
    NewRunSerializer,
    PrimitiveSerializer,
    RunDetailSerializer,
    RunLabelSerializer,
    RunSerializer,
    UploadedCaptureSerializer,
    UploadSerializer,
)

ERROR = ErrorSerializer


# A record id in a URL: a UUID, with or without its dashes, in either case. Anything else
# is not a route at all and answers the API's JSON 404 (archive.errors.not_found).
UUID_PATTERN = "[0-9a-fA-F]{8}-?[0-9a-fA-F]{4}-?[0-9a-fA-F]{4}-?[0-9a-fA-F]{4}-?[0-9a-fA-F]{12}"


def _with_motion(capture: Capture) -> Capture:
    """The capture, if its positions are stored (an archive may bring a capture
    without them); otherwise a 404 that says so."""
    if not capture.motion_file:
        raise NotFound(
            f"capture {capture.id} has no stored positions (an archive can bring a capture"
            f" without them); its original file is at /api/captures/{capture.id}/file/"
        )
    return capture


def _uuid_or_none(text: str) -> UUID | None:
    """A record id from a query parameter; None (matches nothing) if it is not a UUID."""
    try:
        return UUID(text)
    except ValueError:
        return None


MAX_STRIPS = 24  # two library pages of cards


def _pose_count(request: Request) -> int:
    raw = request.query_params.get("n", "5")
    try:
        n = int(raw)
    except ValueError:
        raise InvalidInput("n", f"expected a whole number of poses; got {raw[:40]!r}") from None
    if not 1 <= n <= MAX_POSES:
        raise InvalidInput("n", f"expected 1 to {MAX_POSES} poses; got {n}")
    return n


EXPORT_PARAMETERS = [
    OpenApiParameter(
        "as",
        OpenApiTypes.STR,
        enum=["json", "csv"],
        description="json (the default) or csv; either is sent as a file to download",
    )
]


def _export(run: SegmentationRun, what: str, request: Request) -> HttpResponse:
    kind = request.query_params.get("as", "json")
    if kind not in ("json", "csv"):
        raise InvalidInput("as", f"expected json or csv; got {kind[:40]!r}")
    if kind == "csv":
        rows = boundary_rows(run) if what == "boundaries" else primitive_rows(run)
        columns = BOUNDARY_COLUMNS if what == "boundaries" else PRIMITIVE_COLUMNS
        resp = HttpResponse(to_csv(rows, columns), content_type="text/csv; charset=utf-8")
    else:
        resp = JsonResponse(export_document(run, what))
    resp["Content-Disposition"] = f'attachment; filename="{file_name(run, what, kind)}"'
    return resp


class ApiViewSet(viewsets.GenericViewSet):
    """What every API view set shares: UUID ids in its URLs, and query parameters the
    database can take (a NUL character would reach PostgreSQL as an error)."""

    lookup_value_regex = UUID_PATTERN

    def initial(self, request: Request, *args: Any, **kwargs: Any) -> None:
        super().initial(request, *args, **kwargs)
        for name, values in request.query_params.lists():
            if UNSTORABLE.search(name) or any(UNSTORABLE.search(v) for v in values):
                raise InvalidInput(name, "NUL characters are not allowed in a query parameter")


def _latest_runs() -> Prefetch:
    return Prefetch(
        "runs",
        queryset=SegmentationRun.objects.only(
            "id", "status", "kind", "method", "capture_id", "created_at"
        ).order_by("-created_at"),
        to_attr="prefetched_latest",
    )


class CaptureViewSet(
    mixins.ListModelMixin,
    mixins.RetrieveModelMixin,
    mixins.UpdateModelMixin,
    mixins.DestroyModelMixin,
    ApiViewSet,
):
    """Captures (takes). Private ones answer 404 to everyone but their owner and staff."""

    permission_classes = [permissions.IsAuthenticatedOrReadOnly, OwnerOrStaffWrites]
    filterset_class = CaptureFilter
    search_fields = [
        "title",
        "performer_name",
        "performer_romanized",
        "piece",
        "place",
        "notes",
        "original_name",
    ]
    ordering_fields = ["created_at", "title", "duration_s", "capture_date", "performer_romanized"]
    parser_classes = [JSONParser, MultiPartParser, FormParser]
    http_method_names = ["get", "post", "patch", "delete", "head", "options"]

    def get_queryset(self) -> Any:
        if self.action == "list":
            return visible_captures(self.request.user)
        return (
            visible_captures(self.request.user)
            .select_related("owner")
            .prefetch_related("tags", _latest_runs())
        )

    @extend_schema(responses={200: CaptureSerializer(many=True)})
    def list(self, request: Request, *args: Any, **kwargs: Any) -> Response:
        """The library: the same items as `CaptureSerializer`, built from plain rows.

        A list page is read with six queries whatever its size (count, the page, its
        owners, tags, each capture's latest run and its current run's primitive count) and
        serialized without per-field objects, so it stays fast on a large archive (see
        docs/benchmarks.md).
        """
        qs = self.filter_queryset(self.get_queryset())
        page = self.paginate_queryset(qs.values(*LIST_COLUMNS, "owner_id"))
        items = list_items(list(page or []))
        return self.get_paginated_response(items)

    def get_serializer_class(self) -> Any:
        if self.action == "create":
            return UploadSerializer
        return CaptureSerializer if self.action == "list" else CaptureDetailSerializer

    @extend_schema(
        request={"multipart/form-data": UploadSerializer},
        responses={
            201: inline_serializer(
                "UploadResult",
                {
                    "capture": UploadedCaptureSerializer(),
                    "summary": inline_serializer(
                        "IngestSummary",
                        {
                            "format": serializers.CharField(),
                            "fps": serializers.FloatField(),
                            "n_frames": serializers.IntegerField(),
                            "n_points": serializers.IntegerField(),
                            "source_units": serializers.CharField(),
                            "up_axis": serializers.CharField(),
                            "assumptions": serializers.ListField(child=serializers.CharField()),
                            "warnings": serializers.ListField(child=serializers.CharField()),
                            "report": serializers.CharField(
                                help_text="the URL of the whole ingest report"
                            ),
                        },
                    ),
                    "first_run": inline_serializer(
                        "FirstRun",
                        {"id": serializers.UUIDField(), "status": serializers.CharField()},
                    ),
                },
            ),
            400: OpenApiResponse(
                ERROR, description="the reader's message: file, place, what was expected"
            ),
            409: OpenApiResponse(
                ERROR,
                description="the same bytes were uploaded before (`existing` names the capture)",
            ),
            413: OpenApiResponse(
                ERROR,
                description="over the upload size limit (BUYOFU_MAX_UPLOAD_BYTES), refused"
                " while the body streams in",
            ),
            503: OpenApiResponse(
                ERROR, description="a large file's reading process was stopped; nothing stored"
            ),
            507: OpenApiResponse(
                ERROR, description="the archive's storage is full; nothing stored"
            ),
        },
    )
    def create(self, request: Request, *args: Any, **kwargs: Any) -> Response:
        """Upload a take: it is read at once; segmentation (paper defaults) runs in a worker."""
        limit = settings.BUYOFU_MAX_UPLOAD_BYTES
        upload = request.FILES.get("file")
        if upload is not None and upload.size > limit:
            raise ServiceError(
                f"{upload.name}: {upload.size} bytes is over the limit of {limit} bytes", status=413
            )
        ser = UploadSerializer(data=request.data)
        ser.is_valid(raise_exception=True)
        data = dict(ser.validated_data)
        main = data.pop("file")
        asf = data.pop("asf", None)
        markers = data.pop("markers", None)
        named = data.pop("marker_map", None)
        if named is not None:  # a named map of the lab's, kept as the capture's map file
            check_upload_choice(markers, named)
            markers, _ = upload_map_file(request.user, named)
        tags = [t for t in (data.pop("tags", "") or "").split(",") if t.strip()]
        fps = data.pop("fps", None)
        up_axis = data.pop("up_axis", None)
        units = data.pop("units", None)
        capture, run = create_capture(
            request.user,
            main,
            main.name,
            asf=asf,
            asf_name=asf.name if asf else "",
            markers=markers,
            markers_name=markers.name if markers else "",
            metadata=data,
            tags=tags,
            fps=fps,
            up_axis=up_axis,
            units=units,
        )
        capture = self.get_queryset().get(pk=capture.pk)
        body = UploadedCaptureSerializer(capture, context={"request": request}).data
        return Response(
            {
                "capture": body,
                "first_run": {"id": str(run.id), "status": run.status},
                "summary": ingest_summary(capture),
            },
            status=status.HTTP_201_CREATED,
        )

    @extend_schema(
        responses={200: OpenApiTypes.OBJECT, 404: ERROR},
        description=(
            "The ingest report: what the reader found and assumed (format, frame rate, units,"
            " up axis, rotation orders, channel layout, which points feed which part, missing"
            " samples, assumptions, warnings, and the marker map's reading for a C3D take)."
        ),
    )
    @action(detail=True, methods=["get"])
    def report(self, request: Request, pk: str | None = None, **kwargs: Any) -> Response:
        capture = self.get_object()
        return Response(capture.ingest)

    @extend_schema(
        parameters=[
            OpenApiParameter(
                "capture",
                OpenApiTypes.UUID,
                many=True,
                required=True,
                description=f"a capture's id; repeat it, up to {MAX_STRIPS} captures",
            ),
            OpenApiParameter(
                "n", OpenApiTypes.INT, description=f"how many poses, 1 to {MAX_POSES} (default 5)"
            ),
        ],
        responses={200: OpenApiTypes.OBJECT, 400: ERROR},
        description=(
            "The pose strips of several captures in one request (the library's cards):"
            " `{results: {capture id: {capture, parents, poses}}}` as `/captures/{id}/poses/`"
            " gives one. A capture you may not see, or one that does not exist, is left out"
            " (the same for both)."
        ),
    )
    @action(detail=False, methods=["get"], url_path="pose-strips")
    def pose_strips(self, request: Request, *args: Any, **kwargs: Any) -> Response:
        raw = request.query_params.getlist("capture")
        if not raw:
            raise InvalidInput("capture", "name at least one capture: ?capture=<id>&capture=<id>")
        if len(raw) > MAX_STRIPS:
            raise InvalidInput(
                "capture", f"at most {MAX_STRIPS} captures a request; got {len(raw)}"
            )
        ids = []
        for text in raw:
            cid = _uuid_or_none(text)
            if cid is None:
                raise InvalidInput("capture", f"expected a capture id (a UUID); got {text[:40]!r}")
            ids.append(cid)
        n = _pose_count(request)
        captures = visible_captures(request.user).filter(pk__in=ids)
        # a capture imported without its positions has no strip (absent from the results)
        resp = Response(
            {"results": {str(c.id): pose_strip(c, n) for c in captures if c.motion_file}}
        )
        resp["Cache-Control"] = "private, max-age=3600"
        return resp

    @extend_schema(
        parameters=[
            OpenApiParameter(
                "n", OpenApiTypes.INT, description=f"how many poses, 1 to {MAX_POSES} (default 5)"
            )
        ],
        responses={200: OpenApiTypes.OBJECT, 400: ERROR, 404: ERROR},
        description=(
            "A few poses spread over the take, seen from the front, for a thumbnail:"
            " `{capture, parents, poses: [{frame, time_s, points: [[x, y] | null, ...]}]}`"
            " (metres, x right, y up; `parents` joins the points into bones, -1 for none)."
        ),
    )
    @action(detail=True, methods=["get"])
    def poses(self, request: Request, pk: str | None = None, **kwargs: Any) -> Response:
        capture = _with_motion(self.get_object())
        resp = Response(pose_strip(capture, _pose_count(request)))
        resp["Cache-Control"] = "private, max-age=3600"
        return resp

    @extend_schema(
        request=CaptureUpdateSerializer,
        responses={200: CaptureDetailSerializer},
        description=(
            "Change metadata; a new `part_map` (roles → joints) is stored and starts a new run"
            " (its id in `new_run`). Everything is checked before anything changes: a request"
            " answered 400 changes nothing."
        ),
    )
    def partial_update(self, request: Request, *args: Any, **kwargs: Any) -> Response:
        capture = self.get_object()
        ser = CaptureUpdateSerializer(
            capture, data=request.data, partial=True, context=self.get_serializer_context()
        )
        ser.is_valid(raise_exception=True)
        new_map = "part_map" in ser.validated_data
        part_map = ser.validated_data.pop("part_map", None)
        # One transaction: the part map is checked against the skeleton before it is
        # written, and a failure anywhere leaves the capture as it was (no run is queued:
        # the worker is sent its id only when the transaction commits).
        with transaction.atomic():
            new_run = None
            if new_map:
                try:
                    new_run = change_part_map(capture, request.user, part_map)
                except ServiceError as exc:
                    if exc.status != 400 or "field" in exc.extra:
                        raise
                    raise InvalidInput("part_map", exc.message) from None
            ser.save()
        capture = self.get_queryset().get(pk=capture.pk)
        body = CaptureDetailSerializer(capture, context=self.get_serializer_context()).data
        if new_run is not None:
            body["new_run"] = {"id": str(new_run.id), "status": new_run.status}
        return Response(body)

    def perform_destroy(self, instance: Capture) -> None:
        delete_capture(instance)

    @extend_schema(
        parameters=[
            OpenApiParameter(
                "role",
                OpenApiTypes.STR,
                enum=[r.value for r in CaptureFile.Role],
                description="which original: the take (main, the default), its ASF skeleton or marker map",
            )
        ],
        responses={
            (200, "application/octet-stream"): OpenApiTypes.BINARY,
            404: OpenApiResponse(
                ERROR, description="no such capture, or it has no file of that role"
            ),
        },
    )
    @action(detail=True, methods=["get"])
    def file(self, request: Request, pk: str | None = None, **kwargs: Any) -> FileResponse:
        """The original file, byte for byte (`?role=asf` or `markers` for the others)."""
        capture = self.get_object()
        role = request.query_params.get("role", CaptureFile.Role.MAIN)
        cf = get_object_or_404(CaptureFile, capture=capture, role=role)
        resp = FileResponse(
            cf.file.open("rb"),
            as_attachment=True,
            filename=cf.original_name,
            content_type="application/octet-stream",
        )
        resp["X-Content-SHA256"] = cf.sha256
        return resp

    @extend_schema(
        responses={(200, "application/octet-stream"): OpenApiTypes.BINARY, 404: ERROR},
        description=(
            "Positions for the viewer: little-endian float32, frame-major, `n_frames x n_points x 3`,"
            " metres, Y up, NaN for a missing sample (4 bytes per channel per frame). Headers"
            " `X-Buyofu-Frames`, `X-Buyofu-Points`, `X-Buyofu-Fps`; joint names, parents and"
            " End Sites are in the capture's `skeleton`."
        ),
    )
    @action(detail=True, methods=["get"])
    def motion(self, request: Request, pk: str | None = None, **kwargs: Any) -> HttpResponse:
        capture = _with_motion(self.get_object())
        resp = FileResponse(capture.motion_file.open("rb"), content_type="application/octet-stream")
        resp["X-Buyofu-Frames"] = str(capture.n_frames)
        resp["X-Buyofu-Points"] = str(capture.n_points)
        resp["X-Buyofu-Fps"] = repr(capture.fps)
        resp["Cache-Control"] = "private, max-age=3600"
        return resp

    @extend_schema(
        methods=["post"],
        request=NewRunSerializer,
        responses={202: RunSerializer, 201: RunDetailSerializer, 400: ERROR, 404: ERROR},
        description="`{method, params}` starts an automatic run (202); `{kind: 'manual', parts: {PART: {boundaries: [...]}}}` stores a manual run (201).",
    )
    @extend_schema(methods=["get"], responses={200: RunSerializer(many=True)})
    @action(detail=True, methods=["get", "post"])
    def runs(self, request: Request, pk: str | None = None, **kwargs: Any) -> Response:
        capture = self.get_object()
        if request.method == "GET":
            qs = capture.runs.all().order_by("-created_at")
            page = self.paginate_queryset(qs)
            return self.get_paginated_response(RunSerializer(page, many=True).data)
        self.check_object_permissions(request, capture)
        ser = NewRunSerializer(data=request.data)
        ser.is_valid(raise_exception=True)
        d = ser.validated_data
        if d["kind"] == RunKind.MANUAL:
            parts = d.get("parts") or {}
            source = d.get("source", "hand")
            if d.get("truth") is not None:
                parts = manual_parts_from_truth(capture, d["truth"], d.get("truth_part", "RAM"))
                source = f"truth file {d['truth'].get('source', '')}".strip()
            run = create_manual_run(capture, request.user, parts, source=source)
            return Response(RunDetailSerializer(run).data, status=status.HTTP_201_CREATED)
        parts = d.get("parts")
        if parts is not None and not (
            isinstance(parts, list) and all(isinstance(p, str) for p in parts)
        ):
            raise InvalidInput("parts", 'expected a list of part codes such as ["RAM", "LG"]')
        run = start_run(
            capture,
            request.user,
            d.get("method") or "yukawa2004",
            d.get("params") or {},
            parts,
            d.get("part_map"),
        )
        return Response(RunSerializer(run).data, status=status.HTTP_202_ACCEPTED)


class RunViewSet(mixins.RetrieveModelMixin, ApiViewSet):
    """Segmentation runs. Their results never change (other parameters make a new run);
    the owner may name one (PATCH `label`)."""

    serializer_class = RunDetailSerializer
    permission_classes = [permissions.IsAuthenticatedOrReadOnly, OwnerOrStaffWrites]

    def get_queryset(self) -> Any:
        return (
            SegmentationRun.objects.filter(capture__in=visible_captures(self.request.user))
            .select_related("capture")
            .defer("curves")
        )

    @extend_schema(
        request=RunLabelSerializer,
        responses={200: RunSerializer, 400: ERROR, 403: ERROR, 404: ERROR},
        description='Name the run (`label`, up to 120 characters; "" removes the name). The'
        " capture's owner (or staff) only; the run's boundaries and parameters never change.",
    )
    def partial_update(self, request: Request, pk: str | None = None, **kwargs: Any) -> Response:
        run = self.get_object()  # others: 403 on a visible capture, 404 on a private one
        ser = RunLabelSerializer(data=request.data)
        ser.is_valid(raise_exception=True)
        return Response(RunSerializer(set_run_label(run, ser.validated_data["label"])).data)

    @extend_schema(request=None, responses={200: RunSerializer, 409: ERROR})
    @action(detail=True, methods=["post"])
    def cancel(self, request: Request, pk: str | None = None, **kwargs: Any) -> Response:
        run = self.get_object()
        self.check_object_permissions(request, run)
        return Response(RunSerializer(cancel_run(run)).data)

    @extend_schema(
        responses={200: OpenApiTypes.OBJECT, 409: ERROR},
        description="Feature curves per part: `{PART: {curves_fps, curves: [{point, speed, speed_step, rotation}, ...]}}`.",
    )
    @action(detail=True, methods=["get"])
    def curves(self, request: Request, pk: str | None = None, **kwargs: Any) -> Response:
        run = self.get_object()
        if run.kind == RunKind.MANUAL:
            raise Conflict("a manual run has no feature curves")
        if run.curves is None:
            raise Conflict(f"run {run.id} is {run.status}; curves come when it succeeds")
        return Response({"run": str(run.id), "parts": run.curves})

    @extend_schema(
        operation_id="runs_boundaries_download",
        parameters=EXPORT_PARAMETERS,
        responses={
            (200, "application/json"): OpenApiTypes.OBJECT,
            (200, "text/csv"): OpenApiTypes.STR,
            400: ERROR,
            404: ERROR,
            409: ERROR,
        },
        description=(
            "The run's boundaries to download: one row per boundary, columns part, frame (0-based"
            " at the capture's rate, a new primitive starts there), time_s, cases (`3+5`; 0 for"
            " a manual boundary), filled (in a bridged gap). JSON: `{run, capture, kind,"
            " method, fps, convention, unavailable: {PART: reason}, boundaries: [rows]}`."
            " 409 while the run has not succeeded."
        ),
    )
    @action(detail=True, methods=["get"], url_path="boundaries")
    def boundaries(self, request: Request, pk: str | None = None, **kwargs: Any) -> HttpResponse:
        return _export(self.get_object(), "boundaries", request)

    @extend_schema(
        operation_id="runs_primitives_download",
        parameters=EXPORT_PARAMETERS,
        responses={
            (200, "application/json"): OpenApiTypes.OBJECT,
            (200, "text/csv"): OpenApiTypes.STR,
            400: ERROR,
            404: ERROR,
            409: ERROR,
        },
        description=(
            "The run's primitives to download: part, index, start_frame, end_frame (exclusive),"
            " start_s, end_s, duration_s. JSON: as for boundaries, with `primitives: [rows]`."
            " 409 while the run has not succeeded."
        ),
    )
    @action(detail=True, methods=["get"], url_path="primitives")
    def primitives(self, request: Request, pk: str | None = None, **kwargs: Any) -> HttpResponse:
        return _export(self.get_object(), "primitives", request)

    @extend_schema(
        parameters=[
            OpenApiParameter(
                "against",
                OpenApiTypes.UUID,
                required=True,
                description="a manual run of the same capture",
            ),
            OpenApiParameter(
                "tolerance",
                OpenApiTypes.FLOAT,
                description="matching tolerance in seconds (default 1/3 s = 10 frames at 30 fps)",
            ),
        ],
        responses={200: OpenApiTypes.OBJECT, 400: ERROR, 404: ERROR, 409: ERROR},
        description="C_n, E_n, N_d/N_c and one-to-one precision, recall, F1, mean offset per part (scored in 30 fps frames as the paper does).",
    )
    @action(detail=True, methods=["get"])
    def score(self, request: Request, pk: str | None = None, **kwargs: Any) -> Response:
        run = self.get_object()
        against_id = request.query_params.get("against")
        if not against_id:
            raise InvalidInput("against", "the id of a manual run is required (query parameter)")
        against = self.get_queryset().filter(pk=_uuid_or_none(against_id)).first()
        if against is None:
            raise NotFound(f"against={against_id}: no such run")
        raw = request.query_params.get("tolerance", "")
        try:
            tol = float(raw) if raw else settings.BUYOFU_SCORE_DEFAULT_TOLERANCE_S
        except ValueError:
            raise InvalidInput("tolerance", f"expected seconds, a number; got {raw!r}") from None
        if not 0 <= tol <= 10:
            raise InvalidInput("tolerance", "expected 0 to 10 seconds")
        return Response(score_run(run, against, tol))


class PrimitiveViewSet(mixins.ListModelMixin, ApiViewSet):
    """Primitives, filterable by capture, run, part, duration and a time window."""

    serializer_class = PrimitiveSerializer
    filterset_class = PrimitiveFilter
    ordering_fields = ["start_s", "duration_s", "part"]
    search_fields: list[str] = []

    def get_queryset(self) -> Any:
        return (
            Primitive.objects.filter(capture__in=visible_captures(self.request.user))
            .select_related("capture", "symbol_member__symbol")
            .order_by("capture_id", "run_id", "part", "index")
        )
