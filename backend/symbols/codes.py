"""A symbol's code in the authors' later shape, ``genre-who-when-what-show-times``.

Each field comes from the symbol's canonical example (its exemplar primitive) and that
primitive's capture; docs/symbol-records.md says the same in prose, with examples:

- ``genre``: the capture's dotted genre code (``1.6.40``), ``0`` when it has none;
- ``who``: the performer, romanized if given, else as written, else ``anon``;
- ``when``: the capture date as ``YYYYMMDD``, ``00000000`` when undated;
- ``what``: the piece, else the capture's title, else ``untitled``;
- ``show``: the performance, i.e. the take: the first 8 hex digits of the capture's id;
- ``times``: a 4-digit occurrence counter, one more than the symbols whose code already
  starts with the same five fields (``0001`` for the first).

Within a field, every run of characters other than letters, digits, ``.`` and ``_``
becomes ``_`` (so ``-`` stays the separator); Japanese letters are kept. A curator may
set the code by hand (``check_code``: six non-empty fields); it is then never derived
again (``Symbol.code_edited``).
"""

from __future__ import annotations

import re
from typing import Any

from archive.errors import InvalidInput

_OTHER = re.compile(r"[^\w.]+", re.UNICODE)
_CODE = re.compile(r"^[^\s-]+(-[^\s-]+){5}$")
MAX_FIELD = 40


def clean(text: str, empty: str) -> str:
    """One field: separators and spaces folded to ``_``, at most 40 characters."""
    out = _OTHER.sub("_", (text or "").strip()).strip("_")[:MAX_FIELD].strip("_")
    return out or empty


def stem_of(capture: Any) -> str:
    """The first five fields, from a capture."""
    genre = clean(capture.genre, "0")
    who = clean(capture.performer_romanized or capture.performer_name, "anon")
    when = capture.capture_date.strftime("%Y%m%d") if capture.capture_date else "00000000"
    what = clean(capture.piece or capture.title, "untitled")
    show = str(capture.id).replace("-", "")[:8]
    return f"{genre}-{who}-{when}-{what}-{show}"


def derive_code(capture: Any, taken: set[str] | None = None) -> str:
    """The code of a symbol whose exemplar is in ``capture``; ``times`` counts the codes
    of the same stem in the database (and in ``taken``, codes being made in this batch)."""
    from symbols.models import Symbol  # the model imports this module's users

    stem = stem_of(capture)
    existing = set(
        Symbol.objects.filter(code__startswith=stem + "-").values_list("code", flat=True)
    ) | {c for c in (taken or set()) if c.startswith(stem + "-")}
    n = len(existing) + 1
    while f"{stem}-{n:04d}" in existing:
        n += 1
    return f"{stem}-{n:04d}"


def check_code(code: str, field: str = "code") -> str:
    """A curator's code: six non-empty fields separated by ``-``, no spaces."""
    code = (code or "").strip()
    if len(code) > 255:
        raise InvalidInput(field, "at most 255 characters")
    if not _CODE.match(code):
        raise InvalidInput(
            field,
            "expected genre-who-when-what-show-times: six non-empty fields separated by"
            f" '-', without spaces (got {code[:60]!r})",
        )
    return code
