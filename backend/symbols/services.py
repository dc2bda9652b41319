"""Symbols: who sees them, and every change a curator makes, each one written to the
symbol's history (``SymbolEvent``) in the same transaction.

Permissions follow the captures (``archive.listing.visible_captures``): a symbol is seen
as a capture of the same visibility would be, and it shows its reader only the members
(and the exemplar) whose captures that reader may see. Only the symbol's owner, or staff,
change it; a primitive the actor may not see is answered as a missing one.
"""

from __future__ import annotations

from collections import defaultdict
from typing import Any
from uuid import UUID

from django.db import transaction
from django.db.models import Count, Q, QuerySet
from django.utils.translation import gettext as _

from archive.errors import Conflict, InvalidInput, NotFound
from archive.listing import visible, visible_captures
from archive.models import Primitive, Visibility
from buyofu.body import PARTS
from symbols.codes import check_code, derive_code
from symbols.models import Suggestion, Symbol, SymbolEvent, SymbolMember

Kind = SymbolEvent.Kind
TEXT_FIELDS = ("title_ja", "title_en", "description_ja", "description_en")
RENAMING = ("code", "title_ja", "title_en")


def _user(user: Any) -> Any:
    return user if user is not None and user.is_authenticated else None


def visible_symbols(user: Any) -> QuerySet[Symbol]:
    """The symbols ``user`` may read, as for captures (``archive.listing.visible``)."""
    return visible(Symbol.objects.all(), user)


def visible_primitives(user: Any) -> QuerySet[Primitive]:
    return Primitive.objects.filter(capture__in=visible_captures(user))


def with_member_counts(qs: QuerySet[Symbol], user: Any) -> QuerySet[Symbol]:
    """``n_members``: the members the reader may see, counted in the list's one query."""
    seen = visible_captures(user).values("pk")
    return qs.annotate(
        n_members=Count("members", filter=Q(members__primitive__capture__in=seen), distinct=True)
    )


def may_change(user: Any, symbol: Symbol) -> bool:
    u = _user(user)
    return bool(u and (u.is_staff or symbol.owner_id == u.id))


def get_symbol(user: Any, pk: Any, *, write: bool = False) -> Symbol:
    """A symbol the user may see (and, with ``write``, change); 404 otherwise, the same
    answer as for a symbol that does not exist."""
    symbol = visible_symbols(user).filter(pk=_uuid(pk)).first() if _uuid(pk) else None
    if symbol is None or (write and not may_change(user, symbol)):
        raise NotFound(_("no such symbol"))
    return symbol


def _uuid(value: Any) -> UUID | None:
    try:
        return value if isinstance(value, UUID) else UUID(str(value))
    except (TypeError, ValueError, AttributeError):
        return None


def record(symbol: Symbol, kind: str, actor: Any, **data: Any) -> SymbolEvent:
    return SymbolEvent.objects.create(
        symbol=symbol, symbol_uuid=symbol.id, kind=kind, actor=_user(actor), data=data
    )


def history(symbol_id: Any) -> QuerySet[SymbolEvent]:
    return SymbolEvent.objects.filter(symbol_uuid=symbol_id).select_related("actor")


def check_part(part: Any, field: str = "part") -> str:
    if part not in PARTS:
        raise InvalidInput(
            field, _("expected one of the part codes %(parts)s") % {"parts": ", ".join(PARTS)}
        )
    return str(part)


def check_visibility(value: Any, field: str = "visibility") -> str:
    if value not in Visibility.values:
        raise InvalidInput(
            field, _("expected one of %(choices)s") % {"choices": ", ".join(Visibility.values)}
        )
    return str(value)


