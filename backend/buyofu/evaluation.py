"""Scoring boundaries against truth files: result files and folders of them (``buyofu
evaluate``), and recordings (a take with its truth) with the paper's Table 1.

Nothing here knows a dataset's folder layout: a :class:`Recording` names its files, and
``bench/accuracy.py`` builds the recordings of the shared development data and the
accuracy report from them.
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from buyofu.errors import MotionFormatError
from buyofu.metrics import Score, Truth, evenly_spaced, load_truth, pooled, score

TOLERANCES = (5.0, 10.0, 15.0)


def scored_part(result: dict[str, Any], part: str | None) -> str | None:
    """The part a result is scored on: ``part`` when given, else the result's only
    available part (a DFKI result with the right-arm map has RAM and four unavailable
    parts), else None (the union of every available part).

    Parameters
    ----------
    result : dict
        A ``buyofu segment --json`` document.
    part : str, optional
        The part asked for.

    Returns
    -------
    str or None
        The part code, or None for the union.
    """
    if part is not None:
        return part
    parts = result.get("parts", {})
    available = [p for p, pr in parts.items() if isinstance(pr, dict) and pr.get("available")]
    return available[0] if len(available) == 1 else None


def same_take(result: dict[str, Any], truth: Truth, result_name: str, truth_name: str) -> None:
    """Refuse to score a result against the truth of another take.

    The two must last as long: the truth's ``n_frames`` at its ``fps`` and the result's
    at its own, within one frame of the slower rate (a result made with another
    ``--fps`` than the truth's take lasts longer or shorter, and its frames would be
    mapped to the wrong times).

    Parameters
    ----------
    result : dict
        A ``buyofu segment --json`` document (its ``fps`` and ``n_frames``).
    truth : Truth
        The manual boundaries.
    result_name, truth_name : str
        File names for the message.

    Raises
    ------
    MotionFormatError
        When the lengths disagree.
    """
    fps, n_frames = float(result["fps"]), int(result["n_frames"])
    ratio = fps / truth.fps
    if abs(truth.n_frames * ratio - n_frames) > max(1.0, ratio):
        raise MotionFormatError(
            truth_name,
            "n_frames",
            f"{truth.n_frames} frames at {truth.fps:g} fps ({truth.n_frames / truth.fps:.2f} s),"
            f" but the result {result_name} has {n_frames} at {fps:g} fps"
            f" ({n_frames / fps:.2f} s): not the same take (or not at the same rate)",
        )


def boundaries_for_scoring(
    result: dict[str, Any], part: str | None, name: str = "result"
) -> list[int]:
    """A result JSON's boundaries for one part, or the union of all available parts.

    Parameters
    ----------
    result : dict
        A ``buyofu segment --json`` document.
    part : str, optional
        The part to score; None: the result's only available part, else the union of
        every available part (:func:`scored_part`).
    name : str, optional
        The result's file name, for the message.

    Returns
    -------
    list of int
        Sorted frames at the result's ``fps``.

    Raises
    ------
    MotionFormatError
        If the part asked for is not in the result or is unavailable.

    Examples
    --------
    >>> doc = {"parts": {"RAM": {"available": True, "boundaries": [10, 40]},
    ...                  "LG": {"available": True, "boundaries": [10, 25]}}}
    >>> boundaries_for_scoring(doc, None), boundaries_for_scoring(doc, "LG")
    ([10, 25, 40], [10, 25])
    """
    parts = result.get("parts", {})
    part = scored_part(result, part)
    if part is not None:
        pr = parts.get(part)
        if pr is None or not pr.get("available"):
            have = [p for p, r in parts.items() if r.get("available")]
            why = "unavailable in" if pr is not None else "not in"
            raise MotionFormatError(
                name,
                f"parts.{part}",
                f"part {part} is {why} the result (available: {', '.join(have) or 'none'})",
            )
        return list(pr["boundaries"])
    out: set[int] = set()
    for pr in parts.values():
        if pr.get("available"):
            out.update(pr["boundaries"])
    return sorted(out)


def _load_result(path: Path) -> dict[str, Any]:
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise MotionFormatError(path.name, "", "result file not found") from None
    except OSError as exc:
        raise MotionFormatError(
            path.name, "", f"cannot read the result ({exc.strerror or exc})"
        ) from None
    except UnicodeDecodeError as exc:
        raise MotionFormatError(
            path.name, f"byte {exc.start}", "not a text file; expected a result JSON"
        ) from None
    except json.JSONDecodeError as exc:
        raise MotionFormatError(
            path.name, f"line {exc.lineno} column {exc.colno}", f"invalid JSON: {exc.msg}"
        ) from None
    if (
        not isinstance(data, dict)
        or "parts" not in data
        or "fps" not in data
        or "n_frames" not in data
    ):
        raise MotionFormatError(
            path.name, "", "not a 'buyofu segment --json' result (needs fps, n_frames, parts)"
        )
    return data


def score_result(
    result: dict[str, Any],
    truth: Truth,
    part: str | None,
    tolerance: float,
    name: str = "result",
) -> Score:
    """Score a result JSON against a truth.

    Parameters
    ----------
    result : dict
        A ``buyofu segment --json`` document.
    truth : Truth
        The manual boundaries of the same take.
    part : str, optional
        As in :func:`boundaries_for_scoring`.
    tolerance : float
        Matching window in 30 fps frames.
    name : str, optional
        The result's file name, for messages.

    Returns
    -------
    Score
    """
    det = boundaries_for_scoring(result, part, name)
    return score(
        det,
        truth.boundaries,
        fps=float(result["fps"]),
        n_frames=int(result["n_frames"]),
        tolerance=tolerance,
        truth_fps=truth.fps,
    )


def evaluate_paths(
    truth: Path,
    results: Path,
    *,
    part: str | None,
    tolerances: Iterable[float],
    missing: list[str] | None = None,
) -> list[dict[str, Any]]:
    """Pair truth files with result files (by name stem) and score every pair.

    Parameters
    ----------
    truth : Path
        A ``<name>.truth.json`` file, or a folder of them.
    results : Path
        A result JSON, or a folder holding ``<name>.json`` (or ``<name>.result.json``)
        for every truth file.
    part : str, optional
        As in :func:`boundaries_for_scoring`.
    tolerances : iterable of float
        Matching windows in 30 fps frames.
    missing : list, optional
        With a results folder: a truth file without its result is appended here (its
        name) and not scored, instead of being an error; a folder holding none of them
        is still one.

    Returns
    -------
    list of dict
        One row per truth file: ``{"name", "part", "scores": {str(tolerance): Score as
        dict}}``; ``part`` is the part scored, None for the union of all parts.

    Raises
    ------
    MotionFormatError
        For a folder without truth files, a missing result, a malformed file, or a
        result and a truth of different lengths (:func:`same_take`).
    """
    if truth.is_dir():
        truths = sorted(truth.glob("*.truth.json"))
        if not truths:
            raise MotionFormatError(str(truth), "", "no *.truth.json files in this folder")
    else:
        truths = [truth]
    rows = []
    skipped: list[str] = []
    skipped_stems: list[str] = []
    for t in truths:
        stem = t.name[: -len(".truth.json")] if t.name.endswith(".truth.json") else t.stem
        if results.is_dir():
            candidates = [results / f"{stem}.json", results / f"{stem}.result.json"]
            rpath = next((c for c in candidates if c.exists()), None)
            if rpath is None:
                if missing is None:
                    raise MotionFormatError(str(results), "", f"no result {stem}.json for {t.name}")
                skipped.append(t.name)
                skipped_stems.append(stem)
                continue
        else:
            rpath = results
        tr = load_truth(t)
        res = _load_result(rpath)
        same_take(res, tr, rpath.name, t.name)
        row: dict[str, Any] = {"name": stem, "part": scored_part(res, part), "scores": {}}
        for tol in tolerances:
            row["scores"][str(tol)] = score_result(res, tr, part, tol, rpath.name).to_dict()
        rows.append(row)
    if missing is not None:
        if not rows:
            raise MotionFormatError(
                str(results),
                "",
                f"no result for any of the {len(truths)} truth files (expected"
                f" <name>.json or <name>.result.json, such as {skipped_stems[0]}.json)",
            )
        missing.extend(skipped)
    return rows


def format_table(rows: list[dict[str, Any]], tolerances: Iterable[float]) -> str:
    """The rows of :func:`evaluate_paths` as a text table, one line per file and tolerance.

    Parameters
    ----------
    rows : list of dict
        From :func:`evaluate_paths`.
    tolerances : iterable of float
        The tolerances the rows were scored at.

    Returns
    -------
    str
    """
    lines = [
        f"{'recording':24} {'part':5} {'tol':>4} {'N_c':>4} {'N_d':>4} {'C_n%':>6} {'E_n':>5}"
        f" {'P':>5} {'R':>5} {'F1':>5}"
    ]
    for row in rows:
        part = row.get("part") or "union"
        for tol in tolerances:
            s = row["scores"][str(tol)]
            lines.append(
                f"{row['name'][:24]:24} {part:5} {tol:4g} {s['n_c']:4d} {s['n_d']:4d}"
                f" {s['c_n']:6.1f} {s['e_n']:5.2f} {s['precision']:5.2f} {s['recall']:5.2f}"
                f" {s['f1']:5.2f}"
            )
    if any(not row.get("part") for row in rows):
        lines.append("(union: the boundaries of every available part together)")
    return "\n".join(lines)


# ---------------------------------------------------------------------------
# Recordings: a take with its truth, scored on one part or the union of all


@dataclass
class Recording:
    """A take with its manual boundaries, and how it is scored.

    Attributes
    ----------
    dataset : str
        A label for reports (e.g. ``"dfki"``); nothing here depends on it.
    name : str
        The take's name (a truth file's stem).
    truth : Truth
        Its manual boundaries.
    files : dict of str to Path
        The take's files by kind: ``"c3d"`` and ``"markers"``, ``"bvh"``, ``"amc"`` and
        ``"asf"`` (see :func:`read_recording`).
    scored_part : str or None
        The part scored, or None for the union of all parts.
    """

    dataset: str
    name: str
    truth: Truth
    files: dict[str, Path]
    scored_part: str | None  # None: the union of all parts


def read_recording(rec: Recording, source: str | None = None) -> Any:
    """Read the take a recording names.

    Parameters
    ----------
    rec : Recording
        Its ``files`` name the take: ``"c3d"`` (with ``"markers"``, a marker map, if
        present), or ``"bvh"``, and ``"amc"`` with ``"asf"`` for ``source="asf_amc"``.
    source : {None, "bvh", "asf_amc"}
        Which of the files to read when a take comes in more than one format; default
        the C3D, else the BVH.

    Returns
    -------
    Motion
        The take, as :func:`buyofu.readers.read_motion` reads it.

    Raises
    ------
    MotionFormatError
        If the file is missing or malformed.
    """
    from buyofu.readers import read_motion

    files = rec.files
    if source == "asf_amc":
        return read_motion(files["amc"], asf=files["asf"])
    if "c3d" in files and source is None:
        from buyofu.readers.marker_maps import load_marker_map

        markers = load_marker_map(files["markers"]) if "markers" in files else None
        return read_motion(files["c3d"], markers=markers)
    return read_motion(files["bvh"])


def run_recording(
    rec: Recording, motion: Any, method: str, params: dict[str, Any] | None = None
) -> tuple[list[int], Any]:
    """Segment a recording's take and give the boundaries it is scored on.

    Parameters
    ----------
    rec : Recording
        Says which part is scored.
    motion : Motion
        The take (:func:`read_recording`).
    method : str
        A registered method name.
    params : dict, optional
        The method's parameters.

    Returns
    -------
    boundaries : list of int
        The scored part's boundaries, or the union of all parts', at ``motion.fps``.
    result : SegmentationResult
        The whole result.
    """
    from buyofu.segment import segment

    parts = [rec.scored_part] if rec.scored_part else None
    result = segment(motion, method=method, params=params, parts=parts)
    if rec.scored_part:
        return result.parts[rec.scored_part].boundaries, result
    return result.union_boundaries(), result


def score_recording(
    rec: Recording, detected: list[int], fps: float, n_frames: int, tol: float
) -> Score:
    """Score boundaries detected on a recording's take against its truth.

    Parameters
    ----------
    rec : Recording
        Its truth is the reference, at the truth's own rate.
    detected : list of int
        Frames at ``fps``.
    fps : float
        The take's frame rate.
    n_frames : int
        The take's length at ``fps``.
    tol : float
        Matching window in 30 fps frames.

    Returns
    -------
    Score
    """
    return score(
        detected,
        rec.truth.boundaries,
        fps=fps,
        n_frames=n_frames,
        tolerance=tol,
        truth_fps=rec.truth.fps,
    )


def chance_score(rec: Recording, count: int, fps: float, n_frames: int, tol: float) -> Score:
    """The chance floor: ``count`` evenly spaced boundaries, scored as
    :func:`score_recording` scores a detector's.

    Parameters
    ----------
    rec : Recording
        Its truth is the reference.
    count : int
        How many boundaries (a detector's count on this take).
    fps : float
        The take's frame rate.
    n_frames : int
        The take's length at ``fps``; the boundaries are spread over it.
    tol : float
        Matching window in 30 fps frames.

    Returns
    -------
    Score
    """
    return score_recording(rec, evenly_spaced(count, n_frames), fps, n_frames, tol)


def table1(
    recs: list[Recording],
    motions: dict[str, Any],
    method: str,
    params: dict[str, Any] | None = None,
    thr_ds: Iterable[int] = (5, 10, 15),
) -> dict[str, Any]:
    """The paper's Table 1 (thr_d = n, tolerance n) plus P/R/F1 and the chance F1.

    Parameters
    ----------
    recs : list of Recording
        The recordings, scored each on its part.
    motions : dict of str to Motion
        Their takes by recording name.
    method : str
        A registered method name; a method without ``thr_d_s`` runs once with its
        defaults and is scored at each tolerance.
    params : dict, optional
        Further parameters of the method.
    thr_ds : iterable of int
        The paper's ``n`` values (30 fps frames).

    Returns
    -------
    dict
        ``{"per_recording": {name: {n: {"score", "chance"}}}, "pooled": {n: {...}},
        "has_thr_d": bool}``, scores as dicts.
    """
    table: dict[str, Any] = {"per_recording": {}, "pooled": {}, "has_thr_d": True}
    per_n: dict[int, list[Score]] = {}
    chance_n: dict[int, list[Score]] = {}
    from dataclasses import fields

    from buyofu.segment import get_method

    has_thr_d = "thr_d_s" in {f.name for f in fields(get_method(method).params_type)}
    table["has_thr_d"] = has_thr_d
    for n in thr_ds:
        p = dict(params or {})
        if has_thr_d:  # the paper's protocol: thr_d = n, scored at tolerance n
            p.setdefault("thr_d_s", n / 30.0)
        for rec in recs:
            motion = motions[rec.name]
            det, _ = run_recording(rec, motion, method, p)
            s = score_recording(rec, det, motion.fps, motion.n_frames, float(n))
            c = chance_score(rec, len(det), motion.fps, motion.n_frames, float(n))
            table["per_recording"].setdefault(rec.name, {})[n] = {
                "score": s.to_dict(),
                "chance": c.to_dict(),
            }
            per_n.setdefault(n, []).append(s)
            chance_n.setdefault(n, []).append(c)
    for n in per_n:
        table["pooled"][n] = {
            "score": pooled(per_n[n]).to_dict(),
            "chance": pooled(chance_n[n]).to_dict(),
        }
    return table


def _fmt(v: float, d: int = 1) -> str:
    return "–" if v is None or (isinstance(v, float) and math.isnan(v)) else f"{v:.{d}f}"


def table1_markdown(table: dict[str, Any], names: list[str]) -> str:
    """A :func:`table1` result as a Markdown table: a column per recording, then ``all``.

    Parameters
    ----------
    table : dict
        From :func:`table1`.
    names : list of str
        The recordings' names, in column order.

    Returns
    -------
    str
    """
    cols = [*names, "all"]
    head = "| | " + " | ".join(cols) + " |\n|---|" + "---|" * len(cols) + "\n"

    def cell(name: str, n: int, key: str, which: str = "score") -> float:
        src = table["pooled"] if name == "all" else table["per_recording"][name]
        return src[n][which][key]

    ns = sorted(table["pooled"])
    rows = ["| N_c | " + " | ".join(str(cell(c, ns[0], "n_c")) for c in cols) + " |"]
    for n in ns:
        rows.append(
            f"| N_d (thr_d = {n}) | " + " | ".join(str(cell(c, n, "n_d")) for c in cols) + " |"
        )
    for n in ns:
        rows.append(
            f"| N_d / N_c ({n}) | " + " | ".join(_fmt(cell(c, n, "ratio"), 2) for c in cols) + " |"
        )
    for n in ns:
        rows.append(
            f"| E_{n} (frames) | " + " | ".join(_fmt(cell(c, n, "e_n"), 1) for c in cols) + " |"
        )
    for n in ns:
        rows.append(f"| C_{n} (%) | " + " | ".join(_fmt(cell(c, n, "c_n"), 1) for c in cols) + " |")
    for n in ns:
        rows.append(
            f"| P / R at ±{n} | "
            + " | ".join(
                f"{cell(c, n, 'precision'):.2f} / {cell(c, n, 'recall'):.2f}" for c in cols
            )
            + " |"
        )
    for n in ns:
        rows.append(f"| F1 at ±{n} | " + " | ".join(_fmt(cell(c, n, "f1"), 2) for c in cols) + " |")
    for n in ns:
        rows.append(
            f"| chance F1 at ±{n} | "
            + " | ".join(_fmt(cell(c, n, "f1", "chance"), 2) for c in cols)
            + " |"
        )
    return head + "\n".join(rows) + "\n"


def trimmed(rec: Recording, motion: Any, k: int) -> tuple[Recording, Any]:
    """The recording with its first ``k`` frames cut off (truth shifted, lost ones dropped).

    Parameters
    ----------
    rec : Recording
        The recording.
    motion : Motion
        Its take.
    k : int
        Frames to cut, at ``motion.fps``.

    Returns
    -------
    recording : Recording
        The truth shifted by ``k`` motion frames (in truth frames) and shortened;
        boundaries cut off with the frames are dropped.
    motion : Motion
        The take from frame ``k`` on.
    """
    from dataclasses import replace

    cut = motion.frames(k)
    shift = k * rec.truth.fps / motion.fps  # k motion frames, in truth frames
    n_truth = int(round(rec.truth.n_frames - shift))
    bounds = [int(round(b - shift)) for b in rec.truth.boundaries]
    truth = replace(rec.truth, n_frames=n_truth, boundaries=[b for b in bounds if 0 < b < n_truth])
    return replace(rec, truth=truth), cut
