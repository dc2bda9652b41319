"""Buyo-fu symbols (舞踊符), the pure core: primitive shapes, their distance, suggested symbols.

>>> from buyofu.symbols import describe, suggest, nearest   # doctest: +SKIP

- :mod:`buyofu.symbols.shape`: :func:`describe` a capture's spans of one part as
  :class:`PrimitiveShape` (normalised for duration, the performer's size and heading);
- :mod:`buyofu.symbols.similar`: the exact :func:`distance`, :func:`distance_matrix`,
  :func:`nearest` and :func:`rerank` (for approximate-index candidates) with
  :func:`similar_distance` (the shape distance and the relative duration);
- :mod:`buyofu.symbols.cluster`: :func:`suggest`, the number of symbols chosen by the
  method (:data:`CLUSTER_METHODS`, :data:`DEFAULT_CLUSTER_METHOD`), or given.

``docs/symbols.md`` explains the choices and their figures on the DFKI takes.
"""

from __future__ import annotations

from buyofu.symbols.cluster import (
    CLUSTER_METHODS,
    DEFAULT_CLUSTER_METHOD,
    VERSION,
    Suggested,
    suggest,
)
from buyofu.symbols.shape import PrimitiveShape, describe
from buyofu.symbols.similar import (
    distance,
    distance_matrix,
    nearest,
    rerank,
    similar_distance,
    similar_distances,
)

__all__ = [
    "CLUSTER_METHODS",
    "DEFAULT_CLUSTER_METHOD",
    "VERSION",
    "PrimitiveShape",
    "Suggested",
    "describe",
    "distance",
    "distance_matrix",
    "nearest",
    "rerank",
    "similar_distance",
    "similar_distances",
    "suggest",
]