def primitives_for(user: Any, ids: Any, field: str, part: str | None = None) -> list[Primitive]:
    """The primitives ``ids`` names, in that order, each visible to ``user`` and of
    ``part``; InvalidInput naming ``field.i`` otherwise (an invisible one is "no such")."""
    if not isinstance(ids, list):
        raise InvalidInput(field, _("expected a list of primitive ids"))
    wanted: list[UUID] = []
    for i, raw in enumerate(ids):
        pk = _uuid(raw)
        if pk is None:
            raise InvalidInput(f"{field}.{i}", _("not a primitive id: %(v)r") % {"v": raw})
        if pk in wanted:
            raise InvalidInput(f"{field}.{i}", _("primitive %(id)s is listed twice") % {"id": pk})
        wanted.append(pk)
    found = {
        p.pk: p for p in visible_primitives(user).filter(pk__in=wanted).select_related("capture")
    }
    out = []
    for i, pk in enumerate(wanted):
        p = found.get(pk)
        if p is None:
            raise InvalidInput(f"{field}.{i}", _("no such primitive: %(id)s") % {"id": pk})
        if part is not None and p.part != part:
            raise InvalidInput(
                f"{field}.{i}",
                _("primitive %(id)s is of part %(p)s; the symbol's part is %(s)s")
                % {"id": pk, "p": p.part, "s": part},
            )
        out.append(p)
    return out


def _attach(symbol: Symbol, prims: list[Primitive], actor: Any) -> None:
    """Make ``prims`` members of ``symbol``; a primitive in another symbol is moved (a
    ``member_removed`` event on that one), so a primitive stays in at most one symbol."""
    if not prims:
        return
    current = {
        m.primitive_id: m
        for m in SymbolMember.objects.select_for_update()
        .filter(primitive__in=prims)
        .select_related("symbol")
    }
    moved: dict[Any, list[str]] = defaultdict(list)
    olds: dict[Any, Symbol] = {}
    new = []
    for p in prims:
        m = current.get(p.pk)
        if m is None:
            new.append(SymbolMember(symbol=symbol, primitive=p, added_by=_user(actor)))
        elif m.symbol_id != symbol.id:
            if not may_change(actor, m.symbol):
                raise Conflict(
                    _("primitive %(id)s belongs to a symbol of another curator") % {"id": p.pk}
                )
            moved[m.symbol_id].append(str(p.pk))
            olds[m.symbol_id] = m.symbol
    for old_id, ids in moved.items():
        SymbolMember.objects.filter(primitive_id__in=ids).update(
            symbol=symbol, added_by=_user(actor)
        )
        old = olds[old_id]
        record(old, Kind.MEMBER_REMOVED, actor, primitives=ids, to=str(symbol.id))
        if old.exemplar_id is not None and str(old.exemplar_id) in ids:
            _reset_exemplar(old, actor)
    SymbolMember.objects.bulk_create(new)
    added = [str(m.primitive_id) for m in new] + [i for ids in moved.values() for i in ids]
    if added:
        record(
            symbol,
            Kind.MEMBER_ADDED,
            actor,
            primitives=added,
            moved_from={str(k): v for k, v in moved.items()},
        )


def _reset_exemplar(symbol: Symbol, actor: Any) -> None:
    """The exemplar left the symbol: the oldest remaining member takes its place."""
    first = symbol.members.order_by("added_at", "id").values_list("primitive_id", flat=True).first()
    old = symbol.exemplar_id
    symbol.exemplar_id = first
    symbol.save(update_fields=["exemplar", "updated_at"])
    record(
        symbol,
        Kind.EDITED,
        actor,
        changes={"exemplar": [str(old) if old else None, str(first) if first else None]},
    )


