"""Acclaim ASF/AMC reader (the CMU Graphics Lab Motion Capture Database format).

The ASF file is the skeleton (:mod:`.asf`), the AMC file the motion (:mod:`.amc`);
:mod:`.pose` turns both into positions and rotations (the kinematics are described
there), and :func:`read_asf_amc` makes them one :class:`~buyofu.motion.Motion` with its
ingest report.

Units: an Acclaim ``:units`` ``length L`` is a multiplier (the spec's example: ``2.54``
for data in cm with local units in inches), so a value ``v`` is ``v / L`` inches and
``v / L * 0.0254`` metres; CMU files have ``length 0.45``. ``units=`` overrides this: it
names the unit of the numbers as written in both files (``L`` is then ignored).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from buyofu.errors import MotionFormatError
from buyofu.kinematics import Z_UP_TO_Y_UP, matrices_to_quaternions, to_y_up
from buyofu.motion import IngestReport, Motion
from buyofu.readers.acclaim.amc import AmcMotion, parse_amc
from buyofu.readers.acclaim.asf import ROTATION_DOFS, AsfSkeleton, parse_asf, read_text
from buyofu.readers.acclaim.pose import build_points, compute_pose
from buyofu.readers.numbers import check_fps, shown
from buyofu.readers.units import parse_up_axis, scale_for

INCH_IN_METRES = 0.0254
# AMC files store no frame rate; the CMU database is captured at 120 fps.
DEFAULT_FPS = 120.0


def _rotation_sequences_conflict(sequences: list[str]) -> bool:
    """True when two bones rotate about the same pair of axes in opposite sequences."""
    precedes: set[tuple[str, str]] = set()
    for seq in sequences:
        for i, a in enumerate(seq):
            for b in seq[i + 1 :]:
                precedes.add((a, b))
    return any((b, a) in precedes for a, b in precedes)


def _refuse_non_finite(
    positions: np.ndarray, motion: AmcMotion, names: list[str], file: str
) -> None:
    """Positions (float32 metres, one row per frame in the file) that are not finite:
    every number was finite, but bone lengths and translations add up to more."""
    bad = ~np.isfinite(positions).all(axis=2)
    if not bad.any():
        return
    row, point = (int(x) for x in np.argwhere(bad)[0])
    number = int(motion.frame_numbers[row]) if motion.frame_numbers.size else row
    raise MotionFormatError(
        file,
        f"frame {number}",
        f"the position of {shown(names[point])} is beyond the float32 range (3.4e38) in metres;"
        " the ASF lengths and the AMC translations add up to more",
    )


def read_asf_amc(
    asf_path: str | Path,
    amc_path: str | Path,
    *,
    units: str | None = None,
    up_axis: str | None = None,
    name: str | None = None,
    fps: float | None = None,
) -> Motion:
    """Read an Acclaim skeleton (ASF) and motion (AMC) into a :class:`Motion`.

    ``units`` names the unit of the numbers written in the files (``"in"``, ``"cm"``, ...),
    overriding the ASF's ``:units length`` reading. ``up_axis`` (``"Y"``, the Acclaim
    convention, or ``"Z"``) is the files' vertical axis, rotated into Y up. ``name`` is
    the AMC file's name in messages (defaults to its file name). ``fps`` overrides the
    frame rate (AMC files store none; 120 fps, the CMU rate, is assumed and said so in
    the report unless the AMC has ``:SAMPLES-PER-SECOND``).

    Frames go to their numbers (the first number is frame 0); frames the numbers skip
    are missing samples (NaN), counted in ``missing_share`` and ``inserted_frames``.
    Positions ``(n_frames, n_points, 3)`` float32 metres, Y up; orientations
    ``(n_frames, n_points, 4)`` float32 global quaternions (x, y, z, w).

    Parameters
    ----------
    asf_path : str or Path
        ASF skeleton file.
    amc_path : str or Path
        AMC motion file.
    units : str, optional
        Unit of the numbers in both files; None reads ``:units length`` as the multiplier
        to inches.
    up_axis : str, optional
        ``"Y"`` or ``"Z"``; None means Y (the files declare none).
    name : str, optional
        AMC file name for messages and the report; default ``amc_path``'s name.
    fps : float, optional
        Frame rate, frames per second; None takes ``:SAMPLES-PER-SECOND``, else 120.

    Returns
    -------
    Motion
        One frame per AMC frame number from the first to the last, at ``fps``, with its
        :class:`~buyofu.motion.IngestReport` (format ``"asf_amc"``).

    Raises
    ------
    MotionFormatError
        For any bad input (unreadable files, bad syntax, bad ``units``/``up_axis``/``fps``,
        positions beyond the float32 range).
    """
    asf_file = Path(asf_path).name
    amc_file = name or Path(amc_path).name
    up = "Y" if up_axis is None else parse_up_axis(up_axis, amc_file)
    skeleton = parse_asf(read_text(asf_path, asf_file, "ASF"), asf_file)
    motion = parse_amc(read_text(amc_path, amc_file, "AMC"), amc_file, skeleton)
    tree = build_points(skeleton)

    assumptions = list(skeleton.assumptions)
    if units is None:
        multiplier = skeleton.length_multiplier
        scale = INCH_IN_METRES / multiplier
        source_units = "in" if multiplier == 1.0 else f"in/{multiplier:g}"
        assumptions.append(
            f"ASF :units length {multiplier:g} read as the Acclaim multiplier to inches: a"
            f" value v is v / {multiplier:g} inches (scale to metres {scale:.6g})"
        )
    else:
        scale = scale_for(units, amc_file)
        source_units = units
        assumptions.append(
            f"units={units!r} given: file values are {units} (ASF :units length ignored)"
        )
    if fps is not None:
        frame_rate = check_fps(fps, amc_file)
        fps_source = "given"
        if motion.samples_per_second is not None:
            said = f"its :SAMPLES-PER-SECOND says {motion.samples_per_second:g}"
        else:
            said = "AMC files store no frame rate"
        assumptions.append(f"fps {frame_rate:g} given ({said})")
    elif motion.samples_per_second is not None:
        frame_rate = check_fps(motion.samples_per_second, amc_file, ":SAMPLES-PER-SECOND")
        fps_source = ":SAMPLES-PER-SECOND"
    else:
        frame_rate = DEFAULT_FPS
        fps_source = "default"
        assumptions.append(
            f"the AMC file stores no frame rate: {DEFAULT_FPS:g} fps assumed (the CMU"
            " database's usual rate; some of its takes are 60 fps): give the rate (fps:"
            " --fps on the command line, the frame rate field on the upload page) if the"
            " take was captured at another rate"
        )
    assumptions.append(
        "rotations about fixed axes in the listed order (dof, root order, axis): XYZ is"
        " Rz Ry Rx, the BVH channel order Z Y X; bone rotation G = G_parent C M C^-1"
    )
    if motion.angle_unit_source == "ASF":
        assumptions.append(
            f"AMC has neither :DEGREES nor :RADIANS; the ASF angle unit ({motion.angle_unit})"
            " is used"
        )
    if not motion.fully_specified:
        assumptions.append("AMC is not marked :FULLY-SPECIFIED; values read as absolute")
    if motion.first_frame_number != 0:
        assumptions.append(
            f"AMC frames are numbered from {motion.first_frame_number}; the motion's frame 0"
            " is the first frame in the file"
        )
    warnings = skeleton.warnings + motion.warnings
    n_frames = motion.span
    inserted = n_frames - motion.n_frames
    if inserted:
        warnings.append(
            f"{inserted} frame(s) absent from the AMC frame numbers ({motion.frame_gaps}"
            " gap(s)); every frame is placed at its number and the absent ones are missing"
            " samples"
        )
    root = skeleton.root
    if root.position.any() or root.orientation.any():
        warnings.append(
            "ASF root has a non-zero pre-set position/orientation; applied as a fixed"
            " offset of the whole motion (readers of the format disagree here)"
        )

    if up_axis is None:
        assumptions.append("the ASF declares no up axis; Y up (the Acclaim/CMU convention)")
    # Finite numbers can add up beyond float64 or float32 (a length or a translation of
    # 1e308): the positions are refused when not finite once cast to float32.
    with np.errstate(over="ignore", invalid="ignore"):
        positions, rotations = compute_pose(skeleton, motion, tree)
        _refuse_non_finite((positions * scale).astype(np.float32), motion, tree.names, amc_file)
    if up == "Z":
        positions = to_y_up(positions, up)
        # W G W^T: the body's axes turned with the world (kinematics.quaternions_to_y_up)
        rotations = Z_UP_TO_Y_UP @ rotations @ Z_UP_TO_Y_UP.T
    quaternions = matrices_to_quaternions(rotations)
    if inserted:
        # Frames at their numbers; the ones the file lacks are missing (NaN), as the C3D
        # and sensor CSV readers leave theirs.
        slots = motion.slots
        placed = np.full((n_frames, *positions.shape[1:]), np.nan)
        placed[slots] = positions
        positions = placed
        placed_q = np.full((n_frames, *quaternions.shape[1:]), np.nan)
        placed_q[slots] = quaternions
        quaternions = placed_q
    missing_share = float(inserted / n_frames)

    def rotation_axes(dof: list[str]) -> str:
        return "".join(d[1].upper() for d in dof if d in ROTATION_DOFS)

    rotation_orders = {"root": f"dof {rotation_axes(root.order) or '-'}, axis {root.axis_order}"}
    channel_layout = {"root": list(root.order)}
    for bone in skeleton.bones.values():
        rotation_orders[bone.name] = f"dof {rotation_axes(bone.dof) or '-'}, axis {bone.axis_order}"
        if bone.dof:
            channel_layout[bone.name] = list(bone.dof)
    sequences = [rotation_axes(root.order)] + [
        rotation_axes(b.dof) for b in skeleton.bones.values()
    ]

    report = IngestReport(
        format="asf_amc",
        file=amc_file,
        fps=frame_rate,
        n_frames=n_frames,
        n_points=len(tree.names),
        source_units=source_units,
        scale_to_metres=scale,
        up_axis=up,
        up_axis_source="format" if up_axis is None else "override",
        rotation_orders=rotation_orders,
        mixed_rotation_orders=_rotation_sequences_conflict(sequences),
        channel_layout=channel_layout,
        missing_share=dict.fromkeys(tree.names, missing_share),
        assumptions=assumptions,
        warnings=warnings,
        extra={
            "asf_file": asf_file,
            "skeleton_name": skeleton.name,
            "asf_version": skeleton.version,
            "n_bones": len(skeleton.bones),
            "units": dict(skeleton.units),
            "length_multiplier": skeleton.length_multiplier,
            "asf_angle_unit": skeleton.angle_unit,
            "amc_angle_unit": motion.angle_unit,
            "fully_specified": motion.fully_specified,
            "first_frame_number": motion.first_frame_number,
            "last_frame_number": motion.first_frame_number + n_frames - 1,
            "n_file_frames": motion.n_frames,
            "inserted_frames": inserted,
            "fps_source": fps_source,
            "end_sites": sum(tree.is_end_site),
        },
    )
    return Motion(
        positions=(positions * scale).astype(np.float32),
        orientations=quaternions.astype(np.float32),
        fps=frame_rate,
        names=tuple(tree.names),
        parents=tuple(tree.parents),
        is_end_site=np.array(tree.is_end_site, dtype=bool),
        metadata={"format": "asf_amc", "asf": asf_file, "skeleton": skeleton.name},
        report=report,
    )


__all__ = [
    "DEFAULT_FPS",
    "AmcMotion",
    "AsfSkeleton",
    "parse_amc",
    "parse_asf",
    "read_asf_amc",
]
