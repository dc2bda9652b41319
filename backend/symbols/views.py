"""Thin views over ``symbols.services``, ``symbols.suggestions`` and ``symbols.similar``."""

from __future__ import annotations

from typing import Any

from django.db.models import Q
from django.utils.translation import gettext as _
from drf_spectacular.types import OpenApiTypes
from drf_spectacular.utils import OpenApiParameter, OpenApiResponse, extend_schema
from rest_framework import permissions, status
from rest_framework.decorators import action
from rest_framework.request import Request
from rest_framework.response import Response
from rest_framework.views import APIView

from archive.errors import InvalidInput, NotFound
from archive.listing import visible_captures
from archive.models import GENRE_CODE, Primitive
from archive.serializers import ErrorSerializer, PrimitiveSerializer
from archive.views import UUID_PATTERN, ApiViewSet
from buyofu.body import PARTS
from symbols import services, similar, suggestions, working
from symbols.serializers import (
    ConfirmSerializer,
    MembersChangeSerializer,
    MergeSerializer,
    NewSuggestionSerializer,
    NewSymbolSerializer,
    SimilarItemSerializer,
    SplitSerializer,
    SuggestionSerializer,
    SuggestionUpdateSerializer,
    SymbolEventSerializer,
    SymbolSerializer,
    SymbolUpdateSerializer,
    visible_primitive_map,
)

ERROR = ErrorSerializer
ORDERINGS = {"code", "-code", "created_at", "-created_at", "updated_at", "-updated_at", "part"}
ORDERINGS |= {"-part", "n_members", "-n_members", "title_en", "-title_en", "title_ja", "-title_ja"}
MAX_K = 100


def _valid(serializer_class: Any, data: Any) -> dict[str, Any]:
    ser = serializer_class(data=data)
    ser.is_valid(raise_exception=True)
    return dict(ser.validated_data)


def _ids(values: list[Any]) -> list[str]:
    return [str(v) for v in values]


LIST_PARAMETERS = [
    OpenApiParameter("part", OpenApiTypes.STR, description="a part code (RAM, LG, ...)"),
    OpenApiParameter("q", OpenApiTypes.STR, description="in the code or a title"),
    OpenApiParameter("genre", OpenApiTypes.STR, description="a member's genre code or under it"),
    OpenApiParameter("performer", OpenApiTypes.STR, description="a member's performer"),
    OpenApiParameter("capture", OpenApiTypes.UUID, description="with a member in this capture"),
    OpenApiParameter("ordering", OpenApiTypes.STR, description=", ".join(sorted(ORDERINGS))),
]


