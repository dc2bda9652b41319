"""Suggested symbols: a worker clusters one part's primitives across captures
(``buyofu.symbols.suggest``), with the runs' claim discipline (``archive.jobs``); the
result is stored with its parameters and method version, and nothing becomes a symbol
until a curator confirms a cluster (``confirm``).

Which primitives: one run per capture, the capture's current run (``archive.current``)
unless the request names another (a manual run, an imported truth file). A suggestion is
its owner's (and staff's); its clusters list only primitives the reader may see when read.
"""

from __future__ import annotations

import logging
import time
from typing import Any
from uuid import UUID

from django.db import transaction
from django.db.models import QuerySet
from django.utils.translation import gettext as _

from archive import jobs
from archive.current import current_run
from archive.errors import Canceled, Conflict, InvalidInput, NotFound, ServiceError
from archive.listing import visible_captures
from archive.models import Primitive, RunStatus, SegmentationRun
from buyofu.errors import ParameterError
from symbols import working
from symbols.models import Suggestion, Symbol
from symbols.services import check_part, create_symbol
from symbols.shapes import core, ensure_shapes, load_shapes

log = logging.getLogger(__name__)
MAX_CAPTURES = 1000
MAX_SYMBOLS = 1000


def _uuid(value: Any) -> UUID | None:
    try:
        return UUID(str(value))
    except (TypeError, ValueError, AttributeError):
        return None


def mine(user: Any) -> QuerySet[Suggestion]:
    qs = Suggestion.objects.all()
    if user is not None and user.is_authenticated and user.is_staff:
        return qs
    return qs.filter(owner=user) if user is not None and user.is_authenticated else qs.none()


def get_suggestion(user: Any, pk: Any) -> Suggestion:
    found = mine(user).filter(pk=_uuid(pk)).first() if _uuid(pk) else None
    if found is None:
        raise NotFound(_("no such suggestion"))
    return found


def _runs_for(user: Any, captures: Any, runs: Any) -> list[SegmentationRun]:
    if not isinstance(captures, list) or not captures:
        raise InvalidInput("captures", _("expected a non-empty list of capture ids"))
    if len(captures) > MAX_CAPTURES:
        raise InvalidInput("captures", _("at most %(n)d captures") % {"n": MAX_CAPTURES})
    if runs is not None and not isinstance(runs, dict):
        raise InvalidInput("runs", _("expected an object {capture id: run id}"))
    runs = {str(_uuid(k) or k): v for k, v in (runs or {}).items()}
    seen = visible_captures(user)
    chosen: list[SegmentationRun] = []
    ids: list[UUID] = []
    for i, raw in enumerate(captures):
        pk = _uuid(raw)
        capture = seen.filter(pk=pk).first() if pk else None
        if capture is None:
            raise InvalidInput(f"captures.{i}", _("no such capture: %(id)s") % {"id": raw})
        if pk in ids:
            raise InvalidInput(f"captures.{i}", _("capture %(id)s is listed twice") % {"id": pk})
        ids.append(pk)
        if str(pk) in runs:
            field = f"runs.{pk}"
            run_id = _uuid(runs.pop(str(pk)))
            run = capture.runs.filter(pk=run_id).first() if run_id else None
            if run is None:
                raise InvalidInput(field, _("no such run of this capture"))
            if run.status != RunStatus.SUCCEEDED:
                raise InvalidInput(
                    field,
                    _("run %(id)s is %(status)s; only a succeeded run has primitives")
                    % {"id": run.id, "status": run.status},
                )
        else:
            run = current_run(capture)
            if run is None:
                raise InvalidInput(
                    f"captures.{i}",
                    _("capture %(id)s has no succeeded automatic run yet; choose a run")
                    % {"id": pk},
                )
        chosen.append(run)
    if runs:
        raise InvalidInput(
            f"runs.{next(iter(runs))}", _("this capture is not among the captures asked for")
        )
    return chosen


