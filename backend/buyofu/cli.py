"""The ``buyofu`` command.

Exit status: 0 on success, 2 for bad input (one line on stderr naming the file, the
place and what was expected; never a traceback), 1 for an internal error.

Start-up stays light: this module imports no numpy, SciPy or reader at import time, and
each subcommand imports what it uses, so ``buyofu --help`` and ``buyofu methods`` start
in a fraction of a second.
"""

from __future__ import annotations

import argparse
import gc
import json
import math
import os
import shutil
import sys
from pathlib import Path
from typing import Any

from buyofu.errors import MotionFormatError, ParameterError
from buyofu.segment import DEFAULT_METHOD, method_summaries

EXIT_BAD_INPUT = 2


class UsageError(Exception):
    pass


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="buyofu",
        description="Buyo-fu motion core: read captures, find motion primitive boundaries, score them.",
    )
    sub = p.add_subparsers(dest="command", required=True)

    s = sub.add_parser("segment", help="find primitive boundaries per body part")
    s.add_argument("file", help="a .bvh, .amc (with --asf), .c3d or sensor .csv file")
    s.add_argument("--asf", help="ASF skeleton for an AMC motion file")
    s.add_argument("--markers", help="marker map JSON (or a shipped map's name) for a C3D file")
    s.add_argument("--part-map", help="JSON part map overriding the automatic joint mapping")
    s.add_argument(
        "--part", action="append", help="HD, BD, RAM, LAM or LG (repeatable; default all)"
    )
    names = [name for name, _ in method_summaries()]
    s.add_argument(
        "--method",
        default=DEFAULT_METHOD,
        choices=names,
        help=f"segmentation method (default {DEFAULT_METHOD}; 'buyofu methods' describes each)",
    )
    s.add_argument(
        "--thr-d",
        type=float,
        help="merge distance in frames at 30 fps, 0 to 300 (paper: 5, 10, 15); methods with"
        " thr_d_s only",
    )
    s.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="any method parameter (times in seconds)",
    )
    s.add_argument("--units", help="override the detected length unit (m, cm, mm, in, ft)")
    s.add_argument("--up", help="override the up axis (Y or Z)")
    s.add_argument(
        "--fps",
        type=float,
        help="override the frame rate, 1 to 10000 (AMC files store none: 120 fps is assumed"
        " without it)",
    )
    s.add_argument("--json", action="store_true", help="print one JSON document")
    s.add_argument(
        "--curves", action="store_true", help="include the feature curves in the JSON (with --json)"
    )

    i = sub.add_parser("inspect", help="read a capture and print its ingest report")
    i.add_argument("file", help="a .bvh, .amc (with --asf), .c3d or sensor .csv file")
    i.add_argument("--asf", help="ASF skeleton for an AMC motion file")
    i.add_argument("--markers", help="marker map JSON (or a shipped map's name) for a C3D file")
    i.add_argument("--units", help="override the detected length unit (m, cm, mm, in, ft)")
    i.add_argument("--up", help="override the up axis (Y or Z)")
    i.add_argument("--fps", type=float, help="override the frame rate (see segment --fps)")
    i.add_argument("--json", action="store_true", help="print the report as one JSON document")

    e = sub.add_parser(
        "evaluate", help="score results against truth files (the paper's table and P/R/F1)"
    )
    e.add_argument("--truth", required=True, help="a .truth.json file, or a folder of them")
    e.add_argument(
        "results", help="a result JSON from 'segment --json', or a folder of <name>.json"
    )
    e.add_argument(
        "--part",
        help="part to score (default: the result's only available part, else the union"
        " of every available part; the table says which)",
    )
    e.add_argument(
        "--tolerance",
        type=float,
        action="append",
        help="tolerance in 30 fps frames, 0 to 300 (repeatable; default 5, 10, 15)",
    )
    e.add_argument("--json", action="store_true")

    sub.add_parser("methods", help="list the segmentation methods, one a line, name first")

    g = sub.add_parser(
        "suggest",
        help="suggest Buyo-fu symbols: cluster one part's primitives across captures",
        description=(
            "Cut each FILE into primitives of one part (with --method, or from"
            " <stem>.truth.json beside it), describe them (normalised for duration, the"
            " performer's size and heading) and cluster them into suggested symbols; the"
            " number of symbols is chosen by the clustering unless --symbols gives it."
        ),
    )
    g.add_argument("files", nargs="+", metavar="FILE")
    g.add_argument("--markers", help="marker map JSON for the C3D files")
    g.add_argument("--asf", help="ASF skeleton for the AMC files")
    g.add_argument("--part", required=True, help="HD, BD, RAM, LAM or LG")
    g.add_argument(
        "--method",
        default=DEFAULT_METHOD,
        choices=names,
        help=f"segmentation method (default {DEFAULT_METHOD})",
    )
    g.add_argument(
        "--boundaries-from",
        choices=["truth"],
        help="take each file's primitives from <file stem>.truth.json beside it"
        " (only boundaries, fps and n_frames are read)",
    )
    g.add_argument(
        "--symbols", type=int, metavar="N", help="force N symbols (default: chosen by the method)"
    )
    g.add_argument(
        "--cluster",
        help="clustering method (hdbscan, agglomerative, threshold; default: the library's)",
    )
    g.add_argument("--json", action="store_true", help="print one JSON document")
    return p


