"""Marker maps: which markers of a capture make up each body point (a role).

A marker map is JSON::

    {"name": "my_lab",                      # optional; defaults to the file's stem
     "description": "...",                  # optional
     "points": {"root": ["LASI", "RASI", "LPSI", "RPSI"],
                "right_hand": ["RWRA", "RWRB", "RFIN"], ...}}

The keys of ``points`` are the names of the points the reader produces: the body
model's roles (``root``, ``chest``, ``neck``, ``head``, ``right_shoulder``,
``right_elbow``, ``right_hand``, ``right_hip``, ``right_knee``, ``right_foot`` and the
``left_`` ones) or free names. Each point is the centroid of its markers; the first three
markers also define its orientation (see :mod:`buyofu.readers.c3d`).

Labels are matched exactly first, then without a subject prefix (``"Subject:LFHD"`` is
``LFHD``), then ignoring case, then without a QTM skeleton prefix (``"Q_HeadL"`` is
``HeadL``: QTM names a skeleton's markers ``<prefix>_<label>``). A map may carry a
``reference`` string: where its labels come from (the shipped maps name their source). A map given by the user must name only labels the file
has. The default maps shipped in ``buyofu/data/markers_*.json`` are tried in
:data:`DEFAULT_MAP_FILES` order when no map is given; a default map fits when at least
``min_label_share`` of its labels are present, and then uses the labels that are (a point
with none of its labels is dropped).
"""

from __future__ import annotations

import difflib
import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

from buyofu.errors import MotionFormatError

# Shipped maps, tried in this order (the first that fits wins).
DEFAULT_MAP_FILES: tuple[str, ...] = (
    "markers_plug_in_gait.json",
    "markers_plug_in_gait_upper.json",
    "markers_plug_in_gait_lower.json",
    "markers_qualisys_sports.json",
    "markers_qualisys_animation.json",
    "markers_optitrack_baseline.json",
)

# Drawing skeleton over the body model's roles: each role's parent, nearest first. A
# point's parent is the first of these that the motion has (-1 if none).
ROLE_PARENTS: dict[str, tuple[str, ...]] = {
    "root": (),
    "chest": ("root",),
    "neck": ("chest", "root"),
    "head": ("neck", "chest", "root"),
    "right_shoulder": ("chest", "neck", "root"),
    "left_shoulder": ("chest", "neck", "root"),
    "right_elbow": ("right_shoulder", "chest", "root"),
    "left_elbow": ("left_shoulder", "chest", "root"),
    "right_hand": ("right_elbow", "right_shoulder", "chest", "root"),
    "left_hand": ("left_elbow", "left_shoulder", "chest", "root"),
    "right_hip": ("root",),
    "left_hip": ("root",),
    "right_knee": ("right_hip", "root"),
    "left_knee": ("left_hip", "root"),
    "right_foot": ("right_knee", "right_hip", "root"),
    "left_foot": ("left_knee", "left_hip", "root"),
}


def role_parents(names: Sequence[str]) -> tuple[int, ...]:
    """Parent index of each point named by a role (-1 for free names and the root).

    Parameters
    ----------
    names : Sequence[str]
        Point names of a motion, in its order.

    Returns
    -------
    tuple of int
        For each name, the index in ``names`` of the first of its :data:`ROLE_PARENTS`
        present, else -1.
    """
    index = {n: i for i, n in enumerate(names)}
    out = []
    for n in names:
        parent = -1
        for cand in ROLE_PARENTS.get(n, ()):
            if cand in index:
                parent = index[cand]
                break
        out.append(parent)
    return tuple(out)


def strip_prefix(label: str) -> str:
    """``"Subject:LFHD"`` → ``"LFHD"`` (Vicon Nexus writes ``SUBJECT:LABEL``).

    Parameters
    ----------
    label : str
        Marker label as in the file.

    Returns
    -------
    str
        The part after the last ``:``, spaces stripped (the whole label without one).
    """
    return label.rsplit(":", 1)[-1].strip()


