"""Numbers read from text formats (BVH, ASF/AMC), with errors that say where and what.

Every reader of a text format turns tokens into numbers in two ways: a few header
numbers one at a time (an ``OFFSET``, a bone's ``direction``), and a block of many
numbers at once by numpy's C parser. The first kind goes through :func:`parse_number`
and :func:`parse_numbers`; when the second kind fails, :func:`first_bad_token` finds the
token to name. Either way the error is a :class:`~buyofu.errors.MotionFormatError`
naming the file, the place (``line N`` or a section such as ``:units``) and what was
expected.

>>> parse_numbers(["1", "2.5", "-3e-1"], 3, "a.asf", 4, "direction").tolist()
[1.0, 2.5, -0.3]
>>> parse_number("inf", "a.bvh", 7, "OFFSET")
Traceback (most recent call last):
...
buyofu.errors.MotionFormatError: a.bvh: line 7: OFFSET: expected a finite number, got 'inf'
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from buyofu.errors import MotionFormatError

# How much of a bad token an error message shows.
SHOWN_CHARS = 40


def where_of(line: int | str) -> str:
    """``7`` → ``"line 7"``; a place that is already a string (``":units"``) is kept.

    Parameters
    ----------
    line : int or str
        Line number, or a place already written out.

    Returns
    -------
    str
        The place as an error message names it.
    """
    return f"line {line}" if isinstance(line, int) else line


def shown(token: str | bytes) -> str:
    """A token as an error message shows it: quoted, at most 40 characters.

    Parameters
    ----------
    token : str or bytes
        Token as read; bytes are decoded as UTF-8, bad bytes replaced.

    Returns
    -------
    str
        ``repr`` of the token's first :data:`SHOWN_CHARS` characters.
    """
    if isinstance(token, bytes):
        token = token.decode("utf-8", "replace")
    return repr(token[:SHOWN_CHARS])


def is_number(token: str | bytes) -> bool:
    """True when Python's ``float`` reads ``token`` (``nan`` and ``inf`` included).

    Parameters
    ----------
    token : str or bytes
        Token to test.

    Returns
    -------
    bool
        Whether ``float(token)`` succeeds.
    """
    try:
        float(token)
    except ValueError:
        return False
    return True


def parse_number(token: str, file: str, line: int | str, what: str) -> float:
    """``token`` as a finite float; ``line`` is a line number or a place such as ``":units"``.

    Parameters
    ----------
    token : str
        Text to read.
    file : str
        File name the error message names.
    line : int or str
        Line number (shown as ``line N``) or a place such as ``":units"``, kept as is.
    what : str
        What is being read (``"OFFSET"``, ``"direction"``), named in the error message.

    Returns
    -------
    float
        The finite value.

    Raises
    ------
    MotionFormatError
        When ``token`` is not a number, or is NaN or infinite.
    """
    try:
        value = float(token)
    except ValueError:
        raise MotionFormatError(
            file, where_of(line), f"{what}: expected a number, got {shown(token)}"
        ) from None
    if not math.isfinite(value):
        raise MotionFormatError(
            file, where_of(line), f"{what}: expected a finite number, got {shown(token)}"
        )
    return value


def parse_numbers(
    tokens: Sequence[str], count: int, file: str, line: int | str, what: str
) -> np.ndarray:
    """Exactly ``count`` finite numbers as a float64 array ``(count,)``.

    Parameters
    ----------
    tokens : Sequence[str]
        Tokens to read, one number each.
    count : int
        Number of tokens required.
    file : str
        File name the error message names.
    line : int or str
        Line number (shown as ``line N``) or a place such as ``":units"``, kept as is.
    what : str
        What is being read (``"OFFSET"``, ``"direction"``), named in the error message.

    Returns
    -------
    np.ndarray
        ``(count,)`` float64 values, in token order.

    Raises
    ------
    MotionFormatError
        When there are not exactly ``count`` tokens, or one is not a finite number.
    """
    if len(tokens) != count:
        raise MotionFormatError(
            file, where_of(line), f"{what} needs {count} numbers, got {len(tokens)}"
        )
    return np.array([parse_number(t, file, line, what) for t in tokens], dtype=np.float64)


# The frame rates a capture may have: from 1 fps (slower is not motion capture; the
# analysis resamples to 30 fps, so a slower take would be interpolated up to 30 times
# over) to 10,000 fps (above the fastest optical and inertial systems; the anti-alias
# filter's kernel grows with the rate).
FPS_MIN = 1.0
FPS_MAX = 10_000.0


def check_fps(fps: float, file: str, where: str = "fps") -> float:
    """A frame rate, given by the caller (``fps=``, ``--fps``) or read from a file: a
    number from :data:`FPS_MIN` to :data:`FPS_MAX` frames per second.

    Parameters
    ----------
    fps : float
        Frame rate as given, frames per second; anything ``float()`` accepts.
    file : str
        File name the error message names.
    where : str, optional
        Place the error message names (an option, or the file's field, such as
        ``"POINT:RATE"``); default ``"fps"``.

    Returns
    -------
    float
        The rate as a float, frames per second.

    Raises
    ------
    MotionFormatError
        When ``fps`` is not a number, or is outside the supported range (NaN and the
        infinities included).
    """
    try:
        value = float(fps)
    except (TypeError, ValueError):
        raise MotionFormatError(file, where, f"fps must be a number, got {fps!r}") from None
    if not (math.isfinite(value) and value > 0):
        raise MotionFormatError(file, where, f"fps must be a positive number, got {fps!r}")
    if not FPS_MIN <= value <= FPS_MAX:
        raise MotionFormatError(
            file,
            where,
            f"{value:g} fps is outside the supported {FPS_MIN:g} to {FPS_MAX:g} frames per second",
        )
    return value


def first_bad_token(tokens: Sequence[str | bytes]) -> int | None:
    """Index of the first token that is not a number, or None (slow path, errors only).

    Parameters
    ----------
    tokens : Sequence[str or bytes]
        Tokens of a block that numpy failed to parse.

    Returns
    -------
    int or None
        Index into ``tokens`` of the first one :func:`is_number` refuses; None when all
        read (``nan`` and ``inf`` count as numbers here).
    """
    for k, tok in enumerate(tokens):
        if not is_number(tok):
            return k
    return None


__all__ = [
    "FPS_MAX",
    "FPS_MIN",
    "check_fps",
    "first_bad_token",
    "is_number",
    "parse_number",
    "parse_numbers",
    "shown",
    "where_of",
]
