from __future__ import annotations

from typing import Any

from drf_spectacular.utils import extend_schema_field
from rest_framework import serializers

from archive.listing import visible_captures
from archive.models import Primitive, Visibility
from archive.serializers import PrimitiveSerializer
from symbols.models import Suggestion, Symbol, SymbolEvent


def visible_primitive_map(user: Any, ids: list[Any]) -> dict[str, Primitive]:
    """``{id: primitive}`` for those of ``ids`` the user may see, in one query."""
    if not ids:
        return {}
    qs = Primitive.objects.filter(pk__in=ids, capture__in=visible_captures(user)).select_related(
        "capture", "symbol_member__symbol"
    )
    return {str(p.pk): p for p in qs}


class SymbolSerializer(serializers.ModelSerializer):
    owner = serializers.CharField(source="owner.username", read_only=True)
    exemplar = serializers.SerializerMethodField()
    n_members = serializers.SerializerMethodField()

    class Meta:
        model = Symbol
        fields = [
            "id",
            "code",
            "code_edited",
            "part",
            "title_ja",
            "title_en",
            "description_ja",
            "description_en",
            "exemplar",
            "n_members",
            "owner",
            "visibility",
            "suggestion",
            "created_at",
            "updated_at",
        ]
        read_only_fields = fields

    @extend_schema_field(PrimitiveSerializer(allow_null=True))
    def get_exemplar(self, obj: Symbol) -> dict[str, Any] | None:
        """The canonical example, if the reader may see its capture."""
        seen = self.context.get("exemplars")
        if seen is None:
            seen = visible_primitive_map(self.context["request"].user, [obj.exemplar_id])
        p = seen.get(str(obj.exemplar_id)) if obj.exemplar_id else None
        return PrimitiveSerializer(p, context=self.context).data if p else None

    def get_n_members(self, obj: Symbol) -> int:
        """Members the reader may see."""
        n = getattr(obj, "n_members", None)
        if n is None:
            user = self.context["request"].user
            n = obj.members.filter(primitive__capture__in=visible_captures(user)).count()
        return int(n)


class NewSymbolSerializer(serializers.Serializer):
    part = serializers.CharField(help_text="HD, BD, RAM, LAM or LG")
    members = serializers.ListField(child=serializers.UUIDField(), help_text="primitive ids")
    exemplar = serializers.UUIDField(
        required=False, help_text="one of the members (default the first)"
    )
    code = serializers.CharField(
        required=False,
        allow_blank=True,
        max_length=255,
        help_text="default: derived (docs/symbol-records.md)",
    )
    title_ja = serializers.CharField(required=False, allow_blank=True, max_length=255)
    title_en = serializers.CharField(required=False, allow_blank=True, max_length=255)
    description_ja = serializers.CharField(required=False, allow_blank=True)
    description_en = serializers.CharField(required=False, allow_blank=True)
    visibility = serializers.ChoiceField(choices=Visibility.choices, default=Visibility.INTERNAL)


class SymbolUpdateSerializer(serializers.Serializer):
    code = serializers.CharField(required=False, max_length=255)
    title_ja = serializers.CharField(required=False, allow_blank=True, max_length=255)
    title_en = serializers.CharField(required=False, allow_blank=True, max_length=255)
    description_ja = serializers.CharField(required=False, allow_blank=True)
    description_en = serializers.CharField(required=False, allow_blank=True)
    exemplar = serializers.UUIDField(required=False)
    visibility = serializers.ChoiceField(choices=Visibility.choices, required=False)


class MembersChangeSerializer(serializers.Serializer):
    add = serializers.ListField(child=serializers.UUIDField(), required=False, default=list)
    remove = serializers.ListField(child=serializers.UUIDField(), required=False, default=list)


class SplitSerializer(serializers.Serializer):
    members = serializers.ListField(
        child=serializers.UUIDField(), help_text="the members that go to the new symbol"
    )
    code = serializers.CharField(required=False, allow_blank=True, max_length=255)
    title_ja = serializers.CharField(required=False, allow_blank=True, max_length=255)
    title_en = serializers.CharField(required=False, allow_blank=True, max_length=255)


class MergeSerializer(serializers.Serializer):
    other = serializers.UUIDField(help_text="the symbol merged into this one (and deleted)")


