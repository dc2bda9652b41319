"""The archive's manifest: records as JSON and back, and its JSON Schema.

``manifest.json`` (docs/archives.md) holds every record of an archive with its id from
the exporting installation. A record is written field by field from the model's own
columns (``record_of``), so a field added to a model reaches the manifest (and the
schema test fails until the schema names it); ``fields_of`` reads it back into column
values. User references are written as user names and become the importing user on
import (the names are kept in ``exchange.models.Provenance``).

The schema ships here (``schema/buyofu-archive-1.schema.json``) and is served by the API
(``GET /api/archive-schema/``).
"""

from __future__ import annotations

import json
import uuid
from datetime import UTC, date, datetime
from functools import cache
from pathlib import Path
from typing import Any

from django.db import models

FORMAT = "buyofu-archive"
FORMAT_VERSION = 1
SUPPORTED_VERSIONS = (1,)
SCHEMA_PATH = Path(__file__).with_name("schema") / f"buyofu-archive-{FORMAT_VERSION}.schema.json"

# Fields written differently from their column (or not at all), per model label.
SPECIAL: dict[str, set[str]] = {
    "archive.Capture": {"owner", "motion_file", "tags"},
    "archive.CaptureFile": {"capture", "file"},
    "symbols.SymbolMember": {"id", "symbol"},
}


@cache
def schema() -> dict[str, Any]:
    """The manifest's JSON Schema (draft 2020-12)."""
    loaded: dict[str, Any] = json.loads(SCHEMA_PATH.read_text(encoding="utf-8"))
    return loaded


def iso(value: datetime | None) -> str | None:
    """A timestamp as ISO 8601 in UTC with a ``Z`` (microseconds kept)."""
    if value is None:
        return None
    text = value.astimezone(UTC).isoformat()
    return text[:-6] + "Z" if text.endswith("+00:00") else text


def _out(field: models.Field[Any, Any], value: Any, users: dict[Any, str]) -> Any:
    if value is None:
        return None
    if isinstance(field, models.ForeignKey) and field.related_model._meta.label == "auth.User":
        return users.get(value)
    if isinstance(field, models.DateTimeField):
        return iso(value)
    if isinstance(field, models.DateField):
        return value.isoformat()
    if isinstance(value, uuid.UUID):
        return str(value)
    return value


def plain_fields(model: type[models.Model]) -> list[models.Field[Any, Any]]:
    """The columns written as they are (every concrete field but the special ones)."""
    skip = SPECIAL.get(model._meta.label, set())
    return [f for f in model._meta.concrete_fields if f.name not in skip]


def record_of(obj: models.Model, users: dict[Any, str]) -> dict[str, Any]:
    """A row as a manifest record: every plain column under its field name (a foreign
    key as the related id, a user as the user name); ``users`` maps user ids to names."""
    return {
        f.name: _out(f, getattr(obj, f.attname), users)
        for f in plain_fields(type(obj))  # type: ignore[arg-type]
    }


def _in(field: models.Field[Any, Any], value: Any) -> Any:
    if value is None:
        return None
    if isinstance(field, models.DateTimeField):
        return datetime.fromisoformat(value.replace("Z", "+00:00"))
    if isinstance(field, models.DateField):
        return date.fromisoformat(value)
    if isinstance(field, models.UUIDField) or (
        isinstance(field, models.ForeignKey) and isinstance(field.target_field, models.UUIDField)
    ):
        return uuid.UUID(value)
    return value


def fields_of(
    model: type[models.Model], record: dict[str, Any], user: Any, exclude: set[str] = frozenset()
) -> dict[str, Any]:
    """A manifest record back as keyword arguments for ``model(**...)``: every plain
    column, users replaced by ``user`` (the importing user)."""
    out: dict[str, Any] = {}
    for f in plain_fields(model):
        if f.name in exclude:
            continue
        value = record.get(f.name)
        if isinstance(f, models.ForeignKey) and f.related_model._meta.label == "auth.User":
            out[f.attname] = user.pk if value is not None or not f.null else None
            continue
        out[f.attname] = _in(f, value)
    return out


def user_names(record: dict[str, Any], model: type[models.Model]) -> dict[str, str]:
    """The user names a record carries (``owner``, ``created_by``, ...), for provenance."""
    return {
        f.name: record[f.name]
        for f in model._meta.concrete_fields
        if isinstance(f, models.ForeignKey)
        and f.related_model._meta.label == "auth.User"
        and record.get(f.name)
    }


def dumps(manifest: dict[str, Any]) -> bytes:
    """The manifest as UTF-8 JSON (non-ASCII kept as it is, for the Japanese fields)."""
    return json.dumps(manifest, ensure_ascii=False, indent=1, allow_nan=False).encode("utf-8")


def schema_errors(manifest: Any) -> list[str]:
    """Where and why ``manifest`` fails the schema (``captures[0].fps: ...``), at most 5."""
    from jsonschema import Draft202012Validator

    validator = Draft202012Validator(schema())
    out = []
    for err in sorted(validator.iter_errors(manifest), key=lambda e: list(e.absolute_path))[:5]:
        where = "".join(f"[{p}]" if isinstance(p, int) else f".{p}" for p in err.absolute_path)
        out.append(f"{where.lstrip('.') or '(root)'}: {err.message[:300]}")
    return out


def validate(manifest: Any) -> None:
    """Raise ValueError naming the first places where ``manifest`` fails the schema."""
    errors = schema_errors(manifest)
    if errors:
        raise ValueError("manifest.json fails the schema: " + "; ".join(errors))