@dataclass(frozen=True)
class MarkerMap:
    name: str
    points: dict[str, tuple[str, ...]]
    description: str = ""
    min_label_share: float = 1.0
    source: str = "given"  # "given" (by the user), "default" (shipped) or "inferred"
    reference: str = ""  # where the labels come from (shipped maps)

    @property
    def labels(self) -> tuple[str, ...]:
        """Every label the map names, once, in map order.

        Returns
        -------
        tuple of str
            Labels in order of first appearance over ``points``.
        """
        seen: dict[str, None] = {}
        for labels in self.points.values():
            for label in labels:
                seen.setdefault(label, None)
        return tuple(seen)

    def to_dict(self) -> dict[str, Any]:
        """The map as JSON-ready data (as in the ingest report's ``marker_map``).

        Returns
        -------
        dict
            ``name``, ``description``, ``source`` and ``points`` (point -> list of labels),
            plus ``reference`` when set; ``min_label_share`` is left out.
        """
        out: dict[str, Any] = {
            "name": self.name,
            "description": self.description,
            "source": self.source,
            "points": {k: list(v) for k, v in self.points.items()},
        }
        if self.reference:
            out["reference"] = self.reference
        return out


def _map_error(map_name: str, where: str, message: str) -> MotionFormatError:
    return MotionFormatError(map_name, where, message)


def marker_map_from_dict(
    data: Any, *, name: str = "marker map", source: str = "given"
) -> MarkerMap:
    """Validate a parsed map. ``name`` is used in messages when the map has none.

    Parameters
    ----------
    data : Any
        Parsed JSON: an object with ``points`` and optional ``name``, ``description``,
        ``reference`` and ``min_label_share`` (a number in (0, 1], default 1).
    name : str, optional
        Map name for messages, and the map's name when ``data`` has none.
    source : str, optional
        ``"given"`` (default), ``"default"`` or ``"inferred"``, stored as ``source``.

    Returns
    -------
    MarkerMap
        Point names and labels stripped of surrounding spaces; a single label string
        becomes a one-label point.

    Raises
    ------
    MotionFormatError
        When ``data`` is not an object, a field has the wrong type or value, ``points`` is
        empty, a point has no labels, or a point lists a label twice.
    """
    if not isinstance(data, Mapping):
        raise _map_error(name, "", "a marker map is a JSON object with a 'points' object")
    map_name = data.get("name", name)
    if not isinstance(map_name, str) or not map_name.strip():
        raise _map_error(name, "name", "'name' must be a non-empty string")
    description = data.get("description", "")
    if not isinstance(description, str):
        raise _map_error(map_name, "description", "'description' must be a string")
    reference = data.get("reference", "")
    if not isinstance(reference, str):
        raise _map_error(map_name, "reference", "'reference' must be a string")
    share = data.get("min_label_share", 1.0)
    if isinstance(share, bool) or not isinstance(share, int | float) or not 0 < share <= 1:
        raise _map_error(map_name, "min_label_share", "must be a number in (0, 1]")
    points = data.get("points")
    if not isinstance(points, Mapping) or not points:
        raise _map_error(
            map_name, "points", "expected a non-empty object of point name -> list of labels"
        )
    out: dict[str, tuple[str, ...]] = {}
    for point, labels in points.items():
        if not isinstance(point, str) or not point.strip():
            raise _map_error(map_name, "points", "point names must be non-empty strings")
        if isinstance(labels, str):
            labels = [labels]
        if (
            not isinstance(labels, list)
            or not labels
            or not all(isinstance(x, str) and x.strip() for x in labels)
        ):
            raise _map_error(
                map_name,
                f"point {point!r}",
                "expected a non-empty list of marker labels (strings)",
            )
        clean = tuple(x.strip() for x in labels)
        dup = sorted({x for x in clean if clean.count(x) > 1})
        if dup:
            raise _map_error(map_name, f"point {point!r}", f"label {dup[0]!r} is listed twice")
        if point.strip() in out:  # " root " and "root" are one point
            raise _map_error(
                map_name, f"point {point!r}", f"point {point.strip()!r} is listed twice"
            )
        out[point.strip()] = clean
    return MarkerMap(
        name=map_name.strip(),
        points=out,
        description=description,
        min_label_share=float(share),
        source=source,
        reference=reference,
    )