class SymbolEventSerializer(serializers.ModelSerializer):
    actor = serializers.CharField(source="actor.username", allow_null=True, default=None)
    symbol = serializers.UUIDField(source="symbol_uuid")

    class Meta:
        model = SymbolEvent
        fields = ["id", "symbol", "kind", "actor", "at", "data"]
        read_only_fields = fields


class NewSuggestionSerializer(serializers.Serializer):
    part = serializers.CharField(help_text="HD, BD, RAM, LAM or LG")
    captures = serializers.ListField(child=serializers.UUIDField(), min_length=1)
    runs = serializers.DictField(
        child=serializers.UUIDField(),
        required=False,
        help_text="{capture id: run id} for captures not clustered from their current run",
    )
    method = serializers.CharField(required=False, help_text="a clustering method's name")
    n_symbols = serializers.IntegerField(
        required=False, allow_null=True, help_text="override the number the method chooses"
    )


class ConfirmSerializer(serializers.Serializer):
    draft = serializers.CharField(
        required=False,
        max_length=64,
        help_text="a cluster of the working copy by its key (c2, c2.1): its stored members,"
        " exemplar and names; instead of `cluster`",
    )
    revision = serializers.IntegerField(
        required=False, help_text="with `draft`: the working copy's revision it was read at"
    )
    cluster = serializers.IntegerField(
        min_value=0, required=False, help_text="a suggested cluster by its index"
    )
    members = serializers.ListField(
        child=serializers.UUIDField(),
        required=False,
        help_text="with `cluster`; default: the cluster's members (the curator may move"
        " some in or out)",
    )
    code = serializers.CharField(required=False, allow_blank=True, max_length=255)
    title_ja = serializers.CharField(required=False, allow_blank=True, max_length=255)
    title_en = serializers.CharField(required=False, allow_blank=True, max_length=255)


class ClusterSerializer(serializers.Serializer):
    index = serializers.IntegerField()
    exemplar = PrimitiveSerializer(allow_null=True)
    members = PrimitiveSerializer(many=True)
    confirmed_symbol = serializers.UUIDField(allow_null=True)


class SuggestionResultSerializer(serializers.Serializer):
    n_symbols = serializers.IntegerField()
    n_primitives = serializers.IntegerField()
    clusters = ClusterSerializer(many=True)
    unassigned = PrimitiveSerializer(many=True)


class WorkingClusterSerializer(serializers.Serializer):
    key = serializers.CharField(help_text="c<index> for a suggested cluster, c2.1 ... split off it")
    cluster = serializers.IntegerField(help_text="the suggested cluster it came from")
    members = PrimitiveSerializer(many=True, help_text="empty once confirmed (the symbol's)")
    exemplar = PrimitiveSerializer(allow_null=True)
    symbol = serializers.UUIDField(allow_null=True, help_text="the symbol it was confirmed as")
    code = serializers.CharField(allow_blank=True, help_text="named before confirming")
    title_ja = serializers.CharField(allow_blank=True)
    title_en = serializers.CharField(allow_blank=True)


class WorkingCopySerializer(serializers.Serializer):
    edited_at = serializers.DateTimeField(allow_null=True)
    edited_by = serializers.CharField(allow_null=True)
    clusters = WorkingClusterSerializer(many=True)
    unassigned = PrimitiveSerializer(many=True)


class WorkingClusterInSerializer(serializers.Serializer):
    key = serializers.CharField(max_length=64, help_text="c2, c2.1, ...; unique")
    cluster = serializers.IntegerField(min_value=0)
    members = serializers.ListField(child=serializers.UUIDField(), required=False, default=list)
    exemplar = serializers.UUIDField(required=False, allow_null=True)
    symbol = serializers.UUIDField(required=False, allow_null=True)
    code = serializers.CharField(required=False, allow_blank=True, max_length=255)
    title_ja = serializers.CharField(required=False, allow_blank=True, max_length=255)
    title_en = serializers.CharField(required=False, allow_blank=True, max_length=255)


class WorkingCopyInSerializer(serializers.Serializer):
    clusters = WorkingClusterInSerializer(many=True)
    unassigned = serializers.ListField(child=serializers.UUIDField(), required=False, default=list)