class SymbolViewSet(ApiViewSet):
    """Buyo-fu symbols: seen as captures are (owner, internal, public), changed by their
    owner or staff, every change in the history."""

    permission_classes = [permissions.IsAuthenticatedOrReadOnly]
    serializer_class = SymbolSerializer
    filter_backends: list[Any] = []
    queryset = services.Symbol.objects.none()

    def _symbol(self, pk: Any) -> services.Symbol:
        return services.get_symbol(
            self.request.user, pk, write=self.request.method not in permissions.SAFE_METHODS
        )

    def _out(self, symbol: services.Symbol, code: int = 200) -> Response:
        return Response(
            SymbolSerializer(symbol, context={"request": self.request}).data, status=code
        )

    @extend_schema(parameters=LIST_PARAMETERS, responses={200: SymbolSerializer(many=True)})
    def list(self, request: Request) -> Response:
        user = request.user
        qs = services.visible_symbols(user).select_related("owner")
        p = request.query_params
        if p.get("part"):
            if p["part"] not in PARTS:
                raise InvalidInput(
                    "part", _("expected one of %(choices)s") % {"choices": ", ".join(PARTS)}
                )
            qs = qs.filter(part=p["part"])
        if p.get("q"):
            q = p["q"]
            qs = qs.filter(
                Q(code__icontains=q) | Q(title_ja__icontains=q) | Q(title_en__icontains=q)
            )
        member_filter = Q()
        if p.get("genre"):
            g = p["genre"]
            if not GENRE_CODE.fullmatch(g):
                raise InvalidInput("genre", _("a dotted genre code such as 1.6.40"))
            member_filter &= Q(members__primitive__capture__genre=g) | Q(
                members__primitive__capture__genre__startswith=g + "."
            )
        if p.get("performer"):
            who = p["performer"]
            member_filter &= Q(members__primitive__capture__performer_name__icontains=who) | Q(
                members__primitive__capture__performer_romanized__icontains=who
            )
        if p.get("capture"):
            cid = services._uuid(p["capture"])
            if cid is None:
                raise InvalidInput("capture", _("not a capture id"))
            member_filter &= Q(members__primitive__capture_id=cid)
        if member_filter:
            seen = visible_captures(user).values("pk")
            qs = qs.filter(member_filter, members__primitive__capture__in=seen).distinct()
        qs = services.with_member_counts(qs, user)
        ordering = p.get("ordering") or "code"
        if ordering not in ORDERINGS:
            raise InvalidInput(
                "ordering",
                _("expected one of %(choices)s") % {"choices": ", ".join(sorted(ORDERINGS))},
            )
        qs = qs.order_by(ordering, "id")
        page = self.paginate_queryset(qs)
        items = list(page or [])
        ctx = {
            "request": request,
            "exemplars": visible_primitive_map(
                user, [s.exemplar_id for s in items if s.exemplar_id]
            ),
        }
        return self.get_paginated_response(SymbolSerializer(items, many=True, context=ctx).data)

    @extend_schema(
        request=NewSymbolSerializer,
        responses={201: SymbolSerializer, 400: ERROR, 401: ERROR, 409: ERROR},
        description="A symbol made by hand (confirmed at once; `created` in its history).",
    )
    def create(self, request: Request) -> Response:
        d = _valid(NewSymbolSerializer, request.data)
        symbol = services.create_symbol(
            request.user,
            d.pop("part"),
            _ids(d.pop("members")),
            exemplar=d.pop("exemplar", None),
            code=d.pop("code", None),
            visibility=d.pop("visibility"),
            **d,
        )
        return self._out(symbol, status.HTTP_201_CREATED)

    @extend_schema(responses={200: SymbolSerializer, 404: ERROR})
    def retrieve(self, request: Request, pk: str | None = None) -> Response:
        return self._out(self._symbol(pk))

    @extend_schema(
        request=SymbolUpdateSerializer,
        responses={200: SymbolSerializer, 400: ERROR, 401: ERROR, 404: ERROR},
        description="Change the code, titles, descriptions, exemplar or visibility"
        " (`renamed` / `edited` in the history).",
    )
    def partial_update(self, request: Request, pk: str | None = None) -> Response:
        symbol = self._symbol(pk)
        d = _valid(SymbolUpdateSerializer, request.data)
        if "exemplar" in d:
            d["exemplar"] = str(d["exemplar"])
        return self._out(services.update_symbol(request.user, symbol, d))

    @extend_schema(responses={204: None, 401: ERROR, 404: ERROR})
    def destroy(self, request: Request, pk: str | None = None) -> Response:
        services.delete_symbol(request.user, self._symbol(pk))
        return Response(status=status.HTTP_204_NO_CONTENT)

    @extend_schema(
        methods=["get"],
        responses={200: PrimitiveSerializer(many=True), 404: ERROR},
        description="The members the reader may see.",
    )
    @extend_schema(
        methods=["post"],
        request=MembersChangeSerializer,
        responses={200: SymbolSerializer, 400: ERROR, 401: ERROR, 404: ERROR, 409: ERROR},
        description="Add primitives (one in another symbol is moved) and remove members.",
    )
    @action(detail=True, methods=["get", "post"])
    def members(self, request: Request, pk: str | None = None) -> Response:
        symbol = self._symbol(pk)
        if request.method == "GET":
            qs = (
                Primitive.objects.filter(
                    symbol_member__symbol=symbol, capture__in=visible_captures(request.user)
                )
                .select_related("capture", "symbol_member__symbol")
                .order_by("capture_id", "run_id", "index")
            )
            page = self.paginate_queryset(qs)
            ser = PrimitiveSerializer(page, many=True, context={"request": request})
            return self.get_paginated_response(ser.data)
        d = _valid(MembersChangeSerializer, request.data)
        out = services.change_members(request.user, symbol, _ids(d["add"]), _ids(d["remove"]))
        return self._out(out)

    @extend_schema(
        request=SplitSerializer,
        responses={201: SymbolSerializer, 400: ERROR, 401: ERROR, 404: ERROR, 409: ERROR},
        description="Move some members into a new symbol (answered); `split` on both.",
    )
    @action(detail=True, methods=["post"])
    def split(self, request: Request, pk: str | None = None) -> Response:
        symbol = self._symbol(pk)
        d = _valid(SplitSerializer, request.data)
        new = services.split_symbol(request.user, symbol, _ids(d.pop("members")), **d)
        return self._out(new, status.HTTP_201_CREATED)

    @extend_schema(
        request=MergeSerializer,
        responses={200: SymbolSerializer, 400: ERROR, 401: ERROR, 404: ERROR},
        description="Move the other symbol's members here and delete it; `merged` on both.",
    )
    @action(detail=True, methods=["post"])
    def merge(self, request: Request, pk: str | None = None) -> Response:
        symbol = self._symbol(pk)
        d = _valid(MergeSerializer, request.data)
        return self._out(services.merge_symbols(request.user, symbol, str(d["other"])))

    @extend_schema(responses={200: SymbolEventSerializer(many=True), 404: ERROR})
    @action(detail=True, methods=["get"])
    def history(self, request: Request, pk: str | None = None) -> Response:
        symbol = self._symbol(pk)
        events = services.history(symbol.id)
        return Response(SymbolEventSerializer(events, many=True).data)


