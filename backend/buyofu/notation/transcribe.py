"""Transcribe a performance: a capture's primitives → a draft notation (docs/scores.md).

Each primitive of each part is placed as its nearest confirmed symbol of the same part,
by the symbol layer's distance (:func:`buyofu.symbols.distance` between
:class:`~buyofu.symbols.PrimitiveShape`), or marked *unknown* when even the nearest is
farther than ``threshold``.

The distance from a primitive to a symbol is the distance to the symbol's **nearest
member** (``rule="member"``, the default: a symbol is the set a curator confirmed, and
one close member is evidence enough), or to its exemplar alone (``rule="exemplar"``).
The default threshold, :data:`DEFAULT_THRESHOLD`, and how it was chosen are in
docs/scores.md (``make bench-transcribe``); it is a parameter of the API and of the bench.
"""

from __future__ import annotations

from collections.abc import Hashable, Sequence
from dataclasses import dataclass

import numpy as np

from buyofu.symbols import PrimitiveShape, distance

# The symbol layer's distance between normalised shapes (``symbols.distance``, its default
# metric); beyond it "unknown"
# (chosen on the DFKI takes, docs/scores.md "Transcribe").
DEFAULT_THRESHOLD = 0.2
RULES = ("member", "exemplar")


@dataclass
class SymbolShapes:
    """A confirmed symbol as transcription sees it: its key, its part, the shapes of its
    members and the index of its exemplar among them."""

    key: Hashable
    part: str
    members: list[PrimitiveShape]
    exemplar: int = 0


@dataclass
class Transcribed:
    """One primitive's placement: the symbol's key (None: unknown), the distance to the
    nearest symbol (inf when the part has none) and that symbol's key in any case."""

    symbol: Hashable | None
    distance: float
    nearest: Hashable | None


def symbol_distance(shape: PrimitiveShape, sym: SymbolShapes, rule: str = "member") -> float:
    """The distance from a shape to a symbol, by ``rule`` (see the module docstring).

    Parameters
    ----------
    shape : PrimitiveShape
        The primitive.
    sym : SymbolShapes
        A symbol of the shape's part with at least one member.
    rule : {"member", "exemplar"}, optional
        Distance to the nearest member (default), or to the exemplar alone.

    Returns
    -------
    float
        :func:`buyofu.symbols.distance` (its default metric), body sizes.

    Raises
    ------
    ValueError
        An unknown rule, or a member of another layout.
    """
    if rule == "exemplar":
        return distance(shape, sym.members[sym.exemplar])
    if rule == "member":
        return min(distance(shape, m) for m in sym.members)
    raise ValueError(f"unknown rule {rule!r}; rules are {', '.join(RULES)}")


def transcribe(
    shapes: Sequence[PrimitiveShape],
    symbols: Sequence[SymbolShapes],
    *,
    threshold: float = DEFAULT_THRESHOLD,
    rule: str = "member",
) -> list[Transcribed]:
    """Place every shape as its nearest symbol of its part, or unknown beyond ``threshold``.

    Parameters
    ----------
    shapes : sequence of PrimitiveShape
        The capture's primitives (any parts).
    symbols : sequence of SymbolShapes
        The confirmed symbols (any parts; each shape is compared with its part's only).
    threshold : float
        The largest distance at which a primitive is still placed as a symbol (>= 0).
    rule : {"member", "exemplar"}
        Distance to a symbol's nearest member, or to its exemplar.

    Returns
    -------
    list of Transcribed
        One per shape, in order.
    """
    if not (threshold >= 0):
        raise ValueError("threshold must be a distance >= 0")
    if rule not in RULES:
        raise ValueError(f"unknown rule {rule!r}; rules are {', '.join(RULES)}")
    by_part: dict[str, list[SymbolShapes]] = {}
    for s in symbols:
        if s.members:
            by_part.setdefault(s.part, []).append(s)
    out: list[Transcribed] = []
    for shape in shapes:
        best_key: Hashable | None = None
        best = float(np.inf)
        for sym in by_part.get(shape.part, []):
            d = symbol_distance(shape, sym, rule)
            if d < best:
                best, best_key = d, sym.key
        placed = best_key if best <= threshold else None
        out.append(Transcribed(placed, best, best_key))
    return out


def to_notation_frames(start: int, end: int, fps: float, notation_fps: float) -> tuple[int, int]:
    """A primitive's ``[start, end)`` frames at ``fps`` → ``(start, length)`` at the
    notation's rate (rounded; length at least one frame).

    Parameters
    ----------
    start, end : int
        The primitive's ``[start, end)`` frames at ``fps``.
    fps : float
        The capture's frame rate.
    notation_fps : float
        The notation's frame rate.

    Returns
    -------
    tuple of (int, int)
        ``(start, length)`` in frames at ``notation_fps``.
    """
    s = int(round(start * notation_fps / fps))
    e = int(round(end * notation_fps / fps))
    return s, max(1, e - s)
