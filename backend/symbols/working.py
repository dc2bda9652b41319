"""A suggestion's working copy: the curator's edits of its clusters before they are
confirmed (split, merged, members moved, named), kept on the server with the suggestion
(``Suggestion.working``), so they survive a reload and reach the curator's other
browsers. The method's ``result`` is never changed by them (only confirm's
``confirmed_symbol`` marks are written there), so the method's suggestion stays readable
and a reset (``working`` null) brings it back.

The stored form, ids as strings::

    {"clusters": [{"key": "c2.1", "cluster": 2, "members": [primitive id, ...],
                   "exemplar": primitive id | None, "symbol": symbol id | None,
                   "code": "", "title_ja": "", "title_en": ""}],
     "unassigned": [primitive id, ...]}

A *draft* (one entry of ``clusters``) starts as a suggested cluster (key ``c<index>``)
and may be split (``c2.1``, ...), merged into another draft, lose or gain members, and be
named before it is confirmed. A draft with a ``symbol`` is confirmed: its members are the
symbol's own (kept with the symbol, so ``members`` is empty here). Every primitive is in
at most one draft. Each write makes ``working_revision`` one more; a write that names the
revision it was made on is refused (409) when another one came in between.

Permissions are the suggestion's (its owner and staff); a primitive the writer may not
see (a capture made private since) is never named in an answer, and a write leaves it
where it was (in its draft if the draft is still there, else in ``unassigned``).
"""

from __future__ import annotations

import re
from typing import Any
from uuid import UUID

from django.db import transaction
from django.utils import timezone
from django.utils.translation import gettext as _

from archive.errors import Conflict, InvalidInput
from archive.models import RunStatus
from symbols.codes import check_code
from symbols.models import Suggestion, Symbol
from symbols.services import visible_primitives, visible_symbols

KEY = re.compile(r"^c\d{1,6}(\.\d{1,6}){0,8}$")  # c2, c2.1, c2.1.3
NAMES = ("code", "title_ja", "title_en")


def _draft(key: str, cluster: int, members: list[str], **rest: Any) -> dict[str, Any]:
    d = {
        "key": key,
        "cluster": cluster,
        "members": members,
        "exemplar": None,
        "symbol": None,
        "code": "",
        "title_ja": "",
        "title_en": "",
    }
    d.update(rest)
    return d


def method_copy(suggestion: Suggestion) -> dict[str, Any]:
    """The working copy the method's result stands for (nothing edited yet)."""
    res = suggestion.result or {}
    clusters = []
    for c in res.get("clusters", []):
        symbol = c.get("confirmed_symbol")
        clusters.append(
            _draft(
                f"c{c['index']}",
                int(c["index"]),
                [] if symbol else list(c["members"]),
                exemplar=None if symbol else c.get("exemplar"),
                symbol=symbol,
            )
        )
    return {"clusters": clusters, "unassigned": list(res.get("unassigned", []))}


def current_copy(suggestion: Suggestion) -> dict[str, Any]:
    return suggestion.working if suggestion.working is not None else method_copy(suggestion)


def _all_ids(copy: dict[str, Any]) -> list[str]:
    return [m for c in copy.get("clusters", []) for m in c["members"]] + list(
        copy.get("unassigned", [])
    )


def suggestion_ids(suggestion: Suggestion) -> set[str]:
    """Every primitive the method clustered (the only ones a working copy may hold)."""
    res = suggestion.result or {}
    ids = {m for c in res.get("clusters", []) for m in c["members"]}
    return ids | set(res.get("unassigned", []))


def _norm_id(raw: Any) -> str | None:
    try:
        return str(raw if isinstance(raw, UUID) else UUID(str(raw)))
    except (TypeError, ValueError, AttributeError):
        return None