def _parse_param(text: str) -> tuple[str, Any]:
    if "=" not in text:
        raise UsageError(f"--param {text!r}: expected NAME=VALUE")
    name, raw = text.split("=", 1)
    value: Any
    try:
        value = json.loads(raw)
    except json.JSONDecodeError:
        value = raw
    return name.strip(), value


def _read(args: argparse.Namespace, points: Any = None) -> Any:
    from buyofu.readers import read_motion

    markers = None
    if getattr(args, "markers", None):
        from buyofu.readers.marker_maps import load_marker_map

        markers = load_marker_map(args.markers)
    return read_motion(
        args.file,
        asf=args.asf,
        markers=markers,
        units=args.units,
        up_axis=args.up,
        fps=getattr(args, "fps", None),
        points=points,
    )


def _segment_params(args: argparse.Namespace) -> dict[str, Any]:
    """``--param`` and ``--thr-d`` as the method's parameters, checked against the method,
    so an option the method does not take is named as the user typed it."""
    from dataclasses import fields

    from buyofu.segment import get_method

    params: dict[str, Any] = dict(_parse_param(t) for t in args.param)
    if args.thr_d is not None:
        known = {f.name for f in fields(get_method(args.method).params_type)}
        if "thr_d_s" not in known:
            raise UsageError(
                f"--thr-d: method {args.method} has no merge distance; its parameters are"
                f" {', '.join(sorted(known))} (give them with --param NAME=VALUE)"
            )
        if not (math.isfinite(args.thr_d) and 0 <= args.thr_d <= 300):
            raise UsageError(
                f"--thr-d {args.thr_d:g}: expected frames at 30 fps, from 0 to 300 (10 s)"
            )
        params["thr_d_s"] = args.thr_d / 30.0
    return params


def _read_part_map(path: str, motion: Any) -> Any:
    from buyofu.body import PartMap

    try:
        data = json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise MotionFormatError(Path(path).name, "", f"cannot read part map: {exc}") from None
    return PartMap.from_dict(data, motion)


def cmd_segment(args: argparse.Namespace) -> int:
    # One take per process, its arrays freed by reference counting: Python's cycle
    # collector ran some 200 times here, scanning the objects of numpy's and pyarrow's
    # imports, for about 200 small objects in reference cycles (about 0.04 s of a
    # 10-minute take's 1 s); they are left to the end of the process.
    enabled = gc.isenabled()
    gc.disable()
    _keep_freed_memory()
    try:
        return _segment(args)
    finally:
        if enabled:
            gc.enable()


# glibc's mallopt parameters (malloc.h)
_M_TRIM_THRESHOLD, _M_MMAP_THRESHOLD = -1, -3