class SuggestionViewSet(ApiViewSet):
    """Suggested symbols: a worker's clustering of one part's primitives, its owner's."""

    permission_classes = [permissions.IsAuthenticated]
    serializer_class = SuggestionSerializer
    filter_backends: list[Any] = []
    queryset = suggestions.Suggestion.objects.none()

    def _out(self, s: Any, code: int = 200, with_result: bool = True) -> Response:
        ctx = {"request": self.request, "with_result": with_result}
        return Response(SuggestionSerializer(s, context=ctx).data, status=code)

    @extend_schema(
        responses={200: SuggestionSerializer(many=True), 401: ERROR},
        description="My suggestions, newest first (`result` is null here: read one for it).",
    )
    def list(self, request: Request) -> Response:
        qs = suggestions.mine(request.user).order_by("-created_at")
        page = self.paginate_queryset(qs)
        ctx = {"request": request, "with_result": False}
        return self.get_paginated_response(SuggestionSerializer(page, many=True, context=ctx).data)

    @extend_schema(
        request=NewSuggestionSerializer,
        responses={202: SuggestionSerializer, 400: ERROR, 401: ERROR},
        description="Queue a clustering (a worker runs it); one run per capture, default"
        " its current run. The number of symbols is chosen by the method unless given.",
    )
    def create(self, request: Request) -> Response:
        d = _valid(NewSuggestionSerializer, request.data)
        runs = {str(k): str(v) for k, v in (d.get("runs") or {}).items()}
        s = suggestions.start_suggestion(
            request.user,
            d["part"],
            _ids(d["captures"]),
            runs=runs or None,
            method=d.get("method"),
            n_symbols=d.get("n_symbols"),
        )
        return self._out(s, status.HTTP_202_ACCEPTED, with_result=False)

    @extend_schema(responses={200: SuggestionSerializer, 401: ERROR, 404: ERROR})
    def retrieve(self, request: Request, pk: str | None = None) -> Response:
        return self._out(suggestions.get_suggestion(request.user, pk))

    @extend_schema(
        request=SuggestionUpdateSerializer,
        responses={200: SuggestionSerializer, 400: ERROR, 401: ERROR, 404: ERROR, 409: ERROR},
        description="Store the curator's working copy of the clusters (split, merged, members"
        " moved, named before confirming), or reset it with `working: null`; `result` stays"
        " the method's. 409 when `revision` is not the current `working_revision` (another"
        " browser saved since) or the suggestion has not succeeded.",
    )
    def partial_update(self, request: Request, pk: str | None = None) -> Response:
        s = suggestions.get_suggestion(request.user, pk)
        if not isinstance(request.data, dict) or "working" not in request.data:
            raise InvalidInput("working", _("expected {clusters, unassigned}, or null to reset"))
        _valid(SuggestionUpdateSerializer, request.data)  # the shape; working.py the sense
        saved = working.save_working(
            request.user, s, request.data["working"], request.data.get("revision")
        )
        return self._out(saved)

    @extend_schema(
        request=None, responses={200: SuggestionSerializer, 401: ERROR, 404: ERROR, 409: ERROR}
    )
    @action(detail=True, methods=["post"])
    def cancel(self, request: Request, pk: str | None = None) -> Response:
        s = suggestions.get_suggestion(request.user, pk)
        return self._out(suggestions.cancel_suggestion(s), with_result=False)

    @extend_schema(
        request=ConfirmSerializer,
        responses={201: SymbolSerializer, 400: ERROR, 401: ERROR, 404: ERROR, 409: ERROR},
        description="Make a cluster a symbol (`confirmed` in its history): a cluster of the"
        " working copy by its key (`draft`), or a suggested cluster by its index (`cluster`).",
    )
    @action(detail=True, methods=["post"])
    def confirm(self, request: Request, pk: str | None = None) -> Response:
        s = suggestions.get_suggestion(request.user, pk)
        d = _valid(ConfirmSerializer, request.data)
        if "members" in d:
            d["members"] = _ids(d["members"])
        symbol = suggestions.confirm(request.user, s, d)
        return Response(
            SymbolSerializer(symbol, context={"request": request}).data,
            status=status.HTTP_201_CREATED,
        )