@transaction.atomic
def create_symbol(
    user: Any,
    part: Any,
    members: Any,
    *,
    exemplar: Any = None,
    code: str | None = None,
    visibility: str = Visibility.INTERNAL,
    suggestion: Suggestion | None = None,
    cluster: int | None = None,
    **texts: str,
) -> Symbol:
    """A symbol made by hand or confirmed from a suggestion: a curator's act, so it is a
    symbol at once (``created`` or ``confirmed`` in its history)."""
    part = check_part(part)
    prims = primitives_for(user, members, "members", part)
    if not prims:
        raise InvalidInput("members", _("a symbol needs at least one member"))
    ex = prims[0]
    if exemplar is not None:
        ids = {p.pk: p for p in prims}
        ex_id = _uuid(exemplar)
        if ex_id not in ids:
            raise InvalidInput("exemplar", _("the exemplar must be one of the members"))
        ex = ids[ex_id]
    edited = bool(code)
    code = check_code(code) if code else derive_code(ex.capture)
    symbol = Symbol.objects.create(
        owner=user,
        visibility=check_visibility(visibility),
        part=part,
        code=code,
        code_edited=edited,
        exemplar=ex,
        suggestion=suggestion,
        **{k: texts.get(k, "") or "" for k in TEXT_FIELDS},
    )
    data: dict[str, Any] = {"code": code, "part": part, "members": [str(p.pk) for p in prims]}
    if suggestion is not None:
        record(symbol, Kind.CONFIRMED, user, suggestion=str(suggestion.id), cluster=cluster, **data)
    else:
        record(symbol, Kind.CREATED, user, **data)
    _attach(symbol, prims, user)
    return symbol


@transaction.atomic
def update_symbol(user: Any, symbol: Symbol, changes: dict[str, Any]) -> Symbol:
    """PATCH: code, titles, descriptions, exemplar, visibility. A new code or title is a
    ``renamed`` event, anything else ``edited``; both carry ``{field: [old, new]}``."""
    symbol = Symbol.objects.select_for_update().get(pk=symbol.pk)
    before = {f: getattr(symbol, f) for f in (*TEXT_FIELDS, "code", "visibility")}
    before["exemplar"] = str(symbol.exemplar_id) if symbol.exemplar_id else None
    for f in TEXT_FIELDS:
        if f in changes:
            setattr(symbol, f, changes[f] or "")
    if "visibility" in changes:
        symbol.visibility = check_visibility(changes["visibility"])
    if "exemplar" in changes:
        ex_id = _uuid(changes["exemplar"])
        member = (
            symbol.members.filter(
                primitive_id=ex_id, primitive__capture__in=visible_captures(user)
            ).first()
            if ex_id
            else None
        )
        if member is None:
            raise InvalidInput("exemplar", _("the exemplar must be one of the symbol's members"))
        symbol.exemplar_id = member.primitive_id
        if not symbol.code_edited and "code" not in changes:
            symbol.code = derive_code(member.primitive.capture)
    if changes.get("code") is not None and changes["code"] != symbol.code:
        symbol.code = check_code(changes["code"])
        symbol.code_edited = True
    after = {f: getattr(symbol, f) for f in (*TEXT_FIELDS, "code", "visibility")}
    after["exemplar"] = str(symbol.exemplar_id) if symbol.exemplar_id else None
    diff = {f: [before[f], after[f]] for f in after if before[f] != after[f]}
    if not diff:
        return symbol
    symbol.save()
    renamed = {f: v for f, v in diff.items() if f in RENAMING}
    edited = {f: v for f, v in diff.items() if f not in RENAMING}
    if renamed:
        record(symbol, Kind.RENAMED, user, changes=renamed)
    if edited:
        record(symbol, Kind.EDITED, user, changes=edited)
    return symbol


@transaction.atomic
def change_members(user: Any, symbol: Symbol, add: Any = None, remove: Any = None) -> Symbol:
    """Add primitives (moved from another symbol if they are in one) and remove members."""
    symbol = Symbol.objects.select_for_update().get(pk=symbol.pk)
    adding = primitives_for(user, add or [], "add", symbol.part)
    removing = primitives_for(user, remove or [], "remove")
    both = {p.pk for p in adding} & {p.pk for p in removing}
    if both:
        raise InvalidInput(
            "remove", _("primitive %(id)s is both added and removed") % {"id": next(iter(both))}
        )
    mine = set(symbol.members.filter(primitive__in=removing).values_list("primitive_id", flat=True))
    for i, p in enumerate(removing):
        if p.pk not in mine:
            raise InvalidInput(
                f"remove.{i}", _("primitive %(id)s is not a member of this symbol") % {"id": p.pk}
            )
    if removing:
        ids = [p.pk for p in removing]
        symbol.members.filter(primitive_id__in=ids).delete()
        record(symbol, Kind.MEMBER_REMOVED, user, primitives=[str(i) for i in ids])
        if symbol.exemplar_id in ids:
            _reset_exemplar(symbol, user)
    _attach(symbol, adding, user)
    if symbol.exemplar_id is None and adding:
        symbol.exemplar = adding[0]
        symbol.save(update_fields=["exemplar", "updated_at"])
    return symbol