def _keep_freed_memory() -> None:
    """One take per process: let glibc's malloc keep and reuse what is freed.

    By default glibc gives the top of its heap back to the kernel as soon as 128 KiB of
    it is free, and maps (then unmaps) every block above a threshold that only grows
    once such a block is freed. The kinematics and the segmentation allocate and free
    thousands of arrays of 64 KiB to a few MiB, so the same memory was handed back and
    faulted in again some 10,000 times (0.03-0.1 s of system time on a 10-minute take).
    Blocks up to 32 MiB (glibc's largest threshold) now come from the heap, and the heap
    is trimmed only past 256 MiB free; the process's peak memory does not change. Another
    C library, or no ``mallopt``: nothing is changed.
    """
    if not sys.platform.startswith("linux"):
        return
    try:
        import ctypes

        mallopt = ctypes.CDLL(None).mallopt
    except (OSError, AttributeError):  # pragma: no cover - not glibc
        return
    mallopt(_M_MMAP_THRESHOLD, 32 << 20)
    mallopt(_M_TRIM_THRESHOLD, 256 << 20)


def _segment(args: argparse.Namespace) -> int:
    from buyofu.segment import points_needed, segment

    params = _segment_params(args)
    chosen: dict[str, Any] = {}

    def points(skeleton: Any) -> set[str]:
        # A BVH reader asks, with the skeleton, which joints to compute: the part map is
        # chosen from every joint (as for a full read) and only its points and their
        # ancestors go through the kinematics (the same numbers, fewer joints).
        from buyofu.body import auto_part_map

        pm = _read_part_map(args.part_map, skeleton) if args.part_map else auto_part_map(skeleton)
        chosen["part_map"] = pm
        return points_needed(pm, args.part)

    motion = _read(args, points=points)
    part_map = chosen.get("part_map")
    if part_map is None and args.part_map:
        part_map = _read_part_map(args.part_map, motion)
    result = segment(
        motion,
        method=args.method,
        params=params,
        parts=args.part,
        part_map=part_map,
        strict_parts=bool(args.part),
    )
    note = _marker_map_note(args, motion, result)
    if note:
        import textwrap

        width = shutil.get_terminal_size((100, 24)).columns
        wrapped = textwrap.wrap(note, width, subsequent_indent="    ", break_on_hyphens=False)
        print("\n".join(wrapped), file=sys.stderr)
    if args.json:
        write_json(result.to_dict(curves=args.curves), sys.stdout)
        return 0
    width = shutil.get_terminal_size((100, 24)).columns
    sys.stdout.write(format_segmentation(result, motion, args.file, width))
    return 0


def write_json(doc: Any, out: Any) -> None:
    """Serialise ``doc`` once, with orjson, and write it in one go: UTF-8, compact (no
    space after ``,`` and ``:``), a newline at the end.

    A 10-minute take's result (some 4,500 boundaries, each with its feeds' values) took
    0.03-0.05 s through ``json.dumps`` and 0.003 s through orjson; ``json.dump`` streams
    through the pure-Python encoder, several times slower again. A NaN or an infinity
    (which ``json`` wrote as the invalid ``NaN``) is written as ``null``.

    Parameters
    ----------
    doc : Any
        JSON-able: dicts with str keys, lists, str, int, float, bool, None, and numpy
        scalars and arrays.
    out : text stream
        Where to write, e.g. ``sys.stdout``; its byte buffer when it has one.
    """
    import orjson

    # numpy scalars as numbers (json took numpy's float64, a subclass of float)
    data = orjson.dumps(doc, option=orjson.OPT_APPEND_NEWLINE | orjson.OPT_SERIALIZE_NUMPY)
    buffer = getattr(out, "buffer", None)
    if buffer is None:
        out.write(data.decode("utf-8"))
        return
    out.flush()  # whatever was written as text goes first
    buffer.write(data)
    buffer.flush()