def start_suggestion(
    user: Any,
    part: Any,
    captures: Any,
    runs: Any = None,
    method: Any = None,
    n_symbols: Any = None,
) -> Suggestion:
    """A queued suggestion; its worker is sent once the transaction commits."""
    s = core()
    part = check_part(part)
    method = method or s.DEFAULT_CLUSTER_METHOD
    if method not in s.CLUSTER_METHODS:
        raise InvalidInput(
            "method",
            _("expected one of %(choices)s") % {"choices": ", ".join(sorted(s.CLUSTER_METHODS))},
        )
    if n_symbols is not None and (
        isinstance(n_symbols, bool)
        or not isinstance(n_symbols, int)
        or not 1 <= n_symbols <= MAX_SYMBOLS
    ):
        raise InvalidInput(
            "n_symbols",
            _("expected a whole number of symbols, 1 to %(n)d, or null to let the method choose")
            % {"n": MAX_SYMBOLS},
        )
    chosen = _runs_for(user, captures, runs)
    with transaction.atomic():
        suggestion = Suggestion.objects.create(
            owner=user,
            part=part,
            method=method,
            method_version=s.VERSION,
            n_symbols=n_symbols,
            params={
                "n_symbols": n_symbols,
                "runs": {str(r.capture_id): str(r.id) for r in chosen},
            },
        )
        suggestion.runs.set(chosen)
        jobs.enqueue(suggestion)
    return suggestion


def cancel_suggestion(suggestion: Suggestion) -> Suggestion:
    return jobs.cancel(suggestion)  # type: ignore[return-value]


def _primitive_ids(suggestion: Suggestion) -> list[Any]:
    return list(
        Primitive.objects.filter(run__in=suggestion.runs.all(), part=suggestion.part)
        .order_by("capture_id", "run_id", "index")
        .values_list("pk", flat=True)
    )


def execute_suggestion(pk: str, worker: str) -> str:
    """Cluster a claimed suggestion; returns its final status. Progress: describing the
    primitives up to 50 %, the clustering the rest."""
    s = core()
    suggestion = Suggestion.objects.get(pk=pk)
    t0 = time.perf_counter()

    def step(share: float) -> None:
        jobs.step(Suggestion, pk, worker, share)

    try:
        step(0.01)
        runs = list(suggestion.runs.select_related("capture"))
        ensure_shapes(runs, suggestion.part, lambda d, t: step(0.01 + 0.49 * d / t))
        t_shapes = time.perf_counter()
        ids = _primitive_ids(suggestion)
        loaded = load_shapes(ids)
        ids = [i for i in ids if i in loaded]
        if len(ids) < 2:
            raise ServiceError(
                f"the chosen runs have {len(ids)} primitive(s) of part {suggestion.part};"
                " at least two are needed to suggest symbols"
            )
        step(0.5)

        def progress(share: float) -> None:
            step(0.5 + 0.49 * max(0.0, min(1.0, float(share))))

        res = s.suggest(
            [loaded[i] for i in ids],
            n_symbols=suggestion.n_symbols,
            method=suggestion.method,
            progress=progress,
        )
        t_cluster = time.perf_counter()
        labels = [int(x) for x in res.labels]
        clusters = []
        for c in range(int(res.n_symbols)):
            members = [str(ids[i]) for i, lab in enumerate(labels) if lab == c]
            if not members:
                continue
            ex = int(res.exemplars[c]) if c < len(res.exemplars) else None
            clusters.append(
                {
                    "index": len(clusters),
                    "members": members,
                    "exemplar": str(ids[ex]) if ex is not None else members[0],
                    "confirmed_symbol": None,
                }
            )
        result = {
            "n_symbols": len(clusters),
            "n_primitives": len(ids),
            "clusters": clusters,
            "unassigned": [str(ids[i]) for i, lab in enumerate(labels) if lab < 0],
        }
        params = {**suggestion.params, **dict(res.params), "method": res.method}
        done = jobs.finish(
            Suggestion,
            pk,
            worker,
            result=result,
            params=params,
            method_version=res.version,
            timings={
                "shapes_s": t_shapes - t0,
                "cluster_s": t_cluster - t_shapes,
                "total_s": time.perf_counter() - t0,
            },
        )
        if not done:
            raise Canceled()
        return RunStatus.SUCCEEDED
    except Canceled:
        jobs.canceled(Suggestion, pk, worker)
        return RunStatus.CANCELED
    except (ServiceError, ParameterError) as exc:
        jobs.fail(Suggestion, pk, worker, str(getattr(exc, "message", exc)))
        return RunStatus.FAILED