class SuggestionUpdateSerializer(serializers.Serializer):
    working = WorkingCopyInSerializer(
        allow_null=True,
        help_text="the whole working copy (primitive and symbol ids), or null: back to the"
        " method's suggestion",
    )
    revision = serializers.IntegerField(
        required=False,
        help_text="the `working_revision` this edit was made on: 409 if another came since",
    )


class SuggestionSerializer(serializers.ModelSerializer):
    result = serializers.SerializerMethodField()
    working = serializers.SerializerMethodField()
    runs = serializers.SerializerMethodField()

    class Meta:
        model = Suggestion
        fields = [
            "id",
            "status",
            "progress",
            "error",
            "part",
            "method",
            "method_version",
            "params",
            "n_symbols",
            "runs",
            "attempts",
            "created_at",
            "started_at",
            "finished_at",
            "timings",
            "result",
            "working",
            "working_revision",
        ]
        read_only_fields = fields

    def get_runs(self, obj: Suggestion) -> dict[str, str]:
        """{capture id: run id}: the run whose primitives were clustered, per capture."""
        return dict((obj.params or {}).get("runs", {}))

    @extend_schema_field(SuggestionResultSerializer(allow_null=True))
    def get_result(self, obj: Suggestion) -> dict[str, Any] | None:
        """The clusters with their primitives; only those the reader may see (a capture
        made private since is left out)."""
        if not obj.result or not self.context.get("with_result", True):
            return None
        res = obj.result
        ids = [i for c in res.get("clusters", []) for i in c["members"]]
        ids += list(res.get("unassigned", []))
        seen = self._seen(obj)
        ctx = self.context

        def items(pks: list[str]) -> list[dict[str, Any]]:
            return [PrimitiveSerializer(seen[i], context=ctx).data for i in pks if i in seen]

        clusters = []
        for c in res.get("clusters", []):
            ex = seen.get(c.get("exemplar") or "")
            clusters.append(
                {
                    "index": c["index"],
                    "exemplar": PrimitiveSerializer(ex, context=ctx).data if ex else None,
                    "members": items(c["members"]),
                    "confirmed_symbol": c.get("confirmed_symbol"),
                }
            )
        return {
            "n_symbols": res.get("n_symbols", len(clusters)),
            "n_primitives": res.get("n_primitives", len(ids)),
            "clusters": clusters,
            "unassigned": items(list(res.get("unassigned", []))),
        }

    def _seen(self, obj: Suggestion) -> dict[str, Primitive]:
        """The suggestion's primitives the reader may see, one query for both fields (a
        working copy holds only primitives of the result)."""
        cache = self.context.setdefault("_seen", {})
        if obj.pk not in cache:
            res = obj.result or {}
            ids = [i for c in res.get("clusters", []) for i in c["members"]]
            ids += list(res.get("unassigned", []))
            cache[obj.pk] = visible_primitive_map(self.context["request"].user, ids)
        return cache[obj.pk]

    @extend_schema_field(WorkingCopySerializer(allow_null=True))
    def get_working(self, obj: Suggestion) -> dict[str, Any] | None:
        """The curator's working copy of the clusters (null: not edited, the clusters are
        the result's); only the primitives the reader may see."""
        if obj.working is None or not self.context.get("with_result", True):
            return None
        seen = self._seen(obj)
        ctx = self.context

        def one(pk: str | None) -> dict[str, Any] | None:
            p = seen.get(pk or "")
            return PrimitiveSerializer(p, context=ctx).data if p else None

        clusters = []
        for c in obj.working.get("clusters", []):
            clusters.append(
                {
                    **{k: c.get(k) or "" for k in ("code", "title_ja", "title_en")},
                    "key": c["key"],
                    "cluster": c["cluster"],
                    "symbol": c.get("symbol"),
                    "exemplar": one(c.get("exemplar")),
                    "members": [one(m) for m in c["members"] if m in seen],
                }
            )
        return {
            "edited_at": obj.working_edited_at,
            "edited_by": obj.working_edited_by.username if obj.working_edited_by else None,
            "clusters": clusters,
            "unassigned": [one(m) for m in obj.working.get("unassigned", []) if m in seen],
        }


class SimilarItemSerializer(serializers.Serializer):
    primitive = PrimitiveSerializer()
    distance = serializers.FloatField(help_text="the exact distance (body sizes, RMS per sample)")