def _marker_map_note(args: argparse.Namespace, motion: Any, result: Any) -> str:
    """For a C3D read without ``--markers``: which parts are unavailable and why."""
    rep = motion.report
    if rep is None or rep.format != "c3d" or args.markers:
        return ""
    missing = {p: r.reason for p, r in result.parts.items() if not r.available}
    if not missing:
        return ""
    from buyofu.readers.marker_inference import MAP_HINT

    info = rep.extra.get("marker_map", {})
    labels = rep.extra.get("labels", [])
    covered = [p for p, r in result.parts.items() if r.available]
    if info.get("source") == "none":
        why = (
            f"no shipped marker map covers its {len(labels)} marker labels"
            f" ({', '.join(labels[:6])}{', ...' if len(labels) > 6 else ''})"
        )
    elif info.get("source") == "inferred":
        why = (
            "no shipped marker map covers its labels, and the map read from the labels"
            f" covers only {', '.join(covered) or 'no part'}"
        )
    else:
        why = f"the shipped marker map {info.get('name')!r} it matched has no markers for them"

    def reason(text: str) -> str:
        # the readers' hint on what to do is said once, at the end
        return text.replace(f"; {MAP_HINT}", "").replace(MAP_HINT, "").strip("; ")

    reasons = "; ".join(f"{p}: {reason(r)}" for p, r in missing.items())
    return (
        f"buyofu: note: {rep.file}: parts {', '.join(missing)} are unavailable because {why}"
        f" ({reasons}). Give a marker map with --markers MAP.json (see docs/formats.md)."
    )


def format_segmentation(result: Any, motion: Any, file: str, width: int = 100) -> str:
    """The text report of ``segment``: per part, every boundary as its time in seconds,
    its frame and its cases by name, wrapped to ``width`` columns."""
    import textwrap

    from buyofu.segment.result import case_name

    def para(text: str) -> list[str]:
        return textwrap.wrap(text, width, subsequent_indent="    ", break_on_hyphens=False)

    def count(n: int, one: str, many: str = "") -> str:
        return f"{n} {one if n == 1 else many or one + 's'}"

    rep = motion.report
    lines = para(
        f"{rep.file if rep else file}: {count(result.n_frames, 'frame')} at {result.fps:g} fps"
        f" ({result.n_frames / result.fps:.2f} s), method {result.method}"
    )
    seen: set[int] = set()
    for part, pr in result.parts.items():
        if not pr.available:
            lines += para(f"{part}: unavailable: {pr.reason}")
            continue
        pts = ", ".join(c.point for c in pr.curves)
        n_b = len(pr.boundaries)
        lines += para(
            f"{part} ({pts}): {count(n_b, 'boundary', 'boundaries')},"
            f" {count(len(pr.primitives), 'primitive')}" + ("; time (frame) cases:" if n_b else "")
        )
        entries = []
        for b, cases in zip(pr.boundaries, pr.cases, strict=True):
            seen.update(cases)
            entries.append(f"{b / result.fps:.3f} s ({b}) " + "+".join(map(case_name, cases)))
        lines += _wrap(entries, width, indent="  ", sep="; ")
        for note in pr.notes:  # what the JSON's notes say: gaps not bridged, the frame used
            lines += textwrap.wrap(
                f"note: {note}",
                width,
                initial_indent="  ",
                subsequent_indent="    ",
                break_on_hyphens=False,
            )
    if seen:
        lines += para("cases: " + ", ".join(f"{case_name(c)} = case {c}" for c in sorted(seen)))
    return "\n".join(lines) + "\n"


def _wrap(entries: list[str], width: int, indent: str, sep: str = "") -> list[str]:
    """Entries joined by ``sep``, a line broken only between entries."""
    out: list[str] = []
    line = indent
    for k, e in enumerate(entries):
        piece = e + (sep.rstrip() if k < len(entries) - 1 else "")
        if line.strip() and len(line) + 1 + len(piece) > width:
            out.append(line)
            line = indent
        line += (" " if line.strip() else "") + piece
    if line.strip():
        out.append(line)
    return out


