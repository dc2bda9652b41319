"""The archive's errors, and how the API answers them.

``ServiceError`` is a domain error with a message for the user and an HTTP status; the
services raise it (or one of its kinds: ``InvalidInput`` 400 naming the field,
``Conflict`` 409, ``NotFound`` 404) and the API answers it as JSON, never a traceback.
Input is checked explicitly, never by catching an ``AssertionError``. ``Canceled`` is the
worker's internal signal that a run was taken away or canceled while it ran.

Every error the API answers has one shape (docs/api.md, the schema's ``Error``)::

    {"detail": "genre: a dotted genre code such as 1.6.40",   # always, a sentence
     "field": "genre",                                        # the input at fault, or null
     "errors": {"genre": ["a dotted genre code such as 1.6.40"]}}   # 400 with fields only

``exception_handler`` gives DRF's errors that shape; ``not_found``, ``bad_request`` and
``server_error`` give it to Django's own error pages under ``/api/`` (an unknown URL, a
body Django refused, a crash outside a view).
"""

from __future__ import annotations

import logging
from typing import Any

from django.core.exceptions import RequestDataTooBig, SuspiciousOperation
from django.core.exceptions import ValidationError as DjangoValidationError
from django.db import InterfaceError, OperationalError
from django.http import HttpRequest, HttpResponse, JsonResponse
from django.views import defaults
from rest_framework import exceptions, status
from rest_framework.response import Response
from rest_framework.views import exception_handler as drf_handler

from archive.parsers import PayloadTooLarge  # defined there: the parsers raise it

log = logging.getLogger(__name__)

API_PREFIX = "/api/"
# Seconds a client should wait after a 503 (the database was unreachable).
RETRY_AFTER_UNAVAILABLE = 5


class ServiceError(Exception):
    """A domain error with a message for the user and an HTTP status."""

    def __init__(self, message: str, status: int = 400, **extra: Any) -> None:
        super().__init__(message)
        self.message = message
        self.status = status
        self.extra = extra


class InvalidInput(ServiceError):
    """Bad input (400), naming the field as a dotted path and what was expected:
    ``InvalidInput("parts.RAM.boundaries", "frames must lie in 1 .. 239")``. The API
    answers ``{"detail": "parts.RAM.boundaries: frames must lie in 1 .. 239",
    "field": "parts.RAM.boundaries", "errors": {"parts.RAM.boundaries": ["frames must lie
    in 1 .. 239"]}}``."""

    def __init__(self, field: str, expected: str, **extra: Any) -> None:
        super().__init__(f"{field}: {expected}", status=400, field=field, **extra)
        self.field = field
        self.expected = expected


class Conflict(ServiceError):
    """The request is valid but the record's state refuses it (409)."""

    def __init__(self, message: str, **extra: Any) -> None:
        super().__init__(message, status=409, **extra)


class NotFound(ServiceError):
    """A record the request names does not exist, or the user may not see it (404)."""

    def __init__(self, message: str, **extra: Any) -> None:
        super().__init__(message, status=404, **extra)


class Canceled(Exception):
    """The run was canceled, or another worker holds it now: stop without a result."""


class ServiceUnavailable(exceptions.APIException):
    status_code = status.HTTP_503_SERVICE_UNAVAILABLE
    default_detail = "the database is unreachable for a moment; the request was not applied"
    default_code = "service_unavailable"


def error_body(
    detail: str, field: str | None = None, errors: dict[str, list[str]] | None = None, **extra: Any
) -> dict[str, Any]:
    """The API's one error shape."""
    body: dict[str, Any] = {"detail": detail, "field": field}
    if errors:
        body["errors"] = errors
    body.update(extra)
    return body


