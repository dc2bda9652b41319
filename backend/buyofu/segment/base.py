"""What a segmentation method is, and the candidate type the procedures pass around."""

from __future__ import annotations

from dataclasses import dataclass, field, fields
from typing import Any, ClassVar, Protocol

from buyofu.errors import ParameterError
from buyofu.features import MAX_GAP_S, Feed
from buyofu.segment.result import FeedCurves

COMMON_DOC = {
    "max_gap_s": "gaps of missing samples up to this long (s) are bridged (positions"
    " linearly, orientations by slerp; boundaries there are flagged in filled_boundaries);"
    " a longer gap, or one at either end, splits the part: the method runs on each piece"
    f" alone and no boundary is made in the gap (default {MAX_GAP_S} s)",
}


@dataclass
class Candidate:
    """A candidate boundary: frame, the cases behind it, and which feeds produced it."""

    frame: int
    cases: set[int]
    sources: dict[str, set[int]] = field(default_factory=dict)


@dataclass
class PartOutput:
    boundaries: list[int]
    cases: list[list[int]]
    sources: list[dict[str, list[int]]]
    thresholds: dict[str, float]
    curves: list[FeedCurves]


@dataclass(frozen=True)
class Params:
    """Base for a method's parameters: a dataclass with documented defaults.

    ``from_dict`` rejects unknown names and values of the wrong type, naming them.
    Times are in seconds (``*_s``). Every method takes ``max_gap_s`` (:data:`COMMON_DOC`).
    """

    max_gap_s: float = MAX_GAP_S

    DOC: ClassVar[dict[str, str]] = {}

    @classmethod
    def from_dict(cls, data: dict[str, Any] | None) -> Any:
        """Build and validate the parameters from values given by name.

        Parameters
        ----------
        data : dict or None
            Parameter values by field name (times in seconds); a name not given, or
            ``None`` for all, takes the default. A number given for a float field is
            converted to float.

        Returns
        -------
        Params
            An instance of ``cls``, validated.

        Raises
        ------
        ParameterError
            For an unknown name; a value of the wrong type (a bool field needs a bool, a
            number field an int or float but not a bool, a string field a str);
            ``max_gap_s`` outside ``[0, 10]`` seconds; or a value the subclass's
            ``validate`` rejects.
        """
        data = dict(data or {})
        known = {f.name: f for f in fields(cls)}
        unknown = sorted(set(data) - set(known))
        if unknown:
            raise ParameterError(
                f"unknown parameter(s) {', '.join(unknown)}; expected {', '.join(known)}"
            )
        values: dict[str, Any] = {}
        for name, value in data.items():
            default = getattr(cls, name, None)
            if isinstance(default, bool):
                if not isinstance(value, bool):
                    raise ParameterError(f"parameter {name} must be true or false, got {value!r}")
            elif isinstance(default, (int, float)):
                if isinstance(value, bool) or not isinstance(value, (int, float)):
                    raise ParameterError(f"parameter {name} must be a number, got {value!r}")
                value = type(default)(value) if isinstance(default, float) else value
            elif isinstance(default, str) and not isinstance(value, str):
                raise ParameterError(f"parameter {name} must be a string, got {value!r}")
            values[name] = value
        params = cls(**values)
        if not 0 <= params.max_gap_s <= 10:
            raise ParameterError(
                f"max_gap_s must be between 0 and 10 seconds, got {params.max_gap_s}"
            )
        params.validate()
        return params

    def __init_subclass__(cls, **kwargs: Any) -> None:
        # a method's DOC lists its own parameters; the common ones are added here
        super().__init_subclass__(**kwargs)
        cls.DOC = {**COMMON_DOC, **cls.__dict__.get("DOC", {})}

    def validate(self) -> None:  # pragma: no cover - overridden
        pass

    def to_dict(self) -> dict[str, Any]:
        """Every parameter by name, defaults included.

        Returns
        -------
        dict
            ``field name → value``, in field order; ``from_dict`` accepts it back.
        """
        return {f.name: getattr(self, f.name) for f in fields(self)}

    def changed(self) -> dict[str, Any]:
        """The parameters whose value differs from the method's default, by name.

        Returns
        -------
        dict
            ``field name → value`` for those fields only; empty for the defaults.
        """
        defaults = type(self)()
        return {
            f.name: getattr(self, f.name)
            for f in fields(self)
            if getattr(self, f.name) != getattr(defaults, f.name)
        }

    def min_primitive_s(self) -> float:
        """The shortest primitive (s) the method means to make with these parameters.

        A manual correction that would make a shorter one is refused by the web page. The
        base rule is one analysis frame (0 when the method runs at the file's rate).

        Returns
        -------
        float
            Seconds: ``1 / analysis_fps``, or 0.0 when there is no ``analysis_fps`` or it
            is 0.
        """
        fps = float(getattr(self, "analysis_fps", 0.0) or 0.0)
        return 1.0 / fps if fps > 0 else 0.0