@transaction.atomic
def split_symbol(user: Any, symbol: Symbol, members: Any, **fields: Any) -> Symbol:
    """Move ``members`` (some, not all, of the symbol's) into a new symbol of the same
    part, owner and visibility; ``split`` events on both name the other."""
    symbol = Symbol.objects.select_for_update().get(pk=symbol.pk)
    prims = primitives_for(user, members, "members", symbol.part)
    if not prims:
        raise InvalidInput("members", _("name the members that go to the new symbol"))
    ids = [p.pk for p in prims]
    inside = set(symbol.members.filter(primitive_id__in=ids).values_list("primitive_id", flat=True))
    for i, p in enumerate(prims):
        if p.pk not in inside:
            raise InvalidInput(
                f"members.{i}", _("primitive %(id)s is not a member of this symbol") % {"id": p.pk}
            )
    if symbol.members.exclude(primitive_id__in=ids).count() == 0:
        raise Conflict(_("a split must leave at least one member in the symbol"))
    code = fields.get("code")
    new = Symbol.objects.create(
        owner=symbol.owner,
        visibility=symbol.visibility,
        part=symbol.part,
        code=check_code(code) if code else derive_code(prims[0].capture),
        code_edited=bool(code),
        exemplar=prims[0],
        suggestion=symbol.suggestion,
        title_ja=fields.get("title_ja") or "",
        title_en=fields.get("title_en") or "",
    )
    symbol.members.filter(primitive_id__in=ids).update(symbol=new, added_by=_user(user))
    moved = [str(i) for i in ids]
    record(symbol, Kind.SPLIT, user, into=str(new.id), into_code=new.code, primitives=moved)
    record(new, Kind.SPLIT, user, source=str(symbol.id), source_code=symbol.code, primitives=moved)
    if symbol.exemplar_id in ids:
        _reset_exemplar(symbol, user)
    return new


@transaction.atomic
def merge_symbols(user: Any, symbol: Symbol, other_id: Any) -> Symbol:
    """Move every member of ``other`` into ``symbol`` and delete ``other``; ``merged``
    events on both (the other's history stays readable under its id)."""
    other = get_symbol(user, other_id, write=True) if _uuid(other_id) else None
    if other is None:
        raise InvalidInput("other", _("not a symbol id: %(v)r") % {"v": other_id})
    if other.pk == symbol.pk:
        raise InvalidInput("other", _("a symbol cannot be merged with itself"))
    if other.part != symbol.part:
        raise InvalidInput(
            "other",
            _("symbol %(code)s is of part %(p)s; this one of %(s)s")
            % {"code": other.code, "p": other.part, "s": symbol.part},
        )
    symbol = Symbol.objects.select_for_update().get(pk=symbol.pk)
    other = Symbol.objects.select_for_update().get(pk=other.pk)
    ids = [str(i) for i in other.members.values_list("primitive_id", flat=True)]
    other.members.update(symbol=symbol)
    record(symbol, Kind.MERGED, user, other=str(other.id), other_code=other.code, primitives=ids)
    record(other, Kind.MERGED, user, into=str(symbol.id), into_code=symbol.code, primitives=ids)
    other.delete()  # its events keep symbol_uuid
    if symbol.exemplar_id is None:
        _reset_exemplar(symbol, user)
    return symbol


@transaction.atomic
def delete_symbol(user: Any, symbol: Symbol) -> None:
    record(symbol, Kind.DELETED, user, code=symbol.code)
    symbol.delete()  # the members go with it; the primitives stay
