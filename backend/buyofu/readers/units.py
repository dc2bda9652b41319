"""Length units and up axes shared by the readers."""

from __future__ import annotations

from buyofu.errors import MotionFormatError

SCALE_TO_METRES = {
    "m": 1.0,
    "cm": 0.01,
    "mm": 0.001,
    "in": 0.0254,
    "inch": 0.0254,
    "inches": 0.0254,
    "ft": 0.3048,
}


def scale_for(units: str, file: str, where: str = "units") -> float:
    """The factor that converts a length unit to metres (``"cm"`` → ``0.01``).

    Parameters
    ----------
    units : str
        Unit name, case and surrounding spaces ignored: ``m``, ``cm``, ``mm``, ``in``/``inch``/
        ``inches``, ``ft``, or the spelled-out metre, centimetre and millimetre (either spelling).
    file : str
        File name the error message names.
    where : str, optional
        Place the error message names (the option or header line); default ``"units"``.

    Returns
    -------
    float
        Metres per one ``units``.

    Raises
    ------
    MotionFormatError
        When ``units`` is not a known length unit.
    """
    key = units.strip().lower()
    if key in ("meter", "meters", "metre", "metres"):
        key = "m"
    if key in ("centimeter", "centimeters", "centimetre", "centimetres"):
        key = "cm"
    if key in ("millimeter", "millimeters", "millimetre", "millimetres"):
        key = "mm"
    try:
        return SCALE_TO_METRES[key]
    except KeyError:
        raise MotionFormatError(
            file, where, f"unknown length unit {units[:40]!r}; expected one of m, cm, mm, in, ft"
        ) from None


UP_AXES = ("Y", "Z")


def parse_up_axis(value: str, file: str, where: str = "up_axis") -> str:
    """``"Y"``/``"+y"``/``"Z"``… → ``"Y"`` or ``"Z"``; anything else is a
    :class:`MotionFormatError` naming ``where`` (the option or the header line).

    Parameters
    ----------
    value : str
        Up axis as given: ``Y`` or ``Z``, any case, with an optional leading ``+``.
    file : str
        File name the error message names.
    where : str, optional
        Place the error message names; default ``"up_axis"``.

    Returns
    -------
    str
        ``"Y"`` or ``"Z"``.

    Raises
    ------
    MotionFormatError
        When ``value`` is not Y or Z (a ``-`` sign is refused too).
    """
    key = str(value).strip().upper().lstrip("+")
    if key not in UP_AXES:
        down = key in ("-Y", "-Z")  # -X: no up axis either way
        why = "; a downward axis is not supported" if down else ""
        raise MotionFormatError(file, where, f"up axis must be Y or Z, got {value!r}{why}")
    return key


def guess_units_from_extent(extent: float) -> str:
    """Guess a skeleton's length unit from its rest pose's largest extent.

    The largest extent (over X, Y and Z) of a standing, lying or T-posed person is their
    height or arm span, 0.5-2.5 m, whichever axis is up. An extent below 5 is taken as
    metres, from 5 up to (not including) 400 as centimetres (or inches, which are
    indistinguishable and rarer), 400 and above as millimetres; a zero, negative or NaN
    extent gives metres.

    Parameters
    ----------
    extent : float
        Largest extent of the rest pose over X, Y and Z, in the file's own length unit.

    Returns
    -------
    str
        ``"m"``, ``"cm"`` or ``"mm"``, a key of :data:`SCALE_TO_METRES`.

    >>> guess_units_from_extent(1.7), guess_units_from_extent(170.0), guess_units_from_extent(1700.0)
    ('m', 'cm', 'mm')
    """
    if extent <= 0 or extent != extent:
        return "m"
    if extent < 5:
        return "m"
    if extent < 400:
        return "cm"
    return "mm"