def load_marker_map(
    source: str | Path | Mapping[str, Any], *, source_kind: str = "given"
) -> MarkerMap:
    """A map from a JSON file, a parsed dict, or the name of a shipped default map.

    Parameters
    ----------
    source : str, Path or Mapping
        Path of a JSON map file; a parsed map; or, when no such file exists, the name of
        a shipped map (e.g. ``"plug_in_gait"``).
    source_kind : str, optional
        ``source`` recorded on a map read from a file or a dict; default ``"given"``.
        A shipped map keeps ``"default"``.

    Returns
    -------
    MarkerMap
        The validated map.

    Raises
    ------
    MotionFormatError
        When the file does not exist and is no shipped map's name, cannot be read, is
        not UTF-8 or not valid JSON, or the map is invalid (:func:`marker_map_from_dict`).
    """
    if isinstance(source, Mapping):
        return marker_map_from_dict(source, name="marker map", source=source_kind)
    path = Path(source)
    if not path.exists():
        shipped = {m.name: m for m in default_marker_maps()}
        if str(source) in shipped:
            return shipped[str(source)]
        raise _map_error(
            path.name,
            "",
            "marker map not found (give a JSON file or one of the shipped maps: "
            + ", ".join(shipped)
            + ")",
        )
    try:
        text = path.read_text(encoding="utf-8-sig")
    except OSError as exc:
        raise _map_error(path.name, "", f"cannot read marker map ({exc.strerror})") from None
    except UnicodeDecodeError as exc:
        raise _map_error(path.name, f"byte {exc.start}", "marker map is not UTF-8 text") from None
    return parse_marker_map(text, name=path.name, stem=path.stem, source_kind=source_kind)


def parse_marker_map(
    text: str, *, name: str, stem: str | None = None, source_kind: str = "given"
) -> MarkerMap:
    """A map from the text of a JSON map file.

    Parameters
    ----------
    text : str
        JSON text of the map.
    name : str
        File name the error messages name.
    stem : str, optional
        Map name when the JSON has no ``name``; default ``name``.
    source_kind : str, optional
        ``source`` recorded on the map; default ``"given"``.

    Returns
    -------
    MarkerMap
        The validated map.

    Raises
    ------
    MotionFormatError
        For invalid or too deeply nested JSON, or an invalid map; the error names
        ``name``.
    """
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise _map_error(
            name, f"line {exc.lineno} column {exc.colno}", f"invalid JSON in marker map: {exc.msg}"
        ) from None
    except RecursionError:  # json's C decoder gives up on deep nesting this way
        raise _map_error(
            name, "", "marker map nests too deeply; expected an object of point -> labels"
        ) from None
    if isinstance(data, Mapping) and "name" not in data:
        data = {**data, "name": stem or name}
    try:
        return marker_map_from_dict(data, name=name, source=source_kind)
    except MotionFormatError as exc:
        # Name the map file (not only its "name" field) so the user finds it.
        if exc.file != name:
            raise MotionFormatError(name, exc.where, exc.message) from None
        raise


_DEFAULTS: list[MarkerMap] | None = None


def default_marker_maps() -> list[MarkerMap]:
    """The shipped maps in the order they are tried.

    Returns
    -------
    list of MarkerMap
        One map per :data:`DEFAULT_MAP_FILES` entry, ``source`` ``"default"``; read once
        and cached, a new list on each call.
    """
    global _DEFAULTS
    if _DEFAULTS is None:
        maps = []
        base = resources.files("buyofu") / "data"
        for fname in DEFAULT_MAP_FILES:
            text = (base / fname).read_text(encoding="utf-8")
            maps.append(parse_marker_map(text, name=fname, stem=fname[:-5], source_kind="default"))
        _DEFAULTS = maps
    return list(_DEFAULTS)


@dataclass
class ResolvedMap:
    """A map applied to one file's labels."""

    map: MarkerMap
    indices: dict[str, list[int]]  # point -> marker columns, map order
    sources: dict[str, list[str]]  # point -> labels as in the file
    absent: dict[str, list[str]] = field(default_factory=dict)  # default maps only
    dropped: list[str] = field(default_factory=list)  # points with no label present
    label_share: float = 1.0
    warnings: list[str] = field(default_factory=list)


class _LabelIndex:
    """Exact, then prefix-stripped, then case-insensitive label lookup."""

    def __init__(self, labels: Sequence[str]) -> None:
        self.labels = list(labels)
        self.exact: dict[str, int] = {}
        self.stripped: dict[str, list[int]] = {}
        self.folded: dict[str, list[int]] = {}
        self.unprefixed: dict[str, list[int]] = {}
        for i, lab in enumerate(labels):
            self.exact.setdefault(lab, i)
            s = strip_prefix(lab)
            self.stripped.setdefault(s, []).append(i)
            self.folded.setdefault(s.casefold(), []).append(i)
            if "_" in s:
                self.unprefixed.setdefault(s.split("_", 1)[1].casefold(), []).append(i)

    def find(self, label: str) -> tuple[int | None, list[int]]:
        """``(index or None, ambiguous candidates)``."""
        if label in self.exact:
            return self.exact[label], []
        key = strip_prefix(label)
        for table, k in (
            (self.stripped, key),
            (self.folded, key.casefold()),
            (self.unprefixed, key.casefold()),
        ):
            hits = table.get(k, [])
            if len(hits) == 1:
                return hits[0], []
            if len(hits) > 1:
                return hits[0], hits
        return None, []