def cmd_inspect(args: argparse.Namespace) -> int:
    from buyofu.body import auto_part_map

    motion = _read(args)
    report = motion.report.to_dict() if motion.report else {}
    report["part_map"] = auto_part_map(motion).to_dict()
    if args.json:
        sys.stdout.write(json.dumps(report, ensure_ascii=False, default=str) + "\n")
        return 0
    for key in (
        "format",
        "file",
        "fps",
        "n_frames",
        "n_points",
        "source_units",
        "scale_to_metres",
        "up_axis",
        "up_axis_source",
        "mixed_rotation_orders",
    ):
        print(f"{key:22} {report.get(key)}")
    for a in report.get("assumptions", []):
        print(f"{'assumed':22} {a}")
    for w in report.get("warnings", []):
        print(f"{'warning':22} {w}")
    for part, info in report["part_map"]["parts"].items():
        print(f"{part:22} roles {info['roles']}, {len(info['points'])} points")
    miss = {k: v for k, v in report.get("missing_share", {}).items() if v}
    if miss:
        print(f"{'missing share':22} " + ", ".join(f"{k} {v:.1%}" for k, v in miss.items()))
    return 0


def cmd_methods(_: argparse.Namespace) -> int:
    # The registry's summaries: no method module (numpy, SciPy) is imported.
    for name, summary in method_summaries():
        star = " (default)" if name == DEFAULT_METHOD else ""
        print(f"{name:16} {summary}{star}")
    return 0


def cmd_evaluate(args: argparse.Namespace) -> int:
    from buyofu.evaluation import evaluate_paths, format_table

    tolerances = args.tolerance or [5.0, 10.0, 15.0]
    for tol in tolerances:
        if not (math.isfinite(tol) and 0 <= tol <= 300):
            raise UsageError(f"--tolerance {tol:g}: expected frames at 30 fps, from 0 to 300")
    missing: list[str] = []
    rows = evaluate_paths(
        Path(args.truth),
        Path(args.results),
        part=args.part.upper() if args.part else None,
        tolerances=tolerances,
        missing=missing,
    )
    if args.json:
        write_json(rows, sys.stdout)
    else:
        print(format_table(rows, tolerances))
    if missing:  # scored what has a result; the rest named, not an error
        shown = ", ".join(missing[:5]) + (
            f" and {len(missing) - 5} more" if len(missing) > 5 else ""
        )
        print(
            f"buyofu: note: {len(missing)} of {len(missing) + len(rows)} truth files have no"
            f" result and were not scored: {shown}",
            file=sys.stderr,
        )
    return 0


def _truth_spans(path: Path, motion: Any) -> list[tuple[int, int]]:
    """The primitives ``<stem>.truth.json`` gives a capture: each segment between
    consecutive boundaries, the file's ends included, at the capture's own rate. Only
    ``boundaries``, ``fps`` and ``n_frames`` are read."""
    name = path.name
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise MotionFormatError(
            name, "", "truth file not found (--boundaries-from truth)"
        ) from None
    except OSError as exc:
        raise MotionFormatError(name, "", f"cannot read truth file ({exc.strerror})") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise MotionFormatError(name, "", f"not a JSON truth file ({exc})") from None
    if not isinstance(data, dict):
        raise MotionFormatError(name, "", "a truth file is a JSON object")
    fps, n_frames, bounds = data.get("fps"), data.get("n_frames"), data.get("boundaries")
    if (
        isinstance(fps, bool)
        or not isinstance(fps, int | float)
        or not math.isfinite(fps)
        or fps <= 0
    ):
        raise MotionFormatError(name, "fps", "expected a positive number")
    if isinstance(n_frames, bool) or not isinstance(n_frames, int) or n_frames < 1:
        raise MotionFormatError(name, "n_frames", "expected a positive integer")
    if not isinstance(bounds, list) or not all(
        isinstance(b, int) and not isinstance(b, bool) for b in bounds
    ):
        raise MotionFormatError(name, "boundaries", "expected a list of integer frames")
    if any(not 0 < b < n_frames for b in bounds) or any(
        b1 <= b0 for b0, b1 in zip(bounds, bounds[1:], strict=False)
    ):
        raise MotionFormatError(
            name, "boundaries", f"expected strictly increasing frames in 1 .. {n_frames - 1}"
        )
    ratio = motion.fps / float(fps)
    if abs(n_frames * ratio - motion.n_frames) > max(1.0, ratio):
        raise MotionFormatError(
            name,
            "n_frames",
            f"{n_frames} frames at {fps:g} fps, but the capture has {motion.n_frames}"
            f" at {motion.fps:g} fps",
        )
    cuts = sorted({min(max(int(round(b * ratio)), 1), motion.n_frames - 1) for b in bounds})
    edges = [0, *cuts, motion.n_frames]
    return [(a, b) for a, b in zip(edges, edges[1:], strict=False) if b > a]