def flatten_errors(detail: Any, prefix: str = "") -> dict[str, list[str]]:
    """DRF's nested validation errors as ``{dotted.path: [messages]}`` (``tags.0``,
    ``parts.RAM``); messages not about one input are under ``""``."""
    out: dict[str, list[str]] = {}
    if isinstance(detail, dict):
        for key, value in detail.items():
            key = "" if key in ("non_field_errors", "__all__") else str(key)
            path = f"{prefix}.{key}" if prefix and key else (key or prefix)
            for k, msgs in flatten_errors(value, path).items():
                out.setdefault(k, []).extend(msgs)
    elif isinstance(detail, list):
        if all(not isinstance(x, (dict, list)) for x in detail):
            if detail:
                out.setdefault(prefix, []).extend(str(x) for x in detail)
        else:
            for i, value in enumerate(detail):
                path = f"{prefix}.{i}" if prefix else str(i)
                for k, msgs in flatten_errors(value, path).items():
                    out.setdefault(k, []).extend(msgs)
    elif detail is not None:
        out.setdefault(prefix, []).append(str(detail))
    return out


def validation_body(detail: Any) -> dict[str, Any]:
    """A validation error (DRF's or Django's) in the one shape: ``detail`` is the first
    message with its field, ``errors`` every field's messages."""
    flat = flatten_errors(detail)
    general = flat.pop("", [])
    if flat:
        field = next(iter(flat))
        text = f"{field}: {flat[field][0]}"
        more = sum(len(m) for m in flat.values()) - 1 + len(general)
        if more:
            text += f" (and {more} more: see errors)"
        return error_body(text, field, flat)
    return error_body(" ".join(general) or "invalid input")


def exception_handler(exc: Exception, context: dict[str, Any]) -> Response | None:
    if isinstance(exc, ServiceError):
        extra = dict(exc.extra)
        field = extra.pop("field", None)
        said = getattr(exc, "expected", exc.message)
        if field and said.startswith(f"{field}: "):  # the field once: "name: name: ..." was shown
            said = said[len(field) + 2 :]
        errors = {field: [said]} if field else None
        return Response(error_body(exc.message, field, errors, **extra), status=exc.status)
    if isinstance(exc, DjangoValidationError):  # a model's full_clean, as a 400
        detail = exc.message_dict if hasattr(exc, "error_dict") else exc.messages
        exc = exceptions.ValidationError(detail)
    elif isinstance(exc, RequestDataTooBig):
        exc = PayloadTooLarge(f"the request body is over the size limit ({exc})")
    elif isinstance(exc, SuspiciousOperation):
        exc = exceptions.ParseError(f"the request was refused: {exc}")
    elif isinstance(exc, (OperationalError, InterfaceError)):
        log.warning("database unreachable in %s: %s", context.get("view"), exc)
        exc = ServiceUnavailable()
        exc.wait = RETRY_AFTER_UNAVAILABLE  # type: ignore[attr-defined]
    response = drf_handler(exc, context)
    if response is None:
        log.exception("unhandled error in %s", context.get("view"))
        return Response(
            error_body("internal error; the request was not applied"),
            status=status.HTTP_500_INTERNAL_SERVER_ERROR,
        )
    if isinstance(exc, exceptions.ValidationError):
        response.data = validation_body(response.data)
    elif isinstance(response.data, dict) and "detail" in response.data:
        response.data = error_body(str(response.data["detail"]))
    else:
        response.data = validation_body(response.data)
    return response


# Django's own error views, answered as JSON under /api/ (ROOT_URLCONF's handler404 etc.).


def _is_api(request: HttpRequest) -> bool:
    return request.path.startswith(API_PREFIX)


def not_found(request: HttpRequest, exception: Exception | None = None) -> HttpResponse:
    if _is_api(request):
        path = request.path if len(request.path) <= 200 else request.path[:200] + "…"
        return JsonResponse(error_body(f"no such endpoint or record: {path}"), status=404)
    return defaults.page_not_found(request, exception or Exception())


def bad_request(request: HttpRequest, exception: Exception | None = None) -> HttpResponse:
    if _is_api(request):
        return JsonResponse(error_body("the request was refused (malformed)"), status=400)
    return defaults.bad_request(request, exception or Exception())


def server_error(request: HttpRequest) -> HttpResponse:
    if _is_api(request):
        return JsonResponse(error_body("internal error; the request was not applied"), status=500)
    return defaults.server_error(request)