def _available(labels: Sequence[str], wanted: str, limit: int = 8) -> str:
    close = difflib.get_close_matches(wanted, labels, n=3, cutoff=0.6)
    shown = list(dict.fromkeys([*close, *labels]))[:limit]
    more = f" … ({len(labels)} in all)" if len(labels) > len(shown) else ""
    return ", ".join(repr(x) for x in shown) + more


def resolve_map(m: MarkerMap, labels: Sequence[str], *, file: str, strict: bool) -> ResolvedMap:
    """Apply a map to a file's labels.

    ``strict`` (user maps): a label the file lacks is a :class:`MotionFormatError`
    naming the map, the point and the label. Otherwise (default maps) absent labels are
    skipped and reported.

    Parameters
    ----------
    m : MarkerMap
        Map to apply.
    labels : Sequence[str]
        The file's marker labels, in column order.
    file : str
        Capture file name the error messages name.
    strict : bool
        True: absent or ambiguous labels raise; False: they are skipped (absent) or the
        first match is used (ambiguous), with a warning.

    Returns
    -------
    ResolvedMap
        Marker columns and file labels per point (points with no label found are in
        ``dropped``), and ``label_share``: the share of the map's labels found.

    Raises
    ------
    MotionFormatError
        With ``strict``, when a label is not in the file or matches several markers.
    """
    index = _LabelIndex(labels)
    indices: dict[str, list[int]] = {}
    sources: dict[str, list[str]] = {}
    absent: dict[str, list[str]] = {}
    dropped: list[str] = []
    warnings: list[str] = []
    found_labels: set[str] = set()
    for point, wanted in m.points.items():
        cols: list[int] = []
        for label in wanted:
            i, ambiguous = index.find(label)
            if i is None:
                if strict:
                    raise MotionFormatError(
                        file,
                        f"marker map {m.name!r}, point {point!r}",
                        f"label {label!r} is not in the file; available labels: "
                        + _available(labels, label),
                    )
                absent.setdefault(point, []).append(label)
                continue
            if ambiguous:
                names = ", ".join(repr(labels[k]) for k in ambiguous)
                if strict:
                    raise MotionFormatError(
                        file,
                        f"marker map {m.name!r}, point {point!r}",
                        f"label {label!r} matches several markers ({names}); give the full label",
                    )
                warnings.append(f"label {label!r} matches {names}; used {labels[i]!r}")
            if i not in cols:
                cols.append(i)
            found_labels.add(label)
        if not cols:
            dropped.append(point)
            continue
        indices[point] = cols
        sources[point] = [labels[i] for i in cols]
    all_labels = m.labels
    share = len(found_labels) / len(all_labels) if all_labels else 0.0
    return ResolvedMap(m, indices, sources, absent, dropped, share, warnings)


def match_default_map(labels: Sequence[str], *, file: str) -> ResolvedMap | None:
    """The first shipped map that fits ``labels``, or None.

    Parameters
    ----------
    labels : Sequence[str]
        The file's marker labels, in column order.
    file : str
        Capture file name for messages.

    Returns
    -------
    ResolvedMap or None
        The first map, in :data:`DEFAULT_MAP_FILES` order, that gives at least one point
        and finds at least its ``min_label_share`` of its labels (applied leniently);
        None when none does.
    """
    for m in default_marker_maps():
        r = resolve_map(m, labels, file=file, strict=False)
        if r.indices and r.label_share >= m.min_label_share:
            return r
    return None


__all__ = [
    "DEFAULT_MAP_FILES",
    "ROLE_PARENTS",
    "MarkerMap",
    "ResolvedMap",
    "default_marker_maps",
    "load_marker_map",
    "marker_map_from_dict",
    "match_default_map",
    "parse_marker_map",
    "resolve_map",
    "role_parents",
    "strip_prefix",
]