def _suggest_read(path: str, args: argparse.Namespace) -> Any:
    from buyofu.readers import detect_format, read_motion

    fmt = detect_format(path)
    markers = None
    if args.markers and fmt == "c3d":
        from buyofu.readers.marker_maps import load_marker_map

        markers = load_marker_map(args.markers)
    return read_motion(path, asf=args.asf if fmt == "asf_amc" else None, markers=markers)


def cmd_suggest(args: argparse.Namespace) -> int:
    from buyofu.body import PARTS, auto_part_map
    from buyofu.features import PartUnavailable
    from buyofu.symbols import CLUSTER_METHODS, describe, distance_matrix, nearest, suggest

    args.part = args.part.upper()  # as segment --part takes it
    if args.part not in PARTS:
        raise UsageError(f"--part {args.part}: expected one of {', '.join(PARTS)}")
    if args.symbols is not None and args.symbols < 1:
        raise UsageError(f"--symbols {args.symbols}: expected a number of symbols >= 1")
    if args.cluster is not None and args.cluster not in CLUSTER_METHODS:
        raise UsageError(f"--cluster {args.cluster}: expected one of {', '.join(CLUSTER_METHODS)}")
    shapes: list[Any] = []
    files: list[str] = []
    lacking: list[str] = []
    for path in args.files:
        motion = _suggest_read(path, args)
        if args.boundaries_from == "truth":
            p = Path(path)
            stem = p.name.split(".")[0] if "." in p.name else p.name
            spans = _truth_spans(p.with_name(f"{stem}.truth.json"), motion)
        else:
            from buyofu.segment import segment

            result = segment(motion, method=args.method, parts=[args.part])
            pr = result.parts[args.part]
            if not pr.available:
                lacking.append(f"{path}: part {args.part}: {pr.reason}")
                continue
            spans = [(int(a), int(b)) for a, b in pr.primitives]
        try:
            got = describe(motion, args.part, spans, auto_part_map(motion))
        except PartUnavailable as exc:
            lacking.append(f"{path}: part {args.part}: {exc}")
            continue
        shapes += got
        files += [path] * len(got)
    if not shapes:
        if lacking:
            raise UsageError("; ".join(lacking) + " (no file has this part)")
        raise UsageError(f"{args.files[0]}: no primitive of part {args.part}")
    for line in lacking:
        print(f"buyofu: note: {line}: skipped", file=sys.stderr)
    d = distance_matrix(shapes)
    sug = suggest(shapes, n_symbols=args.symbols, method=args.cluster, matrix=d)
    neigh = nearest(shapes, k=50, matrix=d)
    labels = [int(x) for x in sug.labels]
    doc = {
        "part": args.part,
        "method": "truth" if args.boundaries_from == "truth" else args.method,
        "n_symbols": sug.n_symbols,
        "symbols": [
            {
                "symbol": k,
                "exemplar": ex,
                "members": [i for i, lab in enumerate(labels) if lab == k],
            }
            for k, ex in enumerate(sug.exemplars)
        ],
        "primitives": [
            {
                "file": f,
                "start": sh.start,
                "end": sh.end,
                "symbol": None if lab < 0 else lab,
                "neighbours": nb,
            }
            for f, sh, lab, nb in zip(files, shapes, labels, neigh, strict=True)
        ],
    }
    if args.json:
        write_json(doc, sys.stdout)
        return 0
    sys.stdout.write(format_suggestion(doc, sug.method))
    return 0


