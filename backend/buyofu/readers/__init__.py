"""Readers: every supported capture format becomes one :class:`~buyofu.motion.Motion`.

``read_motion(path, ...)`` picks the reader from the file's extension (``.bvh``,
``.amc`` with ``asf=``, ``.asf`` with ``amc=``, ``.c3d`` with an optional marker map,
``.csv`` six-DOF sensor data). Every reader raises
:class:`~buyofu.errors.MotionFormatError` for bad input and attaches an
:class:`~buyofu.motion.IngestReport` to the motion it returns.
"""

from __future__ import annotations

from collections.abc import Callable, Collection
from pathlib import Path
from typing import TYPE_CHECKING, Any

from buyofu.errors import MotionFormatError
from buyofu.motion import Motion

if TYPE_CHECKING:
    from buyofu.readers.marker_maps import MarkerMap

FORMATS = {
    ".bvh": "bvh",
    ".amc": "asf_amc",
    ".asf": "asf_amc",
    ".c3d": "c3d",
    ".csv": "sensor_csv",
}


def detect_format(path: str | Path) -> str:
    """The reader a file needs, from its extension (case ignored).

    Parameters
    ----------
    path : str or Path
        File name or path; only its suffix is looked at, the file is not opened.

    Returns
    -------
    str
        ``"bvh"``, ``"asf_amc"`` (for ``.amc`` and ``.asf``), ``"c3d"`` or ``"sensor_csv"``.

    Raises
    ------
    MotionFormatError
        When the extension is none of :data:`FORMATS`.
    """
    ext = Path(path).suffix.lower()
    try:
        return FORMATS[ext]
    except KeyError:
        raise MotionFormatError(
            str(path),
            "",
            f"unsupported file type {ext or '(no extension)'!r}; expected one of "
            + ", ".join(sorted(e for e in FORMATS if e != ".asf")),  # an .asf goes with its .amc
        ) from None


def read_motion(
    path: str | Path,
    *,
    asf: str | Path | None = None,
    markers: str | Path | dict[str, Any] | MarkerMap | None = None,
    units: str | None = None,
    up_axis: str | None = None,
    fps: float | None = None,
    name: str | None = None,
    points: Callable[[Motion], Collection[str]] | None = None,
) -> Motion:
    """Read any supported capture. ``units``, ``up_axis`` and ``fps`` override what the
    file says or the reader assumes, for every format (``fps`` matters most for AMC
    files, which store no rate: 120 fps is assumed without it).

    ``asf`` (an AMC's skeleton) and ``markers`` (a C3D's marker map) apply to one format
    each; given for another, they are refused (a :class:`MotionFormatError` naming the
    option) rather than silently ignored. ``name`` is the file name to use in messages
    (defaults to ``path``'s name), so a service reading an uploaded temporary file can
    name the user's file. ``points`` lets the BVH reader compute only the joints a
    caller needs (:func:`buyofu.readers.bvh.parse_bvh`); other readers return every point.

    Parameters
    ----------
    path : str or Path
        Capture file to read; for ASF/AMC, the AMC motion file.
    asf : str or Path, optional
        ASF skeleton of an AMC file; required for AMC, refused for other formats.
    markers : str, Path, dict, MarkerMap or None, optional
        C3D marker map: a map file's path, its parsed dict, or a :class:`MarkerMap`; None
        lets the C3D reader choose. Refused for other formats.
    units : str, optional
        Length unit of the file's coordinates (``m``, ``cm``, ``mm``, ``in``, ``ft``); None
        keeps what the file says or the reader assumes.
    up_axis : str, optional
        ``"Y"`` or ``"Z"``; None keeps the file's or the reader's default.
    fps : float, optional
        File frame rate, frames per second; None keeps the file's (120 for AMC).
    name : str, optional
        File name for messages and for picking the format; default ``path``'s name.
    points : callable, optional
        BVH only: given the parsed motion, returns the joint names to compute; None
        computes every joint. Ignored by the other readers.

    Returns
    -------
    Motion
        The capture, with its :class:`~buyofu.motion.IngestReport` attached.

    Raises
    ------
    MotionFormatError
        For an unsupported extension, an option given for the wrong format, an AMC without
        ``asf``, an ASF given as ``path``, or bad input found by the reader.
    """
    if name is None and Path(path).is_dir():  # it said "unsupported file type '(no extension)'"
        raise MotionFormatError(
            Path(path).name or str(path),
            "",
            "is a folder; expected a capture file ("
            + ", ".join(sorted(e for e in FORMATS if e != ".asf"))
            + ")",
        )
    fmt = detect_format(name or path)
    display = name or Path(path).name
    if markers is not None and fmt != "c3d":
        raise MotionFormatError(
            display, "markers", "a marker map applies to C3D files only; give none for this file"
        )
    if asf is not None and fmt != "asf_amc":
        raise MotionFormatError(
            display, "asf", "an ASF skeleton applies to AMC files only; give none for this file"
        )
    if fmt == "bvh":
        from buyofu.readers.bvh import read_bvh

        return read_bvh(path, units=units, up_axis=up_axis, fps=fps, name=display, points=points)
    if fmt == "asf_amc":
        from buyofu.readers.acclaim import read_asf_amc

        p = Path(name or path)
        if p.suffix.lower() == ".asf":
            raise MotionFormatError(
                display,
                "",
                "an ASF file is a skeleton only; give the AMC motion file"
                " and the ASF as its skeleton",
            )
        if asf is None:
            raise MotionFormatError(
                display, "", "an AMC motion file needs its ASF skeleton (--asf SKELETON.asf)"
            )
        return read_asf_amc(asf, path, units=units, up_axis=up_axis, fps=fps, name=display)
    if fmt == "c3d":
        from buyofu.readers.c3d import read_c3d

        return read_c3d(path, markers=markers, units=units, up_axis=up_axis, fps=fps, name=display)
    from buyofu.readers.sensor_csv import read_sensor_csv

    return read_sensor_csv(path, units=units, up_axis=up_axis, fps=fps, name=display)


__all__ = ["FORMATS", "detect_format", "read_motion"]