def _check(user: Any, suggestion: Suggestion, data: dict[str, Any]) -> dict[str, Any]:
    """A written working copy, checked and in the stored form; InvalidInput names the
    field as ``working.clusters.3.members.0``."""
    allowed = suggestion_ids(suggestion)
    n_clusters = len((suggestion.result or {}).get("clusters", []))
    clusters_in = data.get("clusters")
    if not isinstance(clusters_in, list):
        raise InvalidInput("working.clusters", _("expected a list of clusters"))
    unassigned_in = data.get("unassigned") or []
    if not isinstance(unassigned_in, list):
        raise InvalidInput("working.unassigned", _("expected a list of primitive ids"))
    seen: dict[str, str] = {}  # primitive id → the field that named it

    def ids_of(values: Any, field: str) -> list[str]:
        if not isinstance(values, list):
            raise InvalidInput(field, _("expected a list of primitive ids"))
        out = []
        for j, raw in enumerate(values):
            pk = _norm_id(raw)
            at = f"{field}.{j}"
            if pk is None or pk not in allowed:
                raise InvalidInput(
                    at, _("primitive %(id)s is not one of this suggestion's") % {"id": raw}
                )
            if pk in seen:
                raise InvalidInput(
                    at,
                    _("primitive %(id)s is in two places (also %(other)s)")
                    % {"id": pk, "other": seen[pk]},
                )
            seen[pk] = at
            out.append(pk)
        return out

    keys: set[str] = set()
    symbols: dict[str, str] = {}  # symbol id → field
    clusters: list[dict[str, Any]] = []
    for i, c in enumerate(clusters_in):
        f = f"working.clusters.{i}"
        if not isinstance(c, dict):
            raise InvalidInput(f, _("expected a cluster object"))
        key = c.get("key")
        if not isinstance(key, str) or not KEY.match(key):
            raise InvalidInput(f"{f}.key", _("expected a key such as c2 or c2.1"))
        if key in keys:
            raise InvalidInput(f"{f}.key", _("key %(key)s is used twice") % {"key": key})
        keys.add(key)
        index = c.get("cluster")
        if isinstance(index, bool) or not isinstance(index, int) or not 0 <= index < n_clusters:
            raise InvalidInput(
                f"{f}.cluster",
                _("expected a suggested cluster's index, 0 to %(n)d")
                % {"n": max(0, n_clusters - 1)},
            )
        symbol = c.get("symbol")
        members = ids_of(c.get("members") or [], f"{f}.members")
        names = {}
        for name in NAMES:
            v = c.get(name) or ""
            if not isinstance(v, str) or len(v) > 255:
                raise InvalidInput(f"{f}.{name}", _("expected a text of at most 255 characters"))
            names[name] = v.strip()
        if names["code"]:
            check_code(names["code"], f"{f}.code")
        if symbol is not None:
            sid = _norm_id(symbol)
            if sid is None:
                raise InvalidInput(f"{f}.symbol", _("not a symbol id: %(v)r") % {"v": symbol})
            if sid in symbols:
                raise InvalidInput(f"{f}.symbol", _("symbol %(id)s is listed twice") % {"id": sid})
            symbols[sid] = f"{f}.symbol"
            if members:
                raise InvalidInput(
                    f"{f}.members",
                    _("a confirmed cluster's members are its symbol's: leave this empty"),
                )
            clusters.append(_draft(key, index, [], symbol=sid, **names))
            continue
        if not members:
            raise InvalidInput(f"{f}.members", _("a cluster needs at least one member"))
        ex = _norm_id(c.get("exemplar")) if c.get("exemplar") is not None else members[0]
        if ex not in members:
            raise InvalidInput(f"{f}.exemplar", _("the exemplar must be one of the members"))
        clusters.append(_draft(key, index, members, exemplar=ex, **names))
    unassigned = ids_of(unassigned_in, "working.unassigned")
    if symbols:
        # a confirmed card names a symbol made from this suggestion that the writer sees
        known = {
            str(pk)
            for pk in visible_symbols(user)
            .filter(pk__in=list(symbols), suggestion=suggestion)
            .values_list("pk", flat=True)
        }
        for sid, field in symbols.items():
            if sid not in known:
                raise InvalidInput(
                    field, _("no such symbol of this suggestion: %(id)s") % {"id": sid}
                )
    # what the writer may see: named ones must be visible; hidden ones stay where they were
    before = current_copy(suggestion)
    wanted = set(seen) | set(_all_ids(before))
    visible = {
        str(pk)
        for pk in visible_primitives(user).filter(pk__in=list(wanted)).values_list("pk", flat=True)
    }
    for pk, field in seen.items():
        if pk not in visible:
            raise InvalidInput(field, _("no such primitive: %(id)s") % {"id": pk})
    by_key = {c["key"]: c for c in clusters}
    for c in before.get("clusters", []):
        for pk in c["members"]:
            if pk in visible:
                continue
            home = by_key.get(c["key"])
            if home is not None and home["symbol"] is None:
                home["members"].append(pk)
            else:
                unassigned.append(pk)
    unassigned += [pk for pk in before.get("unassigned", []) if pk not in visible]
    return {"clusters": clusters, "unassigned": unassigned}