class Method(Protocol):
    name: str
    version: str
    summary: str

    @property
    def params_type(self) -> type[Params]:
        """The method's parameter class.

        Returns
        -------
        type of Params
            The :class:`Params` subclass whose ``from_dict`` reads the method's parameters.
        """
        ...

    def run_part(self, part: str, feeds: list[Feed], fps: float, params: Any) -> PartOutput:
        """Find one part's boundaries.

        Parameters
        ----------
        part : str
            The part code (``HD``, ``BD``, ``RAM``, ``LAM``, ``LG``).
        feeds : list of Feed
            The part's representative points, all of the same length, sampled at
            ``fps``; :func:`buyofu.segment.segment` passes one stretch between long gaps
            at a time.
        fps : float
            The analysis rate the feeds are sampled at, frames per second.
        params : Params
            An instance of ``params_type``.

        Returns
        -------
        PartOutput
            Boundaries in analysis frames (strictly increasing, in ``1 .. n - 1``), their
            cases and sources, the thresholds used and one :class:`FeedCurves` per feed.
        """
        ...


def merge_close(candidates: list[Candidate], thr_d_frames: float) -> list[Candidate]:
    """Procedure 3 (and the case-3 merge of procedure 1): chain-merge close candidates.

    Walk the sorted candidates; while the next one is closer than ``thr_d_frames`` to
    the current one, replace both by ``floor((n1 + n2) / 2)`` with the union of their
    cases; the merged candidate is compared with the next in turn.

    Parameters
    ----------
    candidates : list of Candidate
        In any order; not modified.
    thr_d_frames : float
        Merge distance in frames (at the rate the candidates' frames are in); a gap
        strictly under it merges.

    Returns
    -------
    list of Candidate
        New candidates in frame order, with the merged cases and sources (copied sets).
    """
    ordered = sorted(candidates, key=lambda c: c.frame)
    out: list[Candidate] = []
    for cand in ordered:
        if out and cand.frame - out[-1].frame < thr_d_frames:
            cur = out[-1]
            merged_sources = {k: set(v) for k, v in cur.sources.items()}
            for k, v in cand.sources.items():
                merged_sources.setdefault(k, set()).update(v)
            out[-1] = Candidate(
                (cur.frame + cand.frame) // 2, cur.cases | cand.cases, merged_sources
            )
        else:
            out.append(
                Candidate(cand.frame, set(cand.cases), {k: set(v) for k, v in cand.sources.items()})
            )
    return out