def format_suggestion(doc: dict[str, Any], cluster_method: str) -> str:
    """The readable table of ``suggest``: the symbols, then one row per primitive."""
    prims = doc["primitives"]
    n_free = sum(p["symbol"] is None for p in prims)
    lines = [
        f"part {doc['part']}, primitives from {doc['method']}: {len(prims)} primitives,"
        f" {doc['n_symbols']} suggested symbols ({cluster_method}), {n_free} in none",
        "",
        f"{'symbol':>6}  {'members':>7}  exemplar",
    ]
    for s in doc["symbols"]:
        ex = prims[s["exemplar"]]
        lines.append(
            f"{s['symbol']:>6}  {len(s['members']):>7}  #{s['exemplar']} {ex['file']}"
            f" [{ex['start']}, {ex['end']})"
        )
    lines += ["", f"{'#':>4}  {'symbol':>6}  {'start':>6}  {'end':>6}  file  (nearest)"]
    for i, p in enumerate(prims):
        sym = "-" if p["symbol"] is None else str(p["symbol"])
        near = ", ".join(f"#{j}" for j in p["neighbours"][:3])
        lines.append(f"{i:>4}  {sym:>6}  {p['start']:>6}  {p['end']:>6}  {p['file']}  ({near})")
    return "\n".join(lines) + "\n"


COMMANDS = {
    "suggest": cmd_suggest,
    "segment": cmd_segment,
    "inspect": cmd_inspect,
    "evaluate": cmd_evaluate,
    "methods": cmd_methods,
}


def main(argv: list[str] | None = None) -> int:
    parser = _parser()
    given = sys.argv[1:] if argv is None else argv
    for flag, value in zip(given, given[1:], strict=False):
        # argparse reads "--up -Z" as two options and says "expected one argument"
        if flag == "--up" and value.upper() in ("-X", "-Y", "-Z"):
            down = value.upper() != "-X"  # X is no up axis either way
            parser.error(
                f"--up {value}: the up axis is Y or Z"
                + ("; a downward axis is not supported" if down else "")
            )
    args = parser.parse_args(argv)
    if getattr(args, "curves", False) and not args.json:  # it was ignored without a word
        parser.error("--curves adds the curves to the JSON document: give --json too")
    try:
        return COMMANDS[args.command](args)
    except (MotionFormatError, ParameterError, UsageError) as exc:
        print(f"buyofu: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except MemoryError:
        print("buyofu: error: not enough memory for this file", file=sys.stderr)
        return EXIT_BAD_INPUT
    except BrokenPipeError:
        return 0
    except OSError as exc:  # e.g. the output on a full disk: its reason, not "internal"
        where = f"{exc.filename}: " if exc.filename else "writing the output: "
        print(f"buyofu: error: {where}{exc.strerror or exc}", file=sys.stderr)
        return 1
    except Exception as exc:  # the last line of defence: a message, not a traceback
        if os.environ.get("BUYOFU_DEBUG"):
            raise
        print(f"buyofu: internal error ({type(exc).__name__}): {exc}", file=sys.stderr)
        return 1


def run() -> None:  # pragma: no cover - the process entry, tested through the command
    """The ``buyofu`` command: :func:`main`, its output flushed, and the process ended
    at once with its exit status (``os._exit``).

    Python's own shutdown would then tear down every module and free every object one
    by one (numpy's and pyarrow's included): about 0.05-0.08 s of CPU after a 10-minute
    take, for nothing the command needs; the system frees the memory in one go. No
    command leaves a file open or registers work for the end of the process.
    """
    code = main()
    for stream in (sys.stdout, sys.stderr):
        if stream is None:  # closed by the caller (2>&-): nothing to flush
            continue
        try:
            stream.flush()
        except BrokenPipeError:  # the reader went away: nothing left to tell it (as in main)
            pass
        except OSError as exc:  # e.g. a full disk: the output is incomplete, say so
            if stream is not sys.stderr and sys.stderr is not None:
                try:
                    print(f"buyofu: error: writing the output: {exc}", file=sys.stderr)
                    sys.stderr.flush()
                except OSError:
                    pass
            code = code or 1
    os._exit(code)


if __name__ == "__main__":  # pragma: no cover
    run()