def check_revision(suggestion: Suggestion, revision: Any) -> None:
    if revision is None:
        return
    if isinstance(revision, bool) or not isinstance(revision, int):
        raise InvalidInput("revision", _("expected the working copy's revision, a whole number"))
    if revision != suggestion.working_revision:
        raise Conflict(
            _(
                "the clusters were changed elsewhere since revision %(was)d (now %(now)d):"
                " read the suggestion again"
            )
            % {"was": revision, "now": suggestion.working_revision},
            field="revision",
            revision=suggestion.working_revision,
        )


def _store(suggestion: Suggestion, user: Any, working: dict[str, Any] | None) -> None:
    suggestion.working = working
    suggestion.working_revision += 1
    suggestion.working_edited_at = timezone.now()
    suggestion.working_edited_by = user if user is not None and user.is_authenticated else None
    suggestion.save(
        update_fields=["working", "working_revision", "working_edited_at", "working_edited_by"]
    )


@transaction.atomic
def save_working(
    user: Any, suggestion: Suggestion, working: dict[str, Any] | None, revision: Any = None
) -> Suggestion:
    """Replace the working copy (``PATCH /api/suggestions/{id}/``), or with ``None`` reset
    it to the method's suggestion. ``revision``: the one the edit was made on (409 if
    another write came in between); omitted, the last write wins."""
    suggestion = Suggestion.objects.select_for_update().get(pk=suggestion.pk)
    if suggestion.status != RunStatus.SUCCEEDED or not suggestion.result:
        raise Conflict(
            _("suggestion %(id)s is %(status)s; clusters come when it succeeds")
            % {"id": suggestion.id, "status": suggestion.status}
        )
    check_revision(suggestion, revision)
    if working is not None and not isinstance(working, dict):
        raise InvalidInput("working", _("expected {clusters, unassigned}, or null to reset"))
    _store(suggestion, user, None if working is None else _check(user, suggestion, working))
    return suggestion


def free_key(copy: dict[str, Any], cluster: int) -> str:
    taken = {c["key"] for c in copy["clusters"]}
    key, n = f"c{cluster}", 1
    while key in taken:
        key, n = f"c{cluster}.{n}", n + 1
    return key


def record_confirmation(
    user: Any,
    suggestion: Suggestion,
    symbol: Symbol,
    cluster: int,
    members: list[str],
    key: str | None = None,
) -> None:
    """After a confirm (in its transaction, ``suggestion`` locked): draft ``key`` becomes
    the symbol's card and the symbol's members leave every other draft. A confirm by
    cluster index (no ``key``) on an unedited suggestion leaves ``working`` null (the
    result's ``confirmed_symbol`` says it); with a working copy it adds the card."""
    if key is None and suggestion.working is None:
        return
    copy = current_copy(suggestion)
    gone = set(members)
    clusters: list[dict[str, Any]] = []
    leftover: list[str] = []
    for c in copy["clusters"]:
        if c["key"] == key:
            leftover += [m for m in c["members"] if m not in gone]  # hidden from the actor
            clusters.append({**c, "members": [], "exemplar": None, "symbol": str(symbol.id)})
            continue
        if c["symbol"]:
            clusters.append(c)
            continue
        kept = [m for m in c["members"] if m not in gone]
        if kept:
            ex = c["exemplar"] if c["exemplar"] in kept else kept[0]
            clusters.append({**c, "members": kept, "exemplar": ex})
    out = {
        "clusters": clusters,
        "unassigned": [m for m in copy["unassigned"] if m not in gone] + leftover,
    }
    if key is None:
        out["clusters"].append(_draft(free_key(out, cluster), cluster, [], symbol=str(symbol.id)))
    _store(suggestion, user, out)


def draft_of(suggestion: Suggestion, key: Any) -> dict[str, Any]:
    if not isinstance(key, str):
        raise InvalidInput("draft", _("expected a cluster's key such as c2 or c2.1"))
    found = next((c for c in current_copy(suggestion)["clusters"] if c["key"] == key), None)
    if found is None:
        raise InvalidInput("draft", _("no cluster %(key)s in the working copy") % {"key": key})
    return found


def visible_members(user: Any, ids: list[str]) -> list[str]:
    """``ids`` the user may see, in their order."""
    seen = {
        str(pk) for pk in visible_primitives(user).filter(pk__in=ids).values_list("pk", flat=True)
    }
    return [m for m in ids if m in seen]