def finish(
    candidates: list[Candidate], n_frames: int
) -> tuple[list[int], list[list[int]], list[dict[str, list[int]]]]:
    """Apply the output convention: frames in 1 .. n_frames - 1, strictly increasing.

    Frames are clamped into that range; a candidate that lands on or before the previous
    one's frame is folded into it (cases and sources united).

    Parameters
    ----------
    candidates : list of Candidate
        In any order.
    n_frames : int
        Length of the curve the frames index.

    Returns
    -------
    boundaries : list of int
        The frames; empty when ``n_frames < 2``.
    cases : list of list of int
        Each boundary's cases, sorted.
    sources : list of dict
        Each boundary's ``point → sorted cases``.
    """
    frames: list[int] = []
    cases: list[list[int]] = []
    sources: list[dict[str, list[int]]] = []
    for c in sorted(candidates, key=lambda c: c.frame):
        f = min(max(int(c.frame), 1), n_frames - 1)
        if n_frames < 2:
            break
        if frames and f <= frames[-1]:
            cases[-1] = sorted(set(cases[-1]) | c.cases)
            for k, v in c.sources.items():
                sources[-1][k] = sorted(set(sources[-1].get(k, [])) | v)
            continue
        frames.append(f)
        cases.append(sorted(c.cases))
        sources.append({k: sorted(v) for k, v in c.sources.items()})
    return frames, cases, sources


def merge_and_finish(
    frames: list[int],
    cases: list[int],
    points: list[str],
    thr_d_frames: float,
    n_frames: int,
) -> tuple[list[int], list[list[int]], list[dict[str, list[int]]]]:
    """``finish(merge_close(candidates, thr_d_frames), n_frames)``, the same output, for
    candidates given as three lists: the frame, the cases as bits (bit ``c - 1`` for
    case ``c``) and the feed point each came from (its sources: that point with its
    cases). A long take has thousands of candidates per part; this merges plain ints
    and small dicts instead of copying a :class:`Candidate` and its sets at each step.

    Parameters
    ----------
    frames : list of int
        Each candidate's frame, in any order.
    cases : list of int
        Each candidate's cases as bits (bit ``c - 1`` for case ``c``).
    points : list of str
        The feed point each candidate came from.
    thr_d_frames : float
        Merge distance in frames; a gap strictly under it merges.
    n_frames : int
        Length of the curve the frames index.

    Returns
    -------
    boundaries : list of int
        Strictly increasing frames in ``1 .. n_frames - 1``; empty when ``n_frames < 2``.
    cases : list of list of int
        Each boundary's cases, sorted.
    sources : list of dict
        Each boundary's ``point → sorted cases``.
    """
    # procedure 3, as merge_close: candidates in frame order (a stable sort), each
    # closer than thr_d to the last kept one merged into it at the floored mean
    kept: list[int] = []
    kept_cases: list[int] = []
    kept_sources: list[dict[str, int]] = []
    for k in sorted(range(len(frames)), key=frames.__getitem__):
        f, c, p = frames[k], cases[k], points[k]
        if kept and f - kept[-1] < thr_d_frames:
            kept[-1] = (kept[-1] + f) // 2
            kept_cases[-1] |= c
            src = kept_sources[-1]
            src[p] = src.get(p, 0) | c
        else:
            kept.append(f)
            kept_cases.append(c)
            kept_sources.append({p: c})
    # the output convention, as finish
    out: list[int] = []
    out_cases: list[int] = []
    out_sources: list[dict[str, int]] = []
    if n_frames >= 2:
        for k in sorted(range(len(kept)), key=kept.__getitem__):
            f = min(max(kept[k], 1), n_frames - 1)
            if out and f <= out[-1]:
                out_cases[-1] |= kept_cases[k]
                src = out_sources[-1]
                for p, c in kept_sources[k].items():
                    src[p] = src.get(p, 0) | c
                continue
            out.append(f)
            out_cases.append(kept_cases[k])
            out_sources.append(kept_sources[k])
    return (
        out,
        [_case_list(c) for c in out_cases],
        [{p: _case_list(c) for p, c in src.items()} for src in out_sources],
    )


def _case_list(bits: int) -> list[int]:
    """Bits (bit ``c - 1`` for case ``c``) → the sorted list of cases (a new list)."""
    if bits < len(_CASE_LISTS):
        return list(_CASE_LISTS[bits])  # thousands of calls on a long take: a lookup
    return [c + 1 for c in range(bits.bit_length()) if bits >> c & 1]


# the case lists of every combination of cases 1-5
_CASE_LISTS = tuple(tuple(c + 1 for c in range(5) if bits >> c & 1) for bits in range(32))
