"""Thin page views: the pages are shells; the scripts fetch everything from the API.

Permissions stay with the API: a private capture's page is served to anyone, and the
script shows the API's 404 as "does not exist or is private" with a sign-in link.
"""

from __future__ import annotations

import uuid

from django.conf import settings
from django.contrib.auth.decorators import login_required
from django.http import HttpRequest, HttpResponse, HttpResponseRedirect
from django.shortcuts import render
from django.templatetags.static import static

from web.messages import catalogue, server_texts

PARTS = [("HD", "head"), ("BD", "torso"), ("RAM", "right arm"), ("LAM", "left arm"), ("LG", "legs")]
METHODS = ["yukawa2004", "speedvalley2026"]


def _context(request: HttpRequest, page: str, **extra: object) -> dict[str, object]:
    return {
        "page": page,
        "messages_js": catalogue(),
        "server_texts_js": server_texts(),
        "max_upload_bytes": settings.BUYOFU_MAX_UPLOAD_BYTES,
        **extra,
    }


def library(request: HttpRequest) -> HttpResponse:
    return render(request, "web/library.html", _context(request, "library"))


@login_required
def upload(request: HttpRequest) -> HttpResponse:
    return render(request, "web/upload.html", _context(request, "upload"))


def primitives(request: HttpRequest) -> HttpResponse:
    """The primitive library: primitives and symbols across captures (filters in the URL)."""
    return render(request, "web/symbols/primitives.html", _context(request, "primitives"))


@login_required
def suggestions(request: HttpRequest) -> HttpResponse:
    """The suggestion gallery: ask for suggested symbols, confirm and edit them."""
    return render(request, "web/symbols/suggestions.html", _context(request, "suggestions"))


def symbol(request: HttpRequest, symbol_id: uuid.UUID) -> HttpResponse:
    """A symbol's page; as for captures, the API decides who sees it (404 otherwise)."""
    return render(
        request, "web/symbols/symbol.html", _context(request, "symbol", symbol_id=str(symbol_id))
    )


@login_required
def archives(request: HttpRequest) -> HttpResponse:
    """Export and import archives (docs/archives.md); the script calls /api/exports/ and
    /api/imports/."""
    return render(request, "web/archives.html", _context(request, "archives"))


def capture(request: HttpRequest, capture_id: uuid.UUID) -> HttpResponse:
    return render(
        request,
        "web/capture.html",
        _context(request, "capture", capture_id=str(capture_id), methods=METHODS),
    )


def notation(request: HttpRequest, notation_id: uuid.UUID) -> HttpResponse:
    """The notation (舞踊譜) editor: a shell, as the capture page is."""
    return render(
        request,
        "web/notation.html",
        _context(request, "notation", notation_id=str(notation_id), parts=PARTS),
    )


def favicon(request: HttpRequest) -> HttpResponse:
    """/favicon.ico, which browsers ask for where a page names no icon: the site's icon."""
    return HttpResponseRedirect(static("web/favicon.svg"))