@transaction.atomic
def confirm(user: Any, suggestion: Suggestion, data: dict[str, Any]) -> Symbol:
    """Make a cluster a symbol. ``draft``: a cluster of the working copy by its key (its
    stored members, exemplar and names; ``symbols.working``), or ``cluster``: a suggested
    cluster by its index (its members, or the ``members`` the curator chose, which may
    come from other clusters: a moved member). Either way the working copy, if there is
    one, shows the new symbol and its members leave the other drafts."""
    suggestion = Suggestion.objects.select_for_update().get(pk=suggestion.pk)
    if suggestion.status != RunStatus.SUCCEEDED or not suggestion.result:
        raise Conflict(
            _("suggestion %(id)s is %(status)s; clusters come when it succeeds")
            % {"id": suggestion.id, "status": suggestion.status}
        )
    clusters = suggestion.result.get("clusters", [])
    key = data.get("draft")
    if key is not None:
        if data.get("cluster") is not None or data.get("members") is not None:
            raise InvalidInput("draft", _("name a draft, or a cluster with its members, not both"))
        working.check_revision(suggestion, data.get("revision"))
        draft = working.draft_of(suggestion, key)
        if draft["symbol"] and Symbol.objects.filter(pk=draft["symbol"]).exists():
            raise Conflict(
                _("cluster %(key)s is confirmed already (symbol %(id)s)")
                % {"key": key, "id": draft["symbol"]}
            )
        index = int(draft["cluster"])
        members = working.visible_members(user, draft["members"])
        exemplar = draft["exemplar"] if draft["exemplar"] in members else None
        names = {k: data[k] if data.get(k) else draft.get(k) or "" for k in working.NAMES}
    else:
        index = data.get("cluster")
        if isinstance(index, bool) or not isinstance(index, int) or not 0 <= index < len(clusters):
            raise InvalidInput(
                "cluster",
                _("expected a cluster index, 0 to %(n)d") % {"n": max(0, len(clusters) - 1)},
            )
        members = data.get("members")
        if members is None:
            members = working.visible_members(user, clusters[index]["members"])
        exemplar = (
            clusters[index].get("exemplar") if clusters[index].get("exemplar") in members else None
        )
        names = {k: data.get(k) or "" for k in working.NAMES}
    cluster = clusters[index]
    taken = bool(
        cluster.get("confirmed_symbol")
        and Symbol.objects.filter(pk=cluster["confirmed_symbol"]).exists()
    )
    if taken and key is None:
        raise Conflict(
            _("cluster %(i)d is confirmed already (symbol %(id)s)")
            % {"i": index, "id": cluster["confirmed_symbol"]}
        )
    symbol = create_symbol(
        user,
        suggestion.part,
        members,
        exemplar=exemplar,
        code=names["code"] or None,
        suggestion=suggestion,
        cluster=index,
        title_ja=names["title_ja"],
        title_en=names["title_en"],
    )
    if not taken:  # a second half of a split cluster leaves the first half's mark
        cluster["confirmed_symbol"] = str(symbol.id)
        Suggestion.objects.filter(pk=suggestion.pk).update(result=suggestion.result)
    working.record_confirmation(user, suggestion, symbol, index, [str(m) for m in members], key=key)
    return symbol