class SimilarView(APIView):
    """The primitives most similar to one (same part, the reader's visible captures)."""

    permission_classes = [permissions.AllowAny]

    @extend_schema(
        parameters=[
            OpenApiParameter(
                "k", OpenApiTypes.INT, description=f"how many, 1 to {MAX_K} (default 20)"
            )
        ],
        responses={
            200: SimilarItemSerializer(many=True),
            400: ERROR,
            404: OpenApiResponse(
                ERROR, description="no such primitive, or one the reader may not see"
            ),
        },
        description="Nearest first, by the exact distance, among the candidates of the part's"
        " approximate nearest-neighbour index (docs/symbol-records.md).",
    )
    def get(self, request: Request, pk: str) -> Response:
        primitive = (
            services.visible_primitives(request.user)
            .filter(pk=services._uuid(pk))
            .select_related("run", "capture")
            .first()
        )
        if primitive is None:
            raise NotFound(_("no such primitive"))
        raw = request.query_params.get("k", "20")
        try:
            k = int(raw)
        except ValueError:
            k = 0
        if not 1 <= k <= MAX_K:
            raise InvalidInput("k", _("expected a whole number, 1 to %(n)d") % {"n": MAX_K})
        found = similar.similar(request.user, primitive, k)
        # one serializer for the list: its fields are bound once, not once per primitive
        rows = PrimitiveSerializer([p for p, _ in found], many=True, context={"request": request})
        return Response(
            [
                {"primitive": row, "distance": d}
                for row, (_, d) in zip(rows.data, found, strict=True)
            ]
        )


SIMILAR_ROUTE = rf"^primitives/(?P<pk>{UUID_PATTERN})/similar/$"
